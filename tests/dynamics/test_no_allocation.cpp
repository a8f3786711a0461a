// The per-step dynamics calls allocate nothing after construction (house rule 1); counted by the shared
// malloc counter (tests/support/allocation_counter.hpp), which also sees Eigen's allocations.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

using namespace jetsim;

TEST(NoAllocation, DynamicsUpdateMassMatrixBias) {
  const model::RobotModel& m = test::defaultRobot();
  dynamics::FloatingBaseDynamics dyn(m);
  std::mt19937 rng(41);
  const Configuration q = test::randomConfiguration(m, rng);
  const Velocity nu = test::randomVelocity(m, rng);
  const Eigen::VectorXd T = Eigen::VectorXd::Constant(4, 100.0);
  dynamics::Jacobian J(6, m.nv());
  const long before = test::heapAllocations();
  double sink = 0.0;
  for (int i = 0; i < 10; ++i) {
    dyn.update(q, T);
    sink += dyn.centroidalMomentumBias(nu)[0];
    sink += dyn.computeMassMatrix()(0, 0);
    sink += dyn.computeBiasForces(nu)[0];
    dyn.frameJacobian(m.jets[0].frame, J);
    sink += J(0, 0) + dyn.frameBiasAcceleration(m.jets[0].frame, nu)[0];
  }
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
  // the counter itself sees both kinds of allocation
  const long mark = test::heapAllocations();
  int* volatile probe = new int(3);
  delete probe;
  Eigen::VectorXd* volatile v = new Eigen::VectorXd(100);
  delete v;
  EXPECT_GE(test::heapAllocations() - mark, 2);
}
