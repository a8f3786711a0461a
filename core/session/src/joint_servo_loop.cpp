#include "jetsim/session/joint_servo_loop.hpp"

#include <tuple>

namespace jetsim::session {

JointServoLoop::JointServoLoop(sim::Plant& plant, const model::RobotModel& model,
                               const control::JointServoSettings& settings, double gravity)
    : plant_(plant), servo_(model, settings, gravity) {
  std::tie(ratio_, contact_ratio_) = servo_.settings().stepsPerPeriod(plant.settings().world.dt);
  readings_.resize(model.dofs(), static_cast<int>(model.jets.size()));
  hold_.resize(model.dofs(), static_cast<int>(model.jets.size()));
}

void JointServoLoop::reset() {
  servo_.reset();
  plant_.senseForServo(readings_);
  plant_.applyJointTorque(servo_.updateFromReadings(readings_, hold_, plant_.settings().world.dt));
  plant_.startIntegration();
  servo_.reset();  // the first step updates again, from the started state
  k_servo_ = -1;
}

bool JointServoLoop::due() {
  if (k_servo_ < 0) return true;
  const long since = plant_.stepCount() - k_servo_;
  if (since >= (servo_.inContact() ? contact_ratio_ : ratio_)) return true;
  if (servo_.inContact()) return false;
  plant_.senseFeetForServo(feet_);  // a touchdown between two air periods
  const double load = servo_.settings().contact_load_N;
  return feet_[0][2] > load || feet_[1][2] > load;
}

void JointServoLoop::step(const signals::ActuatorCommand& command, int n) {
  for (int i = 0; i < n; ++i) {
    if (due()) {
      const long k = plant_.stepCount();
      const double dt = plant_.settings().world.dt;
      const double Ts = k_servo_ < 0 ? dt : static_cast<double>(k - k_servo_) * dt;
      k_servo_ = k;
      plant_.senseForServo(readings_);
      plant_.applyJointTorque(servo_.updateFromReadings(readings_, command, Ts));
    }
    plant_.step();
  }
}

}  // namespace jetsim::session
