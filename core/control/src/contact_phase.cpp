// The contact phase of the momentum QP (controller-spec §4.11) and the feet-levelling task of a landing.
//
// While both feet are on the ground the decision vector grows to u = (Ṫ, ḟ_c, ṡ) with ḟ_c the rates of the
// two feet wrenches (mixed: world axes, about each sole origin). The momentum task sees the ground through
// the integrated commands f̂_c:
//   L̇_est = A T + A_c f̂_c − m g e_z,   A_c = [[𝟙, 0], [S(r_F), 𝟙]] per foot, r_F = p_F − p_G,
//   L̈ = A Ṫ + A_c ḟ_c + (Λ + Λ_c) ν,   Λ_c = Σ_F [0; −S(f_F)(J_F,lin − J_G)]   (the sole arms move with ν).
// Extra cost terms: 150·½‖J_F ν‖² of both soles and 0.001·½‖ḟ_c‖²; the leg joints are held (see
// hold_legs_in_contact), and a jet-moment term keeps the jets' moment about the CoM near zero. Bounds: |ḟ_c,i| ≤ 100;
// taking off, the vertical upper bounds become (1 − 2 tanh ε_to)·100 with ε_to += 0.05 per step while both f̂_z
// exceed 2.5 N (the ground forces are driven down, the jets take the weight); settling after a touchdown, the vertical
// lower bounds become (2 tanh ε_land − 1)·100 until every jet is at idle (the mirror image: the weight moves to the
// feet). Rows: the friction cone, torsional friction and centre of pressure of contact.hpp on f̂_c + Ts ḟ_c, so the
// integrated wrenches satisfy them after every step.
// Settling with a jet lost, the shared settle (addSharedSettle) replaces the fixed decay: the jets' moment about
// the soles' centre follows their share of the weight's, and the throttle-down slows as a sole's CoP nears its edge.
#include <algorithm>
#include <cmath>
#include <limits>

#include "jetsim/control/flight_controller.hpp"

