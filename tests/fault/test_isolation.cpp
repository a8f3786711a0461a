// The engine-aware detector and fault isolation (docs/architecture.md "Engine-aware detection and control",
// "Fault isolation") against the plant's own turbine (sim::Turbine) in closed loop with synthetic commands:
// a healthy engine is no alarm where the paper's integrator raises one, an engine shutdown is declared within
// 0.4 s, and a failed RPM sensor, a partial loss and a stuck turbine get statuses 3, 4 and 5.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/fault/rpm_fault_detector.hpp"
#include "jetsim/sim/turbine.hpp"

using namespace jetsim;
using fault::JetStatus;

namespace {

constexpr double kTs = 0.01;
constexpr int kSubsteps = 10;

model::Jet jetOf(model::EngineClass engine) {
  model::Jet jet;
  jet.engine = engine;
  jet.max_thrust_N = engine == model::EngineClass::Arm ? 160.0 : 220.0;
  return jet;
}

fault::DetectorSettings engineSettings(bool isolation) {
  fault::DetectorSettings s;
  s.model = fault::ThrustPrediction::Engine;
  s.engine_substeps = kSubsteps;
  s.isolation = isolation;
  return s;
}

/// Isolation on, the detector's prediction matching the turbine model.
fault::DetectorSettings isolationSettings(sim::TurbineModel model) {
  fault::DetectorSettings s = engineSettings(true);
  if (model == sim::TurbineModel::Ideal) s.model = fault::ThrustPrediction::Ideal;
  return s;
}

/// A turbine of the plant and a detector in the loop of the session: the detector sees the quantized RPM of the
/// true thrust (or what `sensor` makes of it), the measured thrust and the previous command; `command(t)` is the
/// thrust-rate command, `fault(t, turbine)` may inject a fault. Returns the statuses per step.
struct Loop {
  sim::Turbine turbine;
  fault::RpmFaultDetector detector;
  std::function<double(double)> command = [](double) { return 0.0; };
  std::function<void(double, sim::Turbine&)> fault = [](double, sim::Turbine&) {};
  std::function<double(double, double)> sensor = [](double, double rpm) { return rpm; };
  double thrust_noise_N = 0.0, rpm_noise = 0.0;
  std::mt19937_64 rng{7};

  Loop(model::EngineClass engine, sim::TurbineModel model, const fault::DetectorSettings& s, double T0)
      : turbine(turbineSettings(model), engine, jetOf(engine).max_thrust_N), detector({jetOf(engine)}, s) {
    turbine.reset(T0);
    Eigen::VectorXd T(1);
    T << T0;
    detector.reset(T);
  }
  static sim::TurbineSettings turbineSettings(sim::TurbineModel model) {
    sim::TurbineSettings s;
    s.model = model;
    return s;
  }

