// The telemetry of one control step, filled by the session each tick (sizes fixed at construction, so the loop
// allocates nothing) and read by the log writer, the service and the renderer.
#pragma once

#include <array>

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"

namespace jetsim::telemetry {

/// Telemetry of one control step (sizes fixed at construction).
struct TelemetryFrame {
  double t = 0.0;                                   ///< [s] time of the readings
  Eigen::VectorXd thrust_N;                         ///< measured thrust per jet
  Eigen::VectorXd thrust_rate_cmd_Nps;              ///< Ṫ* commanded at this step
  Eigen::VectorXd rpm_meas, rpm_ref;                ///< detector inputs
  Eigen::VectorXd window_mean_rpm;                  ///< detector ē
  Eigen::VectorXi status;                           ///< signals::JetStatus: 0 healthy, 1 fault, 2 off, 3–5 isolation
  Eigen::VectorXd capacity;                         ///< detector's delivered share of the healthy thrust (1 healthy)
  double linear_momentum_error = 0.0;               ///< [kg m/s]
  double angular_momentum_error = 0.0;              ///< [kg m²/s]
  double joint_error = 0.0;                         ///< ‖s − s_d‖ [rad]
  Vec3 com = Vec3::Zero(), com_ref = Vec3::Zero();  ///< [m]
  Vec3 rpy = Vec3::Zero(), rpy_ref = Vec3::Zero();  ///< [rad] base roll/pitch/yaw, smoothed reference
  Vec3 base_position = Vec3::Zero();                ///< [m] base-link origin (world), measured
  Eigen::VectorXd joint_positions;                  ///< [rad] measured s (controlled-joint order)
  Eigen::VectorXd joint_references;                 ///< [rad] smoothed s_d
  Eigen::VectorXd thrust_true_N;                    ///< true thrust per jet (plant truth, for logs only)
  double com_error = 0.0;                           ///< [m]
  double attitude_error_rad = 0.0;                  ///< angle of R_dᵀ R_B [rad]
  double angular_rate_radps = 0.0;                  ///< ‖ω_B‖ [rad/s] (measured)
  double weight_momentum = 0.0;
  int qp_status = 0;  ///< qp::Status as int (0 = solved)
  int qp_iterations = 0;
  double qp_solve_time_us = 0.0;
  double controller_step_us = 0.0;  ///< wall time of controller.step
  // ground (scenarios with world.ground)
  int contact_phase = 0;  ///< 0 flight, 1 one foot, 2 both feet (from the measured feet forces)
  std::array<Vec6, 2> foot_wrench{Vec6::Zero(), Vec6::Zero()};  ///< measured (left, right), world axes, about the soles
  Eigen::Matrix<double, 12, 1> foot_wrench_cmd = Eigen::Matrix<double, 12, 1>::Zero();  ///< f̂_c of the contact QP
  double sole_tilt_deg[2] = {0.0, 0.0};  ///< angle of each sole's normal to the vertical
  double sole_clearance_m = 0.0;         ///< height of the lowest sole origin
  /// (p_G − c_F)_xy, world axes: the CoM's horizontal offset from each sole's CoP-rectangle centre c_F
  /// (left x, y, right x, y)
  double com_sole_offset_m[4] = {0.0, 0.0, 0.0, 0.0};
  bool shared_settle = false;  ///< the controller's shared settle ran (a landing after a failure)
  double settle_sigma = 0.0;   ///< its throttle-down factor σ
  /// max (C w − d) of the contact rows this step over the loaded feet (f_z > 3.5 N) for the measured wrenches,
  /// and over the contact QP's planned ones (0 when no foot is loaded / the contact QP did not run)
  double row_violation_meas = 0.0, row_violation_cmd = 0.0;
  bool landing = false, takeoff = false;
  int landing_posture_jet = -1;  ///< jet whose landing posture is the postural reference (0-based), −1 none
  /// the controller's wrench estimate d̂ (force [N], moment [N m], world-aligned, about the CoM; 0 when off)
  Vec6 wrench_estimate = Vec6::Zero();
};

}  // namespace jetsim::telemetry
