// Input bounds of the flight QP (controller-spec §4.7, paper eq. 6) and the fault-aware schedules of §4.8.
//
// For a variable x (a thrust or a joint position) with limits [x_min, x_max] whose rate u = ẋ is the QP's
// decision variable, with rate limit u_max and sharpness ε:
//     −u_max·tanh(ε (x − x_min))  ≤  u  ≤  u_max·tanh(ε (x_max − x)).
// Inside the limits both sides keep their sign (u is free within ±u_max far from them); at a limit the
// rate towards it is 0; beyond a limit the bound forces u back (strictly) towards the admissible range.
#pragma once

namespace jetsim::control {

struct RateBounds {
  double lower = 0.0;
  double upper = 0.0;
};

/// The tanh-parametrized bounds on u = ẋ (paper eq. 6). u_max > 0, ε > 0, x_min ≤ x_max.
RateBounds tanhRateBounds(double x, double x_min, double x_max, double u_max, double epsilon);

/// Momentum-task weight after a detected fault (spec §4.8): with τ_f the time since detection,
/// W goes linearly from W to W/α over `ramp_s`, is held until `hold_s`, then returns to W over `ramp_s`.
/// Without a fault (fault_active false) it is W.
struct WeightSchedule {
  double nominal = 10.0;  // W_mom
  double alpha = 10.0;    // the paper's scaling constant: W → W/α
  double ramp_s = 0.5;    // [s] linear interpolation time
  double hold_s = 5.0;    // [s] from detection to the start of the way back
  double weight(bool fault_active, double tau_f) const;
};

/// Upper thrust bound of a faulty jet, T_max·exp(−rate·τ_f) (spec §4.8: rate 10 s⁻¹).
double decayedThrustBound(double T_max, double tau_f, double rate_per_s = 10.0);

}  // namespace jetsim::control
