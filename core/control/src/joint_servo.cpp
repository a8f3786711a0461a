#include "jetsim/control/joint_servo.hpp"

#include <algorithm>
#include <cmath>

#include "jetsim/common/error.hpp"

namespace jetsim::control {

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
  positive(balancing_feet_weight, "balancing_feet_weight");
  positive(balancing_wrench_weight, "balancing_wrench_weight");
  if (!(contact_load_N >= 0.0)) throwInputError("joint_servo", "contact_load_N must be >= 0");
  if (balancing && !(torque_weight + regularization > 0.0))
    throwInputError("joint_servo", "balancing needs torque_weight + regularization > 0 (a strictly convex QP)");
  contact.validate();
}

std::pair<int, int> JointServoSettings::stepsPerPeriod(double dt) const {
  int steps[2] = {0, 0};
  const std::pair<const char*, double> periods[] = {{"period_s", period_s}, {"contact_period_s", contact_period_s}};
  for (int i = 0; i < 2; ++i) {
    const auto& [name, period] = periods[i];
    const double ratio = period / dt;
    if (std::abs(ratio - std::round(ratio)) > 1e-9 || std::round(ratio) < 1)
      throwInputError("joint_servo", std::string(name) + " (" + std::to_string(period) +
                                         " s) must be a whole multiple of the physics step dt (" + std::to_string(dt) +
                                         " s)");
    steps[i] = static_cast<int>(std::lround(ratio));
  }
  return {steps[0], steps[1]};
}

// The factorizations are sized in the initializer list, not assigned: Eigen's LLT(size) leaves its info member
// unset, and move-assigning such an LLT reads it (undefined behaviour; an invalid enum load under UBSan).
JointServo::JointServo(const model::RobotModel& model, const JointServoSettings& settings, double gravity)
    : settings_(settings),
      model_(model),
      n_(model.dofs()),
      nv_(model.nv()),
      dyn_(model, gravity),
      llt_H_(n_),
      rows_(settings.contact),
      llt_M_(nv_) {
  settings_.validate();
  const std::string* names[2] = {&settings_.left_foot_frame, &settings_.right_foot_frame};
  for (int i = 0; i < 2; ++i)
    if (auto f = model.frameIndex(*names[i])) foot_frame_[i] = *f;
  q_ = Configuration::zero(n_);
  nu_ = Velocity::Zero(nv_);
  Q_ext_ = Eigen::VectorXd::Zero(nv_);
  J_ = dynamics::Jacobian::Zero(6, nv_);
  for (auto& J : feet_.J) J = dynamics::Jacobian::Zero(6, nv_);
  E_v_ = Eigen::VectorXd::Zero(n_);
  e_v_prev_ = Eigen::VectorXd::Zero(n_);
  s_ddot_ref_ = Eigen::VectorXd::Zero(n_);
  tau_ = Eigen::VectorXd::Zero(n_);
  tau_cmd_ = Eigen::VectorXd::Zero(n_);
  b_ = Eigen::VectorXd::Zero(nv_);
  Mbb_inv_Mbs_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n_);
  Lambda_ = Eigen::MatrixXd::Zero(n_, n_);
  H_ = Eigen::MatrixXd::Zero(n_, n_);
  M_inv_ = Eigen::MatrixXd::Zero(nv_, nv_);
  G_ = Eigen::MatrixXd::Zero(nv_, 12 + n_);
  F_ = Eigen::MatrixXd::Zero(12, 12 + n_);
  C_W_ = Eigen::MatrixXd::Zero(rows_.rows(), 6);
  a0_ = Eigen::VectorXd::Zero(nv_);
  aF0_ = Eigen::VectorXd::Zero(12);
  r_s_ = Eigen::VectorXd::Zero(n_);
  problem_.resize(12 + n_, 2 * rows_.rows());
  solver_.resize(12 + n_, 2 * rows_.rows());
}

void JointServo::reset() {
  first_ = true;
  in_contact_ = false;
  balanced_ = false;
  solver_.clearWarmStart();
  E_v_.setZero();
  e_v_prev_.setZero();
  tau_cmd_.setZero();
}

