// The QP tasks of the flight controller (controller-spec §4.5–§4.7, §4.11; docs/architecture.md "The flight
// controller's QPs"): each adds its terms to a problem it does not own, at the offsets of a DecisionLayout, and
// each QP is the list of its tasks in the order they are added, plus the shared rate bounds.
#include <cmath>

#include "jetsim/common/error.hpp"
#include "jetsim/control/flight_controller.hpp"
#include "jetsim/control/input_bounds.hpp"

namespace jetsim::control {

DecisionLayout DecisionLayout::of(const qp::Problem& problem) {
  DecisionLayout L;
  L.T_dot = problem.slice("T_dot").offset;
  L.jets = problem.slice("T_dot").size;
  L.s_dot = problem.slice("s_dot").offset;
  L.joints = problem.slice("s_dot").size;
  if (problem.hasSlice("f_c_dot")) L.f_c_dot = problem.slice("f_c_dot").offset;
  return L;
}

const FlightController::NamedTask FlightController::kFlightTasks[] = {
    {"momentum", &FlightController::momentumTask},
    {"consistency", &FlightController::consistencyTask},
    {"postural", &FlightController::posturalTask},
    {"thrust_rate", &FlightController::thrustRateTask},
    {"joint_velocity_change", &FlightController::jointVelocityChangeTask},
    {"symmetrise", &FlightController::symmetriseTask},
    {"feet_levelling", &FlightController::feetLevellingTask},  // a landing's levelling and centring
    {nullptr, nullptr},
};

const FlightController::NamedTask FlightController::kContactTasks[] = {
    {"momentum", &FlightController::momentumTask},
    {"consistency", &FlightController::consistencyTask},
    {"postural", &FlightController::posturalTask},
    {"thrust_rate", &FlightController::thrustRateTask},
    {"contact_rate", &FlightController::contactRateTask},
    {"settle", &FlightController::settleTask},  // the jets' moment: decay, or the shared settle after a failure
    {"feet_velocity", &FlightController::feetVelocityTask},
    {"symmetrise", &FlightController::symmetriseTask},
    {nullptr, nullptr},
};

void FlightController::addTasks(const NamedTask* tasks, qp::Problem& P, const DecisionLayout& L,
                                const TaskInputs& in) {
  for (const NamedTask* t = tasks; t->add; ++t) (this->*(t->add))(P, L, in);
}

// W_mom ½‖B u + b‖²: the momentum rows of §4.2 and §4.4 (the first task: it sets H and g).
void FlightController::momentumTask(qp::Problem& P, const DecisionLayout&, const TaskInputs& in) {
  P.H.noalias() = in.B.transpose() * in.B;
  P.H *= in.W_mom;
  P.g.noalias() = in.B.transpose() * in.b;
  P.g *= in.W_mom;
}

// The consistency of the frozen inertia: ᵇJ_H ṡ + (ᵇI_c − I_0) ω → 0.
void FlightController::consistencyTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs&) {
  const double w = settings_.tasks.weight_consistency;
  const Mat3 bR_w = q_.R_WB.transpose();
  const Mat3 bI_c = bR_w * dyn_.lockedCentroidalInertia() * q_.R_WB;
  const Vec3 inertia_mismatch = (bI_c - I0_) * omega_body_;
  P.H.block(L.s_dot, L.s_dot, nj_, nj_).noalias() += w * (bJ_H_.transpose() * bJ_H_);
  P.g.segment(L.s_dot, nj_).noalias() += w * (bJ_H_.transpose() * inertia_mismatch);
}

// Postural ṡ → −K_s (s − s_d), with the joint-velocity regularisation on the same diagonal.
void FlightController::posturalTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in) {
  const FlightControllerSettings& s = settings_;
  P.H.diagonal().segment(L.s_dot, nj_).array() += s.tasks.weight_postural + s.tasks.weight_joint_velocity;
  P.g.segment(L.s_dot, nj_).array() += s.tasks.weight_postural * K_s_.array() * (q_.s - in.ref.s_d).array();
}

void FlightController::thrustRateTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs&) {
  P.H.diagonal().segment(L.T_dot, K_).array() += settings_.tasks.weight_thrust_rate;
}

void FlightController::jointVelocityChangeTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs&) {
  const double w = settings_.tasks.weight_joint_velocity_change;
  if (w == 0.0) return;
  P.H.diagonal().segment(L.s_dot, nj_).array() += w;
  P.g.segment(L.s_dot, nj_).noalias() -= w * s_dot_cmd_;
}

// §4.6: H ← ½(H + Hᵀ) + ε𝟙.
void FlightController::symmetriseTask(qp::Problem& P, const DecisionLayout&, const TaskInputs&) {
  Eigen::MatrixXd& H = P.H;
  const int n = P.n();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const double mean = 0.5 * (H(i, j) + H(j, i));
      H(i, j) = mean;
      H(j, i) = mean;
    }
    H(i, i) += settings_.tasks.hessian_regularization;
  }
}

// §4.7: tanh-modulated rate bounds from the measured thrusts and joint positions.
void FlightController::addRateBounds(qp::Problem& P, const DecisionLayout& L, bool hold_legs, bool hold_all) const {
  const FlightControllerSettings& s = settings_;
  for (int k = 0; k < K_; ++k) {
    // a degraded jet's rates are its delivered thrust's: c times the healthy turbine's
    const double c = deliveredShare(k);
    RateBounds b = tanhRateBounds(T_[k], 0.0, T_max_eff_[k], c * s.bounds.thrust_rate_max_Nps, s.bounds.epsilon_T);
    // what the engine can hold at this thrust (docs/architecture.md); a lost jet spools down by itself
    if (s.bounds.engine_rate_envelope && !signals::jetLost(status_[k])) {
      const signals::RateEnvelope e = signals::rateEnvelope(engine_[static_cast<std::size_t>(k)], s.bounds.engine_tracker, T_[k] / c);
      b.lower = std::max(b.lower, c * e.lower);
      b.upper = std::min(b.upper, c * e.upper);
      b.lower = std::min(b.lower, b.upper);  // above T_max^eff the tanh bound asks a faster fall than the envelope's
    }
    if (stuck(k)) b.lower = b.upper = 0.0;  // no longer commanded
    P.lb[L.T_dot + k] = b.lower;
    P.ub[L.T_dot + k] = b.upper;
  }
  for (int j = 0; j < nj_; ++j) {
    const RateBounds b = tanhRateBounds(q_.s[j], s_lo_[j], s_hi_[j], s.bounds.joint_velocity_max_radps, s.bounds.epsilon_s);
    const bool hold = (hold_legs && holds_sole_[j] != 0) || hold_all;
    P.lb[L.s_dot + j] = hold ? 0.0 : b.lower;
    P.ub[L.s_dot + j] = hold ? 0.0 : b.upper;
  }
}

}  // namespace jetsim::control
