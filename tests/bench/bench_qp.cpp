// QP benchmarks: a 27-variable flight-like box QP sequence (controller-spec §4.6–§4.7, slowly varying
// gradient and tanh bounds, fixed seed), solved by our dual active-set solver warm-started as in the
// 100 Hz loop, cold, and by Ipopt on the same problems.
//   ./build/jetsim_bench --benchmark_filter=Qp
// BM_QpFlightMedians reports the per-solve medians of both solvers and their ratio as counters.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "jetsim/qp/qp.hpp"

using namespace jetsim::qp;

namespace {

// ---- the problem sequence ------------------------------------------------------------------------------

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kJointMin[23] = {-14, -21, -35, -72, 0,  -28, 12, -72, 0,   -28, 12, -7,
                                  -3,  -14, -20, -6,  -4, -7,  -3, -14, -20, -6,  -4};
constexpr double kJointMax[23] = {49, 21, 35, 8, 128, 64, 84, 8, 128, 64, 84, 16, 18, 14, 0, 6, 4, 16, 18, 14, 0, 6, 4};
constexpr double kPosture[23] = {10, 0, 0, -10, 25, 40, 15, -10, 25, 40, 15, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
constexpr double kThrustMax[4] = {160, 160, 220, 220};

// H = W MᵀM + diag(0.01·𝟙₄, 15·𝟙₂₃) + 1e-4 𝟙 with a slowly drifting momentum task M = [A | Λ_s] (6×27),
// g = −W Mᵀ L̈*(t) + 5 K_s (s − s_d), bounds −Ṫ_max tanh(2T) ≤ Ṫ ≤ Ṫ_max tanh(2(T_max − T)) and the same
// for the joints, on a random walk of (T, s). Knees sit on their upper limit.
std::vector<Problem> flightSequence(unsigned seed, int length) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Eigen::MatrixXd M(6, 27), M_drift(6, 27);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d a =
        (Eigen::Vector3d(0, 0, 1) + 0.3 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng))).normalized();
    const Eigen::Vector3d r = 0.25 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    M.col(k) << a, r.cross(a);
  }
  for (int j = 4; j < 27; ++j)
    for (int i = 0; i < 6; ++i) M(i, j) = 0.15 * normal(rng);
  for (int j = 0; j < 27; ++j)
    for (int i = 0; i < 6; ++i) M_drift(i, j) = 0.02 * normal(rng);
  Eigen::VectorXd T(4), s(23), s_d(23);
  for (int k = 0; k < 4; ++k) T[k] = uniform(40.0, 0.8 * kThrustMax[k]);
  for (int j = 0; j < 23; ++j) {
    s[j] = kPosture[j] * kDeg;
    s_d[j] = std::clamp(s[j] + 0.3 * normal(rng), kJointMin[j] * kDeg - 0.1, kJointMax[j] * kDeg + 0.1);
  }
  const double demand = 120.0;  // thrust-rate demand amplitude [N/s]; saturates ±100 N/s at times
  Eigen::Matrix<double, 10, 3> amplitude, frequency, phase;
  for (int i = 0; i < 10; ++i) {
    for (int c = 0; c < 3; ++c) {
      amplitude(i, c) = demand * uniform(0.2, 0.6) * (i < 4 ? 1.0 : 0.1);
      frequency(i, c) = uniform(0.1, 1.5);
      phase(i, c) = uniform(0.0, 2.0 * std::numbers::pi);
    }
  }
  const double Ts = 0.01, W = 10.0;
  std::vector<Problem> sequence;
  for (int step = 0; step < length; ++step) {
    const double t = step * Ts;
    Problem p(27, 0);
    const Eigen::MatrixXd M_t = M + std::sin(0.5 * t) * M_drift;
    Eigen::Matrix<double, 10, 1> signal = Eigen::Matrix<double, 10, 1>::Zero();
    for (int i = 0; i < 10; ++i)
      for (int c = 0; c < 3; ++c)
        signal[i] += amplitude(i, c) * std::sin(2.0 * std::numbers::pi * frequency(i, c) * t + phase(i, c));
    const Eigen::Matrix<double, 6, 1> L_ddot_star = M_t.leftCols(4) * signal.head(4) + signal.tail(6);
    p.H = W * M_t.transpose() * M_t;
    p.H.diagonal().head(4).array() += 0.01;
    p.H.diagonal().tail(23).array() += 15.0;
    p.H.diagonal().array() += 1e-4;
    p.H = 0.5 * (p.H + p.H.transpose()).eval();
    p.g = -W * M_t.transpose() * L_ddot_star;
    for (int j = 0; j < 23; ++j) p.g[4 + j] += 5.0 * ((j < 3 || j >= 11) ? 2.0 : 4.0 / 3.0) * (s[j] - s_d[j]);
    for (int k = 0; k < 4; ++k) {
      p.lb[k] = -100.0 * std::tanh(2.0 * T[k]);
      p.ub[k] = 100.0 * std::tanh(2.0 * (kThrustMax[k] - T[k]));
    }
    for (int j = 0; j < 23; ++j) {
      p.lb[4 + j] = -0.785398 * std::tanh(5.0 * (s[j] - kJointMin[j] * kDeg));
      p.ub[4 + j] = 0.785398 * std::tanh(5.0 * (kJointMax[j] * kDeg - s[j]));
    }
    sequence.push_back(std::move(p));
    for (int k = 0; k < 4; ++k) T[k] = std::clamp(T[k] + Ts * 20.0 * normal(rng), 1.0, kThrustMax[k] - 1.0);
    for (int j = 0; j < 23; ++j)
      s[j] = std::clamp(s[j] + Ts * 0.05 * normal(rng), kJointMin[j] * kDeg, kJointMax[j] * kDeg);
  }
  return sequence;
}

