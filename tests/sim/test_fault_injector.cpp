// Fault injection (controller-spec §2.2 and the FaultKind extensions): timing at physics-step granularity,
// the effect of each kind on thrust and RPM reading, clear, and ground truth kept apart from readings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/signals/rpm_map.hpp"
#include "jetsim/sim/fault_injector.hpp"
#include "test_support.hpp"

using namespace jetsim;
using namespace jetsim::sim;
using signals::FaultEvent;
using signals::FaultKind;
using signals::RpmSensorMode;

namespace {

constexpr double kDt = 0.001;

std::vector<model::Jet> fourJets() {
  return test::paperJets();
}

FaultEvent event(double t, int jet, FaultKind kind, double fraction = 0.5, RpmSensorMode mode = RpmSensorMode::Freeze) {
  FaultEvent e;
  e.t = t;
  e.jet = jet;
  e.kind = kind;
  e.fraction = fraction;
  e.rpm_mode = mode;
  return e;
}

// The plant's jet loop, as the session runs it: at the start of physics step k (t_k = k·dt) apply due faults,
// then integrate the step.
struct Rig {
  explicit Rig(TurbineModel model = TurbineModel::Ideal, double T0 = 100.0)
      : bank(settings(model), fourJets()), rpm(RpmSensorSettings{}, fourJets()), injector(bank, rpm) {
    bank.reset(Eigen::VectorXd::Constant(4, T0));
    bank.setThrustRateCommand(Eigen::VectorXd::Zero(4));
  }
  static TurbineSettings settings(TurbineModel model) {
    TurbineSettings s;
    s.model = model;
    return s;
  }
  /// Runs physics steps k = k_next … k_end − 1; returns how many events were applied.
  int runUntil(int k_end) {
    int applied = 0;
    for (; k_next < k_end; ++k_next) {
      applied += injector.applyDue(k_next * kDt);
      bank.step(kDt);
    }
    return applied;
  }
  double T(int jet) const { return bank.jet(jet).T(); }
  Eigen::VectorXd readRpm() {
    Eigen::VectorXd T_meas, out;
    bank.measureThrust(T_meas);
    rpm.read(T_meas, out);
    return out;
  }
  double mapped(int jet, double T_N) const { return signals::quantizeRpm(rpm.trueRpm(jet, T_N)); }

  TurbineBank bank;
  RpmSensor rpm;
  FaultInjector injector;
  int k_next = 0;
};

}  // namespace

TEST(FaultTiming, EventAppliesAtFirstStepStartingAtOrAfterItsTime) {
  Rig rig;
  rig.injector.schedule(event(0.0105, 1, FaultKind::Shutdown));
  EXPECT_EQ(rig.runUntil(11), 0);  // steps 0 … 10 (t_10 = 0.010 < 0.0105)
  EXPECT_EQ(rig.T(1), 100.0);
  EXPECT_EQ(rig.injector.pending(), 1u);
  EXPECT_EQ(rig.runUntil(12), 1);  // step 11 (t_11 = 0.011)
  EXPECT_EQ(rig.T(1), 100.0 - 150.0 * kDt);
  EXPECT_EQ(rig.injector.pending(), 0u);
  EXPECT_EQ(rig.injector.applied(), 1u);
}

TEST(FaultTiming, EventOnAStepBoundaryAppliesAtThatStepDespiteRounding) {
  Rig rig;
  // 0.015 is not k·dt exactly in binary: the 1e-9 tolerance makes it step 15, not 16
  rig.injector.schedule(event(0.015, 0, FaultKind::Shutdown));
  rig.runUntil(15);
  EXPECT_EQ(rig.T(0), 100.0);
  rig.runUntil(16);
  EXPECT_EQ(rig.T(0), 100.0 - 150.0 * kDt);
  // the paper's strict "t > 15" override starts a step later: schedule at 15.001 for that (documented)
  Rig paper;
  paper.injector.schedule(event(0.016, 0, FaultKind::Shutdown));
  paper.runUntil(16);
  EXPECT_EQ(paper.T(0), 100.0);
}

