#include "jetsim/control/input_bounds.hpp"

#include <algorithm>
#include <cmath>

namespace jetsim::control {

RateBounds tanhRateBounds(double x, double x_min, double x_max, double u_max, double epsilon) {
  return {-u_max * std::tanh(epsilon * (x - x_min)), u_max * std::tanh(epsilon * (x_max - x))};
}

double WeightSchedule::weight(bool fault_active, double tau_f) const {
  if (!fault_active) return nominal;
  const double reduced = nominal / alpha;
  if (tau_f < hold_s) {
    const double a = std::min(tau_f / ramp_s, 1.0);
    return (1.0 - a) * nominal + a * reduced;
  }
  const double a = std::min((tau_f - hold_s) / ramp_s, 1.0);
  return (1.0 - a) * reduced + a * nominal;
}

double decayedThrustBound(double T_max, double tau_f, double rate_per_s) {
  return T_max * std::exp(-rate_per_s * tau_f);
}

}  // namespace jetsim::control