const Eigen::VectorXd& JointServo::updateFromReadings(const signals::SensorReadings& r,
                                                      const signals::ActuatorCommand& command, double Ts) {
  r.state(q_, nu_);
  dyn_.setConfiguration(q_);
  // the jets as the thrust sensors and the model see them (no true forces: architecture.md "Joint control")
  Q_ext_.setZero();
  for (std::size_t k = 0; k < model_.jets.size(); ++k) {
    const model::Jet& jet = model_.jets[k];
    const double T = r.thrust_N[static_cast<Eigen::Index>(k)];
    if (!std::isfinite(T)) continue;  // a missing reading pushes nothing
    dyn_.frameJacobian(jet.frame, J_);
    const Vec3 f_W = T * (dyn_.framePose(jet.frame).R * jet.axis_F);
    Q_ext_.noalias() += J_.topRows<3>().transpose() * f_W;
  }
  // the feet whose force sensors read a load (left first); other bodies touching the ground have no sensor
  feet_.count = 0;
  for (int i = 0; i < 2; ++i) {
    if (foot_frame_[i] < 0 || !(r.wrench_feet_W[static_cast<std::size_t>(i)][2] > settings_.contact_load_N)) continue;
    const auto k = static_cast<std::size_t>(feet_.count++);
    dyn_.frameJacobian(foot_frame_[i], feet_.J[k]);
    const SE3 X_WS = dyn_.framePose(foot_frame_[i]);
    feet_.R_WS[k] = X_WS.R;
    feet_.p_WS[k] = X_WS.p;
    feet_.wrench_measured[k] = r.wrench_feet_W[static_cast<std::size_t>(i)];
    feet_.wrench_reference[k] = command.contact_wrench_planned
                                    ? Vec6(command.contact_wrench_W.segment<6>(6 * i))
                                    : feet_.wrench_measured[k];
  }
  in_contact_ = feet_.count > 0;
  feet_.split_planned = command.joint_feet_split_planned && command.contact_wrench_planned;
  const bool balance = command.joint_balancing;
  if (feet_.count == 2 && balance && settings_.balancing)  // J̇ν: only the balancing QP reads it
    for (std::size_t k = 0; k < 2; ++k) feet_.bias_acceleration[k] = dyn_.frameBiasAcceleration(foot_frame_[k], nu_);
  return update(dyn_, nu_, command.joint_velocity, Q_ext_, Ts, in_contact_, command.joint_integral_leak, &feet_,
                balance);
}

