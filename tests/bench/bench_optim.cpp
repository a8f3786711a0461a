// Reference generator (controller-spec §6): one Ipopt solve per failure case of the default robot, with the
// iterations and evaluation counts of the last solve as counters.
#include <benchmark/benchmark.h>

#include <memory>

#include "jetsim/optim/reference_generator.hpp"
#include "test_support.hpp"

namespace {

const jetsim::optim::ReferenceInputs& inputs() {
  static const auto in = std::make_unique<jetsim::optim::ReferenceInputs>(jetsim::optim::loadReferenceInputs(
      jetsim::optim::referenceFilesInDirectory(jetsim::test::sourcePath("scenarios/robots/jet-humanoid"))));
  return *in;
}

void BM_RefgenSolve(benchmark::State& state) {
  const auto& in = inputs();
  const int k = static_cast<int>(state.range(0));
  const std::optional<int> failed = k < 0 ? std::nullopt : std::optional<int>(k);
  state.SetLabel(failed ? in.model.jets[k].name : "none");
  jetsim::optim::ReferenceSolution sol;
  for (auto _ : state) {
    jetsim::optim::ReferenceProblem problem(in.model, in.config, failed, in.s0, in.T0);
    sol = jetsim::optim::solveReference(problem);
    benchmark::DoNotOptimize(sol.x.data());
  }
  state.counters["success"] = sol.success ? 1 : 0;
  state.counters["iterations"] = sol.iterations;
  state.counters["f_evals"] = sol.objective_evaluations;
  state.counters["grad_evals"] = sol.gradient_evaluations;
  state.counters["g_evals"] = sol.constraint_evaluations;
  state.counters["jac_evals"] = sol.jacobian_evaluations;
}
BENCHMARK(BM_RefgenSolve)->DenseRange(-1, 3)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

}  // namespace
