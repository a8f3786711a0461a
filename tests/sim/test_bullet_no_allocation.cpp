// House rule 1 for the Bullet plant: setState, getState, setJointTorques, addForceAtFrame, step and
// generalizedAcceleration allocate nothing after construction and a warm-up step, in free flight and in
// ground contact.
//
// Bullet and Eigen allocate with malloc (btAlignedAlloc, Eigen::internal::aligned_malloc); the shared
// counter (tests/support/allocation_counter.hpp) interposes malloc and so sees them.
#include <gtest/gtest.h>

#include <cstddef>

#include "allocation_counter.hpp"
#include "jetsim/sim/bullet_robot.hpp"
#include "test_support.hpp"

using namespace jetsim;
using sim::BulletRobot;
using sim::WorldSettings;

namespace {

/// Counts allocations over `steps` steps after a 50-step warm-up. The joints follow a PD law towards
/// q0.s, or, with a nonzero `push`, are driven by a constant torque into their limits.
long countWhileStepping(BulletRobot& bullet, const Configuration& q0, int steps, double push = 0.0) {
  const model::RobotModel& m = bullet.model();
  Configuration q = q0;
  Velocity nu(m.nv()), nu_dot(m.nv());
  Eigen::VectorXd tau(m.dofs());
  const Eigen::VectorXd s_ref = q0.s;
  const int frame = m.jets.empty() ? 0 : m.jets[0].frame;
  // warm-up: first contacts, manifolds and solver pools are created here
  for (int k = 0; k < 50; ++k) bullet.step();
  const long before = test::heapAllocations();
  for (int k = 0; k < steps; ++k) {
    bullet.getState(q, nu);
    if (push != 0.0)
      tau.setConstant(push);
    else
      tau = 100.0 * (s_ref - q.s) - 2.0 * nu.tail(m.dofs());
    bullet.setJointTorques(tau);
    bullet.addForceAtFrame(frame, Vec3(0.0, 0.0, 10.0));
    bullet.generalizedAcceleration(nu_dot);
    bullet.step();
  }
  bullet.getState(q, nu);
  bullet.setState(q, nu);
  return test::heapAllocations() - before;
}

}  // namespace

TEST(BulletNoAllocation, CounterSeesMallocAndNew) {
  const long mark = test::heapAllocations();
  int* volatile probe = new int(3);
  delete probe;
  Eigen::VectorXd* volatile v = new Eigen::VectorXd(100);
  delete v;
  EXPECT_GE(test::heapAllocations() - mark, 3);
}

TEST(BulletNoAllocation, FreeFlightSteps) {
  const model::RobotModel& m = test::defaultRobot();
  WorldSettings s;
  s.ground = false;
  BulletRobot bullet(m, s);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  q.p_WB.z() = 1.0;
  bullet.setState(q, Velocity::Zero(m.nv()));
  EXPECT_EQ(countWhileStepping(bullet, q, 200), 0);
}

TEST(BulletNoAllocation, FreeFlightJointsDrivenIntoTheirLimits) {
  const model::RobotModel& m = test::defaultRobot();
  WorldSettings s;
  s.ground = false;
  s.gravity = 0.0;
  BulletRobot bullet(m, s);
  Configuration q = Configuration::zero(m.dofs());
  bullet.setState(q, Velocity::Zero(m.nv()));
  const long n = countWhileStepping(bullet, q, 300, 10.0);
  Velocity nu;
  bullet.getState(q, nu);
  int at_limit = 0;  // the scenario really engages the limit constraints
  for (int i = 0; i < m.dofs(); ++i)
    at_limit += (q.s[i] > m.joints[i].upper - 0.02 || q.s[i] < m.joints[i].lower + 0.02) ? 1 : 0;
  EXPECT_GE(at_limit, m.dofs() / 2);
  EXPECT_EQ(n, 0);
}

TEST(BulletNoAllocation, StepsInGroundContact) {
  const model::RobotModel& m = test::defaultRobot();
  BulletRobot bullet(m);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  // put the soles just onto the ground (the standing height found by the contact test, ± a few mm)
  bullet.setState(q, Velocity::Zero(m.nv()));
  double z_min = 1e9;
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b)
    for (const model::Geometry& g : m.bodies[b].collisions)
      for (int c = 0; c < 8; ++c) {
        const Vec3 corner(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
        z_min = std::min(z_min, (bullet.bodyPose(b) * g.X_BG).act(corner.cwiseProduct(g.box_size)).z());
      }
  q.p_WB.z() = -z_min + 0.002;
  bullet.setState(q, Velocity::Zero(m.nv()));
  const long n = countWhileStepping(bullet, q, 200);
  int feet_in_contact = 0;
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) feet_in_contact += bullet.inContact(b) ? 1 : 0;
  EXPECT_EQ(feet_in_contact, 2);  // the scenario really has contacts
  EXPECT_EQ(n, 0);
}

// The whole plant loop: faults due, turbines, jet forces, the joint servo, Bullet, and sense().
#include "jetsim/sim/plant.hpp"
#include "servoed_plant.hpp"

namespace {

long countPlantSteps(bool ground) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s;
  s.world.ground = ground;
  s.noise.base_position_m = 1e-3;
  s.noise.joint_velocity_radps = 1e-2;
  s.rpm.noise_std_rpm = 100.0;
  test::ServoedPlant plant(m, s);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  q.p_WB.z() = ground ? 0.625 : 50.0;
  plant.reset(q, Velocity::Zero(m.nv()), Eigen::VectorXd::Constant(4, ground ? 0.0 : 110.0));
  signals::ActuatorCommand cmd(m.dofs(), 4);
  cmd.thrust_rate_Nps << 5, -5, 2, -2;
  signals::SensorReadings r(m.dofs(), 4);
  signals::FaultEvent e;
  e.t = 0.15;
  e.jet = 2;
  e.kind = signals::FaultKind::Shutdown;
  plant.schedule(e);  // scheduling allocates; applying it in the loop must not
  for (int k = 0; k < 50; ++k) plant.step();
  const long before = test::heapAllocations();
  for (int c = 0; c < 30; ++c) {
    for (int j = 0; j < m.dofs(); ++j) cmd.joint_velocity[j] = 0.1 * std::sin(0.3 * c + j);
    plant.apply(cmd);
    plant.step(10);
    plant.sense(r);
    (void)plant.truth();
  }
  return test::heapAllocations() - before;
}

TEST(BulletNoAllocation, PlantLoopInTheAir) {
  EXPECT_EQ(countPlantSteps(false), 0);
}
TEST(BulletNoAllocation, PlantLoopOnTheGround) {
  EXPECT_EQ(countPlantSteps(true), 0);
}

}  // namespace
