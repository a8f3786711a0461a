// Joint velocity servo of the controller (controller-spec §4.10, flight version; architecture.md "Joint control").
//
// The flight controller commands joint velocities ṡ*; the robot's joints are torque driven (the plant's joint
// drives apply the torque this servo sends, sim/plant.hpp). The servo works from the readings alone: the estimated
// base state, the joint encoders, the measured thrusts along the model's jet axes and the measured feet wrenches
// (updateFromReadings). Every servo period (in the air 10 ms, as in the spec; 1 ms while a foot carries more than
// `contact_load_N`) this servo
//   1. integrates the velocity error with forward Euler, E_v ← clamp(E_v + Ts·(ṡ − ṡ*)_(previous), ±50°);
//      when asked (ActuatorCommand::joint_integral_leak) and a body touches the ground, the integral then
//      leaks, E_v ← (1 − Ts/τ_leak) E_v;
//   2. asks for the joint acceleration s̈* = −(k_p ė_v + k_i E_v) (k_i_contact on the ground);
//   3. finds the torque whose forward-dynamics joint acceleration is closest to it,
//        s̈(τ) = Sᵀ M⁻¹ (Q_ext − h + S τ),   min ½‖s̈(τ) − s̈*‖² + ½ w_τ ‖τ‖²,
//      with Q_ext the generalized external force (jets, and the ground through the measured contact
//      wrenches: on the ground the weight is carried by the feet and the joints must hold it),
//      (with both feet down and ActuatorCommand::joint_feet_split_planned, the measured net wrench split between
//      the feet as planned: fed back as measured, the split, the legs' internal force, is a neutral mode that the
//      readings' noise drove to 30-55 N in every take-off; docs/decisions/023-joint-control-from-readings.md),
//      i.e. the spec's torque QP, solved in closed form and then clamped to ±τ_max (the bound is rarely
//      active in flight: joint loads are a few N·m against the 50 N·m limit). With the mass matrix in
//      blocks M = [[M_bb, M_bs], [M_sb, M_ss]] and the joint-space inertia Λ = M_ss − M_sb M_bb⁻¹ M_bs
//      (G = Λ⁻¹), the unweighted optimum is τ₀ = Λ s̈* − b_s + M_sb M_bb⁻¹ b_b: matrix–vector products
//      and one 6×6 solve. A torque weight w > 0 gives (1 + w Λ²) τ = τ₀ instead (a 23×23 solve); the
//      default is the spec's w = 1e-3 + 1e-4 (about 5 % of a physics step); w = 0 takes the cheap path;
//   4. rate-limits the command, τ_cmd ← τ_cmd + clamp(τ − τ_cmd, ±τ̇_max·Ts) (first command: τ itself).
// Balancing (spec §4.10, balancing version; `balancing`, on by default): while both feet touch the ground and the
// command allows it (ActuatorCommand::joint_balancing), step 3
// instead picks the torques and the wrenches w of the feet in contact together, x = (w, τ), from
//      ν̇(x) = M⁻¹ (Q_ext − h + Σ_F J_Fᵀ w_F + S τ)
//      min ½‖Sᵀ ν̇ − s̈*‖² + ½ w_a Σ_F ‖J_F ν̇ + J̇_F ν‖² + ½ w_w Σ_F ‖w_F − w_F*‖² + ½ (w_τ + reg) ‖τ‖²
//      s.t. C_F w_F ≤ d (friction cone, torsional friction, f_z ≥ f_z,min, CoP in the sole; signals/
//           contact_wrench.hpp), |τ| ≤ τ_max,
// with J_F the sole frames' mixed Jacobians, w_F* the wrenches the controller's contact QP planned (or the
// measured ones when it sent none) and Q_ext without the feet. The feet-acceleration task makes the torques
// consistent with soles at rest under the chosen wrenches, so the ground answers with about those wrenches:
// the legs no longer squeeze the ground with internal forces the rows forbid. Without balancing (or if the QP
// fails) the measured feet wrenches enter Q_ext and step 3 is the closed form above.
// The torque is held until the next servo period. Why this and not a decoupled PI per joint: the
// arms carry 1.7 kg turbines on 0.28 m levers and the base floats, so the same gains on every joint only
// give the same closed-loop response when the coupling through M is inverted, as the spec does.
#pragma once

#include <Eigen/Cholesky>
#include <array>

