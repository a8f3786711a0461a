// The RPM residual detector on synthetic traces: the timing table of controller-spec §3.3, no false
// alarms on healthy traces with quantization and noise, the window semantics, and no allocation.
#include <gtest/gtest.h>

#include <random>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/fault/rpm_fault_detector.hpp"

using namespace jetsim;
using fault::JetStatus;

namespace {

std::vector<model::Jet> oneJet(model::EngineClass engine) {
  model::Jet jet;
  jet.engine = engine;
  jet.max_thrust_N = engine == model::EngineClass::Arm ? 160.0 : 220.0;
  return {jet};
}

double measuredRpm(double T, model::EngineClass engine) {
  const auto k =
      engine == model::EngineClass::Arm ? signals::RpmMapCoefficients::arm() : signals::RpmMapCoefficients::back();
  return signals::quantizeRpm(signals::rpmFromThrust(T, k));
}

struct Detection {
  double status1_t = -1, status2_t = -1;
};

/// A jet at T0 loses thrust at −150 N/s from t = 15 s (the paper's shutdown); the controller's command is
/// `T_dot_cmd` after the fault (0: constant reference; > 0: the QP asking for more thrust).
Detection shutdownTrace(model::EngineClass engine, double T0, double T_dot_cmd) {
  fault::RpmFaultDetector detector(oneJet(engine));
  Eigen::VectorXd T0v(1), rpm(1), cmd(1);
  T0v << T0;
  detector.reset(T0v);
  Detection d;
  cmd << 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = 0.01 * k;
    const double T = t <= 15.0 ? T0 : std::max(0.0, T0 - 150.0 * (t - 15.0));
    rpm << measuredRpm(T, engine);
    const JetStatus s = detector.update(t, rpm, cmd)[0].status;
    if (s != JetStatus::Healthy && d.status1_t < 0) d.status1_t = t;
    if (s == JetStatus::Off && d.status2_t < 0) d.status2_t = t;
    if (t < 15.0 - 1e-9) {
      EXPECT_EQ(s, JetStatus::Healthy) << "false alarm at " << t;
    }
    // after the fault the QP may ask for up to +100 N/s; the integrated command never exceeds T_max
    cmd << (t >= 15.0 - 1e-9 && detector.diagnostics()[0].T_hat_N < 160.0 ? T_dot_cmd : 0.0);
  }
  return d;
}

struct Row {
  model::EngineClass engine;
  double T0, status1_lo, status1_hi, status2;
};

TEST(Detector, ReproducesTheSpecTimingTable) {
  const Row rows[] = {{model::EngineClass::Arm, 100.0, 15.26, 15.30, 15.67},
                      {model::EngineClass::Arm, 120.0, 15.28, 15.32, 15.80},
                      {model::EngineClass::Back, 120.0, 15.33, 15.33, 15.80},
                      {model::EngineClass::Back, 140.0, 15.34, 15.34, 15.94}};
  // The spec gives a range for the arm rows (reference constant, or rising at up to +100 N/s) and a single
  // value for the back rows (constant reference); a rising reference makes the back jets fire earlier.
  for (const Row& r : rows) {
    for (double rate : {0.0, 100.0}) {
      if (r.engine == model::EngineClass::Back && rate > 0.0) continue;
      const Detection d = shutdownTrace(r.engine, r.T0, rate);
      SCOPED_TRACE(std::string(r.engine == model::EngineClass::Arm ? "arm " : "back ") + std::to_string(r.T0) +
                   " N, command " + std::to_string(rate) + " N/s");
      EXPECT_GE(d.status1_t, r.status1_lo - 0.0101);
      EXPECT_LE(d.status1_t, r.status1_hi + 0.0101);
      // status 2 when the measured thrust reaches zero: T0/150 after the fault, within one control step
      EXPECT_NEAR(d.status2_t, r.status2, 0.0101);
      EXPECT_NEAR(d.status2_t, 15.0 + r.T0 / 150.0, 0.0101);
    }
  }
}

