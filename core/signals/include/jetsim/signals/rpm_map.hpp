// Static thrust → RPM map of the turbines and the 100-RPM quantization of the measured signal
// (controller-spec §2.4 and §3.1). It lives in `signals` because both the plant's RPM sensor (sim) and the
// fault detector (fault, which may not include sim) must evaluate the very same map.
#pragma once

namespace jetsim::signals {

/// α_air = (P_air/T_air)/(P_ref/T_ref) = (101185/288.15)/(101325/288.15) (spec §2.4).
inline constexpr double kAlphaAir = (101185.0 / 288.15) / (101325.0 / 288.15);
/// Quantum of the measured RPM signal (spec §3.1).
inline constexpr double kRpmQuantum = 100.0;

/// ω[kRPM] = a·T'^b + c·T' with T' = T/α_air, for T > 0 (T in N).
struct RpmMapCoefficients {
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;

  /// Arm turbines (jets 1, 2; "P160-4243"): a = 18.66, b = 0.4053, c = −0.1373.
  static constexpr RpmMapCoefficients arm() { return {18.66, 0.4053, -0.1373}; }
  /// Back turbines (jets 3, 4; "P220-689"): a = 14.41, b = 0.4304, c = −0.1330.
  static constexpr RpmMapCoefficients back() { return {14.41, 0.4304, -0.1330}; }
};

/// RPM = 1000·ω(T) [RPM], not quantized; 0 for T ≤ 0 (and for NaN). Allocation-free.
double rpmFromThrust(double T_N, const RpmMapCoefficients& k, double alpha_air = kAlphaAir);

/// Q(x) = quantum·round(x/quantum), rounding half away from zero (std::round). quantum > 0.
double quantizeRpm(double rpm, double quantum = kRpmQuantum);

}  // namespace jetsim::signals
