// Feet contact for the balancing and take-off phase (controller-spec §4.10, §4.11, §5.3): the contact state
// from the measured feet wrenches; the rows a foot's contact wrench must satisfy are signals/contact_wrench.hpp.
//
// Contact state (spec §5.3): a foot is in contact when its measured vertical force exceeds 3.5 N; both
// feet in contact = "feetContactIsActive"; "landed" becomes true only when contact comes back after a
// flight phase (a robot that starts standing has not landed).
#pragma once

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"
#include "jetsim/signals/contact_wrench.hpp"

namespace jetsim::control {

/// The sole's wrench rows live in signals (the balancing joint servo uses them too).
using signals::ContactWrenchConstraints;
using signals::ContactWrenchSettings;

enum class ContactPhase { Flight, OneFoot, BothFeet };

/// Contact flags from the measured feet forces (world z), per control step.
class ContactState {
 public:
  explicit ContactState(double threshold_N = 3.5) : threshold_N_(threshold_N) {}
  /// f_z of the left and right foot [N]; returns the phase after this step.
  ContactPhase update(double fz_left_N, double fz_right_N);
  ContactPhase phase() const { return phase_; }
  bool bothFeet() const { return phase_ == ContactPhase::BothFeet; }     // feetContactIsActive
  bool oneFootOrMore() const { return phase_ != ContactPhase::Flight; }  // oneFootIsInContact
  bool landed() const { return landed_; }                                // contact back after a flight
  bool hasFlown() const { return flown_; }
  /// Starts standing on both feet (a robot placed on the ground at t = 0 has not flown).
  void startStanding() {
    phase_ = ContactPhase::BothFeet;
    flown_ = landed_ = false;
  }
  void reset() { *this = ContactState(threshold_N_); }

 private:
  double threshold_N_;
  ContactPhase phase_ = ContactPhase::Flight;
  bool flown_ = false, landed_ = false;
};

}  // namespace jetsim::control