TEST(FaultTiming, EventsApplyInTimeOrderTiesInSchedulingOrder) {
  Rig rig;
  rig.injector.schedule(event(0.005, 2, FaultKind::Clear));
  rig.injector.schedule(event(0.002, 2, FaultKind::Stuck));
  rig.injector.schedule(event(0.005, 3, FaultKind::Stuck));  // same time as the clear of jet 2: after it
  rig.injector.schedule(event(0.005, 3, FaultKind::Clear));  // … and this one after that
  ASSERT_EQ(rig.injector.timeline().size(), 4u);
  EXPECT_EQ(rig.injector.timeline()[0].kind, FaultKind::Stuck);
  EXPECT_EQ(rig.injector.timeline()[0].t, 0.002);
  EXPECT_EQ(rig.runUntil(3), 1);
  EXPECT_EQ(rig.bank.jet(2).fault(), FaultKind::Stuck);
  EXPECT_EQ(rig.runUntil(6), 3);
  EXPECT_EQ(rig.bank.jet(2).fault(), FaultKind::Clear);
  EXPECT_EQ(rig.bank.jet(3).fault(), FaultKind::Clear);  // stuck then clear, in that order
  // an event scheduled in the past applies at the next step
  rig.injector.schedule(event(0.001, 0, FaultKind::Stuck));
  EXPECT_EQ(rig.runUntil(7), 1);
  EXPECT_EQ(rig.bank.jet(0).fault(), FaultKind::Stuck);
  // clearPending drops what has not happened yet
  rig.injector.schedule(event(1.0, 1, FaultKind::Shutdown));
  rig.injector.clearPending();
  EXPECT_EQ(rig.runUntil(2000), 0);
  EXPECT_EQ(rig.bank.jet(1).fault(), FaultKind::Clear);
}

TEST(FaultShutdown, IdealRampsAtMinus150UntilZeroWhateverTheCommand) {
  Rig rig;
  rig.bank.setThrustRateCommand(Eigen::Vector4d(0.0, 50.0, 0.0, 0.0));  // the controller pushes up
  rig.injector.schedule(event(0.0, 1, FaultKind::Shutdown));
  rig.runUntil(1);
  EXPECT_EQ(rig.injector.activeFault(1), FaultKind::Shutdown);
  EXPECT_EQ(rig.bank.jet(1).thrustRateApplied(), -150.0);
  rig.runUntil(400);
  EXPECT_NEAR(rig.T(1), 100.0 - 150.0 * 0.4, 1e-9);
  EXPECT_NEAR(rig.T(0), 100.0, 1e-12);  // other jets untouched
  rig.runUntil(666);
  EXPECT_GT(rig.T(1), 0.0);  // 100 N / 150 N/s = 0.6667 s
  rig.runUntil(667);
  EXPECT_EQ(rig.T(1), 0.0);
  rig.runUntil(2000);
  EXPECT_EQ(rig.T(1), 0.0);  // stays at 0
  const Eigen::VectorXd rpm = rig.readRpm();
  EXPECT_EQ(rpm[1], 0.0);  // a stopped turbine reads 0 RPM
  EXPECT_EQ(rpm[0], 107000.0);
}

TEST(FaultShutdown, EngineCutsThrottleSpoolsDownByItsOwnDynamicsThenFlamesOut) {
  for (int jet : {0, 2}) {  // an arm and a back engine
    SCOPED_TRACE(jet);
    Rig rig(TurbineModel::Engine, 80.0);
    rig.runUntil(100);  // hold 80 N under Ṫ* = 0
    ASSERT_NEAR(rig.T(jet), 80.0, 1e-9);
    ASSERT_GT(rig.bank.jet(jet).throttle(), 10.0);
    // twin: the same engine at the same state with the throttle cut, open loop, no fault logic
    Turbine twin(Rig::settings(TurbineModel::Engine), rig.bank.jet(jet).engine(), rig.bank.jet(jet).T_max());
    twin.reset(rig.T(jet));
    twin.setThrottle(0.0);
    Eigen::Vector4d cmd = Eigen::Vector4d::Zero();
    cmd[jet] = 30.0;  // ignored by the failed jet
    rig.bank.setThrustRateCommand(cmd);
    rig.injector.applyNow(event(0.0, jet, FaultKind::Shutdown));
    const double T_flameout = rig.bank.settings().engine_flameout_thrust_N;
    ASSERT_EQ(T_flameout, 20.0);
    int spool_steps = 0, ramp_steps = 0;
    double prev = rig.T(jet);
    for (int k = 0; k < 5000; ++k) {
      const bool above = rig.T(jet) >= T_flameout;
      rig.runUntil(rig.k_next + 1);
      twin.step(kDt);
      ASSERT_EQ(rig.bank.jet(jet).throttle(), 0.0);
      ASSERT_EQ(rig.bank.jet(jet).thrustRateApplied(), -150.0);
      if (above) {  // own dynamics: identical to the open-loop engine at u = 0
        ASSERT_NEAR(rig.T(jet), twin.T(), 1e-9) << "step " << k;
        ++spool_steps;
      } else if (prev > 0.0) {  // flamed out: −150 N/s to 0
        ASSERT_NEAR(rig.T(jet), std::max(0.0, prev - 150.0 * kDt), 1e-9);
        ++ramp_steps;
      }
      ASSERT_LE(rig.T(jet), prev + 1e-12);
      prev = rig.T(jet);
    }
    EXPECT_GT(spool_steps, 500);  // the spool-down from 80 to 20 N takes seconds, not a step
    EXPECT_GT(ramp_steps, 100);
    EXPECT_LT(ramp_steps, 140);  // ≤ 20 N / 150 N/s = 0.133 s
    EXPECT_EQ(rig.T(jet), 0.0);  // complete loss
    EXPECT_EQ(rig.readRpm()[jet], 0.0);
    EXPECT_NEAR(rig.T(jet == 0 ? 1 : 3), 80.0, 1e-6);  // healthy jets hold
  }
}

