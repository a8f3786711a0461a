// Cross-check of the dual active-set solver against Ipopt (an interior-point method, an independent
// implementation) on random strictly convex QPs and on flight-like QPs (house rule 7).
#include <gtest/gtest.h>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "jetsim/qp/qp.hpp"

namespace jetsim::qp::test_problems {
// from qp_test_problems.cpp
enum class Shape { Box, BoxFar, Rows, RowsFar };
Problem randomProblem(std::mt19937& rng, int n, int m, Shape shape, Eigen::VectorXd* feasible_point = nullptr);
std::vector<Problem> flightLikeSequence(unsigned seed, int length, double demand = 120.0);
}  // namespace jetsim::qp::test_problems

using namespace jetsim;
using namespace jetsim::qp;
using namespace jetsim::qp::test_problems;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Ipopt reference: the QP as a TNLP (dense Jacobian A, dense lower triangle of H) ---------------------

struct IpoptSolution {
  bool ok = false;
  Ipopt::SolverReturn status = Ipopt::UNASSIGNED;
  Eigen::VectorXd x, lambda_x, lambda_A;  // multipliers in the convention of result.hpp
};

class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const Problem& problem, IpoptSolution& out) : p_(problem), out_(out) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.n();
    m = p_.m();
    nnz_jac_g = p_.n() * p_.m();
    nnz_h_lag = p_.n() * (p_.n() + 1) / 2;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    for (int j = 0; j < n; ++j) {
      x_l[j] = std::isfinite(p_.lb[j]) ? p_.lb[j] : -1e20;
      x_u[j] = std::isfinite(p_.ub[j]) ? p_.ub[j] : 1e20;
    }
    for (int i = 0; i < m; ++i) {
      g_l[i] = std::isfinite(p_.lA[i]) ? p_.lA[i] : -1e20;
      g_u[i] = std::isfinite(p_.uA[i]) ? p_.uA[i] : 1e20;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    for (int j = 0; j < n; ++j) {
      const double lo = std::isfinite(p_.lb[j]) ? p_.lb[j] : -kInf;
      const double hi = std::isfinite(p_.ub[j]) ? p_.ub[j] : kInf;
      x[j] = std::clamp(0.0, lo, hi);
    }
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    obj_value = 0.5 * v.dot(p_.H * v) + p_.g.dot(v);
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(grad_f, n) = p_.H * v + p_.g;
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(g, m) = p_.A * v;
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    int e = 0;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j, ++e) {
        if (values) {
          values[e] = p_.A(i, j);
        } else {
          iRow[e] = i;
          jCol[e] = j;
        }
      }
    }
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
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number*, const Ipopt::Number* lambda,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    out_.status = status;
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    // Ipopt: ∇f + Aᵀλ − z_L + z_U = 0  ⇒  λ_x = z_L − z_U, λ_A = −λ
    out_.lambda_x = Eigen::Map<const Eigen::VectorXd>(z_L, n) - Eigen::Map<const Eigen::VectorXd>(z_U, n);
    out_.lambda_A = -Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

 private:
  const Problem& p_;
  IpoptSolution& out_;
};

Ipopt::SmartPtr<Ipopt::IpoptApplication> makeIpopt() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetIntegerValue("max_iter", 1000);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);  // no relaxation of the bounds by 1e-8
  // "" = read no ./ipopt.opt from the working directory (it would override the options above)
  EXPECT_EQ(app->Initialize(""), Ipopt::Solve_Succeeded);
  return app;
}

IpoptSolution solveWithIpopt(const Problem& problem) {
  static Ipopt::SmartPtr<Ipopt::IpoptApplication> app = makeIpopt();
  IpoptSolution solution;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new QpTnlp(problem, solution);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  solution.ok = (status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level) &&
                solution.x.size() == problem.n();
  return solution;
}

double relativeDeviation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() == 0) return 0.0;
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

struct Tally {
  int problems = 0;
  double max_x_deviation = 0.0;
  double max_stationarity = 0.0, max_primal = 0.0, max_complementarity = 0.0;
  double max_lambda_deviation = 0.0;
  double max_ipopt_stationarity = 0.0, max_ipopt_primal = 0.0;
  long active = 0, iterations = 0;
};

