// Low-level joint velocity servo of the plant (controller-spec §4.10, flight version).
//
// The flight controller commands joint velocities ṡ*; the robot's joints are torque driven. Every servo
// period (in the air 10 ms, as in the spec; 1 ms while a body touches the ground) this servo
//   1. integrates the velocity error with forward Euler, E_v ← clamp(E_v + Ts·(ṡ − ṡ*)_(previous), ±50°);
//      when asked (ActuatorCommand::joint_integral_leak) and a body touches the ground, the integral then
//      leaks, E_v ← (1 − Ts/τ_leak) E_v;
//   2. asks for the joint acceleration s̈* = −(k_p ė_v + k_i E_v) (k_i_contact on the ground);
//   3. finds the torque whose forward-dynamics joint acceleration is closest to it,
//        s̈(τ) = Sᵀ M⁻¹ (Q_ext − h + S τ),   min ½‖s̈(τ) − s̈*‖² + ½ w_τ ‖τ‖²,
//      with Q_ext the generalized external force (jets, and the ground through the measured contact
//      wrenches: on the ground the weight is carried by the feet and the joints must hold it),
//      i.e. the spec's torque QP, solved in closed form and then clamped to ±τ_max (the bound is rarely
//      active in flight: joint loads are a few N·m against the 50 N·m limit). With the mass matrix in
//      blocks M = [[M_bb, M_bs], [M_sb, M_ss]] and the joint-space inertia Λ = M_ss − M_sb M_bb⁻¹ M_bs
//      (G = Λ⁻¹), the unweighted optimum is τ₀ = Λ s̈* − b_s + M_sb M_bb⁻¹ b_b: matrix–vector products
//      and one 6×6 solve. A torque weight w > 0 gives (1 + w Λ²) τ = τ₀ instead (a 23×23 solve); the
//      default is the spec's w = 1e-3 + 1e-4 (about 5 % of a physics step); w = 0 takes the cheap path;
//   4. rate-limits the command, τ_cmd ← τ_cmd + clamp(τ − τ_cmd, ±τ̇_max·Ts) (first command: τ itself).
// The torque is held until the next servo period. Why this and not a decoupled PI per joint: the
// arms carry 1.7 kg turbines on 0.28 m levers and the base floats, so the same gains on every joint only
// give the same closed-loop response when the coupling through M is inverted, as the spec does.
#pragma once

#include <Eigen/Cholesky>

#include "jetsim/dynamics/floating_base_dynamics.hpp"

namespace jetsim::sim {

struct JointServoSettings {
  double k_p = 31.6227766;  // [1/s]   velocity gain, 2·√250
  double k_i = 250.0;       // [1/s²]  integral gain (flight)
  // [1/s²] integral gain while a foot touches the ground. Standing on the soles, k_i = 250 sits at the edge of
  // stability (the robot rocks heel to toe and drifts ~1.3 cm in 5 s); 50–200 all stand still (< 1 mm).
  double k_i_contact = 100.0;
  // [s] time constant with which the integral leaks on the ground when the command asks for it (0: never).
  // Standing on both feet the legs close a kinematic chain, and the integral of joint errors the stance cannot
  // undo (a landing's impact deflection, legs held in their touchdown posture) does not move the joints:
  // without the leak, landed robots rocked heel to toe with growing amplitude and 3 of 40 fell 2-13 s after
  // the touchdown, two of them 5-11 s after the jets were at idle (docs/ground.md, "Standing after a landing").
  double integral_leak_contact_s = 2.0;
  double integral_limit_rad = 50.0 * M_PI / 180.0;  // [rad] clamp of the velocity-error integral
  double torque_limit_Nm = 50.0;                    // [N m]
  double torque_rate_limit_Nmps = 300.0;            // [N m/s]
  double torque_weight = 1e-3;                      // w_τ of the torque QP
  double regularization = 1e-4;                     // added to the Hessian
  // [s] servo period in the air (a multiple of the physics step): the spec's torque loop runs with the
  // controller at 100 Hz and its torques are held for the 10 physics steps in between.
  double period_s = 0.01;
  // [s] servo period while any body touches the ground. Standing on the soles with the spec's gains and the
  // torques held for 10 ms, the ankle loop oscillated and the robot fell within 3 s, so on the ground the
  // servo runs with every 1 ms physics step (tests/sim/test_plant.cpp, StandsOnTheGroundWithJetsOff, checks
  // standing at the defaults).
  double contact_period_s = 0.001;
  void validate() const;  // throws InputError naming the field
};

class JointServo {
 public:
  JointServo(const model::RobotModel& model, const JointServoSettings& settings);

  void reset();
  /// One servo update, `Ts` [s] after the previous one (the integral and the rate limit use it). `dyn`
  /// must hold the current configuration (setConfiguration called); `nu` is the current velocity; `Q_ext`
  /// the generalized external force (nv), e.g. Σ J_kᵀ f_k of the jets and the measured contact wrenches;
  /// `in_contact` selects k_i_contact instead of k_i; `leak` (with `in_contact`) lets the integral leak.
  const Eigen::VectorXd& update(dynamics::FloatingBaseDynamics& dyn, const Velocity& nu,
                                const Eigen::VectorXd& s_dot_ref, const Eigen::VectorXd& Q_ext, double Ts,
                                bool in_contact = false, bool leak = false);
  const Eigen::VectorXd& torque() const { return tau_cmd_; }
  const Eigen::VectorXd& velocityErrorIntegral() const { return E_v_; }
  const JointServoSettings& settings() const { return settings_; }

 private:
  JointServoSettings settings_;
  int n_ = 0, nv_ = 0;
  bool first_ = true;
  Eigen::VectorXd E_v_, e_v_prev_, s_ddot_ref_, b_, tau_, tau_cmd_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Mbb_inv_Mbs_;
  Eigen::MatrixXd Lambda_, H_;
  Eigen::LLT<Mat6> llt_Mbb_;
  Eigen::LLT<Eigen::MatrixXd> llt_H_;
};

}  // namespace jetsim::sim
