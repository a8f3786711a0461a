// QP benchmarks: a 27-variable flight-like box QP sequence (controller-spec §4.6–§4.7, slowly varying
// gradient and tanh bounds, fixed seed), solved by our dual active-set solver warm-started as in the
// 100 Hz loop, cold, and by Ipopt on the same problems.
//   ./build/jetsim_bench --benchmark_filter=Qp
// BM_QpFlightMedians reports the per-solve medians of both solvers and their ratio as counters.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "ipopt_reference.hpp"
#include "jetsim/qp/qp.hpp"
#include "qp_test_problems.hpp"

using namespace jetsim::qp;

namespace {

// ---- the problem sequence: flight-like 27-variable box QPs (tests/qp/qp_test_problems.cpp) ------------

const std::vector<Problem>& sequence() {
  static const std::vector<Problem> problems = test_problems::flightLikeSequence(2023, 300);
  return problems;
}

bool solveWithIpopt(const Problem& p, Eigen::VectorXd& x) {
  const test_problems::IpoptSolution solution = test_problems::solveWithIpopt(p);
  x = solution.x;
  return solution.ok;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// ---- benchmarks -------------------------------------------------------------------------------------------

// One solve per benchmark iteration, walking the sequence in order (warm start from the previous problem).
void runOurs(benchmark::State& state, bool warm) {
  const std::vector<Problem>& problems = sequence();
  ActiveSetSolver solver(27, 0);
  std::size_t k = 0;
  long iterations = 0, solves = 0, failures = 0;
  for (auto _ : state) {
    const Result& r = solver.solve(problems[k], warm);
    benchmark::DoNotOptimize(r.x.data());
    iterations += r.iterations;
    failures += !r.solved();
    ++solves;
    k = (k + 1) % problems.size();
  }
  state.counters["iterations"] = static_cast<double>(iterations) / std::max(1L, solves);
  state.counters["failures"] = static_cast<double>(failures);
}
void BM_QpFlightWarm(benchmark::State& state) {
  runOurs(state, true);
}
void BM_QpFlightCold(benchmark::State& state) {
  runOurs(state, false);
}
BENCHMARK(BM_QpFlightWarm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpFlightCold)->Unit(benchmark::kMicrosecond);

void BM_QpFlightIpopt(benchmark::State& state) {
  const std::vector<Problem>& problems = sequence();
  Eigen::VectorXd x(27);
  std::size_t k = 0;
  long failures = 0;
  for (auto _ : state) {
    failures += !solveWithIpopt(problems[k], x);
    benchmark::DoNotOptimize(x.data());
    k = (k + 1) % problems.size();
  }
  state.counters["failures"] = static_cast<double>(failures);
}
BENCHMARK(BM_QpFlightIpopt)->Unit(benchmark::kMicrosecond);

// The whole sequence once per iteration with both solvers: per-solve medians, their ratio, and the largest
// disagreement between the two solutions (relative to max(1, ‖x‖∞)).
void BM_QpFlightMedians(benchmark::State& state) {
  const std::vector<Problem>& problems = sequence();
  ActiveSetSolver solver(27, 0);
  std::vector<double> ours_us, ipopt_us;
  Eigen::VectorXd x_ipopt(27);
  double max_deviation = 0.0;
  for (auto _ : state) {
    for (const Problem& p : problems) {
      const Result& r = solver.solve(p, true);
      ours_us.push_back(r.solve_time_us);
      const auto t0 = std::chrono::steady_clock::now();
      const bool ok = solveWithIpopt(p, x_ipopt);
      ipopt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      if (ok && r.solved())
        max_deviation = std::max(
            max_deviation, (r.x - x_ipopt).lpNorm<Eigen::Infinity>() / std::max(1.0, r.x.lpNorm<Eigen::Infinity>()));
    }
  }
  const double ours = median(ours_us), reference = median(ipopt_us);
  state.counters["ours_median_us"] = ours;
  state.counters["ipopt_median_us"] = reference;
  state.counters["ipopt_over_ours"] = reference / ours;
  state.counters["max_rel_deviation"] = max_deviation;
}
BENCHMARK(BM_QpFlightMedians)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
