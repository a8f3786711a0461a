// qp::Problem / Settings validation, edge cases, infeasibility detection and warm starts of the dual
// active-set solver.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/qp/qp.hpp"
#include "qp_test_problems.hpp"

using namespace jetsim;
using namespace jetsim::qp;
using namespace jetsim::qp::test_problems;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Problem unconstrained(std::mt19937& rng, int n) {
  Problem p(n, 0);
  p.H = randomSpdMatrix(rng, n);
  for (int j = 0; j < n; ++j) p.g[j] = std::normal_distribution<double>(0.0, 3.0)(rng);
  return p;
}

double relativeDeviation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() == 0) return 0.0;
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

template <typename F>
std::string inputErrorMessage(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// ---- Problem ------------------------------------------------------------------------------------------------

TEST(QpProblem, ResizeGivesAnUnconstrainedZeroProblem) {
  Problem p(4, 2);
  EXPECT_EQ(p.n(), 4);
  EXPECT_EQ(p.m(), 2);
  EXPECT_EQ(p.H.rows(), 4);
  EXPECT_EQ(p.A.rows(), 2);
  EXPECT_EQ(p.A.cols(), 4);
  EXPECT_TRUE(p.H.isZero());
  EXPECT_TRUE((p.lb.array() == -kInf).all());
  EXPECT_TRUE((p.ub.array() == kInf).all());
  EXPECT_TRUE((p.lA.array() == -kInf).all());
  EXPECT_TRUE((p.uA.array() == kInf).all());
  Problem empty;
  EXPECT_EQ(empty.n(), 0);
  EXPECT_NO_THROW(empty.validate());
}

TEST(QpProblem, NamedSlicesAddressBlocks) {
  Problem p(27, 0);
  p.addSlice("T_dot", 0, 4);
  p.addSlice("s_dot", 4, 23);
  EXPECT_EQ(p.slice("s_dot").offset, 4);
  EXPECT_EQ(p.slice("s_dot").size, 23);
  EXPECT_TRUE(p.hasSlice("T_dot"));
  EXPECT_FALSE(p.hasSlice("f_c_dot"));
  p.segment(p.ub, "T_dot").setConstant(100.0);
  EXPECT_EQ(p.ub[3], 100.0);
  EXPECT_EQ(p.ub[4], kInf);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(27, 0.0, 26.0);
  EXPECT_EQ(p.segment(x, "s_dot")[0], 4.0);
  EXPECT_THROW(p.addSlice("T_dot", 0, 4), InputError);
  EXPECT_THROW(p.addSlice("beyond", 20, 8), InputError);
  EXPECT_THROW(p.addSlice("negative", -1, 2), InputError);
  EXPECT_THROW(p.slice("missing"), InputError);
}

TEST(QpProblem, ValidateNamesWhatIsWrong) {
  auto good = [] {
    Problem p(3, 1);
    p.H = Eigen::Matrix3d::Identity();
    p.lb.setConstant(-1.0);
    p.ub.setConstant(1.0);
    p.A << 1, 1, 1;
    p.lA[0] = 0.0;
    p.addSlice("v", 0, 3);
    return p;
  };
  EXPECT_NO_THROW(good().validate());
  EXPECT_TRUE(good().isWellFormed());

  auto expectError = [](Problem p, const std::string& fragment) {
    if (fragment != "symmetric") {
      EXPECT_FALSE(p.isWellFormed()) << fragment;
    }
    const std::string message = inputErrorMessage([&] { p.validate(); });
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "message: '" << message << "', expected '" << fragment << "'";
  };
  Problem p = good();
  p.g.resize(2);
  expectError(p, "g has size 2");
  p = good();
  p.A.resize(1, 2);
  expectError(p, "A is 1×2");
  p = good();
  p.uA.resize(3);
  expectError(p, "uA has size 3");
  p = good();
  p.H(1, 2) = std::nan("");
  expectError(p, "H(1, 2)");
  p = good();
  p.g[0] = kInf;
  expectError(p, "g[0]");
  p = good();
  p.A(0, 1) = std::nan("");
  expectError(p, "A(0, 1)");
  p = good();
  p.lb[2] = 2.0;
  expectError(p, "slice 'v'[2]");
  p = good();
  p.ub[1] = std::nan("");
  expectError(p, "NaN bound");
  p = good();
  p.lb[0] = kInf;
  p.ub[0] = kInf;
  expectError(p, "is +inf");
  p = good();
  p.lA[0] = 5.0;
  p.uA[0] = 4.0;
  expectError(p, "row 0");
  p = good();
  p.H(0, 1) = 0.5;
  expectError(p, "symmetric");
}

// ---- Settings -----------------------------------------------------------------------------------------------

TEST(QpSettings, DefaultsAreValidAndBadValuesAreRejected) {
  EXPECT_NO_THROW(Settings{}.validate());
  auto rejects = [](auto mutate, const std::string& key) {
    Settings s;
    mutate(s);
    const std::string message = inputErrorMessage([&] { s.validate(); });
    EXPECT_NE(message.find(key), std::string::npos) << message;
    EXPECT_THROW({ ActiveSetSolver solver(s); }, InputError);
  };
  rejects([](Settings& s) { s.max_iterations = 0; }, "max_iterations");
  rejects([](Settings& s) { s.feasibility_tolerance = -1.0; }, "feasibility_tolerance");
  rejects([](Settings& s) { s.linear_dependence_tolerance = 2.0; }, "linear_dependence_tolerance");
  rejects([](Settings& s) { s.pivot_tolerance = std::nan(""); }, "pivot_tolerance");
  rejects([](Settings& s) { s.refinement_steps = -1; }, "refinement_steps");
  rejects([](Settings& s) { s.acceptance_tolerance = 0.0; }, "acceptance_tolerance");
}

// ---- edge cases ---------------------------------------------------------------------------------------------

TEST(QpEdge, NoConstraintsGivesTheNewtonStep) {
  std::mt19937 rng(3);
  ActiveSetSolver solver;
  for (int n : {1, 5, 27, 60}) {
    const Problem p = unconstrained(rng, n);
    const Result& r = solver.solve(p);
    ASSERT_EQ(r.status, Status::Solved);
    const Eigen::VectorXd x_newton = -p.H.llt().solve(p.g);
    EXPECT_LT(relativeDeviation(r.x, x_newton), 1e-13) << "n = " << n;
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.active_constraints, 0);
    EXPECT_TRUE(r.lambda_x.isZero());
    EXPECT_LT(r.kkt.stationarity, 1e-12);
    EXPECT_NEAR(r.objective, 0.5 * p.g.dot(x_newton), 1e-10 * std::max(1.0, std::abs(r.objective)));
  }
}