TEST(FaultShutdown, EngineWithoutFlameoutSettlesAtTheModelsIdle) {
  // With the flame-out disabled the back engine at u = 0 settles where f(T, 0) = 0, the larger root of
  // K_TT T² + K_T T + c = 0 (≈14.96 N): u = 0 is idle in the identified model.
  TurbineSettings s = Rig::settings(TurbineModel::Engine);
  s.engine_flameout_thrust_N = 0.0;
  Turbine jet(s, model::EngineClass::Back, 220.0);
  jet.reset(80.0);
  jet.applyFault(FaultKind::Shutdown);
  for (int k = 0; k < 80000; ++k) jet.step(kDt);
  const double K_TT = -0.012799, K_T = 0.237755, c = -0.692913;
  const double T_idle = (-K_T - std::sqrt(K_T * K_T - 4 * K_TT * c)) / (2 * K_TT);
  EXPECT_NEAR(T_idle, 14.96, 0.01);
  EXPECT_NEAR(jet.T(), T_idle, 1e-3);
  EXPECT_EQ(jet.throttle(), 0.0);
}

TEST(FaultPartial, DeliversFractionOfTheHealthyThrust) {
  Rig rig;
  Turbine healthy(TurbineSettings{}, model::EngineClass::Arm, 160.0);  // what jet 0 would do unharmed
  healthy.reset(100.0);
  rig.bank.setThrustRateCommand(Eigen::Vector4d(10.0, 0.0, 0.0, 0.0));
  healthy.setThrustRateCommand(10.0);
  rig.injector.schedule(event(0.0105, 0, FaultKind::Partial, 0.4));
  for (int k = 0; k < 2000; ++k) {
    rig.runUntil(k + 1);
    healthy.step(kDt);
    const double expected = k >= 11 ? 0.4 * healthy.T() : healthy.T();
    ASSERT_DOUBLE_EQ(rig.T(0), expected) << "step " << k;
  }
  EXPECT_NEAR(rig.T(0), 0.4 * (100.0 + 10.0 * 2.0), 1e-9);
  EXPECT_EQ(rig.bank.jet(0).thrustRateApplied(), 10.0);  // the healthy model still receives the command
  EXPECT_NEAR(rig.bank.jet(0).T_dot(), 4.0, 1e-9);
  EXPECT_EQ(rig.readRpm()[0], rig.mapped(0, 48.0));
  // a new fraction rescales the healthy thrust, it does not compound
  rig.injector.applyNow(event(0.0, 0, FaultKind::Partial, 0.5));
  EXPECT_NEAR(rig.T(0), 0.5 * 120.0, 1e-9);
  // clear: the thrust continues from its current true value (60 N), no jump back to 120 N
  rig.injector.applyNow(event(0.0, 0, FaultKind::Clear));
  EXPECT_NEAR(rig.T(0), 60.0, 1e-9);
  rig.runUntil(rig.k_next + 1000);
  EXPECT_NEAR(rig.T(0), 70.0, 1e-9);
}

TEST(FaultPartial, EngineDeliversFractionOfTheHealthyEngine) {
  Rig rig(TurbineModel::Engine, 80.0);
  Turbine healthy(Rig::settings(TurbineModel::Engine), model::EngineClass::Back, 220.0);
  healthy.reset(80.0);
  rig.bank.setThrustRateCommand(Eigen::Vector4d(0.0, 0.0, 0.0, 20.0));
  healthy.setThrustRateCommand(20.0);
  rig.injector.applyNow(event(0.0, 3, FaultKind::Partial, 0.25));
  EXPECT_EQ(rig.T(3), 20.0);  // at once
  for (int k = 0; k < 1000; ++k) {
    rig.runUntil(rig.k_next + 1);
    healthy.step(kDt);
  }
  EXPECT_NEAR(rig.T(3), 0.25 * healthy.T(), 1e-9);
  EXPECT_GT(healthy.T(), 99.0);
}