namespace jetsim::control {

namespace {
constexpr double kSharedSettleLoadN = 10.0;               // a sole carrying less has no meaningful CoP
constexpr double kSharedSettleRatioTimeConstant_s = 0.2;  // low pass of the measured CoP ratio
}  // namespace

void FlightController::updateFeet(bool jacobians) {
  for (int i = 0; i < 2; ++i) {
    X_F_[i] = dyn_.framePose(sole_frame_[i]);
    if (jacobians) dyn_.frameJacobian(sole_frame_[i], J_F_[i]);
  }
  if (!contact_) return;
  if (settings_.contact.contact_wrench_from_measurement && settings_.contact.contact_wrench_projection)
    projectOntoRows();
  const Vec3& p_G = dyn_.com();
  const auto& J_G = dyn_.comJacobian();
  Lambda_c_.setZero();
  for (int i = 0; i < 2; ++i) {
    const Vec3 r_F = X_F_[i].p - p_G;
    A_c_.block<3, 3>(0, 6 * i).setIdentity();
    A_c_.block<3, 3>(0, 6 * i + 3).setZero();
    A_c_.block<3, 3>(3, 6 * i) = skew(r_F);
    A_c_.block<3, 3>(3, 6 * i + 3).setIdentity();
    const Vec3 f = f_c_.segment<3>(6 * i);
    arm_rate_ = J_F_[i].topRows<3>() - J_G;  // d(p_F − p_G)/dν
    Lambda_c_.bottomRows<3>().noalias() -= skew(f) * arm_rate_;
  }
  wrench_c_.noalias() = A_c_ * f_c_;
}

void FlightController::projectOntoRows() {
  // min ½ (w − w_m)ᵀ D (w − w_m) s.t. C_W w ≤ d, D = diag(1, 1, 1, 100, 100, 100): torques about the sole origin
  // count as forces at 0.1 m
  qp::Problem& P = projection_;
  for (int i = 0; i < 2; ++i) {
    if (!foot_loaded_[i]) continue;
    const auto w = f_c_.segment<6>(6 * i);
    if (contact_rows_.worstViolation(X_F_[i].R, w) <= 0.0) continue;  // already inside
    P.resetData();
    P.H.diagonal() << 1.0, 1.0, 1.0, 100.0, 100.0, 100.0;
    P.g = -(P.H.diagonal().array() * w.array()).matrix();
    contact_rows_.mixedRows(X_F_[i].R, C_W_[i]);
    P.A = C_W_[i];
    P.uA = contact_rows_.bounds();
    const qp::Result& res = projection_solver_.solve(P, false);
    if (res.solved()) f_c_.segment<6>(6 * i) = res.x;
  }
}

/// The contact QP: the momentum rows over (Ṫ, ḟ_c, ṡ), its tasks, the rate bounds with the legs held, the
/// contact-rate bounds with the take-off and settling ramps, the sole rows, the solve and f̂_c.
void FlightController::solveContactPhase(const FlightReferences& ref, double W_mom, const ContactCommand& contact) {
  const FlightControllerSettings& s = settings_;
  buildContactMomentumRows(contact);
  const bool shared = contact.settle && fault_at_contact_ && s.settle.settle_share_after_fault;
  shared_settle_ = shared;
  const TaskInputs in{ref, W_mom, contact, task_Bw_, task_bw_, shared};
  addTasks(kContactTasks, problem_c_, layout_c_, in);
  addRateBounds(problem_c_, layout_c_, s.contact.hold_legs_in_contact, shared && s.settle.settle_shared_holds_posture);
  addContactRateBounds(problem_c_, layout_c_, contact, shared);
  addContactRows(problem_c_, layout_c_);
  solveContact();
}

// Momentum task [Ã B̃] over (Ṫ, ḟ_c, ṡ): the flight columns plus A_c (angular rows in body axes). Settling: the
// linear rows are the ground's (standing feet carry any force the task would ask the jets for), the angular rows
// fade with the jets' share of the weight (their authority over the attitude).
void FlightController::buildContactMomentumRows(const ContactCommand& contact) {
  const FlightControllerSettings& s = settings_;
  const int off_f = layout_c_.f_c_dot;
  const Mat3 bR_w = q_.R_WB.transpose();
  task_Bc_.leftCols(K_) = task_B_.leftCols(K_);
  task_Bc_.block(0, off_f, 3, 12) = A_c_.topRows<3>();
  task_Bc_.block(3, off_f, 3, 12).noalias() = bR_w * A_c_.bottomRows<3>();
  task_Bc_.rightCols(nj_) = task_B_.rightCols(nj_);
  task_Bw_ = task_Bc_;
  task_bw_ = task_b_;
  if (contact.settle) {
    const double share = std::clamp(dyn_.jetMap().row(2).dot(T_) / (m_ * s.gravity), 0.0, 1.0);
    const double w_a = std::sqrt(std::pow(share, s.settle.settle_momentum_fade_power));
    const double w_l = std::sqrt(s.settle.settle_linear_weight_scale) * w_a;
    task_Bw_.topRows<3>() *= w_l;
    task_bw_.head<3>() *= w_l;
    task_Bw_.bottomRows<3>() *= w_a;
    task_bw_.tail<3>() *= w_a;
  }
}

void FlightController::contactRateTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs&) {
  P.H.diagonal().segment(L.f_c_dot, 12).array() += settings_.contact.weight_contact_rate;
}

void FlightController::settleTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in) {
  if (in.shared_settle)
    addSharedSettle(P, L);
  else
    addJetMomentDecay(P, L, 3, 3);  // jets' moment about the CoM → 0 (world axes)
}

// Feet velocity J_F,s ṡ + J_F,b ν_b → 0.
void FlightController::feetVelocityTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs&) {
  const double w = settings_.contact.weight_feet_velocity;
  for (int i = 0; i < 2; ++i) {
    const auto J_s = J_F_[i].rightCols(nj_);
    P.H.block(L.s_dot, L.s_dot, nj_, nj_).noalias() += w * (J_s.transpose() * J_s);
    const Vec6 v_b = J_F_[i].leftCols<6>() * nu_.head<6>();
    P.g.segment(L.s_dot, nj_).noalias() += w * (J_s.transpose() * v_b);
  }
}