TEST(QpEdge, InfiniteBoundsAndRowsAreNotConstraints) {
  std::mt19937 rng(4);
  Problem p = unconstrained(rng, 10);
  const Eigen::VectorXd x_newton = -p.H.llt().solve(p.g);
  Problem q(10, 3);
  q.H = p.H;
  q.g = p.g;
  q.A.setRandom();  // all row bounds ±∞
  ActiveSetSolver solver;
  const Result& r = solver.solve(q);
  ASSERT_EQ(r.status, Status::Solved);
  EXPECT_LT(relativeDeviation(r.x, x_newton), 1e-13);
  EXPECT_TRUE(r.lambda_A.isZero());
  // one-sided bounds that happen to be inactive
  q.lb.setConstant(-1e3);
  q.uA.setConstant(1e6);
  const Result& r2 = solver.solve(q);
  ASSERT_EQ(r2.status, Status::Solved);
  EXPECT_LT(relativeDeviation(r2.x, x_newton), 1e-13);
}

TEST(QpEdge, AllVariablesFixed) {
  std::mt19937 rng(5);
  Problem p = unconstrained(rng, 8);
  p.lb = Eigen::VectorXd::Random(8);
  p.ub = p.lb;
  ActiveSetSolver solver;
  const Result& r = solver.solve(p);
  ASSERT_EQ(r.status, Status::Solved);
  for (int j = 0; j < 8; ++j) EXPECT_EQ(r.x[j], p.lb[j]);
  const Eigen::VectorXd gradient = p.H * p.lb + p.g;
  EXPECT_LT((r.lambda_x - gradient).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(r.active_constraints, 8);
  EXPECT_LT(r.kkt.stationarity, 1e-12);
  EXPECT_EQ(r.kkt.primal_violation, 0.0);
}

TEST(QpEdge, ConsistentDependentEqualitiesAreAccepted) {
  std::mt19937 rng(6);
  Problem p = unconstrained(rng, 6);
  Problem q(6, 3);
  q.H = p.H;
  q.g = p.g;
  q.A.row(0) << 1, 2, 3, 0, 0, 1;
  q.A.row(1) = 2.0 * q.A.row(0);  // dependent, consistent
  q.A.row(2) << 0, 1, 0, 1, 0, 0;
  q.lA << 1.0, 2.0, -0.5;
  q.uA = q.lA;
  q.lb[0] = q.ub[0] = 0.25;  // a fixed variable too
  ActiveSetSolver solver;
  const Result& r = solver.solve(q);
  ASSERT_EQ(r.status, Status::Solved);
  EXPECT_LT(r.kkt.primal_violation, 1e-12);
  EXPECT_LT(r.kkt.stationarity, 1e-10);
  EXPECT_EQ(r.x[0], 0.25);
  q.uA[1] = q.lA[1] = 2.1;  // now inconsistent
  EXPECT_EQ(solver.solve(q).status, Status::Infeasible);
}

TEST(QpEdge, ZeroRows) {
  std::mt19937 rng(7);
  Problem p = unconstrained(rng, 5);
  Problem q(5, 1);
  q.H = p.H;
  q.g = p.g;
  q.lA[0] = -1.0;
  q.uA[0] = 0.0;  // 0 ≤ 0·x ≤ 0 holds
  ActiveSetSolver solver;
  EXPECT_EQ(solver.solve(q).status, Status::Solved);
  q.lA[0] = 1.0;  // 1 ≤ 0·x is impossible
  q.uA[0] = kInf;
  EXPECT_EQ(solver.solve(q).status, Status::Infeasible);
}

TEST(QpEdge, EmptyProblems) {
  ActiveSetSolver solver;
  Problem none(0, 0);
  EXPECT_EQ(solver.solve(none).status, Status::Solved);
  Problem rows_only(0, 2);  // 0·x within [−1, 1] and [0, ∞)
  rows_only.lA << -1.0, 0.0;
  rows_only.uA[0] = 1.0;
  EXPECT_EQ(solver.solve(rows_only).status, Status::Solved);
  rows_only.lA[1] = 0.5;
  EXPECT_EQ(solver.solve(rows_only).status, Status::Infeasible);
}

TEST(QpEdge, BadNumericsReturnAStatusAndNeverThrow) {
  ActiveSetSolver solver;
  Problem p(3, 0);
  p.H = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();  // indefinite
  p.g.setOnes();
  Result r;
  EXPECT_NO_THROW(r = solver.solve(p));
  EXPECT_EQ(r.status, Status::NumericalFailure);
  p.H.setZero();  // singular
  EXPECT_EQ(solver.solve(p).status, Status::NumericalFailure);
  p.H.setIdentity();
  p.g[1] = std::nan("");
  EXPECT_EQ(solver.solve(p).status, Status::InvalidProblem);
  p.g[1] = 0.0;
  p.lb[0] = 1.0;
  p.ub[0] = 0.0;
  EXPECT_EQ(solver.solve(p).status, Status::InvalidProblem);
  p.ub[0] = 2.0;
  p.g.resize(2);
  EXPECT_EQ(solver.solve(p).status, Status::InvalidProblem);
  p.g.setZero(3);
  EXPECT_EQ(solver.solve(p).status, Status::Solved);
  EXPECT_EQ(solver.result().x[0], 1.0);
  EXPECT_STREQ(toString(Status::NumericalFailure), "NumericalFailure");
}

TEST(QpEdge, IterationLimitIsReported) {
  std::mt19937 rng(8);
  const Problem p = randomProblem(rng, 40, 0, Shape::BoxFar);
  ActiveSetSolver reference;
  ASSERT_EQ(reference.solve(p).status, Status::Solved);
  ASSERT_GT(reference.result().iterations, 3);
  Settings s;
  s.max_iterations = 2;
  ActiveSetSolver limited(s);
  const Result& r = limited.solve(p);
  EXPECT_EQ(r.status, Status::MaxIterations);
  EXPECT_FALSE(limited.hasWarmStart());
}

TEST(QpEdge, SolveTimeIsMeasured) {
  std::mt19937 rng(9);
  const Problem p = randomProblem(rng, 30, 20, Shape::RowsFar);
  ActiveSetSolver solver;
  const Result& r = solver.solve(p);
  ASSERT_EQ(r.status, Status::Solved);
  EXPECT_GE(r.solve_time_us, 0.0);
  EXPECT_TRUE(std::isfinite(r.solve_time_us));
}

// ---- infeasibility ------------------------------------------------------------------------------------------

TEST(QpInfeasible, OppositeHalfSpaces) {
  std::mt19937 rng(10);
  const Problem base = unconstrained(rng, 7);
  Problem p(7, 2);
  p.H = base.H;
  p.g = base.g;
  p.A.row(0).setRandom();
  p.A.row(1) = p.A.row(0);
  p.lA[0] = 1.0;   // a·x ≥ 1
  p.uA[1] = -1.0;  // a·x ≤ −1
  ActiveSetSolver solver;
  EXPECT_EQ(solver.solve(p).status, Status::Infeasible);
  EXPECT_FALSE(solver.hasWarmStart());
}

TEST(QpInfeasible, BoundsIncompatibleWithRows) {
  std::mt19937 rng(11);
  for (int n : {5, 20, 60}) {
    const Problem base = unconstrained(rng, n);
    Problem p(n, 1);
    p.H = base.H;
    p.g = base.g;
    p.lb.setZero();
    p.ub.setOnes();
    p.A.setOnes();
    p.lA[0] = n + 0.5;  // Σx ≥ n + ½ with x ∈ [0, 1]ⁿ
    ActiveSetSolver solver;
    EXPECT_EQ(solver.solve(p).status, Status::Infeasible) << "n = " << n;
    p.lA[0] = n - 0.5;  // feasible again
    EXPECT_EQ(solver.solve(p).status, Status::Solved) << "n = " << n;
  }
}

TEST(QpInfeasible, FixedVariablesIncompatibleWithAnEquality) {
  std::mt19937 rng(12);
  const Problem base = unconstrained(rng, 4);
  Problem p(4, 1);
  p.H = base.H;
  p.g = base.g;
  p.lb.head(2).setZero();
  p.ub.head(2).setZero();
  p.A << 1, 1, 0, 0;
  p.lA[0] = p.uA[0] = 1.0;  // x₀ + x₁ = 1 but x₀ = x₁ = 0
  ActiveSetSolver solver;
  EXPECT_EQ(solver.solve(p).status, Status::Infeasible);
}

// Random boxes with a row a·x ≥ c beyond the largest value a·x takes on the box.
TEST(QpInfeasible, RandomProblemsWithAnUnreachableRow) {
  std::mt19937 rng(13);
  ActiveSetSolver solver;
  for (int k = 0; k < 60; ++k) {
    const int n = std::uniform_int_distribution<int>(5, 40)(rng);
    Problem p = randomProblem(rng, n, 5, Shape::Rows);
    for (int j = 0; j < n; ++j) {  // make the box bounded
      if (!std::isfinite(p.lb[j])) p.lb[j] = -1.0;
      if (!std::isfinite(p.ub[j])) p.ub[j] = std::max(p.lb[j], 1.0);
    }
    // the feasible point of the generator may have left the box: drop the other rows
    p.lA.setConstant(-kInf);
    p.uA.setConstant(kInf);
    const int i = k % 5;
    double reach = 0.0;
    for (int j = 0; j < n; ++j) reach += std::max(p.A(i, j) * p.lb[j], p.A(i, j) * p.ub[j]);
    p.lA[i] = reach + 0.01 * p.A.row(i).norm();
    ASSERT_NO_THROW(p.validate());
    EXPECT_EQ(solver.solve(p, k % 2 == 0).status, Status::Infeasible) << "#" << k;
    p.lA[i] = reach - 0.01 * p.A.row(i).norm();  // just reachable
    EXPECT_EQ(solver.solve(p, k % 2 == 0).status, Status::Solved) << "#" << k;
  }
}

TEST(QpInfeasible, WarmStartedSolverStillDetectsInfeasibility) {
  std::mt19937 rng(14);
  Problem p = randomProblem(rng, 15, 4, Shape::RowsFar);
  ActiveSetSolver solver;
  ASSERT_EQ(solver.solve(p).status, Status::Solved);
  ASSERT_TRUE(solver.hasWarmStart());
  const Eigen::VectorXd x = solver.result().x;
  Problem bad = p;
  bad.A.row(3) = bad.A.row(2);
  bad.lA[2] = 1.0, bad.uA[2] = kInf;
  bad.lA[3] = -kInf, bad.uA[3] = -1.0;
  EXPECT_EQ(solver.solve(bad, true).status, Status::Infeasible);
  const Result& again = solver.solve(p, true);
  ASSERT_EQ(again.status, Status::Solved);
  EXPECT_LT(relativeDeviation(again.x, x), 1e-9);
}

// ---- warm start ---------------------------------------------------------------------------------------------

namespace {

struct WarmColdStats {
  long warm = 0, cold = 0;
  int steps = 0, strictly_fewer = 0;
  double max_deviation = 0.0;
};

WarmColdStats compareWarmCold(const std::vector<Problem>& sequence) {
  ActiveSetSolver warm, cold;
  WarmColdStats stats;
  for (const Problem& p : sequence) {
    const Result& rc = cold.solve(p, false);
    const Result& rw = warm.solve(p, true);
    EXPECT_EQ(rc.status, Status::Solved);
    EXPECT_EQ(rw.status, Status::Solved);
    const double dev = relativeDeviation(rw.x, rc.x);
    EXPECT_LT(dev, 1e-9) << "step " << stats.steps;
    EXPECT_LT(rw.kkt.stationarity, 1e-8);
    EXPECT_LT(rw.kkt.primal_violation, 1e-8);
    EXPECT_LT(rw.kkt.complementarity, 1e-8);
    EXPECT_LE(rw.iterations, rc.iterations) << "step " << stats.steps;
    if (stats.steps > 0) {
      EXPECT_TRUE(rw.warm_started);
    }
    stats.max_deviation = std::max(stats.max_deviation, dev);
    stats.warm += rw.iterations;
    stats.cold += rc.iterations;
    stats.strictly_fewer += rw.iterations < rc.iterations;
    ++stats.steps;
  }
  return stats;
}

void print(const char* label, const WarmColdStats& s) {
  std::printf(
      "[%s] %d steps: mean iterations warm %.2f vs cold %.2f (warm strictly fewer in %d), max |x_warm - "
      "x_cold| = %.1e\n",
      label, s.steps, static_cast<double>(s.warm) / s.steps, static_cast<double>(s.cold) / s.steps, s.strictly_fewer,
      s.max_deviation);
}

}  // namespace

TEST(QpWarmStart, FlightSequenceSameAnswerFewerIterations) {
  const WarmColdStats s = compareWarmCold(flightLikeSequence(21, 500));
  print("flight-like", s);
  EXPECT_LT(s.warm, s.cold);
  EXPECT_LT(2 * s.warm, s.cold) << "warm start should at least halve the work on a slowly varying sequence";
}

TEST(QpWarmStart, SequenceWithRowsSameAnswerFewerIterations) {
  const WarmColdStats s = compareWarmCold(perturbedSequence(22, 30, 25, 300, 0.01));
  print("box + rows", s);
  EXPECT_LT(s.warm, s.cold);
}

TEST(QpWarmStart, LargeSequenceWithRows) {
  const WarmColdStats s = compareWarmCold(perturbedSequence(23, 60, 60, 100, 0.005));
  print("60 variables + 60 rows", s);
  EXPECT_LT(s.warm, s.cold);
}

TEST(QpWarmStart, ChangingActiveSetsAndSizes) {
  // Unrelated problems: a warm start from a wrong working set must still give the right answer.
  std::mt19937 rng(24);
  ActiveSetSolver warm, cold;
  for (int k = 0; k < 100; ++k) {
    const int n = 10 + (k / 10) % 3;  // the size changes every 10 problems (→ cold start)
    const Problem p = randomProblem(rng, n, 8, k % 2 ? Shape::RowsFar : Shape::Rows);
    const Result& rc = cold.solve(p, false);
    const Result& rw = warm.solve(p, true);
    ASSERT_EQ(rc.status, Status::Solved);
    ASSERT_EQ(rw.status, Status::Solved);
    EXPECT_LT(relativeDeviation(rw.x, rc.x), 1e-9) << "#" << k;
    if (k % 10 == 0) {
      EXPECT_FALSE(rw.warm_started) << "#" << k;
    }
  }
  warm.clearWarmStart();
  EXPECT_FALSE(warm.hasWarmStart());
}