// Solves one problem with both solvers and checks: same x (1e-6 relative), our KKT residuals < 1e-8,
// and the multipliers agree (1e-5 relative; fixed variables excluded, Ipopt treats them as parameters).
void compareWithIpopt(const Problem& p, ActiveSetSolver& solver, Tally& tally, const char* label, int index) {
  const Result& ours = solver.solve(p, /*warm_start=*/false);
  ASSERT_EQ(ours.status, Status::Solved) << label << " #" << index << " n=" << p.n() << " m=" << p.m();
  const IpoptSolution reference = solveWithIpopt(p);
  ASSERT_TRUE(reference.ok) << label << " #" << index << ": Ipopt status " << reference.status;
  const double dx = relativeDeviation(ours.x, reference.x);
  EXPECT_LT(dx, 1e-6) << label << " #" << index << " n=" << p.n() << " m=" << p.m();
  EXPECT_LT(ours.kkt.stationarity, 1e-8) << label << " #" << index;
  EXPECT_LT(ours.kkt.primal_violation, 1e-8) << label << " #" << index;
  EXPECT_LT(ours.kkt.complementarity, 1e-8) << label << " #" << index;
  Eigen::VectorXd lx_ours = ours.lambda_x, lx_ref = reference.lambda_x;
  for (int j = 0; j < p.n(); ++j)
    if (p.lb[j] == p.ub[j]) lx_ours[j] = lx_ref[j] = 0.0;
  const double scale = std::max({1.0, lx_ours.size() ? lx_ours.lpNorm<Eigen::Infinity>() : 0.0,
                                 ours.lambda_A.size() ? ours.lambda_A.lpNorm<Eigen::Infinity>() : 0.0});
  double dl = lx_ours.size() ? (lx_ours - lx_ref).lpNorm<Eigen::Infinity>() : 0.0;
  if (p.m() > 0) dl = std::max(dl, (ours.lambda_A - reference.lambda_A).lpNorm<Eigen::Infinity>());
  EXPECT_LT(dl / scale, 1e-5) << label << " #" << index;
  // Ipopt's own residuals (stationarity without the rows of fixed variables, whose multipliers it omits)
  const KktResiduals ipopt_kkt = computeKktResiduals(p, reference.x, reference.lambda_x, reference.lambda_A);
  Eigen::VectorXd ipopt_gradient = p.H * reference.x + p.g - reference.lambda_x - p.A.transpose() * reference.lambda_A;
  for (int j = 0; j < p.n(); ++j)
    if (p.lb[j] == p.ub[j]) ipopt_gradient[j] = 0.0;
  tally.max_ipopt_stationarity = std::max(tally.max_ipopt_stationarity, ipopt_gradient.lpNorm<Eigen::Infinity>());
  tally.max_ipopt_primal = std::max(tally.max_ipopt_primal, ipopt_kkt.primal_violation);
  ++tally.problems;
  tally.max_x_deviation = std::max(tally.max_x_deviation, dx);
  tally.max_lambda_deviation = std::max(tally.max_lambda_deviation, dl / scale);
  tally.max_stationarity = std::max(tally.max_stationarity, ours.kkt.stationarity);
  tally.max_primal = std::max(tally.max_primal, ours.kkt.primal_violation);
  tally.max_complementarity = std::max(tally.max_complementarity, ours.kkt.complementarity);
  tally.active += ours.active_constraints;
  tally.iterations += ours.iterations;
}

void report(const char* label, const Tally& t) {
  std::printf(
      "[%s] %d QPs: max |x - x_ipopt|/max(1,|x|) = %.2e, max rel. multiplier dev = %.2e, max KKT "
      "(stat, primal, compl) = (%.1e, %.1e, %.1e) [Ipopt's own: stat %.1e, primal %.1e], mean active = %.1f, "
      "mean iterations = %.1f\n",
      label, t.problems, t.max_x_deviation, t.max_lambda_deviation, t.max_stationarity, t.max_primal,
      t.max_complementarity, t.max_ipopt_stationarity, t.max_ipopt_primal, static_cast<double>(t.active) / t.problems,
      static_cast<double>(t.iterations) / t.problems);
}

void runRandom(Shape shape, unsigned seed, int count, const char* label) {
  std::mt19937 rng(seed);
  ActiveSetSolver solver;
  Tally tally;
  for (int k = 0; k < count; ++k) {
    const int n = std::uniform_int_distribution<int>(5, 60)(rng);
    const int m = std::uniform_int_distribution<int>(1, 60)(rng);
    const Problem p = randomProblem(rng, n, m, shape);
    ASSERT_NO_THROW(p.validate());
    compareWithIpopt(p, solver, tally, label, k);
    if (::testing::Test::HasFatalFailure()) return;
  }
  report(label, tally);
  EXPECT_EQ(tally.problems, count);
}

}  // namespace

// 4 × 150 = 600 random QPs, sizes 5–60, up to 60 rows.
TEST(QpVsIpopt, RandomBoxQps) {
  runRandom(Shape::Box, 101, 150, "box");
}
TEST(QpVsIpopt, RandomBoxQpsWithFarMinimiser) {
  runRandom(Shape::BoxFar, 202, 150, "box, far minimiser");
}
TEST(QpVsIpopt, RandomQpsWithRows) {
  runRandom(Shape::Rows, 303, 150, "box + rows");
}
TEST(QpVsIpopt, RandomQpsWithRowsAndFarMinimiser) {
  runRandom(Shape::RowsFar, 404, 150, "box + rows, far");
}

// The 27-variable flight QP shape (§4.6–§4.7): many saturated thrust rates and joint velocities.
TEST(QpVsIpopt, FlightLikeBoxQps) {
  const std::vector<Problem> sequence = flightLikeSequence(7, 400);
  ActiveSetSolver solver(27, 0);
  Tally tally;
  for (int k = 0; k < static_cast<int>(sequence.size()); k += 8) {
    compareWithIpopt(sequence[k], solver, tally, "flight-like", k);
    if (HasFatalFailure()) return;
  }
  report("flight-like", tally);
  EXPECT_GT(static_cast<double>(tally.active) / tally.problems, 3.0) << "the sequence should saturate bounds";
}

// Variables with one or both bounds infinite, rows with one infinite side.
TEST(QpVsIpopt, InfiniteBounds) {
  std::mt19937 rng(55);
  ActiveSetSolver solver;
  Tally tally;
  for (int k = 0; k < 20; ++k) {
    Problem p = randomProblem(rng, 12, 6, Shape::RowsFar);
    for (int j = 0; j < p.n(); ++j) {
      if (p.lb[j] == p.ub[j]) continue;
      if (j % 3 == 0) p.lb[j] = -kInf;
      if (j % 3 == 1) p.ub[j] = kInf;
      if (j % 6 == 2) p.lb[j] = -kInf, p.ub[j] = kInf;
    }
    compareWithIpopt(p, solver, tally, "infinite bounds", k);
    if (HasFatalFailure()) return;
  }
  report("infinite bounds", tally);
}
