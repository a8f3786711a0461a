#include "jetsim/sim/turbine.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"

namespace jetsim::sim {

using signals::FaultKind;

// ---- names ------------------------------------------------------------------------------------------------

std::string_view toString(TurbineModel model) {
  switch (model) {
    case TurbineModel::Ideal:
      return "ideal";
    case TurbineModel::Engine:
      return "engine";
  }
  return "invalid";
}

TurbineModel turbineModelFromString(std::string_view name) {
  if (name == "ideal") return TurbineModel::Ideal;
  if (name == "engine") return TurbineModel::Engine;
  throwInputError("turbine model", "unknown name '" + std::string(name) + "', expected one of: ideal, engine");
}

// ---- engine coefficients (spec §2.3, kerosene set) ------------------------------------------------------

EngineCoefficients engineCoefficients(model::EngineClass engine) {
  return engine == model::EngineClass::Back ? EngineCoefficients::keroseneBack() : EngineCoefficients::keroseneArm();
}

// ---- settings -----------------------------------------------------------------------------------------------

void TurbineSettings::validate() const {
  if (model != TurbineModel::Ideal && model != TurbineModel::Engine)
    throwInputError("turbine settings",
                    "field 'model' = " + std::to_string(static_cast<int>(model)) + ": expected ideal or engine");
  requireNonNegative("turbine settings", "K_P", tracker.K_P);
  requireNonNegative("turbine settings", "K_I", tracker.K_I);
  requireNonNegative("turbine settings", "u_min", tracker.u_min);
  if (!std::isfinite(tracker.u_max) || tracker.u_max <= tracker.u_min)
    throwInputError("turbine settings", "field 'u_max' = " + numberText(tracker.u_max) +
                                            ": expected a finite value > u_min = " + numberText(tracker.u_min));
  if (!std::isfinite(shutdown_rate_Nps) || shutdown_rate_Nps >= 0.0)
    throwInputError("turbine settings", "field 'shutdown_rate_Nps' = " + numberText(shutdown_rate_Nps) +
                                            ": expected a finite thrust rate < 0 N/s");
  requireNonNegative("turbine settings", "engine_flameout_thrust_N", engine_flameout_thrust_N);
}

// ---- one turbine ------------------------------------------------------------------------------------------

Turbine::Turbine(const TurbineSettings& settings, model::EngineClass engine, double T_max_N)
    : settings_(settings), k_(engineCoefficients(engine)), engine_(engine), T_max_(T_max_N) {
  settings_.validate();
  if (!std::isfinite(T_max_N) || T_max_N <= 0.0)
    throwInputError("turbine", "T_max = " + numberText(T_max_N) + " N: expected a finite value > 0");
  reset(0.0);
}

void Turbine::reset(double T0_N) {
  h_.T = std::isfinite(T0_N) ? std::clamp(T0_N, 0.0, T_max_) : 0.0;
  h_.T_dot = 0.0;
  h_.e_int = 0.0;
  T_dot_cmd_ = 0.0;
  u_open_ = 0.0;
  open_loop_ = false;
  flameout_ = false;
  fault_ = FaultKind::Clear;
  fraction_ = 1.0;
  u_ = 0.0;
  T_dot_applied_ = 0.0;
  updateDelivered();
}

void Turbine::setThrustRateCommand(double T_dot_cmd_Nps) {
  if (!std::isfinite(T_dot_cmd_Nps)) {
    ++non_finite_commands_;
    T_dot_cmd_Nps = 0.0;
  }
  T_dot_cmd_ = T_dot_cmd_Nps;
  open_loop_ = false;
}

bool Turbine::setThrottle(double u) {
  if (settings_.model != TurbineModel::Engine || !std::isfinite(u)) return false;
  u_open_ = std::clamp(u, settings_.tracker.u_min, settings_.tracker.u_max);
  open_loop_ = true;
  return true;
}

void Turbine::step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  if (fault_ == FaultKind::Stuck) {  // frozen: nothing evolves, commands ignored
    T_dot_ = 0.0;
    T_dot_applied_ = 0.0;
    return;
  }
  if (settings_.model == TurbineModel::Ideal)
    stepIdeal(dt);
  else
    stepEngine(dt);
}

// spec §2.1: T ← clamp(T + u·dt, 0, T_max) with u the held command (or the §2.2 override).
void Turbine::stepIdeal(double dt) {
  const double T_before = T_;
  const double rate = fault_ == FaultKind::Shutdown ? settings_.shutdown_rate_Nps : T_dot_cmd_;
  h_.T = std::clamp(h_.T + rate * dt, 0.0, T_max_);
  T_dot_applied_ = rate;
  u_ = 0.0;
  T_ = fault_ == FaultKind::Partial ? fraction_ * h_.T : h_.T;
  T_dot_ = (T_ - T_before) / dt;
}

// spec §2.3: second-order Taylor step of the identified model, then the simulator's clamping rules.
void Turbine::stepEngine(double dt) {
  if (fault_ == FaultKind::Shutdown && (flameout_ || h_.T < settings_.engine_flameout_thrust_N)) {
    flameout_ = true;  // fuel cut below idle: the identified model no longer applies, ramp to 0
    h_.T = std::max(0.0, h_.T + settings_.shutdown_rate_Nps * dt);
    h_.T_dot = h_.T > 0.0 ? settings_.shutdown_rate_Nps : 0.0;
    u_ = 0.0;
    h_.e_int = 0.0;
    T_dot_applied_ = settings_.shutdown_rate_Nps;
    updateDelivered();
    return;
  }
  double u = 0.0;
  if (fault_ == FaultKind::Shutdown) {
    u = 0.0;  // fuel cut: the engine spools down by itself
    h_.e_int = 0.0;
    T_dot_applied_ = settings_.shutdown_rate_Nps;
  } else if (open_loop_) {
    u = u_open_;
  } else {
    u = signals::trackingThrottle(k_, settings_.tracker, h_, T_dot_cmd_, dt);
    T_dot_applied_ = T_dot_cmd_;
  }
  signals::advanceEngine(k_, h_, u, dt, T_max_);
  u_ = u;
  updateDelivered();
  if (open_loop_ && fault_ != FaultKind::Shutdown) T_dot_applied_ = T_dot_;
}

