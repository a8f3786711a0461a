// What the robot knows about the ground, from its readings alone (docs/ground.md "Ground estimate"): the contact
// phase from the measured feet forces, and from the measured configuration the CoM, the soles' poses and
// clearance, the base attitude that would lay the soles flat, and the CoM's offset from each sole.
#pragma once

#include "jetsim/common/configuration.hpp"
#include "jetsim/common/spatial.hpp"
#include "jetsim/control/contact.hpp"
#include "jetsim/control/reference_generator.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/signals/sensor_readings.hpp"

namespace jetsim::control {

struct GroundEstimate {
  /// The reference generator's ground input (thrust_headroom_N is the caller's: it needs the detector)
  GroundInput input;
  ContactPhase phase = ContactPhase::Flight;
  SE3 X_sole[2];                                      ///< left, right sole frames in the world
  double com_sole_offset_m[4] = {0.0, 0.0, 0.0, 0.0};  ///< (p_G − c_L)_xy, (p_G − c_R)_xy, world axes
  double sole_tilt_deg[2] = {0.0, 0.0};               ///< angle of each sole's normal to the vertical
};

class GroundEstimator {
 public:
  /// `sole_frames`: the left and right sole frame indices of `model`; `cop_centre_S`: the centre of the soles'
  /// CoP rectangle in sole axes.
  GroundEstimator(const model::RobotModel& model, const int sole_frames[2], const Vec3& cop_centre_S);
  /// The soles' poses at q0 (the start of the feet-slip measure); `standing`: a robot placed on its feet.
  void reset(const Configuration& q0, bool standing);
  const GroundEstimate& update(const signals::SensorReadings& readings);
  const GroundEstimate& estimate() const { return estimate_; }
  const ContactState& contact() const { return contact_; }
  const Vec3& soleStart(int i) const { return sole_start_[i]; }

 private:
  dynamics::FloatingBaseDynamics kinematics_;  // measured configuration → CoM, soles
  Configuration q_;
  int sole_frame_[2];
  Vec3 cop_centre_S_;
  Vec3 sole_start_[2] = {Vec3::Zero(), Vec3::Zero()};
  ContactState contact_;
  GroundEstimate estimate_;
};

}  // namespace jetsim::control