  /// Runs until t_end; calls `each(t, diagnostics, true thrust)` every control step.
  void run(double t_end, const std::function<void(double, const fault::JetDiagnostics&, double)>& each) {
    const auto map = turbine.engine() == model::EngineClass::Arm ? signals::RpmMapCoefficients::arm()
                                                                 : signals::RpmMapCoefficients::back();
    std::normal_distribution<double> unit(0.0, 1.0);
    Eigen::VectorXd rpm(1), thrust(1), cmd(1);
    cmd << 0.0;
    for (int i = 0; 0.01 * i <= t_end + 1e-9; ++i) {
      const double t = kTs * i;
      fault(t, turbine);
      const double T = turbine.T();
      rpm << sensor(t, signals::quantizeRpm(signals::rpmFromThrust(T, map) + rpm_noise * unit(rng)));
      thrust << T + thrust_noise_N * unit(rng);
      const auto& d = detector.update(t, rpm, thrust, cmd)[0];
      each(t, d, T);
      cmd << command(t);
      turbine.setThrustRateCommand(cmd[0]);
      for (int s = 0; s < kSubsteps; ++s) turbine.step(kTs / kSubsteps);
    }
  }
};

/// A flight's command: ±100 N/s for 0.3 s, alternating (the QP's rate bound; the engine lags behind it).
double squareCommand(double t) {
  return std::fmod(t, 0.6) < 0.3 ? 100.0 : -100.0;
}

TEST(EngineModel, SteadyRateIsWhereTheThrottleHoldsTheRate) {
  for (const auto& k : {signals::EngineCoefficients::keroseneArm(), signals::EngineCoefficients::keroseneBack()})
    for (double T : {30.0, 80.0, 130.0})
      for (double u : {0.0, 60.0, 120.0}) {
        const double r = k.steadyRate(T, u);
        ASSERT_TRUE(std::isfinite(r)) << T << " " << u;
        EXPECT_NEAR(k.T_ddot(T, r, u), 0.0, 1e-9);
        // stable: a rate a little off decays back towards it
        EXPECT_LT(k.T_ddot(T, r + 1.0, u), 0.0);
        EXPECT_GT(k.T_ddot(T, r - 1.0, u), 0.0);
      }
}

// The envelope bounds what the tracked engine does over the next control steps: commanded far beyond it from rest,
// the turbine's rate stays inside the envelope at its thrust for 0.2 s (later the rate carried from another thrust
// may exceed the steady one there by a little), and it does reach the edge.
TEST(EngineModel, TheTurbineCannotLeaveItsRateEnvelope) {
  const auto k = signals::EngineCoefficients::keroseneArm();
  const signals::ThrustRateTracker tracker;
  sim::TurbineSettings s;
  s.model = sim::TurbineModel::Engine;
  sim::Turbine up(s, model::EngineClass::Arm, 160.0), down(s, model::EngineClass::Arm, 160.0);
  up.reset(60.0);
  down.reset(100.0);
  up.setThrustRateCommand(500.0);
  down.setThrustRateCommand(-500.0);
  for (int i = 0; i < 2000; ++i) {
    up.step(1e-3);
    down.step(1e-3);
    if (i < 200) {
      ASSERT_LE(up.T_dot(), signals::rateEnvelope(k, tracker, up.T()).upper + 1e-6) << i;
    }
    if (i < 200) {
      ASSERT_GE(down.T_dot(), signals::rateEnvelope(k, tracker, down.T()).lower - 1e-6) << i;
    }
  }
  // and it does reach the edge: after 2 s of full throttle the rate is within 10 % of the upper bound
  const double edge = signals::rateEnvelope(k, tracker, up.T()).upper;
  EXPECT_GT(up.T_dot(), 0.9 * edge);
}

TEST(EngineDetector, ExpectedThrustIsTheHealthyEngineAndRaisesNoAlarm) {
  Loop loop(model::EngineClass::Arm, sim::TurbineModel::Engine, engineSettings(false), 90.0);
  loop.command = squareCommand;
  int alarms = 0;
  double worst = 0.0;
  loop.run(20.0, [&](double, const fault::JetDiagnostics& d, double T) {
    alarms += d.status != JetStatus::Healthy;
    worst = std::max(worst, std::abs(d.T_hat_N - T));
  });
  EXPECT_EQ(alarms, 0);
  EXPECT_LT(worst, 1e-9);  // the same model and step as the plant's turbine

  // the paper's integrator on the same engine: the lag is a residual, and it is flagged
  Loop paper(model::EngineClass::Arm, sim::TurbineModel::Engine, fault::DetectorSettings{}, 90.0);
  paper.command = squareCommand;
  int paper_alarms = 0;
  paper.run(20.0, [&](double, const fault::JetDiagnostics& d, double) { paper_alarms += d.status != JetStatus::Healthy; });
  EXPECT_GT(paper_alarms, 0);
}

TEST(EngineDetector, NoiseAveragesOutOfTheSignedResidual) {
  for (auto engine : {model::EngineClass::Arm, model::EngineClass::Back}) {
    Loop loop(engine, sim::TurbineModel::Engine, engineSettings(true), 100.0);
    loop.command = squareCommand;
    loop.rpm_noise = 500.0;
    loop.thrust_noise_N = 0.5;
    int alarms = 0;
    loop.run(60.0, [&](double, const fault::JetDiagnostics& d, double) { alarms += d.status != JetStatus::Healthy; });
    EXPECT_EQ(alarms, 0);
  }
}

TEST(EngineDetector, AnEngineShutdownIsDeclaredWithinAFewTenthsOfASecond) {
  for (auto [engine, T0] : {std::pair{model::EngineClass::Arm, 98.0}, std::pair{model::EngineClass::Back, 130.0}}) {
    Loop loop(engine, sim::TurbineModel::Engine, engineSettings(true), T0);
    loop.fault = [](double t, sim::Turbine& tb) {
      if (std::abs(t - 15.0) < 1e-9) tb.applyFault(signals::FaultKind::Shutdown);
    };
    double t1 = -1.0, t2 = -1.0;
    loop.run(20.0, [&](double t, const fault::JetDiagnostics& d, double) {
      if (t < 15.0 - 1e-9) {
        ASSERT_EQ(d.status, JetStatus::Healthy) << t;
      }
      if (d.status == JetStatus::Fault && t1 < 0.0) t1 = t;
      if (d.status == JetStatus::Off && t2 < 0.0) t2 = t;
      if (t1 > 0.0) {
        ASSERT_TRUE(d.status == JetStatus::Fault || d.status == JetStatus::Off) << t;
      }
    });
    EXPECT_GT(t1, 15.0);
    EXPECT_LE(t1 - 15.0, 0.4 + 1e-9);
    EXPECT_GT(t2, t1);
  }
}

TEST(Isolation, AZeroRpmSensorIsASensorFaultAndTheTurbineStaysWatched) {
  Loop loop(model::EngineClass::Arm, sim::TurbineModel::Engine, engineSettings(true), 95.0);
  loop.command = squareCommand;
  loop.sensor = [](double t, double rpm) { return t >= 10.0 ? 0.0 : rpm; };
  loop.fault = [](double t, sim::Turbine& tb) {
    if (std::abs(t - 14.0) < 1e-9) tb.applyFault(signals::FaultKind::Shutdown);  // later, the turbine itself
  };
  double t3 = -1.0, t1 = -1.0;
  loop.run(18.0, [&](double t, const fault::JetDiagnostics& d, double) {
    if (t < 10.0 - 1e-9) {
      ASSERT_EQ(d.status, JetStatus::Healthy) << t;
    }
    if (d.status == JetStatus::SensorFault && t3 < 0.0) t3 = t;
    if (t3 > 0.0 && t < 14.0 - 1e-9) {
      ASSERT_EQ(d.status, JetStatus::SensorFault) << t;  // never a turbine fault
    }
    if ((d.status == JetStatus::Fault || d.status == JetStatus::Off) && t1 < 0.0) t1 = t;
  });
  EXPECT_GT(t3, 10.0);
  EXPECT_LE(t3 - 10.0, 0.5);
  EXPECT_GT(t1, 14.0);  // the shutdown is still found, on the measured thrust
  EXPECT_LE(t1 - 14.0, 0.5);
}

TEST(Isolation, AFrozenRpmSensorIsASensorFaultOnceTheThrustMoves) {
  Loop loop(model::EngineClass::Back, sim::TurbineModel::Engine, engineSettings(true), 120.0);
  loop.command = [](double t) { return t >= 10.0 && t < 12.0 ? 20.0 : 0.0; };  // a climb starts with the fault
  double frozen = -1.0, t3 = -1.0;
  loop.sensor = [&](double t, double rpm) {
    if (t < 10.0) return rpm;
    if (frozen < 0.0) frozen = rpm;
    return frozen;
  };
  loop.run(13.0, [&](double t, const fault::JetDiagnostics& d, double) {
    if (t < 10.0 - 1e-9) {
      ASSERT_EQ(d.status, JetStatus::Healthy) << t;
    }
    if (d.status == JetStatus::SensorFault && t3 < 0.0) t3 = t;
    ASSERT_NE(d.status, JetStatus::Fault) << t;
  });
  EXPECT_GT(t3, 10.0);
  EXPECT_LE(t3 - 10.0, 0.5);
}

TEST(Isolation, APartialLossIsDegradedWithItsCapacity) {
  for (double fraction : {0.3, 0.5, 0.8}) {
    for (auto model : {sim::TurbineModel::Ideal, sim::TurbineModel::Engine}) {
      Loop loop(model::EngineClass::Arm, model, isolationSettings(model), 100.0);
      loop.thrust_noise_N = 0.5;
      loop.rpm_noise = 500.0;
      // the QP asks for more after the loss, then holds
      loop.command = [](double t) { return t >= 15.0 && t < 15.3 ? 40.0 : 0.0; };
      loop.fault = [&](double t, sim::Turbine& tb) {
        if (std::abs(t - 15.0) < 1e-9) tb.applyFault(signals::FaultKind::Partial, fraction);
      };
      double t4 = -1.0, capacity_at_2s = -1.0;
      loop.run(20.0, [&](double t, const fault::JetDiagnostics& d, double) {
        if (t < 15.0 - 1e-9) {
          ASSERT_EQ(d.status, JetStatus::Healthy) << t;
        }
        if (d.status == JetStatus::Degraded && t4 < 0.0) t4 = t;
        if (t4 > 0.0) {
          ASSERT_EQ(d.status, JetStatus::Degraded) << "fraction " << fraction << " t " << t;
        }
        if (std::abs(t - 17.0) < 1e-9) capacity_at_2s = d.capacity;
      });
      EXPECT_GT(t4, 15.0) << fraction;
      EXPECT_LE(t4 - 15.0, 0.4) << fraction;
      EXPECT_NEAR(capacity_at_2s, fraction, 0.1 * fraction) << fraction;
    }
  }
}

TEST(Isolation, AStuckTurbineIsFoundOnceTheCommandMovesAway) {
  for (auto model : {sim::TurbineModel::Ideal, sim::TurbineModel::Engine}) {
    Loop loop(model::EngineClass::Back, model, isolationSettings(model), 120.0);
    loop.thrust_noise_N = 0.5;
    loop.rpm_noise = 500.0;
    loop.command = [](double t) { return t >= 16.0 ? 10.0 : 0.0; };  // stuck at 15 s, the command moves at 16 s
    loop.fault = [](double t, sim::Turbine& tb) {
      if (std::abs(t - 15.0) < 1e-9) tb.applyFault(signals::FaultKind::Stuck);
    };
    double t5 = -1.0;
    loop.run(19.0, [&](double t, const fault::JetDiagnostics& d, double) {
      if (t < 16.0 - 1e-9) {
        ASSERT_EQ(d.status, JetStatus::Healthy) << t;  // nothing to see while it holds
      }
      if (d.status == JetStatus::Stuck && t5 < 0.0) t5 = t;
      if (t5 > 0.0) {
        ASSERT_EQ(d.status, JetStatus::Stuck) << t;
      }
    });
    EXPECT_GT(t5, 16.0);
    EXPECT_LE(t5 - 16.0, 1.0);
  }
}

// Isolation keeps the paper's trigger: on the paper's shutdown it declares at the very step the paper's
// detector does, and the jet goes off at the same step.
TEST(Isolation, ThePapersShutdownIsDeclaredAtTheSameStep) {
  for (auto engine : {model::EngineClass::Arm, model::EngineClass::Back}) {
    double t1[2] = {-1, -1}, t2[2] = {-1, -1};
    for (int iso = 0; iso < 2; ++iso) {
      fault::DetectorSettings s;
      s.isolation = iso == 1;
      Loop loop(engine, sim::TurbineModel::Ideal, s, 100.0);
      loop.fault = [](double t, sim::Turbine& tb) {
        if (std::abs(t - 15.0) < 1e-9) tb.applyFault(signals::FaultKind::Shutdown);
      };
      loop.command = [](double t) { return t >= 15.0 ? 30.0 : 0.0; };
      loop.run(18.0, [&](double t, const fault::JetDiagnostics& d, double) {
        if (d.status == JetStatus::Fault && t1[iso] < 0.0) t1[iso] = t;
        if (d.status == JetStatus::Off && t2[iso] < 0.0) t2[iso] = t;
      });
    }
    EXPECT_GT(t1[0], 15.0);
    EXPECT_DOUBLE_EQ(t1[1], t1[0]);
    EXPECT_DOUBLE_EQ(t2[1], t2[0]);
  }
}

TEST(Isolation, UpdateDoesNotAllocate) {
  Loop loop(model::EngineClass::Arm, sim::TurbineModel::Engine, engineSettings(true), 90.0);
  loop.command = squareCommand;
  Eigen::VectorXd rpm(1), thrust(1), cmd(1);
  rpm << 90000.0;
  thrust << 90.0;
  cmd << 10.0;
  loop.detector.update(0.0, rpm, thrust, cmd);
  const long before = test::heapAllocations();
  for (int i = 1; i < 200; ++i) loop.detector.update(0.01 * i, rpm, thrust, cmd);
  EXPECT_EQ(test::heapAllocations() - before, 0);
}

TEST(Isolation, BadSettingsNameTheField) {
  auto expectField = [](fault::DetectorSettings s, const char* field) {
    try {
      fault::RpmFaultDetector d({jetOf(model::EngineClass::Arm)}, s);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  fault::DetectorSettings s;
  s.engine_substeps = 0;
  expectField(s, "engine_substeps");
  s = {};
  s.capacity_min = 1.0;
  expectField(s, "capacity_min");
  s = {};
  s.capacity_healthy = 0.1;
  expectField(s, "capacity_healthy");
  s = {};
  s.engine_rpm_threshold = 0.0;
  expectField(s, "engine_rpm_threshold");
  s = {};
  s.tracker.u_max = -1.0;
  expectField(s, "tracker.u_max");
}

}  // namespace
