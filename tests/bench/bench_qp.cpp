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
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "qp_test_problems.hpp"
#include "test_support.hpp"

using namespace jetsim;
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

namespace {

// ---- recorded flight QPs: the controller's problems along paper-left-back-fault.json ---------------------

// Every control step's QP from 10 s to 25 s of the paper's left-back fault flight (hover, the fault at
// 15 s, detection, the weight schedule and the decaying thrust bound), as the controller built them.
const std::vector<Problem>& recordedFlight() {
  static const std::vector<Problem> problems = [] {
    std::vector<Problem> out;
    session::Session s(
        scenario::loadScenario(test::sourcePath("scenarios/paper-left-back-fault.json"), {"duration_s=25"}));
    while (s.tick())
      if (s.time() > 10.0) out.push_back(s.controller().problem());
    return out;
  }();
  return problems;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// The recorded sequence in flight order, warm-started as in the loop and cold, and every 10th problem by
// Ipopt: medians, p99, the Ipopt/ours ratio of medians and the largest disagreement of the solutions.
void BM_QpRecordedFlight(benchmark::State& state) {
  const std::vector<Problem>& problems = recordedFlight();
  const int n = problems.front().n();
  ActiveSetSolver warm_solver(n, 0), cold_solver(n, 0);
  std::vector<double> warm_us, cold_us, ipopt_us, cold_on_sample_us;
  Eigen::VectorXd x_ipopt(n);
  double max_deviation = 0.0;
  long failures = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < problems.size(); ++k) {
      const Result& w = warm_solver.solve(problems[k], true);
      warm_us.push_back(w.solve_time_us);
      failures += !w.solved();
      const Result& c = cold_solver.solve(problems[k], false);
      cold_us.push_back(c.solve_time_us);
      if (k % 10 != 0) continue;
      cold_on_sample_us.push_back(c.solve_time_us);
      const auto t0 = std::chrono::steady_clock::now();
      const bool ok = solveWithIpopt(problems[k], x_ipopt);
      ipopt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      if (ok && c.solved())
        max_deviation = std::max(
            max_deviation, (c.x - x_ipopt).lpNorm<Eigen::Infinity>() / std::max(1.0, c.x.lpNorm<Eigen::Infinity>()));
    }
  }
  state.counters["problems"] = static_cast<double>(problems.size());
  state.counters["variables"] = n;
  state.counters["warm_median_us"] = percentile(warm_us, 0.5);
  state.counters["warm_p99_us"] = percentile(warm_us, 0.99);
  state.counters["cold_median_us"] = percentile(cold_us, 0.5);
  state.counters["cold_p99_us"] = percentile(cold_us, 0.99);
  state.counters["ipopt_median_us"] = percentile(ipopt_us, 0.5);
  state.counters["ipopt_over_ours_cold"] = percentile(ipopt_us, 0.5) / percentile(cold_on_sample_us, 0.5);
  state.counters["max_rel_deviation"] = max_deviation;
  state.counters["failures"] = static_cast<double>(failures);
}
BENCHMARK(BM_QpRecordedFlight)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
