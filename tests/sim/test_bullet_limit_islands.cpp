// The placeholder colliders are placed sparingly (bullet_robot.hpp, "Contact"): Bullet 3.24 keeps a
// joint-limit constraint only if its link or the link's parent has a collider. These tests pin that
// every limited joint is covered, that fewer placeholders are made than bodies without geometry, and
// that a single joint pushed hard into each of its limits stops there (the limit still holds when the
// other joints are free and the link itself has no collider).
#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "jetsim/sim/bullet_robot.hpp"
#include "test_support.hpp"

using namespace jetsim;
using sim::BulletRobot;
using sim::BulletWorldSettings;

namespace {

BulletWorldSettings freeSpaceWithLimits() {
  BulletWorldSettings s;
  s.gravity = 0.0;
  s.ground = false;
  s.joint_damping = false;
  return s;
}

bool limited(const model::Joint& j) {
  return j.lower > -1e299 && j.upper < 1e299;
}

TEST(BulletLimitIslands, EveryLimitedLinkOrItsParentHasACollider) {
  model::RobotModel bare = test::defaultRobot();
  for (model::Body& b : bare.bodies) b.collisions.clear();
  for (const model::RobotModel* m : {&test::defaultRobot(), static_cast<const model::RobotModel*>(&bare)}) {
    BulletRobot bullet(*m, freeSpaceWithLimits());
    btMultiBody* mb = bullet.multiBody();
    ASSERT_NE(mb->getBaseCollider(), nullptr);
    int without_geometry = 0;
    for (int b = 0; b < static_cast<int>(m->bodies.size()); ++b) without_geometry += bullet.hasColliders(b) ? 0 : 1;
    int checked = 0;
    for (int k = 0; k < mb->getNumLinks(); ++k) {
      const model::Body& body = m->bodies[k + 1];
      if (!limited(m->joints[body.joint])) continue;
      const int parent = mb->getParent(k);
      const bool parent_has = parent < 0 ? mb->getBaseCollider() != nullptr : mb->getLink(parent).m_collider != nullptr;
      EXPECT_TRUE(mb->getLink(k).m_collider != nullptr || parent_has) << body.name;
      ++checked;
    }
    EXPECT_GT(checked, 0);
    const int real = static_cast<int>(m->bodies.size()) - without_geometry;
    const int placeholders = bullet.world()->getNumCollisionObjects() - real;
    EXPECT_GE(placeholders, 1);
    EXPECT_LT(placeholders, without_geometry);  // sparing: not one per body without geometry
  }
}

TEST(BulletLimitIslands, EachJointDrivenAloneIntoEitherLimitStopsThere) {
  model::RobotModel bare = test::defaultRobot();
  for (model::Body& b : bare.bodies) b.collisions.clear();
  const model::RobotModel& m = bare;  // no real colliders: only the placeholders keep the limits
  for (int i = 0; i < m.dofs(); ++i) {
    if (!limited(m.joints[i])) continue;
    for (double sign : {1.0, -1.0}) {
      BulletRobot bullet(m, freeSpaceWithLimits());
      Configuration q0 = Configuration::zero(m.dofs());  // every joint inside its range
      for (int j = 0; j < m.dofs(); ++j)
        if (limited(m.joints[j])) q0.s[j] = 0.5 * (m.joints[j].lower + m.joints[j].upper);
      bullet.setState(q0, Velocity::Zero(m.nv()));
      Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.dofs());
      tau[i] = 10.0 * sign;
      bullet.setJointTorques(tau);
      Configuration q;
      Velocity nu;
      for (int k = 0; k < 500; ++k) bullet.step();
      bullet.getState(q, nu);
      const double limit = sign > 0 ? m.joints[i].upper : m.joints[i].lower;
      EXPECT_LT(sign * (q.s[i] - limit), 0.01) << m.joints[i].name << (sign > 0 ? " upper" : " lower");
    }
  }
}

}  // namespace
