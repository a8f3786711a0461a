// Jacobians of every frame, of the CoM, and Λ against central finite differences along random ν.
#include <gtest/gtest.h>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

using namespace jetsim;
using dynamics::FloatingBaseDynamics;

namespace {

constexpr double kEps = 1e-6;

class JacobianTest : public ::testing::TestWithParam<const char*> {
 protected:
  const model::RobotModel* robot() {
    return std::string(GetParam()) == "real" ? test::realRobot() : &test::defaultRobot();
  }
};

TEST_P(JacobianTest, EveryFrameMatchesFiniteDifferences) {
  if (!robot()) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1 not present: skipped";
  const model::RobotModel& m = *robot();
  FloatingBaseDynamics dyn(m), plus(m), minus(m);
  std::mt19937 rng(11);
  dynamics::Jacobian J(6, m.nv());
  double worst = 0.0;
  for (int trial = 0; trial < 5; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    plus.setConfiguration(test::integrate(q, nu, kEps));
    minus.setConfiguration(test::integrate(q, nu, -kEps));
    for (int f = 0; f < static_cast<int>(m.frames.size()); ++f) {
      dyn.frameJacobian(f, J);
      const Vec6 analytic = J * nu;
      const SE3 Xp = plus.framePose(f), Xm = minus.framePose(f);
      Vec6 fd;
      fd.head<3>() = (Xp.p - Xm.p) / (2 * kEps);
      fd.tail<3>() = logSO3(Xp.R * Xm.R.transpose()) / (2 * kEps);
      const double err = (analytic - fd).norm() / std::max(1.0, fd.norm());
      worst = std::max(worst, err);
      ASSERT_LT(err, 1e-7) << "frame " << m.frames[f].name << " trial " << trial;
    }
  }
  // The velocities are not trivially zero: a sanity guard on the test itself.
  EXPECT_GT(J.norm(), 1.0);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST_P(JacobianTest, ComJacobianMatchesFiniteDifferences) {
  if (!robot()) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1 not present: skipped";
  const model::RobotModel& m = *robot();
  FloatingBaseDynamics dyn(m), plus(m), minus(m);
  std::mt19937 rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    dyn.computeCentroidal();
    plus.setConfiguration(test::integrate(q, nu, kEps));
    minus.setConfiguration(test::integrate(q, nu, -kEps));
    const Vec3 fd = (plus.com() - minus.com()) / (2 * kEps);
    const Vec3 analytic = dyn.comJacobian() * nu;
    EXPECT_GT(fd.norm(), 0.1);
    EXPECT_LT((analytic - fd).norm(), 1e-8 * std::max(1.0, fd.norm())) << "trial " << trial;
  }
}

TEST_P(JacobianTest, LambdaIsDerivativeOfJetWrench) {
  if (!robot()) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1 not present: skipped";
  const model::RobotModel& m = *robot();
  FloatingBaseDynamics dyn(m), plus(m), minus(m);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> thrust(20.0, 150.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    Eigen::VectorXd T(4);
    for (int k = 0; k < 4; ++k) T[k] = thrust(rng);
    dyn.update(q, T);
    plus.update(test::integrate(q, nu, kEps), T);
    minus.update(test::integrate(q, nu, -kEps), T);
    const Vec6 fd = (plus.jetMap() * T - minus.jetMap() * T) / (2 * kEps);
    const Vec6 analytic = dyn.jetMapDerivative() * nu;
    EXPECT_GT(fd.norm(), 1.0);
    EXPECT_LT((analytic - fd).norm(), 1e-7 * fd.norm()) << "trial " << trial;
    // A's columns are [a_k; r_k × a_k] with unit a_k.
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(dyn.jetMap().col(k).head<3>().norm(), 1.0, 1e-12);
      EXPECT_LT((dyn.jetMap().col(k).tail<3>() - dyn.jetArm(k).cross(dyn.thrustAxis(k))).norm(), 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, JacobianTest, ::testing::Values("default", "real"));

}  // namespace
