// Turbine models (controller-spec §2.1 ideal integrator, §2.3 identified engine + throttle controller).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/sim/turbine.hpp"

using namespace jetsim;
using namespace jetsim::sim;
using model::EngineClass;

namespace {

TurbineSettings engineSettings() {
  TurbineSettings s;
  s.model = TurbineModel::Engine;
  return s;
}

// ---- an independent integration of the §2.3 model, written from the table, for cross-checks ----------------
struct Coeffs {
  double K_T, K_TT, K_D, K_DD, K_TD, B_U, B_T, B_D, B_UU, c;
};
// Straight from the spec's table (kerosene): arms, back.
constexpr Coeffs kArm{0.306530, -0.024867, -0.973422, 0.055786, 0.022618,
                      0.688710, 0.038025,  -0.089879, -0.001393, -0.958953};
constexpr Coeffs kBack{0.237755, -0.012799, -0.860374, 0.023606, 0.008599,
                       1.139026, 0.019914,  -0.050257, 0.000302,  -0.692913};

double accel(const Coeffs& k, double T, double Td, double u) {
  const double f = k.K_T * T + k.K_TT * T * T + k.K_D * Td + k.K_DD * Td * Td + k.K_TD * T * Td + k.c;
  const double g = k.B_U + k.B_T * T + k.B_D * Td;
  return f + g * (u + k.B_UU * u * u);
}

// Classic RK4 of x = (T, Ṫ) at constant throttle; returns T sampled every `sample` seconds.
std::vector<double> rk4Response(const Coeffs& k, double u, double duration, double h, double sample) {
  double T = 0.0, Td = 0.0;
  std::vector<double> out{T};
  const int n = static_cast<int>(std::lround(duration / h));
  const int every = static_cast<int>(std::lround(sample / h));
  for (int i = 1; i <= n; ++i) {
    const double k1T = Td, k1D = accel(k, T, Td, u);
    const double k2T = Td + 0.5 * h * k1D, k2D = accel(k, T + 0.5 * h * k1T, Td + 0.5 * h * k1D, u);
    const double k3T = Td + 0.5 * h * k2D, k3D = accel(k, T + 0.5 * h * k2T, Td + 0.5 * h * k2D, u);
    const double k4T = Td + h * k3D, k4D = accel(k, T + h * k3T, Td + h * k3D, u);
    T += h / 6.0 * (k1T + 2 * k2T + 2 * k3T + k4T);
    Td += h / 6.0 * (k1D + 2 * k2D + 2 * k3D + k4D);
    if (i % every == 0) out.push_back(T);
  }
  return out;
}

// Equilibrium thrust at constant throttle (Ṫ = 0): K_TT T² + (K_T + B_T v) T + (c + B_U v) = 0, positive root.
double equilibrium(const Coeffs& k, double u) {
  const double v = u + k.B_UU * u * u;
  const double a = k.K_TT, b = k.K_T + k.B_T * v, c = k.c + k.B_U * v;
  return (-b - std::sqrt(b * b - 4 * a * c)) / (2 * a);  // a < 0: this is the positive root
}

// Last sample time at which |T − T_final| > 2 % T_final.
double settlingTime(const std::vector<double>& T, double T_final, double sample) {
  for (int i = static_cast<int>(T.size()) - 1; i >= 0; --i)
    if (std::abs(T[static_cast<std::size_t>(i)] - T_final) > 0.02 * T_final) return (i + 1) * sample;
  return 0.0;
}

}  // namespace

// ---- ideal (§2.1) -------------------------------------------------------------------------------------------

TEST(TurbineIdeal, RampsExactlyByRateTimesDt) {
  Turbine jet(TurbineSettings{}, EngineClass::Arm, 160.0);
  const double dt = 0.0009765625;  // 2^-10 s, so that u·dt is exact in binary
  jet.setThrustRateCommand(64.0);  // N/s → +1/16 N per step
  for (int k = 0; k < 100; ++k) jet.step(dt);
  EXPECT_EQ(jet.T(), 6.25);
  EXPECT_EQ(jet.thrustRateApplied(), 64.0);
  EXPECT_EQ(jet.T_dot(), 64.0);
  jet.setThrustRateCommand(-32.0);
  for (int k = 0; k < 50; ++k) jet.step(dt);
  EXPECT_EQ(jet.T(), 6.25 - 50 * 0.03125);
  EXPECT_EQ(jet.throttle(), 0.0);
}

