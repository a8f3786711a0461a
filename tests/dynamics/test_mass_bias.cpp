// Mass matrix (CRBA) and bias forces (RNEA) against independent references: kinetic energy from the
// bodies, Lagrange's equations by finite differences, Newton–Euler for the whole robot, and the gravity
// wrench summed directly from link masses.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

using namespace jetsim;
using dynamics::FloatingBaseDynamics;

namespace {

double kineticEnergyFromBodies(const model::RobotModel& m, const FloatingBaseDynamics& dyn, const Velocity& nu) {
  dynamics::Jacobian J(6, m.nv());
  double K = 0.0;
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
    const model::Inertia& in = m.bodies[b].inertia;
    const SE3& X = dyn.bodyPose(b);
    dyn.pointJacobian(b, X.act(in.com), J);
    const Vec6 tw = J * nu;
    K += 0.5 * in.mass * tw.head<3>().squaredNorm() +
         0.5 * tw.tail<3>().dot(X.R * in.I_com * X.R.transpose() * tw.tail<3>());
  }
  return K;
}

TEST(MassMatrix, SymmetricPositiveDefiniteWithMassBlock) {
  const model::RobotModel& m = test::defaultRobot();
  FloatingBaseDynamics dyn(m);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    dyn.setConfiguration(q);
    const Eigen::MatrixXd& M = dyn.computeMassMatrix();
    EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
    EXPECT_LT((M.topLeftCorner<3, 3>() - m.totalMass() * Mat3::Identity()).norm(), 1e-12);
    // ½ νᵀ M ν is the kinetic energy summed body by body.
    const Velocity nu = test::randomVelocity(m, rng);
    const double K = kineticEnergyFromBodies(m, dyn, nu);
    EXPECT_GT(K, 0.1);
    EXPECT_NEAR(0.5 * nu.dot(M * nu), K, 1e-11 * K);
    // First rows = m J_G: linear momentum.
    dyn.computeCentroidal();
    EXPECT_LT((M.topRows<3>() - m.totalMass() * dyn.comJacobian()).norm(), 1e-11);
  }
}

TEST(BiasForces, ZeroVelocityIsGravityWrenchFromLinkMasses) {
  const model::RobotModel& m = test::defaultRobot();
  const double g = 9.81;
  FloatingBaseDynamics dyn(m, g);
  std::mt19937 rng(32);
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    dyn.setConfiguration(q);
    const Eigen::VectorXd h = dyn.computeBiasForces(Velocity::Zero(m.nv()));
    // Direct: the generalized force that holds every link's weight m_i g e3 at its CoM.
    Eigen::VectorXd ref = Eigen::VectorXd::Zero(m.nv());
    for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
      const model::Inertia& in = m.bodies[b].inertia;
      const Vec3 c = dyn.bodyPose(b).act(in.com);
      const Vec3 f(0, 0, in.mass * g);
      ref.segment<3>(0) += f;
      ref.segment<3>(3) += (c - q.p_WB).cross(f);
      for (int a = b; a > 0; a = m.bodies[a].parent) {
        const SE3 X_WJ = dyn.bodyPose(m.bodies[a].parent) * m.bodies[a].X_PB0;
        const Vec3 z = X_WJ.R * m.bodies[a].axis;
        ref[6 + m.bodies[a].joint] += z.dot((c - X_WJ.p).cross(f));
      }
    }
    EXPECT_LT((h - ref).norm(), 1e-10 * ref.norm());
    EXPECT_NEAR(h[2], m.totalMass() * g, 1e-10);
  }
}

TEST(BiasForces, LagrangeEquationsForTranslationAndJointRows) {
  // Without gravity, for every coordinate whose vector field commutes with all others (base translation,
  // joints): h_r = (Ṁ ν)_r − ½ νᵀ (∂M/∂q_r) ν.
  const model::RobotModel& m = test::defaultRobot();
  FloatingBaseDynamics dyn(m, 0.0), a(m, 0.0), b(m, 0.0);
  std::mt19937 rng(33);
  const double eps = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    const Eigen::VectorXd h = dyn.computeBiasForces(nu);
    a.setConfiguration(test::integrate(q, nu, eps));
    b.setConfiguration(test::integrate(q, nu, -eps));
    const Eigen::VectorXd Mdot_nu = (a.computeMassMatrix() * nu - b.computeMassMatrix() * nu) / (2 * eps);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(h[r], Mdot_nu[r], 1e-6 * (1 + std::abs(h[r])));
    for (int j = 0; j < m.dofs(); ++j) {
      Configuration qp = q, qm = q;
      qp.s[j] += eps;
      qm.s[j] -= eps;
      a.setConfiguration(qp);
      b.setConfiguration(qm);
      const double dK = 0.5 * nu.dot((a.computeMassMatrix() - b.computeMassMatrix()) * nu) / (2 * eps);
      const double ref = Mdot_nu[6 + j] - dK;
      EXPECT_NEAR(h[6 + j], ref, 1e-6 * (1 + std::abs(ref))) << "joint " << m.joints[j].name;
    }
    EXPECT_GT(h.norm(), 0.1);
  }
}

TEST(BiasForces, BaseRowsAreRateOfMomentum) {
  // Newton–Euler for the whole robot at ν̇ = 0: base linear rows are the net external force l̇ + m g e3;
  // base angular rows are its moment about the base origin, k̇_G + (p_G − p_B) × (l̇ + m g e3).
  const model::RobotModel& m = test::defaultRobot();
  const double g = 9.81;
  FloatingBaseDynamics dyn(m, g);
  std::mt19937 rng(34);
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    dyn.computeCentroidal();
    const Vec6 L = dyn.centroidalMomentumMatrix() * nu;
    const Vec6 Ldot = dyn.centroidalMomentumBias(nu);  // checked against finite differences elsewhere
    const Eigen::VectorXd h = dyn.computeBiasForces(nu);
    const Vec3 weight(0, 0, m.totalMass() * g);
    const Vec3 r = dyn.com() - q.p_WB;
    EXPECT_LT((h.head<3>() - (Ldot.head<3>() + weight)).norm(), 1e-10 * h.head<3>().norm());
    const Vec3 moment_B = Ldot.tail<3>() + r.cross(Ldot.head<3>() + weight);
    EXPECT_LT((h.segment<3>(3) - moment_B).norm(), 1e-9 * (1 + moment_B.norm()));
    EXPECT_GT(L.norm(), 1.0);
  }
}

TEST(BiasForces, FreeMotionConservesKineticEnergy) {
  // With ν̇ = −M⁻¹h (no gravity, no torque), dK/dt = νᵀ M ν̇ + ½ νᵀ Ṁ ν must vanish.
  const model::RobotModel& m = test::defaultRobot();
  FloatingBaseDynamics dyn(m, 0.0), a(m, 0.0), b(m, 0.0);
  std::mt19937 rng(35);
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    dyn.setConfiguration(q);
    const Eigen::VectorXd h = dyn.computeBiasForces(nu);
    a.setConfiguration(test::integrate(q, nu, eps));
    b.setConfiguration(test::integrate(q, nu, -eps));
    const double half_nu_Mdot_nu = 0.5 * nu.dot((a.computeMassMatrix() - b.computeMassMatrix()) * nu) / (2 * eps);
    EXPECT_GT(std::abs(half_nu_Mdot_nu), 1e-3);
    EXPECT_NEAR(nu.dot(h), half_nu_Mdot_nu, 1e-6 * (1 + std::abs(half_nu_Mdot_nu)));
  }
}

}  // namespace
