// The per-step dynamics calls allocate nothing after construction (house rule 1).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace jetsim;

TEST(NoAllocation, DynamicsUpdateMassMatrixBias) {
  const model::RobotModel& m = test::defaultRobot();
  dynamics::FloatingBaseDynamics dyn(m);
  std::mt19937 rng(41);
  const Configuration q = test::randomConfiguration(m, rng);
  const Velocity nu = test::randomVelocity(m, rng);
  const Eigen::VectorXd T = Eigen::VectorXd::Constant(4, 100.0);
  dynamics::Jacobian J(6, m.nv());
  const long before = g_allocations.load();
  double sink = 0.0;
  for (int i = 0; i < 10; ++i) {
    dyn.update(q, T);
    sink += dyn.centroidalMomentumBias(nu)[0];
    sink += dyn.computeMassMatrix()(0, 0);
    sink += dyn.computeBiasForces(nu)[0];
    dyn.frameJacobian(m.jets[0].frame, J);
    sink += J(0, 0) + dyn.frameBiasAcceleration(m.jets[0].frame, nu)[0];
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
  // the counter itself sees both kinds of allocation
  const long mark = g_allocations.load();
  int* volatile probe = new int(3);
  delete probe;
  Eigen::VectorXd* volatile v = new Eigen::VectorXd(100);
  delete v;
  EXPECT_GE(g_allocations.load() - mark, 2);
}