TEST(TurbineIdeal, RampWithMillisecondStep) {
  Turbine jet(TurbineSettings{}, EngineClass::Back, 220.0);
  jet.reset(100.0);
  jet.setThrustRateCommand(20.0);
  for (int k = 0; k < 1000; ++k) jet.step(0.001);
  EXPECT_NEAR(jet.T(), 120.0, 1e-10);
  jet.setThrustRateCommand(0.0);  // held: no drift
  const double held = jet.T();
  for (int k = 0; k < 1000; ++k) jet.step(0.001);
  EXPECT_EQ(jet.T(), held);
}

TEST(TurbineIdeal, ClampsAtZeroAndAtTmax) {
  Turbine jet(TurbineSettings{}, EngineClass::Arm, 160.0);
  jet.reset(150.0);
  jet.setThrustRateCommand(1000.0);  // +1 N per ms
  for (int k = 0; k < 9; ++k) jet.step(0.001);
  EXPECT_NEAR(jet.T(), 159.0, 1e-9);
  jet.step(0.001);
  jet.step(0.001);
  EXPECT_EQ(jet.T(), 160.0);  // clamped, not 161
  for (int k = 0; k < 100; ++k) jet.step(0.001);
  EXPECT_EQ(jet.T(), 160.0);
  EXPECT_EQ(jet.T_dot(), 0.0);  // true rate after the clamp

  jet.setThrustRateCommand(-10000.0);  // −10 N per ms
  for (int k = 0; k < 15; ++k) jet.step(0.001);
  EXPECT_NEAR(jet.T(), 10.0, 1e-9);
  jet.step(0.001);
  jet.step(0.001);
  EXPECT_EQ(jet.T(), 0.0);  // clamped, not −10
  // leaving the clamp is immediate (no wind-up): the integrator state is the clamped thrust
  jet.setThrustRateCommand(1000.0);
  jet.step(0.001);
  EXPECT_NEAR(jet.T(), 1.0, 1e-12);
}

TEST(TurbineIdeal, ResetClampsAndNonFiniteCommandIsCountedAndIgnored) {
  Turbine jet(TurbineSettings{}, EngineClass::Arm, 160.0);
  jet.reset(500.0);
  EXPECT_EQ(jet.T(), 160.0);
  jet.reset(-3.0);
  EXPECT_EQ(jet.T(), 0.0);
  jet.reset(50.0);
  jet.setThrustRateCommand(std::nan(""));
  jet.step(0.001);
  EXPECT_EQ(jet.T(), 50.0);
  EXPECT_EQ(jet.nonFiniteCommands(), 1);
  EXPECT_FALSE(jet.setThrottle(10.0));  // open loop exists only for the engine model
}

TEST(TurbineIdeal, BankFollowsJetOrderAndLimits) {
  std::vector<model::Jet> jets(4);
  for (int k = 0; k < 4; ++k) {
    jets[static_cast<std::size_t>(k)].max_thrust_N = k < 2 ? 160.0 : 220.0;
    jets[static_cast<std::size_t>(k)].engine = k < 2 ? EngineClass::Arm : EngineClass::Back;
  }
  TurbineBank bank(TurbineSettings{}, jets);
  ASSERT_EQ(bank.size(), 4);
  EXPECT_EQ(bank.jet(0).T_max(), 160.0);
  EXPECT_EQ(bank.jet(3).T_max(), 220.0);
  EXPECT_EQ(bank.jet(3).engine(), EngineClass::Back);
  bank.setThrustRateCommand(Eigen::Vector4d(1000.0, 500.0, 1000.0, -5.0));
  for (int k = 0; k < 200; ++k) bank.step(0.001);
  Eigen::VectorXd T, T_meas;
  bank.trueThrust(T);
  bank.measureThrust(T_meas);
  EXPECT_EQ(T[0], 160.0);
  EXPECT_NEAR(T[1], 100.0, 1e-9);
  EXPECT_NEAR(T[2], 200.0, 1e-9);
  EXPECT_EQ(T[3], 0.0);
  EXPECT_EQ(T_meas, T);  // the published "measured thrust" is the thrust itself (§2.1)
  EXPECT_THROW(bank.setThrustRateCommand(Eigen::Vector3d::Zero()), std::invalid_argument);
  jets[1].max_thrust_N = 0.0;
  EXPECT_THROW(TurbineBank(TurbineSettings{}, jets), InputError);
}

