#include "jetsim/signals/rpm_map.hpp"

#include <cmath>

namespace jetsim::signals {

double rpmFromThrust(double T_N, const RpmMapCoefficients& k, double alpha_air) {
  if (!(T_N > 0.0)) return 0.0;  // also NaN
  const double T_prime = T_N / alpha_air;
  const double omega_kRPM = k.a * std::pow(T_prime, k.b) + k.c * T_prime;
  return 1000.0 * omega_kRPM;
}

double quantizeRpm(double rpm, double quantum) { return quantum * std::round(rpm / quantum); }

}  // namespace jetsim::signals
