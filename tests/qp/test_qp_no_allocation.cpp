// Repeated solves of same-size problems allocate nothing (house rule 1). Counts both global operator new
// and the C allocator: Eigen's dynamic matrices allocate through std::malloc, not operator new, so malloc,
// calloc and realloc are interposed here as well (forwarding to glibc's __libc_* entry points).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "jetsim/qp/qp.hpp"
#include "qp_test_problems.hpp"

namespace {
std::atomic<long> g_new_calls{0};
std::atomic<long> g_malloc_calls{0};
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);

void* malloc(std::size_t size) noexcept {
  ++g_malloc_calls;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  ++g_malloc_calls;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  ++g_malloc_calls;
  return __libc_realloc(pointer, size);
}
}

void* operator new(std::size_t size) {
  ++g_new_calls;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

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

  const long new_before = g_new_calls.load();
  const long malloc_before = g_malloc_calls.load();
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
  const long new_calls = g_new_calls.load() - new_before;
  const long malloc_calls = g_malloc_calls.load() - malloc_before;
  EXPECT_EQ(new_calls, 0);
  EXPECT_EQ(malloc_calls, 0);
  EXPECT_EQ(solved, 2 * static_cast<int>(flight.size() + rows.size()));
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(rows_solver.solve(infeasible).status, Status::Infeasible);
  EXPECT_EQ(rows_solver.solve(indefinite).status, Status::NumericalFailure);

  // the counters themselves work: operator new and Eigen's heap storage are both seen
  const long new_mark = g_new_calls.load();
  const long malloc_mark = g_malloc_calls.load();
  int* volatile probe = new int(3);
  delete probe;
  EXPECT_EQ(g_new_calls.load() - new_mark, 1);
  const long eigen_mark = g_malloc_calls.load();
  {
    Eigen::VectorXd v(100);
    v.setZero();
    sink += v.sum();
  }
  EXPECT_EQ(g_malloc_calls.load() - eigen_mark, 1);
  EXPECT_GE(g_malloc_calls.load() - malloc_mark, 2);
}