const Eigen::VectorXd& JointServo::update(dynamics::FloatingBaseDynamics& dyn, const Velocity& nu,
                                          const Eigen::VectorXd& s_dot_ref, const Eigen::VectorXd& Q_ext, double Ts,
                                          bool in_contact, bool leak, const ServoFeet* feet, bool balance) {
  if (!(Ts > 0.0)) throwInputError("joint_servo", "update interval must be > 0, got " + std::to_string(Ts));
  const double E_max = settings_.integral_limit_rad;
  // 1. integral of the previous error (forward Euler), saturated; on the ground it then leaks
  E_v_ = (E_v_ + Ts * e_v_prev_).cwiseMax(-E_max).cwiseMin(E_max);
  const double tau_leak = settings_.integral_leak_contact_s;
  if (in_contact && leak && tau_leak > 0.0) E_v_ *= std::max(0.0, 1.0 - Ts / tau_leak);
  e_v_prev_ = nu.tail(n_) - s_dot_ref;
  // 2. desired joint acceleration
  s_ddot_ref_ = -(settings_.k_p * e_v_prev_ + (in_contact ? settings_.k_i_contact : settings_.k_i) * E_v_);
  // 3. the torques: balancing QP with the feet wrenches, or the closed form with the measured ones
  const Eigen::MatrixXd& M = dyn.computeMassMatrix();
  b_ = Q_ext - dyn.computeBiasForces(nu);
  const bool with_feet = feet != nullptr && feet->count > 0;
  balanced_ = with_feet && feet->count == 2 && balance && settings_.balancing && solveBalancing(M, *feet);
  if (!balanced_) {
    if (with_feet) addFeetWrenches(*feet);
    closedFormTorque(M);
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

void JointServo::addFeetWrenches(const ServoFeet& feet) {
  if (feet.count != 2 || !feet.split_planned) {
    for (std::size_t i = 0; i < static_cast<std::size_t>(feet.count); ++i)
      b_.noalias() += feet.J[i].transpose() * feet.wrench_measured[i];
    return;
  }
  // the measured net wrench, split as planned (header): half the difference to the plan goes to each foot
  const Vec3 r = feet.p_WS[1] - feet.p_WS[0];  // left → right sole origin
  auto atLeft = [&](const Vec6& w_L, const Vec6& w_R) {
    Vec6 W = w_L + w_R;
    W.tail<3>() += r.cross(w_R.head<3>());
    return W;
  };
  const Vec6 d = 0.5 * (atLeft(feet.wrench_measured[0], feet.wrench_measured[1]) -
                        atLeft(feet.wrench_reference[0], feet.wrench_reference[1]));
  Vec6 d_R = d;  // the same half, about the right sole origin
  d_R.tail<3>() -= r.cross(d.head<3>());
  b_.noalias() += feet.J[0].transpose() * (feet.wrench_reference[0] + d);
  b_.noalias() += feet.J[1].transpose() * (feet.wrench_reference[1] + d_R);
}

void JointServo::closedFormTorque(const Eigen::MatrixXd& M) {
  // τ₀ = Λ s̈* − b_s + M_sb M_bb⁻¹ b_b with b = Q_ext − h (see the header)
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
}

bool JointServo::solveBalancing(const Eigen::MatrixXd& M, const ServoFeet& feet) {
  constexpr int c = 2, nw = 6 * c;  // both feet (update calls it only then): x = (w_L, w_R, τ)
  const auto foot = [](int i) { return static_cast<std::size_t>(i); };
  qp::Problem& P = problem_;
  // ν̇(x) = a0 + G x, a0 = M⁻¹ b (b without the feet), G = M⁻¹ [J_Lᵀ J_Rᵀ | S]
  llt_M_.compute(M);
  if (llt_M_.info() != Eigen::Success) return false;
  M_inv_.setIdentity();
  llt_M_.solveInPlace(M_inv_);
  a0_.noalias() = M_inv_ * b_;
  Eigen::MatrixXd& G = G_;
  for (int i = 0; i < c; ++i) G.middleCols(6 * i, 6).noalias() = M_inv_ * feet.J[foot(i)].transpose();
  G.rightCols(n_) = M_inv_.rightCols(n_);
  // soles' accelerations J_F ν̇ + J̇_F ν = F x + aF0
  Eigen::MatrixXd& F = F_;
  Eigen::VectorXd& aF0 = aF0_;
  for (int i = 0; i < c; ++i) {
    F.middleRows(6 * i, 6).noalias() = feet.J[foot(i)] * G;
    aF0.segment<6>(6 * i).noalias() = feet.J[foot(i)] * a0_;
    aF0.segment<6>(6 * i) += feet.bias_acceleration[foot(i)];
  }
  // joint accelerations Sᵀ ν̇ = G_s x + a0_s, against s̈*
  const auto G_s = G.bottomRows(n_);
  r_s_ = s_ddot_ref_ - a0_.tail(n_);
  const double w_a = settings_.balancing_feet_weight, w_w = settings_.balancing_wrench_weight;
  P.resetData();
  P.H.noalias() = G_s.transpose() * G_s;
  P.H.noalias() += w_a * (F.transpose() * F);
  P.H.diagonal().head(nw).array() += w_w;
  P.H.diagonal().tail(n_).array() += settings_.torque_weight + settings_.regularization;
  P.g.noalias() -= G_s.transpose() * r_s_;  // g = 0 after resetData
  P.g.noalias() += w_a * (F.transpose() * aF0);
  const int r = rows_.rows();
  for (int i = 0; i < c; ++i) {
    P.g.segment<6>(6 * i) -= w_w * feet.wrench_reference[foot(i)];
    rows_.mixedRows(feet.R_WS[foot(i)], C_W_);
    P.A.block(r * i, 6 * i, r, 6) = C_W_;
    P.uA.segment(r * i, r) = rows_.bounds();
  }
  P.lb.tail(n_).setConstant(-settings_.torque_limit_Nm);
  P.ub.tail(n_).setConstant(settings_.torque_limit_Nm);
  const qp::Result& res = solver_.solve(P, true);
  if (!res.solved()) {
    ++balancing_failures_;
    return false;
  }
  for (int i = 0; i < c; ++i) w_bal_[foot(i)] = res.x.segment<6>(6 * i);
  tau_ = res.x.tail(n_);
  return true;
}

}  // namespace jetsim::control
