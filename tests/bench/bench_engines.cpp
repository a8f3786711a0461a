// The two physics engines side by side (docs/decisions/028-second-engine.md "Speed"): one step of the bare
// engine (the robot's joints held by a PD, the four jet forces at hover) and one step of the whole
// plant around it (turbines, sensors, the joint servo, the momentum projection), Bullet and MuJoCo, in the air
// and standing, measured in interleaved rounds in one run so the machine's drift cancels out of the ratios.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "jetsim/sim/physics_engine.hpp"
#include "jetsim/sim/plant.hpp"
#include "servoed_plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

constexpr int kSteps = 2000;  // per timed block: 2 s of flight, before the open-loop robot drifts far
constexpr int kRounds = 7;

Configuration startConfiguration(bool ground) {
  const model::RobotModel& m = test::defaultRobot();
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  q.p_WB.z() = ground ? 0.62 : 100.0;
  return q;
}

sim::WorldSettings world(sim::Engine e, bool ground) {
  sim::WorldSettings w;
  w.engine = e;
  w.ground = ground;
  return w;
}

/// Seconds per step of the bare engine from the start state.
double timeEngine(sim::Engine e, bool ground) {
  const model::RobotModel& m = test::defaultRobot();
  const auto engine = sim::makePhysicsEngine(m, world(e, ground));
  const Configuration q0 = startConfiguration(ground);
  engine->setState(q0, Velocity::Zero(m.nv()));
  Configuration q;
  Velocity nu;
  Eigen::VectorXd tau(m.dofs());
  const double share = ground ? 0.0 : m.totalMass() * 9.81 / static_cast<double>(m.jets.size());
  for (int k = 0; k < 100; ++k) engine->step();  // warm-up: first contacts and solver pools
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kSteps; ++k) {
    engine->getState(q, nu);  // a joint PD holding the posture (stable at 1 kHz)
    tau = 100.0 * (q0.s - q.s) - 2.0 * nu.tail(m.dofs());
    engine->setJointTorques(tau);
    for (const model::Jet& jet : m.jets) {
      const model::Frame& f = m.frames[static_cast<std::size_t>(jet.frame)];
      const Mat3 R_WJ = engine->bodyPose(f.body).R * f.X_BF.R;
      engine->addForceAtFrame(jet.frame, share * (R_WJ * jet.axis_F));
    }
    engine->step();
  }
  const auto t1 = std::chrono::steady_clock::now();
  benchmark::DoNotOptimize(engine->bodyPose(0).p);
  return std::chrono::duration<double>(t1 - t0).count() / kSteps;
}

/// Seconds per step of the plant with its joint servo, on engine `e`, from the same start state; `projection`
/// off shows the momentum projection's share of the plant's own work.
double timePlant(sim::Engine e, bool ground, bool projection = true) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s;
  s.world = world(e, ground);
  s.momentum_projection = projection;
  test::ServoedPlant plant(m, s);
  const double share = ground ? 0.0 : m.totalMass() * 9.81 / static_cast<double>(m.jets.size());
  plant.reset(startConfiguration(ground), Velocity::Zero(m.nv()),
              Eigen::VectorXd::Constant(static_cast<int>(m.jets.size()), share));
  signals::ActuatorCommand cmd(m.dofs(), static_cast<int>(m.jets.size()));
  plant.apply(cmd);
  plant.step(100);
  const auto t0 = std::chrono::steady_clock::now();
  plant.step(kSteps);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(t1 - t0).count() / kSteps;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Arg 0: in the air; 1: standing on the ground. Counters in µs per 1 ms step, and the ratios.
void BM_EnginesSideBySide(benchmark::State& state) {
  const bool ground = state.range(0) == 1;
  std::vector<double> eb, ej, pb, pj, nb, nj;
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {  // interleaved, so a change of the machine's speed hits all four alike
      eb.push_back(timeEngine(sim::Engine::Bullet, ground));
      ej.push_back(timeEngine(sim::Engine::Mujoco, ground));
      pb.push_back(timePlant(sim::Engine::Bullet, ground));
      pj.push_back(timePlant(sim::Engine::Mujoco, ground));
      nb.push_back(timePlant(sim::Engine::Bullet, ground, false));
      nj.push_back(timePlant(sim::Engine::Mujoco, ground, false));
    }
  }
  const double b = median(eb), j = median(ej), plant_b = median(pb), plant_j = median(pj);
  const double bare_b = median(nb), bare_j = median(nj);  // the plant without the momentum projection
  state.counters["bullet_engine_us"] = 1e6 * b;
  state.counters["mujoco_engine_us"] = 1e6 * j;
  state.counters["bullet_plant_us"] = 1e6 * plant_b;
  state.counters["mujoco_plant_us"] = 1e6 * plant_j;
  state.counters["engine_ratio_mujoco_over_bullet"] = j / b;
  state.counters["plant_ratio_mujoco_over_bullet"] = plant_j / plant_b;
  state.counters["bullet_plant_overhead"] = (plant_b - b) / b;  // the plant's share outside the engine
  state.counters["mujoco_plant_overhead"] = (plant_j - j) / j;
  state.counters["bullet_overhead_without_projection"] = (bare_b - b) / b;
  state.counters["mujoco_overhead_without_projection"] = (bare_j - j) / j;
  state.SetLabel(ground ? "standing on the ground" : "in the air");
}
BENCHMARK(BM_EnginesSideBySide)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