// ---- settings -------------------------------------------------------------------------------------------------

TEST(TurbineSettings, DefaultsAreTheSpecsAndValidate) {
  const TurbineSettings s;
  EXPECT_EQ(s.model, TurbineModel::Ideal);
  EXPECT_EQ(s.tracker.K_P, 50.0);
  EXPECT_EQ(s.tracker.K_I, 0.0);
  EXPECT_EQ(s.tracker.u_min, 0.0);
  EXPECT_EQ(s.tracker.u_max, 120.0);
  EXPECT_EQ(s.shutdown_rate_Nps, -150.0);
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(turbineModelFromString("engine"), TurbineModel::Engine);
  EXPECT_EQ(toString(TurbineModel::Ideal), "ideal");
}

TEST(TurbineSettings, InvalidValuesNameTheField) {
  auto message = [](TurbineSettings s) -> std::string {
    try {
      s.validate();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  TurbineSettings s;
  s.tracker.K_P = -1.0;
  EXPECT_NE(message(s).find("K_P"), std::string::npos);
  s = {};
  s.tracker.u_max = -1.0;
  EXPECT_NE(message(s).find("u_max"), std::string::npos);
  s = {};
  s.shutdown_rate_Nps = 150.0;
  EXPECT_NE(message(s).find("shutdown_rate_Nps"), std::string::npos);
  s = {};
  s.tracker.K_I = std::nan("");
  EXPECT_NE(message(s).find("K_I"), std::string::npos);
  try {
    turbineModelFromString("jet");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'jet'"), std::string::npos);
  }
  EXPECT_THROW(Turbine(TurbineSettings{}, EngineClass::Arm, -5.0), InputError);
}

// ---- engine (§2.3) --------------------------------------------------------------------------------------------

TEST(TurbineEngine, CoefficientsAreTheKeroseneRows) {
  const EngineCoefficients arm = engineCoefficients(EngineClass::Arm);
  const EngineCoefficients back = engineCoefficients(EngineClass::Back);
  // T̈ at a few states equals the table's model
  for (double T : {0.0, 40.0, 120.0})
    for (double Td : {-10.0, 0.0, 15.0})
      for (double u : {0.0, 37.0, 120.0}) {
        EXPECT_NEAR(arm.T_ddot(T, Td, u), accel(kArm, T, Td, u), 1e-12);
        EXPECT_NEAR(back.T_ddot(T, Td, u), accel(kBack, T, Td, u), 1e-12);
      }
  // v⁻¹ inverts v on [0, 120]
  for (double u : {0.0, 1.0, 60.0, 120.0}) {
    EXPECT_NEAR(arm.throttleFromV(arm.v(u)), u, 1e-9);
    EXPECT_NEAR(back.throttleFromV(back.v(u)), u, 1e-9);
  }
}

// Open-loop throttle step from rest: our Taylor-stepped engine vs an independent RK4 (h = 0.1 ms) of the table.
TEST(TurbineEngine, ThrottleStepResponseMatchesIndependentIntegration) {
  struct Case {
    EngineClass engine;
    Coeffs k;
    double T_max;
    double u;
  };
  for (const Case& c : {Case{EngineClass::Arm, kArm, 160.0, 60.0}, Case{EngineClass::Back, kBack, 220.0, 60.0},
                        Case{EngineClass::Arm, kArm, 160.0, 35.0}}) {
    const double duration = 20.0, sample = 0.01, dt = 0.001;
    const std::vector<double> ref = rk4Response(c.k, c.u, duration, 1e-4, sample);

    Turbine jet(engineSettings(), c.engine, c.T_max);
    ASSERT_TRUE(jet.setThrottle(c.u));
    std::vector<double> ours{jet.T()};
    const int steps_per_sample = static_cast<int>(std::lround(sample / dt));
    for (std::size_t i = 1; i < ref.size(); ++i) {
      for (int j = 0; j < steps_per_sample; ++j) jet.step(dt);
      ours.push_back(jet.T());
      EXPECT_EQ(jet.throttle(), c.u);
    }
    const double T_eq = equilibrium(c.k, c.u);
    ASSERT_GT(T_eq, 20.0);
    ASSERT_LT(T_eq, c.T_max);  // no clamping in play
    // final value within 2 % of the model's equilibrium, for both integrations
    EXPECT_NEAR(ours.back(), T_eq, 0.02 * T_eq);
    EXPECT_NEAR(ref.back(), T_eq, 0.02 * T_eq);
    EXPECT_NEAR(ours.back(), ref.back(), 0.02 * T_eq);
    // settling time (2 % band) within 2 %, and non-trivial
    const double ts_ours = settlingTime(ours, T_eq, sample), ts_ref = settlingTime(ref, T_eq, sample);
    EXPECT_GT(ts_ref, 0.3);
    EXPECT_LT(ts_ref, 0.8 * duration);
    EXPECT_NEAR(ts_ours, ts_ref, 0.02 * ts_ref) << "u = " << c.u;
    // and the whole trajectory agrees
    double worst = 0.0;
    for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ours[i] - ref[i]));
    EXPECT_LT(worst, 0.01 * T_eq);
  }
}

