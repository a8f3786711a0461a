#include "jetsim/sim/joint_servo.hpp"

#include <algorithm>

#include "jetsim/common/error.hpp"

namespace jetsim::sim {

void JointServoSettings::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0)) throwInputError("joint_servo", std::string(name) + " must be > 0, got " + std::to_string(v));
  };
  positive(k_p, "k_p");
  positive(integral_limit_rad, "integral_limit_rad");
  positive(torque_limit_Nm, "torque_limit_Nm");
  positive(torque_rate_limit_Nmps, "torque_rate_limit_Nmps");
  positive(period_s, "period_s");
  positive(contact_period_s, "contact_period_s");
  if (!(k_i >= 0.0)) throwInputError("joint_servo", "k_i must be >= 0");
  if (!(k_i_contact >= 0.0)) throwInputError("joint_servo", "k_i_contact must be >= 0");
  if (!(integral_leak_contact_s >= 0.0))
    throwInputError("joint_servo", "integral_leak_contact_s must be >= 0 (0: no leak)");
  if (!(torque_weight >= 0.0) || !(regularization >= 0.0))
    throwInputError("joint_servo", "torque_weight and regularization must be >= 0");
}

JointServo::JointServo(const model::RobotModel& model, const JointServoSettings& settings)
    : settings_(settings), n_(model.dofs()), nv_(model.nv()) {
  settings_.validate();
  E_v_ = Eigen::VectorXd::Zero(n_);
  e_v_prev_ = Eigen::VectorXd::Zero(n_);
  s_ddot_ref_ = Eigen::VectorXd::Zero(n_);
  tau_ = Eigen::VectorXd::Zero(n_);
  tau_cmd_ = Eigen::VectorXd::Zero(n_);
  b_ = Eigen::VectorXd::Zero(nv_);
  Mbb_inv_Mbs_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n_);
  Lambda_ = Eigen::MatrixXd::Zero(n_, n_);
  H_ = Eigen::MatrixXd::Zero(n_, n_);
  llt_H_ = Eigen::LLT<Eigen::MatrixXd>(n_);
}

void JointServo::reset() {
  first_ = true;
  E_v_.setZero();
  e_v_prev_.setZero();
  tau_cmd_.setZero();
}

const Eigen::VectorXd& JointServo::update(dynamics::FloatingBaseDynamics& dyn, const Velocity& nu,
                                          const Eigen::VectorXd& s_dot_ref, const Eigen::VectorXd& Q_ext, double Ts,
                                          bool in_contact, bool leak) {
  if (!(Ts > 0.0)) throwInputError("joint_servo", "update interval must be > 0, got " + std::to_string(Ts));
  const double E_max = settings_.integral_limit_rad;
  // 1. integral of the previous error (forward Euler), saturated; on the ground it then leaks
  E_v_ = (E_v_ + Ts * e_v_prev_).cwiseMax(-E_max).cwiseMin(E_max);
  const double tau_leak = settings_.integral_leak_contact_s;
  if (in_contact && leak && tau_leak > 0.0) E_v_ *= std::max(0.0, 1.0 - Ts / tau_leak);
  e_v_prev_ = nu.tail(n_) - s_dot_ref;
  // 2. desired joint acceleration
  s_ddot_ref_ = -(settings_.k_p * e_v_prev_ + (in_contact ? settings_.k_i_contact : settings_.k_i) * E_v_);
  // 3. torque QP in closed form (see the header): τ₀ = Λ s̈* − b_s + M_sb M_bb⁻¹ b_b, b = Q_ext − h
  const Eigen::MatrixXd& M = dyn.computeMassMatrix();
  b_ = Q_ext - dyn.computeBiasForces(nu);
  llt_Mbb_.compute(M.topLeftCorner<6, 6>());
  const auto M_bs = M.topRightCorner(6, n_);
  const auto M_ss = M.bottomRightCorner(n_, n_);
  const Vec6 y = llt_Mbb_.solve(b_.head<6>() - M_bs * s_ddot_ref_);  // M_bb⁻¹ (b_b − M_bs s̈*)
  tau_.noalias() = M_ss * s_ddot_ref_;
  tau_.noalias() += M_bs.transpose() * y;
  tau_ -= b_.tail(n_);
  const double w = settings_.torque_weight + settings_.regularization;
  if (w > 0.0) {  // (1 + w Λ²) τ = τ₀
    Mbb_inv_Mbs_ = M_bs;
    llt_Mbb_.solveInPlace(Mbb_inv_Mbs_);
    Lambda_ = M_ss;
    Lambda_.noalias() -= M_bs.transpose() * Mbb_inv_Mbs_;
    // Λ is symmetric, so Λ² = Λ Λᵀ: a symmetric rank update of the lower triangle (the half the LLT
    // reads) at half the cost of the full product.
    H_.setZero();
    H_.selfadjointView<Eigen::Lower>().rankUpdate(Lambda_, w);
    H_.diagonal().array() += 1.0;
    llt_H_.compute(H_);
    llt_H_.solveInPlace(tau_);
  }
  const double tau_max = settings_.torque_limit_Nm;
  tau_ = tau_.cwiseMax(-tau_max).cwiseMin(tau_max);
  // 4. rate limit
  if (first_) {
    tau_cmd_ = tau_;
    first_ = false;
  } else {
    const double d_max = settings_.torque_rate_limit_Nmps * Ts;
    tau_cmd_ += (tau_ - tau_cmd_).cwiseMax(-d_max).cwiseMin(d_max);
  }
  return tau_cmd_;
}

}  // namespace jetsim::sim
