// Sizing of the plain value types (signals/*.hpp).
#include "jetsim/signals/actuator_command.hpp"
#include "jetsim/signals/plant_truth.hpp"
#include "jetsim/signals/sensor_readings.hpp"

namespace jetsim::signals {

void SensorReadings::configuration(Configuration& q) const {
  q.p_WB = p_WB;
  q.R_WB = R_WB;
  q.s = s;
}

void SensorReadings::state(Configuration& q, Velocity& nu) const {
  configuration(q);
  nu.segment<3>(0) = v_WB;
  nu.segment<3>(3) = omega_WB;
  nu.tail(s.size()) = s_dot;
}

void SensorReadings::resize(int n_joints, int n_jets) {
  t = 0.0;
  p_WB.setZero();
  R_WB.setIdentity();
  v_WB.setZero();
  omega_WB.setZero();
  s = Eigen::VectorXd::Zero(n_joints);
  s_dot = Eigen::VectorXd::Zero(n_joints);
  for (Vec6& w : wrench_feet_W) w.setZero();
  thrust_N = Eigen::VectorXd::Zero(n_jets);
  rpm = Eigen::VectorXd::Zero(n_jets);
}

void ActuatorCommand::resize(int n_joints, int n_jets) {
  thrust_rate_Nps = Eigen::VectorXd::Zero(n_jets);
  joint_velocity = Eigen::VectorXd::Zero(n_joints);
  joint_integral_leak = false;
  contact_wrench_W.setZero();
  contact_wrench_planned = false;
  joint_balancing = false;
}

void PlantTruth::resize(int n_jets) {
  t = 0.0;
  thrust_N = Eigen::VectorXd::Zero(n_jets);
  thrust_dot_Nps = Eigen::VectorXd::Zero(n_jets);
  thrust_rate_applied_Nps = Eigen::VectorXd::Zero(n_jets);
  throttle = Eigen::VectorXd::Zero(n_jets);
  rpm_true = Eigen::VectorXd::Zero(n_jets);
  fault.assign(static_cast<std::size_t>(n_jets), FaultKind::Clear);
  rpm_sensor_fault.assign(static_cast<std::size_t>(n_jets), 0);
}

}  // namespace jetsim::signals