#include <string>
#include <utility>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/qp/active_set_solver.hpp"
#include "jetsim/signals/actuator_command.hpp"
#include "jetsim/signals/contact_wrench.hpp"
#include "jetsim/signals/sensor_readings.hpp"

namespace jetsim::control {

struct JointServoSettings {
  double k_p = 31.6227766;  // [1/s]   velocity gain, 2·√250
  double k_i = 250.0;       // [1/s²]  integral gain (flight)
  // [1/s²] integral gain while a foot touches the ground: standing on the soles, the flight's 250 sits at the edge
  // of stability (docs/decisions/001-joint-servo-rates.md).
  double k_i_contact = 100.0;
  // [s] time constant with which the integral leaks on the ground when the command asks for it (0: never).
  // Standing on both feet the legs close a kinematic chain, and the integral of joint errors the stance cannot
  // undo (a landing's impact deflection, legs held in their touchdown posture) does not move the joints:
  // without the leak, landed robots rocked heel to toe with growing amplitude until they fell
  // (docs/decisions/011-servo-integral-leak.md).
  double integral_leak_contact_s = 2.0;
  double integral_limit_rad = 50.0 * M_PI / 180.0;  // [rad] clamp of the velocity-error integral
  double torque_limit_Nm = 50.0;                    // [N m]
  double torque_rate_limit_Nmps = 300.0;            // [N m/s]
  double torque_weight = 1e-3;                      // w_τ of the torque QP
  double regularization = 1e-4;                     // added to the Hessian
  // [s] servo period in the air (a multiple of the physics step): the spec's torque loop runs with the
  // controller at 100 Hz and its torques are held for the 10 physics steps in between
  // (docs/decisions/001-joint-servo-rates.md).
  double period_s = 0.01;
  // [s] servo period while any body touches the ground: with the torques held for 10 ms the standing ankle loop
  // oscillates, so on the ground the servo runs with every 1 ms physics step (docs/decisions/001-joint-servo-rates.md;
  // tests/sim/test_plant.cpp, StandsOnTheGroundWithJetsOff, checks standing at the defaults).
  double contact_period_s = 0.001;
  // Balancing torque QP while a foot touches the ground (see the header comment).
  bool balancing = true;
  double balancing_feet_weight = 50.0;  // w_a, on the soles' accelerations [(m/s²)⁻², (rad/s²)⁻²]
  // w_w, on the distance to the planned wrenches [N⁻², (N m)⁻²]. The spec's 1 makes the wrench a state the
  // joints barely move, and a landed robot rocked heel to toe until it fell (docs/decisions/012-balancing-servo.md).
  double balancing_wrench_weight = 1e-4;
  signals::ContactWrenchSettings contact;  // the rows of each sole (the session copies the controller's)
  // [N] a foot whose measured normal force exceeds this is in contact: it selects the contact period, k_i_contact,
  // the leak and the feet of step 3. 0: any load (a lift-off then stays at the contact rate until the last touch,
  // docs/decisions/023-joint-control-from-readings.md).
  double contact_load_N = 0.0;
  std::string left_foot_frame = "l_sole", right_foot_frame = "r_sole";  // the frames of the feet wrenches
  void validate() const;                   // throws InputError naming the field
  /// Both periods whole multiples of the physics step `dt` [s] (InputError naming the period otherwise); returns
  /// the physics steps per period (in the air, in contact).
  std::pair<int, int> stepsPerPeriod(double dt) const;
};

/// The feet a servo update sees: for each foot touching the ground (count of them, left first), its sole
/// frame's mixed Jacobian, orientation, bias acceleration J̇ν, the measured wrench and the wrench to track
/// (both world axes, about the sole origin).
struct ServoFeet {
  int count = 0;
  std::array<dynamics::Jacobian, 2> J;
  std::array<Mat3, 2> R_WS{Mat3::Identity(), Mat3::Identity()};
  std::array<Vec3, 2> p_WS{Vec3::Zero(), Vec3::Zero()};  ///< sole origins, world
  std::array<Vec6, 2> bias_acceleration{Vec6::Zero(), Vec6::Zero()};
  std::array<Vec6, 2> wrench_measured{Vec6::Zero(), Vec6::Zero()};
  std::array<Vec6, 2> wrench_reference{Vec6::Zero(), Vec6::Zero()};
  bool split_planned = false;  ///< closed form with both feet: the measured net wrench, split as wrench_reference
};

class JointServo {
 public:
  /// `model` is the controller's (nominal) model, `gravity` [m/s²] its gravity; both must outlive the servo.
  JointServo(const model::RobotModel& model, const JointServoSettings& settings, double gravity = 9.81);