void Turbine::updateDelivered() {
  switch (fault_) {
    case FaultKind::Stuck:
      T_dot_ = 0.0;  // T_ keeps its frozen value
      return;
    case FaultKind::Partial:
      T_ = fraction_ * h_.T;
      T_dot_ = fraction_ * h_.T_dot;
      return;
    default:
      T_ = h_.T;
      T_dot_ = h_.T_dot;
      return;
  }
}

void Turbine::rebaseHealthy() {
  h_.T = T_;
  h_.T_dot = settings_.model == TurbineModel::Engine ? T_dot_ : 0.0;
  h_.e_int = 0.0;
  flameout_ = false;
}

void Turbine::applyFault(FaultKind kind, double fraction) {
  switch (kind) {
    case FaultKind::RpmSensor:
      return;  // a sensor fault: the thrust stays healthy
    case FaultKind::Partial:
      if (!(fraction > 0.0 && fraction < 1.0)) return;  // validated upstream (FaultEvent::validate)
      if (fault_ != FaultKind::Partial) rebaseHealthy();
      fault_ = FaultKind::Partial;
      fraction_ = fraction;
      updateDelivered();
      return;
    case FaultKind::Shutdown:
      if (fault_ == FaultKind::Shutdown) return;
      rebaseHealthy();
      fault_ = FaultKind::Shutdown;
      fraction_ = 1.0;
      updateDelivered();
      return;
    case FaultKind::Stuck:
      rebaseHealthy();
      fault_ = FaultKind::Stuck;
      fraction_ = 1.0;
      T_dot_ = 0.0;
      T_dot_applied_ = 0.0;
      return;
    case FaultKind::Clear:
      rebaseHealthy();
      fault_ = FaultKind::Clear;
      fraction_ = 1.0;
      updateDelivered();
      return;
  }
}

// ---- bank ---------------------------------------------------------------------------------------------------

TurbineBank::TurbineBank(const TurbineSettings& settings, const std::vector<model::Jet>& jets) : settings_(settings) {
  settings_.validate();
  turbines_.reserve(jets.size());
  for (const model::Jet& jet : jets) {
    if (!std::isfinite(jet.max_thrust_N) || jet.max_thrust_N <= 0.0)
      throwInputError("turbine bank", "jet '" + jet.name + "': max_thrust_N = " + numberText(jet.max_thrust_N) +
                                          ", expected a finite value > 0");
    turbines_.emplace_back(settings_, jet.engine, jet.max_thrust_N);
  }
}

void TurbineBank::reset() {
  for (Turbine& t : turbines_) t.reset(0.0);
}

void TurbineBank::reset(const Eigen::Ref<const Eigen::VectorXd>& T0_N) {
  if (T0_N.size() != size())
    throw std::invalid_argument("TurbineBank::reset: " + std::to_string(T0_N.size()) + " thrusts for " +
                                std::to_string(size()) + " jets");
  for (int k = 0; k < size(); ++k) jet(k).reset(T0_N[k]);
}

void TurbineBank::setThrustRateCommand(const Eigen::Ref<const Eigen::VectorXd>& T_dot_cmd_Nps) {
  if (T_dot_cmd_Nps.size() != size())
    throw std::invalid_argument("TurbineBank::setThrustRateCommand: " + std::to_string(T_dot_cmd_Nps.size()) +
                                " rates for " + std::to_string(size()) + " jets");
  for (int k = 0; k < size(); ++k) jet(k).setThrustRateCommand(T_dot_cmd_Nps[k]);
}

void TurbineBank::step(double dt) {
  for (Turbine& t : turbines_) t.step(dt);
}

void TurbineBank::measureThrust(Eigen::VectorXd& thrust_N) const {
  // The paper's simulator publishes the thrust itself as "measured thrust" (spec §2.1).
  trueThrust(thrust_N);
}

void TurbineBank::trueThrust(Eigen::VectorXd& T_N) const {
  if (T_N.size() != size()) T_N.resize(size());
  for (int k = 0; k < size(); ++k) T_N[k] = jet(k).T();
}

void TurbineBank::fillTruth(signals::PlantTruth& truth) const {
  const auto n = static_cast<Eigen::Index>(size());
  const bool sized = truth.thrust_N.size() == n && truth.thrust_dot_Nps.size() == n &&
                     truth.thrust_rate_applied_Nps.size() == n && truth.throttle.size() == n &&
                     truth.rpm_true.size() == n && static_cast<Eigen::Index>(truth.fault.size()) == n &&
                     static_cast<Eigen::Index>(truth.rpm_sensor_fault.size()) == n;
  if (!sized) {
    const double t = truth.t;
    truth.resize(size());
    truth.t = t;
  }
  for (int k = 0; k < size(); ++k) {
    const Turbine& tb = jet(k);
    truth.thrust_N[k] = tb.T();
    truth.thrust_dot_Nps[k] = tb.T_dot();
    truth.thrust_rate_applied_Nps[k] = tb.thrustRateApplied();
    truth.throttle[k] = tb.throttle();
    truth.fault[static_cast<std::size_t>(k)] = tb.fault();
  }
}

}  // namespace jetsim::sim