TEST(Detector, NoFalseAlarmOnHealthyNoisyTraces) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::vector<model::Jet> jets = oneJet(model::EngineClass::Arm);
    jets.push_back(oneJet(model::EngineClass::Back)[0]);
    fault::RpmFaultDetector detector(jets);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> rate(-100.0, 100.0);
    std::normal_distribution<double> noise(0.0, 300.0);
    Eigen::VectorXd T(2), rpm(2), cmd = Eigen::VectorXd::Zero(2);
    T << 110.0, 120.0;
    detector.reset(T);
    double max_mean = 0.0;
    for (int k = 0; k < 6000; ++k) {
      // the turbine integrates the same held command over the 10 ms (ideal model)
      if (k > 0) T = (T + 0.01 * cmd).cwiseMax(5.0).cwiseMin(155.0);
      for (int j = 0; j < 2; ++j)
        rpm[j] = signals::quantizeRpm(signals::rpmFromThrust(T[j], j == 0 ? signals::RpmMapCoefficients::arm()
                                                                          : signals::RpmMapCoefficients::back()) +
                                      noise(rng));
      const auto& d = detector.update(0.01 * k, rpm, cmd);
      for (int j = 0; j < 2; ++j) {
        ASSERT_EQ(d[j].status, JetStatus::Healthy) << "seed " << seed << " t " << 0.01 * k;
        max_mean = std::max(max_mean, d[j].window_mean);
      }
      for (int j = 0; j < 2; ++j) {  // stay inside the band where the integrator does not clamp
        cmd[j] = rate(rng);
        if (T[j] + 0.01 * cmd[j] < 5.0 || T[j] + 0.01 * cmd[j] > 155.0) cmd[j] = -cmd[j];
      }
    }
    EXPECT_GT(max_mean, 100.0);  // the noise is really there
    EXPECT_LT(max_mean, 3750.0);
  }
}

TEST(Detector, WindowHoldsThePreviousErrorsAndStatusFallsBack) {
  fault::RpmFaultDetector detector(oneJet(model::EngineClass::Arm));
  Eigen::VectorXd T0(1), rpm(1), cmd = Eigen::VectorXd::Zero(1);
  T0 << 100.0;
  detector.reset(T0);
  const double ref = signals::rpmFromThrust(100.0, signals::RpmMapCoefficients::arm());
  rpm << ref + 10000.0;  // a constant 10 000 RPM error
  auto d = detector.update(0.0, rpm, cmd)[0];
  EXPECT_DOUBLE_EQ(d.error, 10000.0);
  EXPECT_DOUBLE_EQ(d.window_mean, 0.0);  // the window holds only previous errors
  d = detector.update(0.01, rpm, cmd)[0];
  EXPECT_DOUBLE_EQ(d.window_mean, 10000.0 / 25.0);
  double t = 0.01;
  // mean exceeds 3750 once 10 errors are in (4000 > 3750): at the 11th step; fault 0.1 s later (strict)
  int k = 1;
  while (detector.diagnostics()[0].status == JetStatus::Healthy && k < 100)
    t = 0.01 * ++k, detector.update(t, rpm, cmd);
  EXPECT_EQ(detector.status(0), JetStatus::Fault);
  EXPECT_NEAR(t, 0.21, 1e-9);  // possible from t = 0.10 (10 errors: 4000), confirmed at t > 0.20
  // errors vanish: the mean drops below the threshold after enough clean samples and the status falls back
  rpm << ref;
  for (int i = 0; i < 25; ++i) detector.update(t += 0.01, rpm, cmd);
  EXPECT_EQ(detector.status(0), JetStatus::Healthy);
  EXPECT_FALSE(detector.anyFault());
}