const std::vector<Problem>& sequence() {
  static const std::vector<Problem> problems = flightSequence(2023, 300);
  return problems;
}

// ---- Ipopt on the same QP (box bounds only; dense lower-triangular Hessian) ------------------------------

class BoxQpTnlp : public Ipopt::TNLP {
 public:
  BoxQpTnlp(const Problem& problem, Eigen::VectorXd& x_out) : p_(problem), x_out_(x_out) {}
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.n();
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = p_.n() * (p_.n() + 1) / 2;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index, Ipopt::Number*,
                       Ipopt::Number*) override {
    for (int j = 0; j < n; ++j) {
      x_l[j] = std::isfinite(p_.lb[j]) ? p_.lb[j] : -1e20;
      x_u[j] = std::isfinite(p_.ub[j]) ? p_.ub[j] : 1e20;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    for (int j = 0; j < n; ++j) x[j] = std::clamp(0.0, p_.lb[j], p_.ub[j]);
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    f = 0.5 * v.dot(p_.H * v) + p_.g.dot(v);
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    Eigen::Map<Eigen::VectorXd>(grad, n) = p_.H * Eigen::Map<const Eigen::VectorXd>(x, n) + p_.g;
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override { return true; }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index*, Ipopt::Index*,
                  Ipopt::Number*) override {
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    int e = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j, ++e) {
        if (values) {
          values[e] = obj_factor * p_.H(i, j);
        } else {
          iRow[e] = i;
          jCol[e] = j;
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_out_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

 private:
  const Problem& p_;
  Eigen::VectorXd& x_out_;
};

Ipopt::IpoptApplication& ipopt() {
  static Ipopt::SmartPtr<Ipopt::IpoptApplication> app = [] {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> a = IpoptApplicationFactory();
    a->Options()->SetNumericValue("tol", 1e-9);
    a->Options()->SetIntegerValue("print_level", 0);
    a->Options()->SetStringValue("sb", "yes");
    a->Options()->SetStringValue("hessian_constant", "yes");
    a->Options()->SetNumericValue("bound_relax_factor", 0.0);
    a->Initialize("");  // no ./ipopt.opt
    return a;
  }();
  return *app;
}

bool solveWithIpopt(const Problem& p, Eigen::VectorXd& x) {
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new BoxQpTnlp(p, x);
  const Ipopt::ApplicationReturnStatus status = ipopt().OptimizeTNLP(nlp);
  return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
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
