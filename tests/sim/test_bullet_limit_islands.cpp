// The placeholder colliders are placed sparingly (bullet_robot.hpp, "Contact"): Bullet 3.24 keeps a
// joint-limit constraint only if its link or the link's parent has a collider. These tests pin that
// every limited joint is covered, that fewer placeholders are made than bodies without geometry, and
// that a single joint pushed hard into each of its limits stops there (the limit still holds when the
// other joints are free and the link itself has no collider).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "jetsim/sim/bullet_robot.hpp"
#include "test_support.hpp"

using namespace jetsim;
using sim::BulletRobot;
using sim::WorldSettings;

namespace {

WorldSettings freeSpaceWithLimits() {
  WorldSettings s;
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

// Limit rows are in the world only near a limit (bullet_robot.hpp, "Joint limits"). Every joint is
// pushed back and forth at the servo's full ±50 N m, so most of them hit their limits many times.
struct LimitRun {
  double gap = 0;                // max |s_gated − s_always| over the run [rad]
  double overshoot[2] = {0, 0};  // max excursion beyond a limit, gated / always [rad]
  int min_active = 1 << 30, max_active = 0, total = 0;
  int rises = 0, falls = 0;      // steps where the number of limits in the world went up / down
  int crossed_without_rows = 0;  // a joint ended a step beyond a limit whose rows were not in the world
};

/// residual_threshold: the solver's early stop (WorldSettings::solver_residual_threshold); 0 runs
/// every iteration.
LimitRun gatedAgainstAlways(int solver_iterations, int steps, double residual_threshold) {
  const model::RobotModel& m = test::defaultRobot();
  WorldSettings gated = freeSpaceWithLimits(), always = freeSpaceWithLimits();
  always.joint_limit_gating = false;
  gated.solver_iterations = always.solver_iterations = solver_iterations;
  gated.solver_residual_threshold = always.solver_residual_threshold = residual_threshold;
  BulletRobot a(m, gated), b(m, always);
  Configuration q0 = Configuration::zero(m.dofs());
  q0.s = test::initialPosture(m);
  a.setState(q0, Velocity::Zero(m.nv()));
  b.setState(q0, Velocity::Zero(m.nv()));
  Eigen::VectorXd tau(m.dofs());
  Configuration qa, qb;
  Velocity va, vb;
  LimitRun r;
  int last_active = 0;
  for (int j = 0; j < m.dofs(); ++j) r.total += limited(m.joints[j]) ? 1 : 0;
  for (int k = 0; k < steps; ++k) {
    for (int j = 0; j < m.dofs(); ++j) tau[j] = 50.0 * std::sin(3.0 * k * 1e-3 + 0.9 * j);
    a.setJointTorques(tau);
    b.setJointTorques(tau);
    a.step();
    b.step();
    if (k > 0 && a.activeLimitConstraints() > last_active) ++r.rises;
    if (k > 0 && a.activeLimitConstraints() < last_active) ++r.falls;
    last_active = a.activeLimitConstraints();
    r.min_active = std::min(r.min_active, a.activeLimitConstraints());
    r.max_active = std::max(r.max_active, a.activeLimitConstraints());
    EXPECT_EQ(b.activeLimitConstraints(), r.total);
    a.getState(qa, va);
    b.getState(qb, vb);
    r.gap = std::max(r.gap, (qa.s - qb.s).cwiseAbs().maxCoeff());
    for (int j = 0; j < m.dofs(); ++j) {
      if (!limited(m.joints[j])) continue;
      const bool beyond = qa.s[j] < m.joints[j].lower - 1e-9 || qa.s[j] > m.joints[j].upper + 1e-9;
      if (beyond && !a.limitRowsInWorld(j)) ++r.crossed_without_rows;
      r.overshoot[0] = std::max({r.overshoot[0], m.joints[j].lower - qa.s[j], qa.s[j] - m.joints[j].upper});
      r.overshoot[1] = std::max({r.overshoot[1], m.joints[j].lower - qb.s[j], qb.s[j] - m.joints[j].upper});
    }
  }
  std::printf(
      "%d solver iterations, %d steps: limit constraints in the world %d to %d of %d (%d rises, %d falls); "
      "gated vs always: max joint gap %.2e rad, max overshoot %.2e / %.2e rad\n",
      solver_iterations, steps, r.min_active, r.max_active, r.total, r.rises, r.falls, r.gap, r.overshoot[0],
      r.overshoot[1]);
  return r;
}

TEST(BulletLimitGating, SameMotionAsEveryLimitAlwaysInTheWorld) {
  // With the sequential-impulse solver run to convergence, rows of joints far from their limits carry
  // no impulse, so leaving them out changes nothing: over the first 0.3 s, while 2 to 20 of the 23
  // limits come into and drop out of the world, the runs agree to round-off. (Later, with three joints
  // of one arm pinned at their limits at once, even 400 iterations leave the coupled limit rows
  // unconverged, the solves differ with the set of rows present, and the runs, chaotic under these
  // torques, drift apart; at the default 50 iterations that happens sooner. That case is checked for
  // the limits holding below.) Run to convergence means without the early stop: it ends the iterations
  // once no row changes by more than 1e-8, and the two solves then stop at different points.
  const LimitRun r = gatedAgainstAlways(400, 300, 0.0);
  EXPECT_GT(r.max_active, r.min_active + 10);  // limits were hit
  EXPECT_GT(r.rises, 5);
  EXPECT_GT(r.falls, 0);
  EXPECT_LT(r.min_active, r.total);  // and the gate did leave some out
  EXPECT_LT(r.gap, 1e-9);
  EXPECT_EQ(r.crossed_without_rows, 0);
}

TEST(BulletLimitGating, LimitsHoldAsWellAsWithEveryLimitInTheWorld) {
  const LimitRun r = gatedAgainstAlways(WorldSettings{}.solver_iterations, 3000,
                                        WorldSettings{}.solver_residual_threshold);
  EXPECT_GT(r.max_active, 0);
  EXPECT_LT(r.overshoot[0], r.overshoot[1] + 0.01);  // Bullet's limits are soft under 50 N m either way
  EXPECT_LT(r.overshoot[0], 0.1);
  EXPECT_EQ(r.crossed_without_rows, 0);  // the gate never lets a joint past a limit unguarded
}

}  // namespace
