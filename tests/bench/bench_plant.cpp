// Plant benchmarks: one physics step of the 23-DoF robot in the air (turbines + joint servo + Bullet),
// one simulated second (1000 steps), and one step standing on the ground (contacts).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "jetsim/sim/plant.hpp"
#include "servoed_plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

struct PlantFixture {
  test::ServoedPlant plant;
  signals::ActuatorCommand cmd;
  explicit PlantFixture(bool ground, int variant = 0)
      : plant(test::defaultRobot(), settings(ground, variant), servoSettings(variant)), cmd(test::defaultRobot().dofs(), 4) {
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
    if (variant >= 9) restart_steps = 1000;
    restart();
  }
  Configuration q0;
  Eigen::VectorXd T0;
  int steps_since_restart = 0;
  // Variants 9-11 restart every simulated second: the open-loop robot tips over and falls 100 m in
  // about 5 s, and these variants have a ground below; in its first second it stays within 0.6 m of its
  // start.
  int restart_steps = 20000;
  /// Back to the start state, so that a long benchmark loop measures 20 s windows of the same flight
  /// instead of a robot that has been falling and spinning for minutes.
  void restart() {
    plant.reset(q0, Velocity::Zero(test::defaultRobot().nv()), T0);
    plant.apply(cmd);
    plant.step(100);
    steps_since_restart = 0;
  }
  void step(benchmark::State& state) {
    if (++steps_since_restart > restart_steps) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    plant.step();
  }
  static control::JointServoSettings servoSettings(int variant) {
    control::JointServoSettings s;
    if (variant == 3) s.period_s = 0.001;
    return s;
  }
  static sim::PlantSettings settings(bool ground, int variant) {
    sim::PlantSettings s;
    s.world.ground = ground;
    if (variant == 1) s.world.joint_limits = false;
    if (variant == 2) s.world.solver_iterations = 10;
    if (variant == 7) s.world.predict_motion = true;
    if (variant == 8) s.world.solver_residual_threshold = 0.0;
    if (variant == 5) s.momentum_projection = false;
    if (variant == 6) s.world.joint_limit_gating = false;
    if (variant == 9 || variant == 10) s.world.ground = true;  // 100 m below
    if (variant == 10) s.world.skip_far_collision = false;
    return s;
  }
};

void BM_PlantStepInAir(benchmark::State& state) {
  PlantFixture f(false);
  for (auto _ : state) f.step(state);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3, benchmark::Counter::kIsRate);
}
// exactly one 20 s window of the flight (PlantFixture::restart), whatever the machine's speed
BENCHMARK(BM_PlantStepInAir)->Iterations(20000);

// Where the time goes: 1 = without Bullet's joint-limit constraints, 2 = 10 solver iterations instead of
// 50, 3 = joint servo at 1 kHz in the air instead of 100 Hz, 4 = joints driven into their limits,
// 5 = without the momentum projection, 6 = without gating the limit rows (every limit constraint in every
// step), 7 = with Bullet's motion prediction, 8 = the constraint solver without its early stop; in 1 s
// windows (see PlantFixture::restart_steps): 9 = with the ground plane 100 m below, 10 = the same with
// collision detection at every step (not skipped that far up), 11 = without the ground.
void BM_PlantStepInAirVariant(benchmark::State& state) {
  static const char* labels[] = {"default",
                                 "no joint limits",
                                 "10 solver iterations",
                                 "servo at 1 kHz",
                                 "joints driven into their limits",
                                 "no momentum projection",
                                 "every limit in the world at every step",
                                 "with Bullet's motion prediction",
                                 "solver without early stop",
                                 "1 s windows, ground 100 m below",
                                 "1 s windows, ground 100 m below, collision detection every step",
                                 "1 s windows, no ground"};
  PlantFixture f(false, static_cast<int>(state.range(0)));
  for (auto _ : state) f.step(state);
  state.SetLabel(labels[state.range(0)]);
}
BENCHMARK(BM_PlantStepInAirVariant)->DenseRange(1, 11)->Iterations(20000);

void BM_PlantSecondInAir(benchmark::State& state) {
  PlantFixture f(false);
  for (auto _ : state)
    for (int i = 0; i < 1000; ++i) f.step(state);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantSecondInAir)->Iterations(20)->Unit(benchmark::kMillisecond);  // one 20 s window

/// A closed-loop flight, recorded once (every command its controller handed to the plant), then
/// replayed open loop into the plant and joint servo of a fresh session of the same scenario (built and reset
/// exactly as the recorded one): the same physics steps as the flight, without the detector and flight controller. The
/// replay is checked to end bit for bit in the recorded flight's state.
struct RecordedFlight {
  scenario::Scenario scenario;
  std::vector<signals::ActuatorCommand> commands;
  int physics_per_tick = 10;
  Configuration q_end;
  Velocity nu_end;

  RecordedFlight(const std::string& scenario_file, const std::vector<std::string>& overrides)
      : scenario(scenario::loadScenario(test::sourcePath("scenarios/" + scenario_file), overrides)) {
    session::Session flight(scenario);
    while (flight.tick()) commands.push_back(flight.command());
    commands.push_back(flight.command());  // the last tick stepped the plant, then ended the run
    physics_per_tick = scenario.rates.physicsStepsPerControl();
    flight.plant().state(q_end, nu_end);
  }
  double seconds() const { return static_cast<double>(commands.size()) * physics_per_tick * scenario.plant.world.dt; }
  void replay(session::Session& s) const {  // the plant with its joint servo (the torque loop runs between ticks)
    for (const signals::ActuatorCommand& c : commands) {
      s.plant().apply(c);
      s.jointServoLoop().step(c, physics_per_tick);
    }
  }
  bool endsInTheRecordedState(sim::Plant& plant) const {
    Configuration q;
    Velocity nu;
    plant.state(q, nu);
    return q.p_WB == q_end.p_WB && q.R_WB == q_end.R_WB && q.s == q_end.s && nu == nu_end;
  }
};

// 0: paper-right-arm-fault.json (45 s from hover: climb, fault at 15 s, the maneuvers after it);
// 1: paper-right-arm-fault-from-ground.json to 45 s (the same from standing: the take-off in contact; the
//    scenario's landing after 45 s is left out, so that both replay the paper's timeline).
void BM_PlantReplayedFlight(benchmark::State& state) {
  static const char* files[] = {"paper-right-arm-fault.json", "paper-right-arm-fault-from-ground.json"};
  const RecordedFlight flight(files[state.range(0)], {"duration_s=45"});
  {
    session::Session check(flight.scenario);
    flight.replay(check);
    if (!flight.endsInTheRecordedState(check.plant())) {
      state.SkipWithError("the replay did not end in the recorded flight's state");
      return;
    }
  }
  for (auto _ : state) {
    state.PauseTiming();
    auto fresh = std::make_unique<session::Session>(flight.scenario);
    state.ResumeTiming();
    flight.replay(*fresh);
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * flight.seconds(), benchmark::Counter::kIsRate);
  state.SetLabel(files[state.range(0)]);
}
BENCHMARK(BM_PlantReplayedFlight)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

void BM_PlantStepOnGround(benchmark::State& state) {
  PlantFixture f(true);
  for (auto _ : state) f.step(state);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStepOnGround);

}  // namespace
