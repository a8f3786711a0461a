// Centroidal momentum: J_CMM ν against the sum of body momenta, J_G, the locked inertia, and J̇_CMM ν
// against finite differences.
#include <gtest/gtest.h>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

using namespace jetsim;
using dynamics::FloatingBaseDynamics;

namespace {

/// Σ over bodies of (m v_c ; I ω + m (c − p_G) × v_c), each body's twist from its own point Jacobian.
Vec6 momentumFromBodies(const model::RobotModel& m, const FloatingBaseDynamics& dyn, const Velocity& nu) {
  dynamics::Jacobian J(6, m.nv());
  Vec6 L = Vec6::Zero();
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
    const model::Inertia& in = m.bodies[b].inertia;
    const SE3& X = dyn.bodyPose(b);
    const Vec3 c = X.act(in.com);
    dyn.pointJacobian(b, c, J);
    const Vec6 tw = J * nu;
    const Vec3 v = tw.head<3>(), w = tw.tail<3>();
    L.head<3>() += in.mass * v;
    L.tail<3>() += X.R * in.I_com * X.R.transpose() * w + in.mass * (c - dyn.com()).cross(v);
  }
  return L;
}

TEST(Centroidal, CmmEqualsSumOfBodyMomenta) {
  const model::RobotModel& m = test::defaultRobot();
  FloatingBaseDynamics dyn(m);
  std::mt19937 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    dyn.computeCentroidal();
    const Vec6 L = dyn.centroidalMomentumMatrix() * nu;
    const Vec6 L_ref = momentumFromBodies(m, dyn, nu);
    EXPECT_GT(L_ref.norm(), 1.0);
    EXPECT_LT((L - L_ref).norm(), 1e-10 * L_ref.norm());
    // linear part = m J_G ν
    EXPECT_LT((L.head<3>() - dyn.totalMass() * dyn.comJacobian() * nu).norm(), 1e-10 * L.head<3>().norm());
  }
}

TEST(Centroidal, BaseAngularBlockIsLockedInertia) {
  const model::RobotModel& m = test::defaultRobot();
  FloatingBaseDynamics dyn(m);
  std::mt19937 rng(22);
  for (int trial = 0; trial < 10; ++trial) {
    dyn.setConfiguration(test::randomConfiguration(m, rng));
    dyn.computeCentroidal();
    const auto& J = dyn.centroidalMomentumMatrix();
    // Independent locked inertia: Σ R I Rᵀ + m (|r|² 1 − r rᵀ), r = body CoM − system CoM.
    Mat3 I_ref = Mat3::Zero();
    for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
      const model::Inertia& in = m.bodies[b].inertia;
      const SE3& X = dyn.bodyPose(b);
      const Vec3 r = X.act(in.com) - dyn.com();
      I_ref += X.R * in.I_com * X.R.transpose() + in.mass * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
    }
    EXPECT_LT((J.block<3, 3>(3, 3) - I_ref).norm(), 1e-12 * I_ref.norm());
    EXPECT_LT((dyn.lockedCentroidalInertia() - I_ref).norm(), 1e-12 * I_ref.norm());
    EXPECT_LT((J.block<3, 3>(3, 0)).norm(), 1e-12);  // translating the base makes no angular momentum
    EXPECT_LT((J.block<3, 3>(0, 0) - dyn.totalMass() * Mat3::Identity()).norm(), 1e-12);
  }
}

TEST(Centroidal, CmmBiasMatchesFiniteDifferences) {
  const model::RobotModel& m = test::defaultRobot();
  FloatingBaseDynamics dyn(m), plus(m), minus(m);
  std::mt19937 rng(23);
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    const Vec6 bias = dyn.centroidalMomentumBias(nu);
    plus.setConfiguration(test::integrate(q, nu, eps));
    plus.computeCentroidal();
    minus.setConfiguration(test::integrate(q, nu, -eps));
    minus.computeCentroidal();
    const Vec6 fd = (plus.centroidalMomentumMatrix() * nu - minus.centroidalMomentumMatrix() * nu) / (2 * eps);
    EXPECT_GT(fd.norm(), 0.1);
    EXPECT_LT((bias - fd).norm(), 1e-6 * fd.norm()) << "trial " << trial;
  }
}

TEST(Centroidal, FrameBiasAccelerationMatchesFiniteDifferences) {
  const model::RobotModel& m = test::defaultRobot();
  FloatingBaseDynamics dyn(m), plus(m), minus(m);
  std::mt19937 rng(24);
  const double eps = 1e-6;
  dynamics::Jacobian Jp(6, m.nv()), Jm(6, m.nv());
  const int sole = m.requireFrame("l_sole");
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    const Vec6 bias = dyn.frameBiasAcceleration(sole, nu);
    plus.setConfiguration(test::integrate(q, nu, eps));
    minus.setConfiguration(test::integrate(q, nu, -eps));
    plus.frameJacobian(sole, Jp);
    minus.frameJacobian(sole, Jm);
    const Vec6 fd = (Jp * nu - Jm * nu) / (2 * eps);
    EXPECT_GT(fd.norm(), 0.1);
    EXPECT_LT((bias - fd).norm(), 1e-6 * fd.norm()) << "trial " << trial;
  }
}

}  // namespace