// Contact rates ±max, with the take-off and settling ramps on the vertical forces.
void FlightController::addContactRateBounds(qp::Problem& P, const DecisionLayout& L, const ContactCommand& contact,
                                            bool shared) {
  const FlightControllerSettings& s = settings_;
  const int off_f = L.f_c_dot;
  P.lb.segment(off_f, 12).setConstant(-s.contact.contact_rate_max);
  P.ub.segment(off_f, 12).setConstant(s.contact.contact_rate_max);
  if (contact.takeoff && f_c_[2] > s.contact.takeoff_force_threshold_N &&
      f_c_[8] > s.contact.takeoff_force_threshold_N) {
    const double ub = (1.0 - 2.0 * std::tanh(eps_to_)) * s.contact.contact_rate_max;
    P.ub[off_f + 2] = ub;
    P.ub[off_f + 8] = ub;
    eps_to_ += s.contact.takeoff_epsilon_step;
  } else if (shared) {
    // Ṫ inside the tanh bounds only: the shared-settle terms choose the throttle-down
  } else if (contact.settle && s.settle.settle_thrust_decay_rate > 0.0) {
    for (int k = 0; k < K_; ++k) {  // Ṫ = −max(r T, floor), not below 0 N, inside the tanh bounds
      const double decay = std::min(
          std::max(s.settle.settle_thrust_decay_rate * T_[k], s.settle.settle_thrust_decay_floor_Nps), T_[k] / s.Ts);
      const double rate = std::clamp(-decay, P.lb[L.T_dot + k], P.ub[L.T_dot + k]);
      P.lb[L.T_dot + k] = P.ub[L.T_dot + k] = rate;
    }
  } else if (contact.settle && T_.maxCoeff() > s.settle.settle_idle_thrust_N) {
    const double lb = std::min(2.0 * std::tanh(eps_land_) * s.contact.contact_rate_max - s.contact.contact_rate_max,
                               s.settle.settle_rate_max);
    P.lb[off_f + 2] = lb;
    P.lb[off_f + 8] = lb;
    eps_land_ += s.settle.settle_epsilon_step;
  }
}

// Rows: C_W (f̂ + Ts ḟ) ≤ d per foot.
void FlightController::addContactRows(qp::Problem& P, const DecisionLayout& L) {
  const Eigen::VectorXd& d = contact_rows_.bounds();
  const int r = contact_rows_.rows();
  for (int i = 0; i < 2; ++i) {
    contact_rows_.mixedRows(X_F_[i].R, C_W_[i]);
    P.A.block(i * r, L.f_c_dot + 6 * i, r, 6) = settings_.Ts * C_W_[i];
    // C (f̂ + Ts ḟ) ≤ d; a row the measured f̂ already breaks may not get worse (ḟ = 0 stays feasible)
    P.uA.segment(i * r, r) = d;
    P.uA.segment(i * r, r).noalias() -= C_W_[i] * f_c_.segment<6>(6 * i);
    P.uA.segment(i * r, r) = P.uA.segment(i * r, r).cwiseMax(0.0);
    P.lA.segment(i * r, r).setConstant(-std::numeric_limits<double>::infinity());
  }
}

void FlightController::addJetMomentDecay(qp::Problem& P, const DecisionLayout& L, int first_row, int rows) {
  const FlightControllerSettings& s = settings_;
  const auto A_w = dyn_.jetMap().middleRows(first_row, rows);
  P.H.block(L.T_dot, L.T_dot, K_, K_).noalias() += s.contact.weight_contact_jet_moment * (A_w.transpose() * A_w);
  jet_moment_.head(rows).noalias() = A_w * T_;
  P.g.segment(L.T_dot, K_).noalias() += s.contact.weight_contact_jet_moment * s.contact.contact_jet_moment_gain *
                                        (A_w.transpose() * jet_moment_.head(rows));
}

