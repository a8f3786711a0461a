// Controller benchmarks: one 100 Hz step of the flight controller (dynamics + QP assembly + solve) on a
// hovering robot, and the detector update.
#include <benchmark/benchmark.h>

#include "jetsim/control/flight_controller.hpp"
#include "jetsim/dynamics/static_balance.hpp"
#include "jetsim/fault/rpm_fault_detector.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/sim/plant.hpp"
#include "servoed_plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

struct HoverLoop {
  const model::RobotModel& m = test::defaultRobot();
  test::ServoedPlant plant{m, settings()};
  control::FlightController controller;
  control::FlightReferences ref;
  signals::SensorReadings readings{m.dofs(), 4};
  signals::ActuatorCommand cmd{m.dofs(), 4};
  control::FlightDiagnostics diag;
  Eigen::VectorXi status = Eigen::VectorXi::Zero(4);

  static sim::PlantSettings settings() {
    sim::PlantSettings s;
    s.world.ground = false;
    return s;
  }
  /// false: the spec's controller; true: the scenarios' defaults (the thrust and wrench estimates, the joint-velocity
  /// change task; docs/architecture.md)
  explicit HoverLoop(bool scenario_defaults = false)
      : controller(m, scenario_defaults ? scenario::scenarioControllerDefaults() : control::FlightControllerSettings{}) {
    Configuration q = Configuration::zero(m.dofs());
    q.s = test::initialPosture(m);
    q.p_WB.z() = 5.0;
    const Eigen::VectorXd T0 = dynamics::staticBalanceThrusts(m, q);
    plant.reset(q, Velocity::Zero(m.nv()), T0);
    dynamics::FloatingBaseDynamics dyn(m);
    dyn.setConfiguration(q);
    ref.p_d = dyn.com();
    ref.R_d = q.R_WB;
    ref.s_d = q.s;
    for (int k = 0; k < 100; ++k) tick();  // 1 s of hover: warm start and a realistic state
  }
  void tick() {
    plant.sense(readings);
    controller.step(plant.time(), readings, status, ref, cmd, diag);
    plant.apply(cmd);
    plant.step(10);
  }
};

// Arg 0: the spec's controller; 1: the scenarios' defaults.
void BM_ControllerStep(benchmark::State& state) {
  HoverLoop loop(state.range(0) != 0);
  loop.plant.sense(loop.readings);
  for (auto _ : state) {
    loop.controller.step(loop.plant.time(), loop.readings, loop.status, loop.ref, loop.cmd, loop.diag);
    benchmark::DoNotOptimize(loop.cmd.thrust_rate_Nps.data());
  }
  state.counters["qp_iterations"] = loop.diag.qp_iterations;
}
BENCHMARK(BM_ControllerStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One second of closed-loop hover: 100 controller steps and 1000 physics steps.
void BM_ClosedLoopSecond(benchmark::State& state) {
  HoverLoop loop;
  for (auto _ : state)
    for (int k = 0; k < 100; ++k) loop.tick();
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClosedLoopSecond)->Unit(benchmark::kMillisecond);

// 0: the paper's detector; 1: the engine model and fault isolation (scenarios with turbine.model engine)
void BM_DetectorUpdate(benchmark::State& state) {
  const model::RobotModel& m = test::defaultRobot();
  fault::DetectorSettings s;
  if (state.range(0) == 1) {
    s.model = fault::ThrustPrediction::Engine;
    s.isolation = true;
  }
  fault::RpmFaultDetector detector(m.jets, s);
  Eigen::VectorXd T = Eigen::VectorXd::Constant(4, 110.0), rpm = Eigen::VectorXd::Constant(4, 110000.0),
                  cmd = Eigen::VectorXd::Zero(4);
  detector.reset(T);
  double t = 0.0;
  for (auto _ : state) benchmark::DoNotOptimize(detector.update(t += 0.01, rpm, T, cmd).data());
}
BENCHMARK(BM_DetectorUpdate)->Arg(0)->Arg(1);

}  // namespace
