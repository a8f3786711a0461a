// The identified jet-engine model of controller-spec §2.3 and its thrust-rate tracker, in `signals` because
// three modules that may not include each other evaluate it: the plant's turbines (sim), the detector's expected
// thrust (fault) and the controller's rate envelope (control). docs/architecture.md "Engine-aware detection
// and control". Allocation-free.
#pragma once

namespace jetsim::signals {

/// Coefficients of the identified engine model (spec §2.3):
///   T̈ = f(T,Ṫ) + g(T,Ṫ)·v(u),  v(u) = u + B_UU u²,
///   f = K_T T + K_TT T² + K_D Ṫ + K_DD Ṫ² + K_TD T Ṫ + c,   g = B_U + B_T T + B_D Ṫ.
struct EngineCoefficients {
  double K_T = 0.0, K_TT = 0.0, K_D = 0.0, K_DD = 0.0, K_TD = 0.0;
  double B_U = 0.0, B_T = 0.0, B_D = 0.0, B_UU = 0.0;
  double c = 0.0;

  double f(double T, double T_dot) const {
    return K_T * T + K_TT * T * T + K_D * T_dot + K_DD * T_dot * T_dot + K_TD * T * T_dot + c;
  }
  double g(double T, double T_dot) const { return B_U + B_T * T + B_D * T_dot; }
  double v(double u) const { return u + B_UU * u * u; }
  double T_ddot(double T, double T_dot, double u) const { return f(T, T_dot) + g(T, T_dot) * v(u); }
  /// Inverse of v on the throttle branch through the origin: u = (−1 + √max(1 + 4 B_UU v, 0)) / (2 B_UU)
  /// (u = v when B_UU = 0).
  double throttleFromV(double v_value) const;
  /// The steady thrust rate at thrust T and constant throttle u: the root of T̈(T, Ṫ, u) = 0 in Ṫ that is
  /// stable (∂T̈/∂Ṫ < 0), which Ṫ approaches from below. NaN when there is none.
  double steadyRate(double T, double u) const;

  /// Kerosene set of the arm engines (jets 1, 2; labelled "P100" in the active config, "P160" elsewhere).
  static EngineCoefficients keroseneArm();
  /// Kerosene set of the back engines (jets 3, 4; "P220").
  static EngineCoefficients keroseneBack();
};

/// The feedback-linearising thrust-rate tracker of spec §2.3 (its gains and throttle range).
struct ThrustRateTracker {
  double K_P = 50.0;    ///< [1/s]
  double K_I = 0.0;     ///< [1/s²]
  double u_min = 0.0;   ///< throttle lower limit (units of the identified model)
  double u_max = 120.0; ///< throttle upper limit
};

/// The healthy engine's state under the tracker.
struct EngineState {
  double T = 0.0;      ///< [N]
  double T_dot = 0.0;  ///< [N/s]
  double e_int = 0.0;  ///< [N] the tracker's integral of Ṫ − Ṫ*
};

/// Spec §2.3: e = Ṫ − Ṫ*, v = −(K_P e + f + K_I ∫e)/g, v clamped to [v(u_min), v(u_max)], u = v⁻¹(v); ∫e
/// advanced by forward Euler (this step's value uses the integral up to the previous step).
double trackingThrottle(const EngineCoefficients& k, const ThrustRateTracker& tracker, EngineState& x,
                        double T_dot_cmd, double dt);

/// One second-order Taylor step of length dt with throttle u, then the simulator's clamps: T ∈ [0, T_max],
/// and Ṫ not pushing further past either bound.
void advanceEngine(const EngineCoefficients& k, EngineState& x, double u, double dt, double T_max);

/// The thrust rates the engine can hold at thrust T: [steadyRate(T, u_min), steadyRate(T, u_max)] (a missing
/// root gives 0 on that side). What the controller may plan on (docs/architecture.md).
struct RateEnvelope {
  double lower = 0.0;  ///< [N/s] fastest steady spool-down
  double upper = 0.0;  ///< [N/s] fastest steady spool-up
};
RateEnvelope rateEnvelope(const EngineCoefficients& k, const ThrustRateTracker& tracker, double T);

}  // namespace jetsim::signals