void FlightController::addSharedSettle(qp::Problem& P, const DecisionLayout& L) {
  const FlightControllerSettings& s = settings_;
  const ContactWrenchSettings& cs = contact_rows_.settings();
  const Vec3 c_S = cs.copCentre();
  const double half_x = 0.5 * (cs.cop_x_max_m - cs.cop_x_min_m), half_y = 0.5 * (cs.cop_y_max_m - cs.cop_y_min_m);
  // the worst CoP ratio of a loaded sole (the measured wrenches), low-passed: touchdown impacts
  double ratio = 0.0;
  for (int i = 0; i < 2; ++i) {
    const Vec3 f_S = X_F_[i].R.transpose() * f_meas_.segment<3>(6 * i);
    const Vec3 tau_S = X_F_[i].R.transpose() * f_meas_.segment<3>(6 * i + 3);
    if (f_S.z() < kSharedSettleLoadN) continue;
    const double dx = -tau_S.y() / f_S.z() - c_S.x(), dy = tau_S.x() / f_S.z() - c_S.y();
    ratio = std::max({ratio, std::abs(dx) / half_x, std::abs(dy) / half_y});
  }
  const double a = s.Ts / (s.Ts + kSharedSettleRatioTimeConstant_s);
  settle_ratio_ += a * (ratio - settle_ratio_);
  const double lo = s.settle.settle_cop_ratio_lo, hi = s.settle.settle_cop_ratio_hi;
  settle_sigma_ = std::clamp((hi - settle_ratio_) / (hi - lo), 0.0, 1.0);

  // c: the mid-point of the soles' CoP-rectangle centres, also after a one-sole landing posture (a point under the
  // CoM asks the jets for no moment as the robot tips: docs/decisions/016-one-sole-landing-posture.md)
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 2; ++i) c += 0.5 * (X_F_[i].p + X_F_[i].R * c_S);

  Eigen::MatrixXd& H = P.H;
  Eigen::VectorXd& g = P.g;
  const auto& A = dyn_.jetMap();
  const auto& Lambda = dyn_.jetMapDerivative();  // d(A T)/dt at fixed T = Λ ν
  // x, y: the jets' moment about c → their share of the weight's moment about c (the soles' load then acts under
  // the CoM; flight_controller.hpp SettleSettings): B Ṫ + Λ_B ν + k (B T − σ_J M_g) → 0
  const Vec3 r_G = dyn_.com() - c;
  jet_moment_c_ = A.bottomRows<3>();
  jet_moment_c_.noalias() += skew(r_G) * A.topRows<3>();
  jet_moment_c_rate_ = Lambda.bottomRows<3>();
  jet_moment_c_rate_.noalias() += skew(r_G) * Lambda.topRows<3>();
  const double jet_share = s.settle.settle_moment_follows_jet_share
                               ? std::clamp(dyn_.jetMap().row(2).dot(T_) / (m_ * s.gravity), 0.0, 1.0)
                               : 1.0;
  const Vec3 moment_error = jet_moment_c_ * T_ - jet_share * r_G.cross(Vec3(0.0, 0.0, m_ * s.gravity));
  const auto B_xy = jet_moment_c_.topRows<2>();
  const auto L_s = jet_moment_c_rate_.block(0, 6, 2, nj_);
  const Eigen::Vector2d rest =
      jet_moment_c_rate_.topLeftCorner<2, 6>() * nu_.head<6>() + s.settle.settle_cop_gain * moment_error.head<2>();
  const double w = s.settle.weight_settle_cop;
  const int off_T = L.T_dot, off_s = L.s_dot;
  H.block(off_T, off_T, K_, K_).noalias() += w * (B_xy.transpose() * B_xy);
  H.block(off_T, off_s, K_, nj_).noalias() += w * (B_xy.transpose() * L_s);
  H.block(off_s, off_T, nj_, K_).noalias() += w * (L_s.transpose() * B_xy);
  H.block(off_s, off_s, nj_, nj_).noalias() += w * (L_s.transpose() * L_s);
  g.segment(off_T, K_).noalias() += w * (B_xy.transpose() * rest);
  g.segment(off_s, nj_).noalias() += w * (L_s.transpose() * rest);
  // yaw: the jets' moment about the CoM decays as in the healthy settle
  addJetMomentDecay(P, L, 5, 1);
  // the jets' vertical force decays at σ r
  const auto e_z = A.row(2);
  H.block(off_T, off_T, K_, K_).noalias() += s.settle.weight_settle_decay * (e_z.transpose() * e_z);
  g.segment(off_T, K_).noalias() +=
      (s.settle.weight_settle_decay * settle_sigma_ * s.settle.settle_shared_decay_rate * e_z.dot(T_)) *
      e_z.transpose();
}

void FlightController::solveContact() {
  solveKeepingLast(solver_c_, problem_c_, warm_c_, u_c_);
  for (int i = 0; i < 12; ++i) {  // f̂_c ← f̂_c + Ts ḟ_c* (dead zone on the rate): the planned next wrench
    const double rate = u_c_[layout_c_.f_c_dot + i];
    if (std::abs(rate) > settings_.contact.contact_rate_deadzone) f_c_[i] += settings_.Ts * rate;
  }
  // over the loaded feet (a foot off the ground has no contact wrench to check); 0 when none is loaded
  row_violation_ = 0.0;
  bool any = false;
  for (int i = 0; i < 2; ++i) {
    if (!foot_loaded_[i]) continue;
    const double v = contact_rows_.worstViolation(X_F_[i].R, f_c_.segment<6>(6 * i));
    row_violation_ = any ? std::max(row_violation_, v) : v;
    any = true;
  }
}

