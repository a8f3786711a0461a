// Hot-path benchmarks. Run: ./build/jetsim_bench  (not part of ./test.sh)
#include <benchmark/benchmark.h>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

struct Fixture {
  dynamics::FloatingBaseDynamics dyn{test::defaultRobot()};
  Configuration q;
  Velocity nu;
  Eigen::VectorXd T = Eigen::VectorXd::Constant(4, 110.0);
  Fixture() {
    std::mt19937 rng(1);
    q = test::randomConfiguration(test::defaultRobot(), rng);
    nu = test::randomVelocity(test::defaultRobot(), rng);
  }
};

// What the 100 Hz controller needs each step: kinematics, jet Jacobians, CoM Jacobian, CMM, A, Λ.
void BM_ControllerUpdate(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    f.dyn.update(f.q, f.T);
    benchmark::DoNotOptimize(f.dyn.jetMapDerivative().data());
  }
}
BENCHMARK(BM_ControllerUpdate);

void BM_ControllerUpdateWithBias(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    f.dyn.update(f.q, f.T);
    benchmark::DoNotOptimize(f.dyn.centroidalMomentumBias(f.nu));
  }
}
BENCHMARK(BM_ControllerUpdateWithBias);

void BM_MassMatrix(benchmark::State& state) {
  Fixture f;
  f.dyn.setConfiguration(f.q);
  for (auto _ : state) benchmark::DoNotOptimize(f.dyn.computeMassMatrix().data());
}
BENCHMARK(BM_MassMatrix);

void BM_BiasForces(benchmark::State& state) {
  Fixture f;
  f.dyn.setConfiguration(f.q);
  for (auto _ : state) benchmark::DoNotOptimize(f.dyn.computeBiasForces(f.nu).data());
}
BENCHMARK(BM_BiasForces);

}  // namespace

BENCHMARK_MAIN();