  void reset();
  /// One servo update from the readings (architecture.md "Joint control"): the configuration and velocity are the
  /// readings' estimate, Q_ext = Σ_k J_kᵀ T_k a_k with the measured thrusts along the model's jet axes, and each foot
  /// whose measured normal force exceeds contact_load_N brings its measured wrench (and the command's planned one).
  /// `Ts` [s] since the previous update. Allocation-free.
  const Eigen::VectorXd& updateFromReadings(const signals::SensorReadings& readings,
                                            const signals::ActuatorCommand& command, double Ts);
  /// Whether the last readings had a foot in contact (the session then runs the servo at contact_period_s).
  bool inContact() const { return in_contact_; }
  /// One servo update, `Ts` [s] after the previous one (the integral and the rate limit use it). `dyn`
  /// must hold the current configuration (setConfiguration called); `nu` is the current velocity; `Q_ext`
  /// the generalized external force (nv), e.g. Σ J_kᵀ f_k of the jets and the measured contact wrenches;
  /// `in_contact` selects k_i_contact instead of k_i; `leak` (with `in_contact`) lets the integral leak.
  /// `feet` (optional) are the feet touching the ground, whose wrenches `Q_ext` must not contain: with
  /// `balancing` and `balance`, when both feet touch, they are chosen by the balancing QP, otherwise their
  /// measured wrenches are added to Q_ext.
  const Eigen::VectorXd& update(dynamics::FloatingBaseDynamics& dyn, const Velocity& nu,
                                const Eigen::VectorXd& s_dot_ref, const Eigen::VectorXd& Q_ext, double Ts,
                                bool in_contact = false, bool leak = false, const ServoFeet* feet = nullptr,
                                bool balance = true);
  const Eigen::VectorXd& torque() const { return tau_cmd_; }
  /// Whether the last update solved the balancing QP, and the feet wrenches it chose (left, right).
  bool balanced() const { return balanced_; }
  const Vec6& balancingWrench(int i) const { return w_bal_[static_cast<std::size_t>(i)]; }
  long balancingFailures() const { return balancing_failures_; }
  const Eigen::VectorXd& velocityErrorIntegral() const { return E_v_; }
  const JointServoSettings& settings() const { return settings_; }

 private:
  JointServoSettings settings_;
  const model::RobotModel& model_;
  int n_ = 0, nv_ = 0;
  // updateFromReadings: the model's dynamics at the estimated state, and what it hands to update()
  dynamics::FloatingBaseDynamics dyn_;
  Configuration q_;
  Velocity nu_;
  Eigen::VectorXd Q_ext_;
  dynamics::Jacobian J_;
  ServoFeet feet_;
  int foot_frame_[2] = {-1, -1};
  bool in_contact_ = false;
  bool first_ = true;
  Eigen::VectorXd E_v_, e_v_prev_, s_ddot_ref_, b_, tau_, tau_cmd_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Mbb_inv_Mbs_;
  Eigen::MatrixXd Lambda_, H_;
  Eigen::LLT<Mat6> llt_Mbb_;
  Eigen::LLT<Eigen::MatrixXd> llt_H_;
  // balancing QP (both feet on the ground)
  void addFeetWrenches(const ServoFeet& feet);                           // step 3's feet into b_ (closed form)
  void closedFormTorque(const Eigen::MatrixXd& M);                       // step 3 → tau_ (b_ holds the feet)
  bool solveBalancing(const Eigen::MatrixXd& M, const ServoFeet& feet);  // step 3 by the balancing QP
  signals::ContactWrenchConstraints rows_;
  Eigen::LLT<Eigen::MatrixXd> llt_M_;
  Eigen::MatrixXd M_inv_, G_, F_, C_W_;
  Eigen::VectorXd a0_, aF0_, r_s_;
  qp::Problem problem_;
  qp::ActiveSetSolver solver_;
  std::array<Vec6, 2> w_bal_{Vec6::Zero(), Vec6::Zero()};
  bool balanced_ = false;
  long balancing_failures_ = 0;
};

}  // namespace jetsim::control