TEST(FaultStuck, FreezesThrustAndIgnoresCommandsUntilClear) {
  Rig rig;
  rig.bank.setThrustRateCommand(Eigen::Vector4d(0.0, 0.0, 20.0, 0.0));
  rig.injector.schedule(event(0.5, 2, FaultKind::Stuck));
  rig.injector.schedule(event(1.5, 2, FaultKind::Clear));
  rig.runUntil(501);  // applied at step 500, before its integration
  const double frozen = 100.0 + 20.0 * 0.5;
  EXPECT_NEAR(rig.T(2), frozen, 1e-9);
  const Eigen::VectorXd rpm_at_fault = rig.readRpm();
  rig.bank.setThrustRateCommand(Eigen::Vector4d(0.0, 0.0, -80.0, 0.0));
  rig.runUntil(1000);
  EXPECT_NEAR(rig.T(2), frozen, 1e-9);
  EXPECT_EQ(rig.bank.jet(2).thrustRateApplied(), 0.0);
  EXPECT_EQ(rig.bank.jet(2).T_dot(), 0.0);
  rig.bank.setThrustRateCommand(Eigen::Vector4d(0.0, 0.0, 80.0, 0.0));
  rig.runUntil(1500);
  EXPECT_NEAR(rig.T(2), frozen, 1e-9);
  EXPECT_EQ(rig.readRpm()[2], rpm_at_fault[2]);  // the reading follows the (frozen) true thrust
  rig.runUntil(1501);                            // clear applies at step 1500
  EXPECT_NEAR(rig.T(2), frozen + 80.0 * kDt, 1e-9);
  EXPECT_EQ(rig.bank.jet(2).fault(), FaultKind::Clear);
}

TEST(FaultRpmSensor, FreezeHoldsTheReadingWhileThrustStaysHealthy) {
  Rig rig;
  rig.bank.setThrustRateCommand(Eigen::Vector4d(20.0, 0.0, 0.0, 0.0));
  rig.runUntil(10);
  const double before = rig.readRpm()[0];
  EXPECT_EQ(before, rig.mapped(0, 100.0 + 20.0 * 0.01));
  rig.injector.schedule(event(0.01, 0, FaultKind::RpmSensor, 0.5, RpmSensorMode::Freeze));
  rig.runUntil(1010);
  EXPECT_NEAR(rig.T(0), 120.2, 1e-9);  // thrust healthy
  EXPECT_EQ(rig.injector.activeFault(0), FaultKind::RpmSensor);
  EXPECT_EQ(rig.bank.jet(0).fault(), FaultKind::Clear);  // not an actuator fault
  EXPECT_EQ(rig.readRpm()[0], before);
  EXPECT_EQ(rig.readRpm()[1], 107000.0);
  rig.injector.applyNow(event(0.0, 0, FaultKind::Clear));
  EXPECT_EQ(rig.readRpm()[0], rig.mapped(0, rig.T(0)));  // live again
  EXPECT_NE(rig.readRpm()[0], before);
  EXPECT_NEAR(rig.T(0), 120.2, 1e-9);  // clear did not disturb the thrust
}

TEST(FaultRpmSensor, ZeroDropsTheReadingToZero) {
  Rig rig;
  rig.injector.schedule(event(0.0105, 3, FaultKind::RpmSensor, 0.5, RpmSensorMode::Zero));
  rig.runUntil(11);
  EXPECT_EQ(rig.readRpm()[3], rig.mapped(3, 100.0));
  rig.runUntil(12);
  EXPECT_EQ(rig.readRpm()[3], 0.0);
  EXPECT_EQ(rig.T(3), 100.0);
  rig.injector.applyNow(event(0.0, 3, FaultKind::Clear));
  EXPECT_EQ(rig.readRpm()[3], rig.mapped(3, 100.0));
}

