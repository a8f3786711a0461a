#include "jetsim/signals/engine_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jetsim::signals {

double EngineCoefficients::throttleFromV(double v_value) const {
  if (std::abs(B_UU) < 1e-12) return v_value;
  return (-1.0 + std::sqrt(std::max(1.0 + 4.0 * B_UU * v_value, 0.0))) / (2.0 * B_UU);
}

// T̈ = a Ṫ² + b Ṫ + c0 with a = K_DD, b = K_D + K_TD T + B_D v, c0 = K_T T + K_TT T² + c + (B_U + B_T T) v; the
// stable root is the one where 2aṪ + b < 0.
double EngineCoefficients::steadyRate(double T, double u) const {
  const double vv = v(u);
  const double a = K_DD;
  const double b = K_D + K_TD * T + B_D * vv;
  const double c0 = K_T * T + K_TT * T * T + c + (B_U + B_T * T) * vv;
  if (std::abs(a) < 1e-12) return std::abs(b) > 1e-12 && b < 0.0 ? -c0 / b : std::numeric_limits<double>::quiet_NaN();
  const double d = b * b - 4.0 * a * c0;
  if (d < 0.0) return std::numeric_limits<double>::quiet_NaN();
  return (-b - std::sqrt(d)) / (2.0 * a);  // 2a·root + b = −√d < 0
}

// the identified kerosene rows of spec §2.3 (arm: "P100/P160"; back: "P220")
EngineCoefficients EngineCoefficients::keroseneArm() {
  return {.K_T = 0.306530, .K_TT = -0.024867, .K_D = -0.973422, .K_DD = 0.055786, .K_TD = 0.022618,
          .B_U = 0.688710, .B_T = 0.038025, .B_D = -0.089879, .B_UU = -0.001393, .c = -0.958953};
}

EngineCoefficients EngineCoefficients::keroseneBack() {
  return {.K_T = 0.237755, .K_TT = -0.012799, .K_D = -0.860374, .K_DD = 0.023606, .K_TD = 0.008599,
          .B_U = 1.139026, .B_T = 0.019914, .B_D = -0.050257, .B_UU = 0.000302, .c = -0.692913};
}

double trackingThrottle(const EngineCoefficients& k, const ThrustRateTracker& tracker, EngineState& x,
                        double T_dot_cmd, double dt) {
  const double e = x.T_dot - T_dot_cmd;
  double g = k.g(x.T, x.T_dot);
  constexpr double kMinAbsG = 1e-6;  // avoid dividing by ~0 far outside the identified envelope
  if (std::abs(g) < kMinAbsG) g = g < 0.0 ? -kMinAbsG : kMinAbsG;
  const double v = -(tracker.K_P * e + k.f(x.T, x.T_dot) + tracker.K_I * x.e_int) / g;
  x.e_int += e * dt;
  // v(u) is increasing on [u_min, u_max] for both coefficient sets; at a bound return the bound itself
  // rather than v⁻¹(v(bound)), which differs from it by rounding.
  if (v <= k.v(tracker.u_min)) return tracker.u_min;
  if (v >= k.v(tracker.u_max)) return tracker.u_max;
  const double u = std::clamp(k.throttleFromV(v), tracker.u_min, tracker.u_max);
  return u == 0.0 ? 0.0 : u;  // no −0 in telemetry
}

void advanceEngine(const EngineCoefficients& k, EngineState& x, double u, double dt, double T_max) {
  const double T_ddot = k.T_ddot(x.T, x.T_dot, u);
  x.T += x.T_dot * dt + 0.5 * T_ddot * dt * dt;
  x.T_dot += T_ddot * dt;
  if (x.T <= 0.0) x.T_dot = std::max(0.0, x.T_dot);
  if (x.T >= T_max) x.T_dot = std::min(0.0, x.T_dot);
  x.T = std::clamp(x.T, 0.0, T_max);
}

RateEnvelope rateEnvelope(const EngineCoefficients& k, const ThrustRateTracker& tracker, double T) {
  RateEnvelope e;
  const double lo = k.steadyRate(T, tracker.u_min);
  const double hi = k.steadyRate(T, tracker.u_max);
  e.lower = std::isfinite(lo) ? std::min(lo, 0.0) : 0.0;
  e.upper = std::isfinite(hi) ? std::max(hi, 0.0) : 0.0;
  return e;
}

}  // namespace jetsim::signals
