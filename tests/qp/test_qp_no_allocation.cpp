// Repeated solves of same-size problems allocate nothing (house rule 1). The shared counter
// (tests/support/allocation_counter.hpp) interposes malloc, which Eigen and operator new both end in.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "jetsim/qp/qp.hpp"
#include "qp_test_problems.hpp"

using namespace jetsim::qp;

TEST(QpNoAllocation, RepeatedSolvesOfSameSizeProblems) {
  const std::vector<Problem> flight = test_problems::flightLikeSequence(31, 60);
  const std::vector<Problem> rows = test_problems::perturbedSequence(32, 40, 30, 60, 0.01);
  Problem infeasible = rows.front();
  infeasible.A.row(1) = infeasible.A.row(0);
  infeasible.lA[0] = 1.0, infeasible.uA[0] = std::numeric_limits<double>::infinity();
  infeasible.lA[1] = -std::numeric_limits<double>::infinity(), infeasible.uA[1] = -1.0;
  Problem indefinite = rows.front();
  indefinite.H(0, 0) = -1.0;

  ActiveSetSolver flight_solver(27, 0);
  ActiveSetSolver rows_solver;
  rows_solver.solve(rows.front());  // first solve of this size may allocate
  Problem scratch = flight.front();

  const long before = jetsim::test::heapAllocations();
  int solved = 0;
  double sink = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Problem& p : flight) {
      scratch.H = p.H;  // refilling a preallocated problem does not allocate either
      scratch.g = p.g;
      scratch.lb = p.lb;
      scratch.ub = p.ub;
      solved += flight_solver.solve(scratch, pass == 0).solved();
      sink += flight_solver.result().x[0];
    }
    for (const Problem& p : rows) {
      solved += rows_solver.solve(p, pass == 0).solved();
      sink += rows_solver.result().kkt.stationarity;
    }
    sink += static_cast<int>(rows_solver.solve(infeasible).status);
    sink += static_cast<int>(rows_solver.solve(indefinite).status);
  }
  EXPECT_EQ(jetsim::test::heapAllocations() - before, 0);
  EXPECT_EQ(solved, 2 * static_cast<int>(flight.size() + rows.size()));
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(rows_solver.solve(infeasible).status, Status::Infeasible);
  EXPECT_EQ(rows_solver.solve(indefinite).status, Status::NumericalFailure);

  // the counter itself works: operator new and Eigen's heap storage are both seen
  const long new_mark = jetsim::test::heapAllocations();
  int* volatile probe = new int(3);
  delete probe;
  EXPECT_EQ(jetsim::test::heapAllocations() - new_mark, 1);
  const long eigen_mark = jetsim::test::heapAllocations();
  {
    Eigen::VectorXd v(100);
    v.setZero();
    sink += v.sum();
  }
  EXPECT_EQ(jetsim::test::heapAllocations() - eigen_mark, 1);
}
