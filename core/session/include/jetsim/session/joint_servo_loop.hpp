// The joint servo's loop around the plant (architecture.md "Joint control"): between two control steps it samples
// the robot's sensors and sends the servo's torques to the plant's joint drives, every servo period (10 ms in
// the air, 1 ms while a foot's force sensor reads a load; the feet sensors are polled at every physics step so
// that a touchdown switches the rate at once). The servo (control/joint_servo.hpp) sees readings only.
#pragma once

#include <array>

#include "jetsim/control/joint_servo.hpp"
#include "jetsim/sim/plant.hpp"

namespace jetsim::session {

class JointServoLoop {
 public:
  /// `model` and `gravity` are the controller's; `plant` must outlive the loop. The servo periods must be whole
  /// multiples of the plant's physics step (InputError naming them otherwise).
  JointServoLoop(sim::Plant& plant, const model::RobotModel& model, const control::JointServoSettings& settings,
                 double gravity);

  /// After plant.reset(): the first torque from the initial readings, then the plant's leapfrog start with it.
  void reset();
  /// `n` physics steps with `command` held (its thrust rates must already be applied to the plant).
  void step(const signals::ActuatorCommand& command, int n = 1);

  const control::JointServo& servo() const { return servo_; }

 private:
  bool due();
  sim::Plant& plant_;
  control::JointServo servo_;
  signals::SensorReadings readings_;
  std::array<Vec6, 2> feet_{Vec6::Zero(), Vec6::Zero()};
  signals::ActuatorCommand hold_;  // zero command for the first torque
  int ratio_ = 10, contact_ratio_ = 1;
  long k_servo_ = -1;  // physics step of the last update (-1: none since reset)
};

}  // namespace jetsim::session
