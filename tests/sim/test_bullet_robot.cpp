// BulletRobot against the project's own rigid-body dynamics, where Bullet's internals are read: the model mapping
// (body poses and link velocities), the state conversion, one-step conservation laws, settings validation and
// joint limits. The mass matrix, the forward dynamics and standing on the soles are checked on both engines in
// test_physics_engines.cpp.
#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <cmath>
#include <cstdio>

#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/sim/bullet_robot.hpp"
#include "test_support.hpp"

using namespace jetsim;
using dynamics::FloatingBaseDynamics;
using sim::BulletRobot;
using sim::WorldSettings;

namespace {

/// Free space: no gravity, no ground, no damping, no limits (random states may lie outside the limits).
WorldSettings freeSpace() {
  WorldSettings s;
  s.gravity = 0.0;
  s.ground = false;
  s.joint_damping = false;
  s.joint_limits = false;
  return s;
}

}  // namespace

TEST(BulletSettings, ValidateNamesTheBadField) {
  WorldSettings s;
  EXPECT_NO_THROW(s.validate());
  auto expectField = [](WorldSettings bad, const std::string& field) {
    try {
      bad.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  WorldSettings bad = s;
  bad.dt = 0.0;
  expectField(bad, "dt");
  bad = s;
  bad.gravity = std::nan("");
  expectField(bad, "gravity");
  bad = s;
  bad.ground_friction = -1.0;
  expectField(bad, "ground_friction");
  bad = s;
  bad.ground_restitution = 1.5;
  expectField(bad, "ground_restitution");
  bad = s;
  bad.solver_iterations = 0;
  expectField(bad, "solver_iterations");
  // the constructor validates too
  bad = s;
  bad.dt = -1.0;
  EXPECT_THROW(BulletRobot(test::defaultRobot(), bad), InputError);
}

TEST(BulletInputs, BadSizesAndIndicesThrow) {
  const model::RobotModel& m = test::defaultRobot();
  BulletRobot bullet(m, freeSpace());
  EXPECT_THROW(bullet.setJointTorques(Eigen::VectorXd::Zero(m.dofs() + 1)), InputError);
  EXPECT_THROW(bullet.addForceAtFrame(-1, Vec3::UnitX()), InputError);
  EXPECT_THROW(bullet.addForceAtFrame(static_cast<int>(m.frames.size()), Vec3::UnitX()), InputError);
  EXPECT_THROW(bullet.setState(Configuration::zero(m.dofs() - 1), Velocity::Zero(m.nv())), InputError);
  EXPECT_THROW(bullet.setState(Configuration::zero(m.dofs()), Velocity::Zero(m.nv() + 2)), InputError);
}

TEST(BulletModelMapping, BodyPosesAndLinkVelocitiesMatchOurKinematics) {
  const model::RobotModel& m = test::defaultRobot();
  BulletRobot bullet(m, freeSpace());
  FloatingBaseDynamics dyn(m);
  std::mt19937 rng(7);
  dynamics::Jacobian J(6, m.nv());
  const int nb = static_cast<int>(m.bodies.size());
  std::vector<btVector3> omega(nb), vel(nb);
  for (int trial = 0; trial < 5; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    bullet.setState(q, nu);
    dyn.setConfiguration(q);
    // Bullet's link velocities, in each link's (CoM, principal) frame, against J ν at the CoM.
    bullet.multiBody()->compTreeLinkVelocities(omega.data(), vel.data());
    for (int b = 0; b < nb; ++b) {
      const SE3 X_bullet = bullet.bodyPose(b);
      const SE3& X = dyn.bodyPose(b);
      EXPECT_LT((X_bullet.p - X.p).norm(), 1e-12) << m.bodies[b].name;
      EXPECT_LT((X_bullet.R - X.R).norm(), 1e-12) << m.bodies[b].name;
      const Vec3 c_W = X.act(m.bodies[b].inertia.com);
      dyn.pointJacobian(b, c_W, J);
      const Vec6 twist = J * nu;  // (v_c, ω), world
      // Bullet link frame L: R_WL = R_WB R_BL, so world = R_WL · local; recover R_WL from Bullet itself.
      const btMatrix3x3 R_WL = b == 0 ? btMatrix3x3(bullet.multiBody()->getWorldToBaseRot().inverse())
                                      : bullet.multiBody()->localFrameToWorld(b - 1, btMatrix3x3::getIdentity());
      const btVector3 w_W = R_WL * omega[b], v_W = R_WL * vel[b];
      EXPECT_LT((Vec3(v_W.x(), v_W.y(), v_W.z()) - twist.head<3>()).norm(), 1e-12) << m.bodies[b].name;
      EXPECT_LT((Vec3(w_W.x(), w_W.y(), w_W.z()) - twist.tail<3>()).norm(), 1e-12) << m.bodies[b].name;
    }
  }
}

TEST(BulletState, RoundTripIsExact) {
  const model::RobotModel& m = test::defaultRobot();
  BulletRobot bullet(m, freeSpace());
  std::mt19937 rng(13);
  Configuration q_out;
  Velocity nu_out;
  for (int trial = 0; trial < 20; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    bullet.setState(q, nu);
    bullet.getState(q_out, nu_out);
    EXPECT_LT((q_out.p_WB - q.p_WB).norm(), 1e-12);
    EXPECT_LT((q_out.R_WB - q.R_WB).norm(), 1e-12);
    EXPECT_LT((q_out.s - q.s).norm(), 1e-12);
    EXPECT_LT((nu_out - nu).norm(), 1e-12);
    // Bullet's own base velocity is that of the base CoM, not of the base-link origin: the conversion is
    // not the identity for this model (guard against a vacuous round trip).
    const btVector3 v_C = bullet.multiBody()->getBaseVel();
    const Vec3 r = q.R_WB * m.bodies[0].inertia.com;
    EXPECT_LT((Vec3(v_C.x(), v_C.y(), v_C.z()) - (nu.head<3>() + nu.segment<3>(3).cross(r))).norm(), 1e-12);
    EXPECT_GT(nu.segment<3>(3).cross(r).norm(), 1e-4);
  }
}

namespace {

/// Linear momentum as Bullet itself has it: Σ m_i v_i over its link CoM velocities (world).
Vec3 bulletLinearMomentum(BulletRobot& bullet) {
  btMultiBody* mb = bullet.multiBody();
  const int nb = mb->getNumLinks() + 1;
  std::vector<btVector3> omega(nb), vel(nb);
  mb->compTreeLinkVelocities(omega.data(), vel.data());
  btVector3 P = btMatrix3x3(mb->getWorldToBaseRot().inverse()) * vel[0] * mb->getBaseMass();
  for (int k = 0; k < nb - 1; ++k)
    P += mb->localFrameToWorld(k, btMatrix3x3::getIdentity()) * vel[k + 1] * mb->getLinkMass(k);
  return Vec3(P.x(), P.y(), P.z());
}

struct OneStepChange {
  double K0 = 0.0, P0 = 0.0;                   // |before|
  double dK = 0.0, dP = 0.0;                   // relative change over the step
  double conv_before = 0.0, conv_after = 0.0;  // |P_ours − P_bullet| / |P|
  double wrong_convention = 0.0;               // m |ω_B × R_WB c_0| / |P|: error of taking v_B for v_C
};

OneStepChange oneStep(const model::RobotModel& m, double dt, const Configuration& q0, const Velocity& nu0) {
  WorldSettings s = freeSpace();
  s.dt = dt;
  BulletRobot bullet(m, s);
  FloatingBaseDynamics dyn(m);
  Configuration q1;
  Velocity nu1;
  OneStepChange c;
  dyn.setConfiguration(q0);
  dyn.computeCentroidal();
  const double K0 = 0.5 * nu0.dot(dyn.computeMassMatrix() * nu0);
  const Vec3 P0 = m.totalMass() * dyn.comJacobian() * nu0;
  bullet.setState(q0, nu0);
  c.conv_before = (bulletLinearMomentum(bullet) - P0).norm() / P0.norm();
  c.wrong_convention = m.totalMass() * nu0.segment<3>(3).cross(q0.R_WB * m.bodies[0].inertia.com).norm() / P0.norm();
  bullet.step();
  bullet.getState(q1, nu1);
  dyn.setConfiguration(q1);
  dyn.computeCentroidal();
  const double K1 = 0.5 * nu1.dot(dyn.computeMassMatrix() * nu1);
  const Vec3 P1 = m.totalMass() * dyn.comJacobian() * nu1;
  c.conv_after = (bulletLinearMomentum(bullet) - P1).norm() / P1.norm();
  c.K0 = K0;
  c.P0 = P0.norm();
  c.dK = std::abs(K1 - K0) / K0;
  c.dP = (P1 - P0).norm() / P0.norm();
  return c;
}

}  // namespace

// Kinetic energy and linear momentum evaluated with OUR dynamics on the state read back from Bullet.
// Bullet integrates in reduced coordinates with semi-implicit Euler, which conserves neither exactly:
// both change by O(dt²) per step (measured ≈ 5e-7 relative at dt = 1 ms, |ν_i| ≤ 1), so the brief's
// 1e-9 for the momentum is out of reach. What does pin the velocity conversion down exactly is that our
// m J_G ν equals Bullet's own Σ m_i v_i to round-off before and after the step (a wrong base-velocity
// convention, v_B taken for the CoM velocity, is off by m ω × r, ~1e-2 relative here), and that the
// one-step change shrinks 4× when dt is halved (second order; a conversion error would be first order).
TEST(BulletConservation, OneStepKeepsKineticEnergyAndLinearMomentum) {
  const model::RobotModel& m = test::defaultRobot();
  std::mt19937 rng(19);
  double worst_K = 0.0, worst_P = 0.0, worst_conv = 0.0, min_ratio_P = 1e9, max_ratio_P = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q0 = test::randomConfiguration(m, rng);
    const Velocity nu0 = test::randomVelocity(m, rng);
    const OneStepChange c = oneStep(m, 1e-3, q0, nu0);
    const OneStepChange h = oneStep(m, 0.5e-3, q0, nu0);
    ASSERT_GT(c.K0, 0.1);
    ASSERT_GT(c.P0, 1.0);
    EXPECT_GT(c.wrong_convention, 1e-3);  // the check below would see a wrong base-velocity convention
    EXPECT_LT(c.conv_before, 1e-13) << "trial " << trial;
    EXPECT_LT(c.conv_after, 1e-13) << "trial " << trial;
    EXPECT_LT(c.dK, 1e-6) << "trial " << trial;
    EXPECT_LT(c.dP, 1e-6) << "trial " << trial;
    const double ratio = c.dP / h.dP;
    EXPECT_GT(ratio, 3.0) << "trial " << trial;  // ≈ 4: second order in dt
    EXPECT_LT(ratio, 5.0) << "trial " << trial;
    worst_K = std::max(worst_K, c.dK);
    worst_P = std::max(worst_P, c.dP);
    worst_conv = std::max({worst_conv, c.conv_before, c.conv_after});
    min_ratio_P = std::min(min_ratio_P, ratio);
    max_ratio_P = std::max(max_ratio_P, ratio);
  }
  std::printf(
      "one Bullet step, dt = 1 ms, |nu_i| <= 1: worst relative change of kinetic energy %.3e, of linear "
      "momentum %.3e (ratio dt/(dt/2) in [%.2f, %.2f]); ours vs Bullet's own momentum %.1e\n",
      worst_K, worst_P, min_ratio_P, max_ratio_P, worst_conv);
}

// Joint limits hold (also for a model without any collision geometry, where only the base placeholder
// collider gives Bullet an island to file the limit constraints under), and are really the constraint:
// without them the same torques drive the joints past their limits.
TEST(BulletJointLimits, HoldUnderLargeTorquesWithAndWithoutColliders) {
  model::RobotModel bare = test::defaultRobot();
  for (model::Body& b : bare.bodies) b.collisions.clear();
  for (const model::RobotModel* m : {&test::defaultRobot(), static_cast<const model::RobotModel*>(&bare)}) {
    for (bool limits : {true, false}) {
      WorldSettings s;
      s.gravity = 0.0;
      s.ground = false;
      s.joint_limits = limits;
      BulletRobot bullet(*m, s);
      bullet.setJointTorques(Eigen::VectorXd::Constant(m->dofs(), 10.0));
      double worst_excess = -1e9;
      int beyond = 0;
      Configuration q;
      Velocity nu;
      for (int k = 0; k < 1000; ++k) {
        bullet.step();
        bullet.getState(q, nu);
      }
      for (int i = 0; i < m->dofs(); ++i) {
        const double excess = q.s[i] - m->joints[i].upper;
        worst_excess = std::max(worst_excess, excess);
        beyond += excess > 0.05 ? 1 : 0;
      }
      std::printf("%s colliders, limits %s: worst excess over the upper limit %.4f rad, %d joints > 0.05 rad beyond\n",
                  m == &bare ? "without" : "with", limits ? "on" : "off", worst_excess, beyond);
      if (limits) {
        EXPECT_LT(worst_excess, 0.01);
      } else {
        EXPECT_GE(beyond, m->dofs() / 2);
      }
    }
  }
}
