#include "jetsim/control/contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "jetsim/common/error.hpp"

namespace jetsim::control {

ContactPhase ContactState::update(double fz_left_N, double fz_right_N) {
  const int feet = (fz_left_N > threshold_N_ ? 1 : 0) + (fz_right_N > threshold_N_ ? 1 : 0);
  const ContactPhase next = feet == 2   ? ContactPhase::BothFeet
                            : feet == 1 ? ContactPhase::OneFoot
                                        : ContactPhase::Flight;
  if (next == ContactPhase::Flight) flown_ = true;  // in the air now (or from the start)
  landed_ = flown_ && next != ContactPhase::Flight;
  phase_ = next;
  return phase_;
}

}  // namespace jetsim::control
