// controller-spec §1.4 verification numbers at the initial posture, from the real URDF and from the
// project's default robot; and the default robot equals the real one's lumped mass properties.
#include <gtest/gtest.h>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

using namespace jetsim;
using dynamics::FloatingBaseDynamics;

namespace {

struct Expected {
  Vec3 com{-0.00077, -0.00035, -0.04878};
  Vec3 jet_origin[4] = {
      {-0.2136, -0.2459, -0.2237}, {-0.2136, 0.2459, -0.2237}, {0.1143, -0.1700, -0.0124}, {0.1143, 0.1700, -0.0124}};
  Vec3 jet_axis[4] = {{0.3002, 0.1973, 0.9332}, {0.3002, -0.1973, 0.9332}, {-0.1736, 0, 0.9848}, {-0.1736, 0, 0.9848}};
  Mat3 inertia = (Mat3() << 3.3440, 0.0001, -0.1340, 0.0001, 3.0575, 0.0027, -0.1340, 0.0027, 0.9318).finished();
  Vec3 l_sole{0.0073, -0.0702, -0.6194};
};

void checkSpecNumbers(const model::RobotModel& m) {
  const Expected e;
  FloatingBaseDynamics dyn(m);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  dyn.update(q, Eigen::VectorXd::Zero(4));
  EXPECT_NEAR(m.totalMass(), 44.72626, 1e-5);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(dyn.com()[i], e.com[i], 1e-4) << "CoM[" << i << "]";
  ASSERT_EQ(m.jets.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const SE3 X = dyn.framePose(m.jets[k].frame);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(X.p[i], e.jet_origin[k][i], 1e-4) << "jet " << k + 1 << " origin[" << i << "]";
      EXPECT_NEAR(dyn.thrustAxis(k)[i], e.jet_axis[k][i], 1e-4) << "jet " << k + 1 << " axis[" << i << "]";
    }
  }
  const Mat3& I = dyn.lockedCentroidalInertia();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(I(r, c), e.inertia(r, c), 1e-4) << "I(" << r << "," << c << ")";
  const SE3 sole = dyn.framePose(m.requireFrame("l_sole"));
  EXPECT_LT((sole.p - e.l_sole).norm(), 2e-4);
  EXPECT_LT((sole.R - Vec3(-1, -1, 1).asDiagonal().toDenseMatrix()).norm(), 1e-6);
}

TEST(Verification, RealUrdfReproducesSpecNumbers) {
  if (!test::realRobot()) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1/model.urdf not present: skipped";
  checkSpecNumbers(*test::realRobot());
}

TEST(Verification, DefaultRobotReproducesSpecNumbers) {
  checkSpecNumbers(test::defaultRobot());
}

TEST(Verification, DefaultRobotMatchesRealRobotToOnePartPerMillion) {
  if (!test::realRobot()) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1/model.urdf not present: skipped";
  const model::RobotModel& ours = test::defaultRobot();
  const model::RobotModel& real = *test::realRobot();
  ASSERT_EQ(ours.dofs(), real.dofs());
  for (int i = 0; i < ours.dofs(); ++i) EXPECT_EQ(ours.joints[i].name, real.joints[i].name);
  for (std::size_t k = 0; k < ours.jets.size(); ++k)
    EXPECT_EQ(ours.frames[ours.jets[k].frame].name, real.frames[real.jets[k].frame].name);
  FloatingBaseDynamics a(ours), b(real);
  Configuration q = Configuration::zero(ours.dofs());
  q.s = test::initialPosture(ours);
  a.setConfiguration(q);
  a.computeCentroidal();
  b.setConfiguration(q);
  b.computeCentroidal();
  EXPECT_NEAR(ours.totalMass(), real.totalMass(), 1e-6 * real.totalMass());
  EXPECT_LT((a.com() - b.com()).norm(), 1e-6 * b.com().norm());
  EXPECT_LT((a.lockedCentroidalInertia() - b.lockedCentroidalInertia()).norm(),
            1e-6 * b.lockedCentroidalInertia().norm());
  // and the whole mass matrix at a random posture, which covers every body's inertia and placement
  std::mt19937 rng(5);
  const Configuration qr = test::randomConfiguration(ours, rng);
  a.setConfiguration(qr);
  b.setConfiguration(qr);
  EXPECT_LT((a.computeMassMatrix() - b.computeMassMatrix()).norm(), 1e-6 * b.computeMassMatrix().norm());
}

}  // namespace

#include "jetsim/dynamics/static_balance.hpp"

namespace {

TEST(StaticBalance, LeastSquaresThrustsAtTheInitialPosture) {
  const model::RobotModel& m = test::defaultRobot();
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  const Eigen::VectorXd T = dynamics::staticBalanceThrusts(m, q, 9.81);
  FloatingBaseDynamics dyn(m);
  dyn.update(q, T);
  Vec6 weight = Vec6::Zero();
  weight[2] = m.totalMass() * 9.81;
  const Vec6 residual = dyn.jetMap() * T - weight;
  // normal equations of the least-squares problem
  EXPECT_LT((dyn.jetMap().transpose() * residual).norm(), 1e-9 * weight.norm());
  EXPECT_TRUE((T.array() > 0.0).all()) << T.transpose();
  // with the base held upright no exact balance exists (model-notes §11: a few N and N·m are left over)
  EXPECT_GT(residual.norm(), 1.0);
  EXPECT_LT(residual.norm(), 0.05 * weight.norm());
}

}  // namespace