TEST(FaultClear, ShutdownThenClearResumesFromCurrentThrust) {
  Rig rig;
  rig.bank.setThrustRateCommand(Eigen::Vector4d(0.0, 20.0, 0.0, 0.0));
  rig.injector.schedule(event(0.0, 1, FaultKind::Shutdown));
  rig.injector.schedule(event(0.2, 1, FaultKind::Clear));
  rig.runUntil(200);
  EXPECT_NEAR(rig.T(1), 70.0, 1e-9);  // 100 − 150·0.2
  rig.runUntil(1200);
  EXPECT_NEAR(rig.T(1), 90.0, 1e-9);  // 70 + 20·1.0
  EXPECT_EQ(rig.bank.jet(1).thrustRateApplied(), 20.0);
  EXPECT_EQ(rig.injector.activeFault(1), FaultKind::Clear);
}

TEST(FaultClear, AnActuatorFaultAfterAnotherStartsFromTheCurrentThrust) {
  Rig rig;
  rig.injector.applyNow(event(0.0, 0, FaultKind::Partial, 0.5));
  EXPECT_EQ(rig.T(0), 50.0);
  rig.injector.applyNow(event(0.0, 0, FaultKind::Shutdown));
  rig.runUntil(100);
  EXPECT_NEAR(rig.T(0), 50.0 - 15.0, 1e-9);
  rig.injector.applyNow(event(0.0, 0, FaultKind::Stuck));
  rig.runUntil(200);
  EXPECT_NEAR(rig.T(0), 35.0, 1e-9);
}

TEST(FaultTruth, TruthReportsFaultsAndReadingsDoNot) {
  Rig rig;
  rig.injector.applyNow(event(0.0, 0, FaultKind::Shutdown));
  rig.injector.applyNow(event(0.0, 1, FaultKind::Partial, 0.3));
  rig.injector.applyNow(event(0.0, 2, FaultKind::Stuck));
  rig.injector.applyNow(event(0.0, 3, FaultKind::RpmSensor, 0.5, RpmSensorMode::Zero));
  rig.runUntil(100);
  signals::PlantTruth truth;
  fillPlantTruth(rig.bank, rig.rpm, truth);
  ASSERT_EQ(truth.nJets(), 4);
  EXPECT_EQ(truth.fault[0], FaultKind::Shutdown);
  EXPECT_EQ(truth.fault[1], FaultKind::Partial);
  EXPECT_EQ(truth.fault[2], FaultKind::Stuck);
  EXPECT_EQ(truth.fault[3], FaultKind::RpmSensor);
  EXPECT_EQ(truth.rpm_sensor_fault[3], 1);
  EXPECT_EQ(truth.rpm_sensor_fault[0], 0);
  EXPECT_NEAR(truth.thrust_N[0], 85.0, 1e-9);
  EXPECT_NEAR(truth.thrust_N[1], 30.0, 1e-9);
  EXPECT_EQ(truth.thrust_rate_applied_Nps[0], -150.0);
  EXPECT_EQ(truth.thrust_rate_applied_Nps[2], 0.0);
  EXPECT_NEAR(truth.rpm_true[3], rig.rpm.trueRpm(3, 100.0), 1e-9);  // true speed, unlike the zero reading
  EXPECT_EQ(rig.readRpm()[3], 0.0);
}

TEST(FaultBadInput, InvalidEventsThrowAndLeaveThePlantAlone) {
  Rig rig;
  auto message = [&](const FaultEvent& e, bool now) -> std::string {
    try {
      if (now)
        rig.injector.applyNow(e);
      else
        rig.injector.schedule(e);
    } catch (const InputError& err) {
      return err.what();
    }
    return "";
  };
  EXPECT_NE(message(event(1.0, 4, FaultKind::Shutdown), false).find("jet"), std::string::npos);
  EXPECT_NE(message(event(1.0, 7, FaultKind::Stuck), true).find("jet"), std::string::npos);
  EXPECT_NE(message(event(1.0, 0, FaultKind::Partial, 1.0), false).find("fraction"), std::string::npos);
  EXPECT_NE(message(event(1.0, 0, FaultKind::Partial, 0.0), true).find("fraction"), std::string::npos);
  EXPECT_NE(message(event(-2.0, 0, FaultKind::Shutdown), false).find("'t'"), std::string::npos);
  EXPECT_EQ(rig.injector.pending(), 0u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(rig.bank.jet(k).fault(), FaultKind::Clear);
  FaultInjectorSettings s;
  s.time_tolerance_s = -1.0;
  EXPECT_THROW(s.validate(), InputError);
  std::vector<model::Jet> three = fourJets();
  three.pop_back();
  RpmSensor small(RpmSensorSettings{}, three);
  EXPECT_THROW(FaultInjector(rig.bank, small), InputError);
}
