// What the controller sends to the plant (controller-spec §0, §4.1: u = [Ṫ*; ṡ*]). Held by the plant
// between controller steps.
#pragma once

#include <Eigen/Core>

namespace jetsim::signals {

struct ActuatorCommand {
  Eigen::VectorXd thrust_rate_Nps;  ///< Ṫ* [N/s] per jet (RobotModel::jets order), before fault injection
  Eigen::VectorXd joint_velocity;   ///< ṡ* [rad/s] per controlled joint (RobotModel::joints order)
  /// The joint servo's velocity-error integral leaks while a body touches the ground (the controller asks for
  /// it while settling after a landing; see control/joint_servo.hpp).
  bool joint_integral_leak = false;
  /// The feet wrenches the controller's contact QP planned for this step (left 6, right 6; world axes, force
  /// then torque about the sole origin), valid when `contact_wrench_planned`. The plant's balancing joint
  /// servo tracks them (control/joint_servo.hpp); without a plan it tracks the measured wrenches.
  Eigen::Matrix<double, 12, 1> contact_wrench_W = Eigen::Matrix<double, 12, 1>::Zero();
  bool contact_wrench_planned = false;
  /// The joint servo may balance (pick the feet wrenches with the torques) while both feet touch the ground.
  /// The controller allows it while standing, not during a take-off (the ground forces go to zero, and soles
  /// scuffing the ground after the lift-off got kicks from it) nor while a landing after a failure shares the
  /// load with the jets (every joint is held at its posture there, the soles carry only what the jets cannot
  /// balance).
  bool joint_balancing = false;
  /// Without balancing, with both feet down, the joint servo takes the measured net feet wrench split between the
  /// feet as planned (the split is the closed chain's internal force). The controller asks for it during a take-off
  /// (docs/decisions/023-joint-control-from-readings.md).
  bool joint_feet_split_planned = false;

  ActuatorCommand() = default;
  /// All-zero command sized for the robot.
  ActuatorCommand(int n_joints, int n_jets) { resize(n_joints, n_jets); }
  /// Sizes and zeroes both vectors. Copy-assigning between objects of the same sizes does not allocate.
  void resize(int n_joints, int n_jets);

  int nJoints() const { return static_cast<int>(joint_velocity.size()); }
  int nJets() const { return static_cast<int>(thrust_rate_Nps.size()); }
};

}  // namespace jetsim::signals