TEST(Detector, AJetDeclaredOffStaysOffWhileItReadsZeroRpm) {
  // After a shutdown the controller's small negative commands bring T̂ to 0; with the measured RPM at 0
  // too, the error vanishes. The status must stay 2 (off) while the RPM reads 0, and follow the spec's rule
  // again once the turbine turns (a cleared fault).
  fault::RpmFaultDetector detector(oneJet(model::EngineClass::Back));
  Eigen::VectorXd T0(1), rpm(1), cmd(1);
  T0 << 120.0;
  detector.reset(T0);
  double t = 0.0;
  double T = 120.0;
  bool was_off = false;
  for (int k = 0; k < 4000; ++k, t += 0.01) {
    if (t >= 1.0) T = std::max(0.0, T - 1.5);  // −150 N/s from 1 s
    cmd << (t >= 1.0 ? -5.0 : 0.0);            // T̂ falls to 0 at ~25 s
    rpm << measuredRpm(T, model::EngineClass::Back);
    const auto& d = detector.update(t, rpm, cmd)[0];
    was_off = was_off || d.status == JetStatus::Off;
    if (was_off) {
      ASSERT_EQ(d.status, JetStatus::Off) << "t = " << t << ", T_hat = " << d.T_hat_N;
    }
  }
  ASSERT_TRUE(was_off);
  EXPECT_DOUBLE_EQ(detector.diagnostics()[0].T_hat_N, 0.0);  // the error is gone, the status is not
  EXPECT_LT(detector.diagnostics()[0].error, 1.0);
  // the operator re-arms the jet (session: a `clear`): healthy at once, even while it still reads 0 RPM
  fault::RpmFaultDetector rearmed = detector;
  rearmed.rearm(0, 0.0);
  rpm << 0.0;
  cmd << 0.0;
  EXPECT_EQ(rearmed.update(t, rpm, cmd)[0].status, JetStatus::Healthy);
  EXPECT_THROW(rearmed.rearm(1, 0.0), InputError);
  // the turbine turns again and the command follows it: back to healthy by the spec's rule
  cmd << 0.0;
  for (int k = 0; k < 200; ++k, t += 0.01) {
    T = std::min(80.0, T + 1.5);
    cmd << (T < 80.0 ? 150.0 : 0.0);
    rpm << measuredRpm(T, model::EngineClass::Back);
    detector.update(t, rpm, cmd);
  }
  EXPECT_EQ(detector.status(0), JetStatus::Healthy);
}

TEST(Detector, IntegratesThePreviousCommandAndAllocatesNothing) {
  fault::RpmFaultDetector detector(oneJet(model::EngineClass::Back));
  Eigen::VectorXd T0(1), rpm(1), cmd(1);
  T0 << 50.0;
  rpm << 0.0;
  cmd << 80.0;
  detector.reset(T0);
  const long before = test::heapAllocations();
  detector.update(0.0, rpm, cmd);  // first step: T̂ = T_meas(0), the command is not integrated yet
  const double T_first = detector.diagnostics()[0].T_hat_N;
  detector.update(0.01, rpm, cmd);
  const double T_second = detector.diagnostics()[0].T_hat_N;
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_DOUBLE_EQ(T_first, 50.0);
  EXPECT_DOUBLE_EQ(T_second, 50.8);
}

TEST(Detector, BadSettingsAreRejected) {
  fault::DetectorSettings s;
  s.window = 0;
  EXPECT_THROW(fault::RpmFaultDetector(oneJet(model::EngineClass::Arm), s), InputError);
  s = {};
  s.rpm_threshold = -1;
  try {
    fault::RpmFaultDetector d(oneJet(model::EngineClass::Arm), s);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rpm_threshold"), std::string::npos);
  }
}

}  // namespace

namespace {

// A healthy jet held at T_max while the commands ask for more (or, with noisy thrust, for less than the
// saturated turbine delivers): the integrated command saturates like the turbine and no alarm is raised.
TEST(Detector, IntegratedCommandSaturatesLikeTheTurbine) {
  fault::RpmFaultDetector detector(oneJet(model::EngineClass::Arm));
  Eigen::VectorXd T0(1), rpm(1), cmd(1);
  T0 << 160.0;
  detector.reset(T0);
  rpm << measuredRpm(160.0, model::EngineClass::Arm);
  for (int k = 0; k < 300; ++k) {
    cmd << (k % 2 == 0 ? 100.0 : 0.0);  // asks to climb above T_max; the turbine stays clamped at 160 N
    const auto& d = detector.update(0.01 * k, rpm, cmd)[0];
    ASSERT_EQ(d.status, JetStatus::Healthy) << k;
    ASSERT_LE(d.T_hat_N, 160.0);
  }
  EXPECT_DOUBLE_EQ(detector.diagnostics()[0].T_hat_N, 160.0);
}

}  // namespace