TEST(TurbineEngine, ZeroThrottleStaysAtZeroThrust) {
  Turbine jet(engineSettings(), EngineClass::Arm, 160.0);
  ASSERT_TRUE(jet.setThrottle(0.0));
  for (int k = 0; k < 1000; ++k) jet.step(0.001);
  EXPECT_EQ(jet.T(), 0.0);   // c < 0 pushes below 0: clamped with Ṫ ← max(0, Ṫ)
  EXPECT_EQ(jet.T_dot(), 0.0);
}

TEST(TurbineEngine, FullThrottleClampsAtTmax) {
  // arm equilibrium at u = 120 is ≈ 180 N > T_max = 160 N
  Turbine jet(engineSettings(), EngineClass::Arm, 160.0);
  ASSERT_TRUE(jet.setThrottle(500.0));  // clamped to u_max
  double T_peak = 0.0;
  for (int k = 0; k < 20000; ++k) {
    jet.step(0.001);
    T_peak = std::max(T_peak, jet.T());
  }
  EXPECT_EQ(jet.throttle(), 120.0);
  EXPECT_EQ(T_peak, 160.0);
  EXPECT_EQ(jet.T(), 160.0);
  EXPECT_LE(jet.T_dot(), 0.0);
}

TEST(TurbineEngine, HoldsSteadyThrustUnderZeroRateCommand) {
  for (EngineClass engine : {EngineClass::Arm, EngineClass::Back}) {
    Turbine jet(engineSettings(), engine, engine == EngineClass::Arm ? 160.0 : 220.0);
    jet.reset(80.0);
    jet.setThrustRateCommand(0.0);
    for (int k = 0; k < 2000; ++k) jet.step(0.001);
    EXPECT_NEAR(jet.T(), 80.0, 1e-9);
    EXPECT_GT(jet.throttle(), 0.0);
    EXPECT_LT(jet.throttle(), 120.0);
    // the throttle is the one that makes T̈ = 0 at (80, 0)
    EXPECT_NEAR(jet.coefficients().T_ddot(80.0, 0.0, jet.throttle()), 0.0, 1e-9);
  }
}

