// Plant benchmarks: one physics step of the 23-DoF robot in the air (turbines + joint servo + Bullet),
// one simulated second (1000 steps), and one step standing on the ground (contacts).
#include <benchmark/benchmark.h>

#include "jetsim/sim/plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

struct PlantFixture {
  sim::Plant plant;
  signals::ActuatorCommand cmd;
  explicit PlantFixture(bool ground, int variant = 0)
      : plant(test::defaultRobot(), settings(ground, variant)), cmd(test::defaultRobot().dofs(), 4) {
    const model::RobotModel& m = test::defaultRobot();
    Configuration q = Configuration::zero(m.dofs());
    q.s = test::initialPosture(m);
    q.p_WB.z() = ground ? 0.62 : 100.0;
    cmd.thrust_rate_Nps << 1, -1, 1, -1;
    // variant 4: every joint commanded at 0.05 rad/s, which drives several into their limits (Bullet then
    // solves limit rows every step); otherwise the posture is held, as in hover
    for (int j = 0; j < m.dofs(); ++j) cmd.joint_velocity[j] = variant == 4 ? 0.05 : 0.0;
    q0 = q;
    T0 = Eigen::VectorXd::Constant(4, ground ? 0.0 : 110.0);
    restart();
  }
  Configuration q0;
  Eigen::VectorXd T0;
  int steps_since_restart = 0;
  /// Back to the start state, so that a long benchmark loop measures 20 s windows of the same flight
  /// instead of a robot that has been falling and spinning for minutes.
  void restart() {
    plant.reset(q0, Velocity::Zero(test::defaultRobot().nv()), T0);
    plant.apply(cmd);
    plant.step(100);
    steps_since_restart = 0;
  }
  void step(benchmark::State& state) {
    if (++steps_since_restart > 20000) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    plant.step();
  }
  static sim::PlantSettings settings(bool ground, int variant) {
    sim::PlantSettings s;
    s.world.ground = ground;
    if (variant == 1) s.world.joint_limits = false;
    if (variant == 2) s.world.solver_iterations = 10;
    if (variant == 3) s.servo.period_s = 0.001;
    if (variant == 7) s.world.predict_motion = true;
    if (variant == 8) s.world.solver_residual_threshold = 0.0;
    if (variant == 5) s.momentum_projection = false;
    if (variant == 6) s.world.joint_limit_gating = false;
    return s;
  }
};

void BM_PlantStepInAir(benchmark::State& state) {
  PlantFixture f(false);
  for (auto _ : state) f.step(state);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStepInAir);

// Where the time goes: 1 = without Bullet's joint-limit constraints, 2 = 10 solver iterations instead of
// 50, 3 = joint servo at 1 kHz in the air instead of 100 Hz, 4 = joints driven into their limits,
// 5 = without the momentum projection, 6 = without gating the limit rows (every limit constraint in every
// step), 7 = with Bullet's motion prediction, 8 = the constraint solver without its early stop.
void BM_PlantStepInAirVariant(benchmark::State& state) {
  static const char* labels[] = {"default",
                                 "no joint limits",
                                 "10 solver iterations",
                                 "servo at 1 kHz",
                                 "joints driven into their limits",
                                 "no momentum projection",
                                 "every limit in the world at every step",
                                 "with Bullet's motion prediction",
                                 "solver without early stop"};
  PlantFixture f(false, static_cast<int>(state.range(0)));
  for (auto _ : state) f.step(state);
  state.SetLabel(labels[state.range(0)]);
}
BENCHMARK(BM_PlantStepInAirVariant)->DenseRange(1, 8);

void BM_PlantSecondInAir(benchmark::State& state) {
  PlantFixture f(false);
  for (auto _ : state)
    for (int i = 0; i < 1000; ++i) f.step(state);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantSecondInAir)->Unit(benchmark::kMillisecond);

void BM_PlantStepOnGround(benchmark::State& state) {
  PlantFixture f(true);
  for (auto _ : state) f.step(state);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStepOnGround);

}  // namespace