// A landing's soles flat and at one height, and the CoM over them (weighted by ContactCommand::feet_level).
void FlightController::feetLevellingTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in) {
  const double scale = in.contact.feet_level;
  if (!(scale > 0.0)) return;
  const double w = scale * settings_.landing.weight_feet_level;
  Eigen::MatrixXd& H = P.H;
  Eigen::VectorXd& g = P.g;
  const int off_s = L.s_dot;
  for (int i = 0; i < 2; ++i) {
    // world ω_x, ω_y of the sole toward ω = k (z_F × e_z): the sole normal turns to the vertical
    const Vec3 z_F = X_F_[i].R.col(2);
    const Vec3 phi = z_F.cross(Vec3::UnitZ());
    const auto J_s = J_F_[i].block(3, 6, 2, nj_);
    const Eigen::Vector2d target = settings_.landing.feet_level_gain * phi.head<2>();
    const Eigen::Vector2d offset = J_F_[i].block<2, 6>(3, 0) * nu_.head<6>() - target;
    H.block(off_s, off_s, nj_, nj_).noalias() += w * (J_s.transpose() * J_s);
    g.segment(off_s, nj_).noalias() += w * (J_s.transpose() * offset);
  }
  // both soles at one height: ż_L − ż_R → −k (z_L − z_R) (a tilted base puts one hip lower than the other)
  Eigen::RowVectorXd& dz_s = level_dz_;
  dz_s = J_F_[0].block(2, 6, 1, nj_) - J_F_[1].block(2, 6, 1, nj_);
  const double dz_offset = (J_F_[0].block<1, 6>(2, 0) - J_F_[1].block<1, 6>(2, 0)).dot(nu_.head<6>()) +
                           settings_.landing.feet_level_gain * (X_F_[0].p.z() - X_F_[1].p.z());
  H.block(off_s, off_s, nj_, nj_).noalias() += w * (dz_s.transpose() * dz_s);
  g.segment(off_s, nj_).noalias() += (w * dz_offset) * dz_s.transpose();

  const double w_c = scale * (!landing_posture_  ? settings_.landing.weight_feet_centring
                              : oneSolePosture() ? settings_.landing.weight_feet_centring_one_sole_posture
                                                 : settings_.landing.weight_feet_centring_landing_posture);
  addCentring(P, L, w_c, settings_.landing.feet_centring_gain);
}

void FlightController::addCentring(qp::Problem& P, const DecisionLayout& L, double w, double k) {
  // the CoM over the soles: d/dt (p_G − c)_xy → −k (p_G − c)_xy, c = Σ w_i (p_F + R_F c_S)
  if (w <= 0.0) return;
  const Vec3 c_S = contact_rows_.settings().copCentre();
  // a one-sole posture's weights, moved δ toward the mid-point (LandingSettings::feet_centring_one_sole_shift)
  Eigen::Vector2d centring_weights = com_sole_weights_;
  if (oneSolePosture()) {
    const int near = com_sole_weights_[0] > com_sole_weights_[1] ? 0 : 1;
    const double delta = std::min(settings_.landing.feet_centring_one_sole_shift, com_sole_weights_[near] - 0.5);
    centring_weights[near] -= delta;
    centring_weights[1 - near] += delta;
  }
  centring_J_ = dyn_.comJacobian().topRows<2>();
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 2; ++i) {
    const Vec3 r = X_F_[i].R * c_S;  // v_c = v_F + ω_F × r
    const double w_i = centring_weights[i];
    c += w_i * (X_F_[i].p + r);
    centring_J_.noalias() -= w_i * J_F_[i].topRows<2>();
    centring_J_.noalias() += w_i * skew(r).topRows<2>() * J_F_[i].bottomRows<3>();
  }
  const auto J_s = centring_J_.rightCols(nj_);
  const Eigen::Vector2d offset = centring_J_.leftCols<6>() * nu_.head<6>() + k * (dyn_.com() - c).head<2>();
  P.H.block(L.s_dot, L.s_dot, nj_, nj_).noalias() += w * (J_s.transpose() * J_s);
  P.g.segment(L.s_dot, nj_).noalias() += w * (J_s.transpose() * offset);
}

}  // namespace jetsim::control