// The feedback-linearising tracker makes T̈ = −K_P (Ṫ − Ṫ*) while the throttle is not saturated (Ṫ → Ṫ* with
// τ = 1/K_P = 20 ms). A step of Ṫ* from 0 asks for T̈ = 1000 N/s², more than the engine can give: the throttle
// saturates first (at 120, or at 0 on the way down), then the linear tracking takes over.
TEST(TurbineEngine, RateTrackingFollowsCommandedThrustRate) {
  for (EngineClass engine : {EngineClass::Arm, EngineClass::Back}) {
    SCOPED_TRACE(engine == EngineClass::Arm ? "arm" : "back");
    Turbine jet(engineSettings(), engine, engine == EngineClass::Arm ? 160.0 : 220.0);
    const EngineCoefficients& k = jet.coefficients();
    jet.reset(80.0);
    jet.setThrustRateCommand(20.0);
    double T_half = 0.0;
    for (int i = 1; i <= 1000; ++i) {
      const double T = jet.T(), T_dot = jet.T_dot();
      jet.step(0.001);
      const double u = jet.throttle();
      ASSERT_GE(u, 0.0);
      ASSERT_LE(u, 120.0);
      if (u > 0.0 && u < 120.0) {  // unsaturated: the closed loop is exactly T̈ = −K_P (Ṫ − Ṫ*)
        EXPECT_NEAR(k.T_ddot(T, T_dot, u), -50.0 * (T_dot - 20.0), 1e-6) << "step " << i;
      }
      if (i == 1) {
        EXPECT_EQ(u, 120.0);  // saturated at first
      }
      if (i == 250) {
        EXPECT_NEAR(jet.T_dot(), 20.0, 0.02 * 20.0);
      }
      if (i == 500) T_half = jet.T();
    }
    EXPECT_NEAR(jet.T_dot(), 20.0, 1e-3);
    EXPECT_NEAR(jet.T() - T_half, 10.0, 0.01);  // +20 N/s over the last 0.5 s
    EXPECT_GT(jet.T(), 98.0);                   // lost < 2 N to the spool-up
    EXPECT_EQ(jet.thrustRateApplied(), 20.0);

    jet.setThrustRateCommand(-20.0);
    for (int i = 1; i <= 1000; ++i) {
      jet.step(0.001);
      if (i == 600) {
        EXPECT_NEAR(jet.T_dot(), -20.0, 0.02 * 20.0);
      }
      if (i == 700) T_half = jet.T();
    }
    EXPECT_NEAR(jet.T_dot(), -20.0, 1e-3);
    EXPECT_NEAR(jet.T() - T_half, -6.0, 0.01);  // −20 N/s over the last 0.3 s
  }
}

TEST(TurbineEngine, SaturatedThrottleLimitsTheRate) {
  // A +400 N/s request cannot be met: the throttle saturates at u_max and Ṫ stays below the command.
  Turbine jet(engineSettings(), EngineClass::Arm, 160.0);
  jet.reset(40.0);
  jet.setThrustRateCommand(400.0);
  double T_peak = 0.0;
  for (int k = 0; k < 3000; ++k) {
    jet.step(0.001);
    EXPECT_LE(jet.throttle(), 120.0);
    EXPECT_GE(jet.throttle(), 0.0);
    T_peak = std::max(T_peak, jet.T());
  }
  EXPECT_LE(T_peak, 160.0);
  EXPECT_GT(jet.T(), 100.0);
  // and a large negative request cuts the throttle to u_min
  jet.setThrustRateCommand(-400.0);
  jet.step(0.001);
  EXPECT_EQ(jet.throttle(), 0.0);
}

TEST(TurbineEngine, IntegralGainIsUsedWhenSet) {
  // K_I > 0 is accepted and changes the response (the spec's default is 0).
  TurbineSettings s = engineSettings();
  s.tracker.K_I = 100.0;
  Turbine with_I(s, EngineClass::Arm, 160.0), without_I(engineSettings(), EngineClass::Arm, 160.0);
  with_I.reset(80.0);
  without_I.reset(80.0);
  with_I.setThrustRateCommand(10.0);
  without_I.setThrustRateCommand(10.0);
  for (int k = 0; k < 50; ++k) {
    with_I.step(0.001);
    without_I.step(0.001);
  }
  EXPECT_NE(with_I.T(), without_I.T());
  EXPECT_NEAR(with_I.T_dot(), 10.0, 2.0);
}
