// Cross-check of the dual active-set solver against Ipopt (an interior-point method, an independent
// implementation) on random strictly convex QPs and on flight-like QPs (house rule 7).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "ipopt_reference.hpp"
#include "jetsim/qp/qp.hpp"
#include "qp_test_problems.hpp"

using namespace jetsim;
using namespace jetsim::qp;
using namespace jetsim::qp::test_problems;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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
