// Both physics engines behind sim::PhysicsEngine (Bullet and MuJoCo) against the project's own rigid-body
// dynamics, and against each other under the same open-loop inputs (docs/decisions/028-second-engine.md): body
// poses, the state conversion, the mass matrix, forward dynamics, the momentum rate equal to the external
// wrench, free fall, a drop onto the ground coming to rest on the soles, and the same flight on both.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/sim/mujoco_robot.hpp"
#include "jetsim/sim/physics_engine.hpp"
#include "test_support.hpp"

using namespace jetsim;
using dynamics::FloatingBaseDynamics;
using sim::Engine;
using sim::PhysicsEngine;
using sim::WorldSettings;

namespace {

WorldSettings on(Engine e, WorldSettings s = {}) {
  s.engine = e;
  return s;
}

/// Free space: no gravity, no ground, no damping, no limits (random states may lie outside the limits).
WorldSettings freeSpace(Engine e) {
  WorldSettings s;
  s.engine = e;
  s.gravity = 0.0;
  s.ground = false;
  s.joint_damping = false;
  s.joint_limits = false;
  return s;
}

/// Gravity and damping, no ground and no limits: the unconstrained dynamics.
WorldSettings gravityOnly(Engine e) {
  WorldSettings s = on(e);
  s.ground = false;
  s.joint_limits = false;
  return s;
}

class EachEngine : public ::testing::TestWithParam<Engine> {};

std::string engineParamName(const ::testing::TestParamInfo<Engine>& info) {
  return sim::engineName(info.param);
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Engines, EachEngine, ::testing::Values(Engine::Bullet, Engine::Mujoco), engineParamName);

TEST_P(EachEngine, BodyPosesAndStateRoundTripMatchOurKinematics) {
  const model::RobotModel& m = test::defaultRobot();
  const auto engine = sim::makePhysicsEngine(m, freeSpace(GetParam()));
  EXPECT_EQ(engine->kind(), GetParam());
  FloatingBaseDynamics dyn(m);
  std::mt19937 rng(7);
  Configuration q_out;
  Velocity nu_out;
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    engine->setState(q, nu);
    engine->getState(q_out, nu_out);
    EXPECT_LT((q_out.p_WB - q.p_WB).norm(), 1e-12);
    EXPECT_LT((q_out.R_WB - q.R_WB).norm(), 1e-12);
    EXPECT_LT((q_out.s - q.s).norm(), 1e-12);
    EXPECT_LT((nu_out - nu).norm(), 1e-12);
    dyn.setConfiguration(q);
    for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
      EXPECT_LT((engine->bodyPose(b).p - dyn.bodyPose(b).p).norm(), 1e-12) << m.bodies[b].name;
      EXPECT_LT((engine->bodyPose(b).R - dyn.bodyPose(b).R).norm(), 1e-12) << m.bodies[b].name;
    }
  }
}

TEST_P(EachEngine, MassMatrixEqualsCompositeRigidBody) {
  std::vector<const model::RobotModel*> robots{&test::defaultRobot()};
  if (const model::RobotModel* real = test::realRobot()) robots.push_back(real);
  for (const model::RobotModel* m : robots) {
    const auto engine = sim::makePhysicsEngine(*m, freeSpace(GetParam()));
    FloatingBaseDynamics dyn(*m);
    std::mt19937 rng(11);
    double worst = 0.0;
    for (int trial = 0; trial < 6; ++trial) {
      const Configuration q = test::randomConfiguration(*m, rng);
      engine->setState(q, test::randomVelocity(*m, rng));  // ν must not matter
      const Eigen::MatrixXd M_engine = engine->massMatrixMixed();
      dyn.setConfiguration(q);
      const Eigen::MatrixXd& M = dyn.computeMassMatrix();
      ASSERT_EQ(M_engine.rows(), m->nv());
      const double rel = (M_engine - M).norm() / M.norm();
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 1e-6) << m->name << " trial " << trial;
      // the base-joint coupling is not negligible: a wrong angular-velocity frame would show
      EXPECT_GT(M.block(3, 6, 3, m->dofs()).norm(), 1e-3 * M.norm());
    }
    std::printf("[%s, %s] mass matrix: worst relative difference to ours %.2e\n", sim::engineName(GetParam()),
                m->name.c_str(), worst);
  }
}

TEST_P(EachEngine, AccelerationMatchesOurForwardDynamicsWithTorquesDampingAndFrameForce) {
  const model::RobotModel& m = test::defaultRobot();
  const WorldSettings s = gravityOnly(GetParam());
  const auto engine = sim::makePhysicsEngine(m, s);
  FloatingBaseDynamics dyn(m, s.gravity);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int frame = m.jets[0].frame;
  dynamics::Jacobian J(6, m.nv());
  Velocity nu_dot(m.nv());
  for (int trial = 0; trial < 5; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    Eigen::VectorXd tau(m.dofs());
    for (int i = 0; i < m.dofs(); ++i) tau[i] = 5.0 * u(rng);
    const Vec3 f(30.0 * u(rng), 30.0 * u(rng), 100.0);
    engine->setState(q, nu);
    engine->setJointTorques(tau);
    engine->addForceAtFrame(frame, f);
    engine->generalizedAcceleration(nu_dot);
    dyn.setConfiguration(q);  // M ν̇ = Sᵀτ − d∘ṡ + J_Fᵀ f − h
    const Eigen::MatrixXd M = dyn.computeMassMatrix();
    Eigen::VectorXd rhs = -dyn.computeBiasForces(nu);
    for (int i = 0; i < m.dofs(); ++i) rhs[6 + i] += tau[i] - m.joints[i].damping * nu[6 + i];
    dyn.frameJacobian(frame, J);
    rhs += J.topRows<3>().transpose() * f;
    const Eigen::VectorXd ref = M.ldlt().solve(rhs);
    EXPECT_LT((nu_dot - ref).norm(), 1e-6 * ref.norm()) << "trial " << trial;
    EXPECT_GT(ref.norm(), 1.0);
  }
}

// Newton–Euler: whatever the joints do, the centroidal momentum changes at the external wrench about the CoM,
// ḣ_G = (Σ f_k − m g e3, Σ (p_k − p_G) × f_k), with ḣ_G = J_CMM ν̇ + J̇_CMM ν from each engine's ν̇.
TEST_P(EachEngine, MomentumRateEqualsTheJetWrenchMinusTheWeight) {
  const model::RobotModel& m = test::defaultRobot();
  const WorldSettings s = gravityOnly(GetParam());
  const auto engine = sim::makePhysicsEngine(m, s);
  FloatingBaseDynamics dyn(m, s.gravity);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Velocity nu_dot(m.nv());
  for (int trial = 0; trial < 5; ++trial) {
    const Configuration q = test::randomConfiguration(m, rng);
    const Velocity nu = test::randomVelocity(m, rng);
    Eigen::VectorXd tau(m.dofs());
    for (int i = 0; i < m.dofs(); ++i) tau[i] = 10.0 * u(rng);  // internal: must drop out
    engine->setState(q, nu);
    engine->setJointTorques(tau);
    dyn.setConfiguration(q);
    dyn.computeCentroidal();
    Vec6 wrench = Vec6::Zero();
    wrench[2] = -m.totalMass() * s.gravity;
    for (const model::Jet& jet : m.jets) {
      const Vec3 f(20.0 * u(rng), 20.0 * u(rng), 60.0 + 40.0 * u(rng));
      engine->addForceAtFrame(jet.frame, f);
      wrench.head<3>() += f;
      wrench.tail<3>() += (dyn.framePose(jet.frame).p - dyn.com()).cross(f);
    }
    engine->generalizedAcceleration(nu_dot);
    const Vec6 h_dot = dyn.centroidalMomentumMatrix() * nu_dot + dyn.centroidalMomentumBias(nu);
    EXPECT_LT((h_dot - wrench).norm(), 1e-6 * wrench.norm()) << "trial " << trial;
  }
}

// Free fall from rest: no joint moves, and the base follows semi-implicit Euler's z_n = z_0 − g dt² n(n+1)/2 on
// both engines (the plant's leapfrog start turns this into ½ g t², tests/sim/test_plant.cpp).
TEST_P(EachEngine, FreeFallMovesNoJointAndFollowsTheIntegrator) {
  const model::RobotModel& m = test::defaultRobot();
  WorldSettings s = on(GetParam());
  s.ground = false;
  const auto engine = sim::makePhysicsEngine(m, s);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  q.p_WB.z() = 2.0;
  engine->setState(q, Velocity::Zero(m.nv()));
  const int n = 500;
  for (int k = 0; k < n; ++k) engine->step();
  Configuration q1;
  Velocity nu1;
  engine->getState(q1, nu1);
  const double dt = s.dt, z_ref = 2.0 - s.gravity * dt * dt * n * (n + 1) / 2.0;
  EXPECT_NEAR(q1.p_WB.z(), z_ref, 1e-9);
  EXPECT_NEAR(nu1[2], -s.gravity * dt * n, 1e-9);
  EXPECT_LT((q1.s - q.s).norm(), 1e-9);
  EXPECT_LT(nu1.tail(m.dofs()).norm(), 1e-9);
  EXPECT_LT((q1.R_WB - q.R_WB).norm(), 1e-9);
}

// Semi-implicit Euler moves the base's integrated point C with its new velocity: X_end·C − X_start·C =
// dt (v_B + ω × R_WB C) at the step's end, to round-off; any other base point misses by dt |ω × R (C' − C)|.
TEST_P(EachEngine, TheIntegratedBasePointMovesWithItsEndOfStepVelocity) {
  const model::RobotModel& m = test::defaultRobot();
  const auto engine = sim::makePhysicsEngine(m, freeSpace(GetParam()));
  const Vec3 C = engine->integratedBasePoint();
  std::mt19937 rng(29);
  Configuration q0, q1;
  Velocity nu1;
  for (int trial = 0; trial < 5; ++trial) {
    q0 = test::randomConfiguration(m, rng);
    engine->setState(q0, 3.0 * test::randomVelocity(m, rng));  // |ω| of a few rad/s: the other point misses by ~1e-7
    engine->step();
    engine->getState(q1, nu1);
    const Vec3 moved = (q1.R_WB * C + q1.p_WB) - (q0.R_WB * C + q0.p_WB);
    const Vec3 predicted = engine->settings().dt * (nu1.head<3>() + nu1.segment<3>(3).cross(q1.R_WB * C));
    EXPECT_LT((moved - predicted).norm(), 1e-12) << "trial " << trial;
    // the other engine's point would not do: the check tells them apart
    const Vec3 other = C.isZero() ? m.bodies[0].inertia.com : Vec3::Zero();
    const Vec3 moved_other = (q1.R_WB * other + q1.p_WB) - (q0.R_WB * other + q0.p_WB);
    const Vec3 predicted_other = engine->settings().dt * (nu1.head<3>() + nu1.segment<3>(3).cross(q1.R_WB * other));
    EXPECT_GT((moved_other - predicted_other).norm(), 1e-8) << "trial " << trial;
  }
}

namespace {

struct Standing {
  double dz_max = 0.0, vz_max = 0.0, tilt_max_deg = 0.0;  // over the settled second
  Vec3 force_mean = Vec3::Zero();                         // on the soles
  Vec3 moment_G_mean = Vec3::Zero();                      // of the sole forces about the CoM
  bool colliders_match = true, both_soles_always = true;
  double z_mean = 0.0, z_stand = 0.0;
  bool touched_down = false, other_contact = false;
};

/// The default robot, posture held by a joint PD, dropped from 5 cm with the soles level: 1 s to settle, then
/// 1 s observed.
Standing dropOnSoles(Engine e) {
  const model::RobotModel& m = test::defaultRobot();
  const auto engine = sim::makePhysicsEngine(m, on(e));
  FloatingBaseDynamics dyn(m);
  const Eigen::VectorXd s_ref = test::initialPosture(m);
  Configuration q = Configuration::zero(m.dofs());
  q.s = s_ref;
  dyn.setConfiguration(q);
  double z_min = 1e9;
  std::vector<int> soles;
  Standing r;
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
    if (engine->hasColliders(b) != !m.bodies[b].collisions.empty()) r.colliders_match = false;
    if (m.bodies[b].collisions.empty()) continue;
    soles.push_back(b);
    for (const model::Geometry& g : m.bodies[b].collisions)
      for (int c = 0; c < 8; ++c) {
        const Vec3 corner(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
        z_min = std::min(z_min, (dyn.bodyPose(b) * g.X_BG).act(corner.cwiseProduct(g.box_size)).z());
      }
  }
  r.z_stand = -z_min;
  q.p_WB.z() = r.z_stand + 0.05;
  engine->setState(q, Velocity::Zero(m.nv()));
  Velocity nu;
  int samples = 0;
  for (int k = 0; k < 2000; ++k) {
    engine->getState(q, nu);
    engine->setJointTorques(1000.0 * (s_ref - q.s) - 5.0 * nu.tail(m.dofs()));
    engine->step();
    if (k == 300) r.touched_down = engine->contact(soles[0]).points > 0 && engine->contact(soles[1]).points > 0;
    if (k < 1000) continue;
    engine->getState(q, nu);
    r.dz_max = std::max(r.dz_max, std::abs(q.p_WB.z() - r.z_stand));
    r.vz_max = std::max(r.vz_max, std::abs(nu[2]));
    r.tilt_max_deg = std::max(r.tilt_max_deg, std::acos(std::min(1.0, q.R_WB(2, 2))) * 180.0 / M_PI);
    r.z_mean += q.p_WB.z();
    dyn.setConfiguration(q);
    if (engine->contact(soles[0]).points == 0 || engine->contact(soles[1]).points == 0) r.both_soles_always = false;
    for (int b : soles) {
      const sim::BodyContact& c = engine->contact(b);
      r.force_mean += c.force_W;
      r.moment_G_mean += c.torque_W + (dyn.bodyPose(b).p - dyn.com()).cross(c.force_W);  // moved to G
    }
    for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b)
      if (std::find(soles.begin(), soles.end(), b) == soles.end() && engine->contact(b).points > 0)
        r.other_contact = true;
    ++samples;
  }
  r.force_mean /= samples;
  r.moment_G_mean /= samples;
  r.z_mean /= samples;
  return r;
}

}  // namespace

TEST(CrossEngine, DropOntoTheGroundComesToRestOnTheSolesOnBoth) {
  const double mg = test::defaultRobot().totalMass() * 9.81;
  const Standing b = dropOnSoles(Engine::Bullet), j = dropOnSoles(Engine::Mujoco);
  for (const auto& [name, r] : {std::pair{"bullet", b}, std::pair{"mujoco", j}}) {
    SCOPED_TRACE(name);
    std::printf(
        "[%s] standing 1..2 s: base %.2f mm from the rigid-contact height, max |v_z| %.1e m/s, tilt %.2f deg, sole "
        "force (%.2f, %.2f, %.2f) N vs m g %.2f N, its moment about G %.3f N m\n",
        name, 1e3 * (r.z_mean - r.z_stand), r.vz_max, r.tilt_max_deg, r.force_mean.x(), r.force_mean.y(),
        r.force_mean.z(), mg, r.moment_G_mean.norm());
    EXPECT_TRUE(r.colliders_match);
    EXPECT_TRUE(r.touched_down);
    EXPECT_TRUE(r.both_soles_always);
    EXPECT_FALSE(r.other_contact);
    EXPECT_LT(r.dz_max, 0.005);
    EXPECT_LT(r.vz_max, 0.02);
    EXPECT_LT(r.tilt_max_deg, 3.0);
    EXPECT_NEAR(r.force_mean.z(), mg, 0.01 * mg);
    EXPECT_LT(r.force_mean.head<2>().norm(), 0.01 * mg);
    EXPECT_LT(r.moment_G_mean.norm(), 0.02 * mg * 0.1);  // through the CoM: torque signs and lever arms
  }
  // MuJoCo's soft contact lets the soles sink where Bullet's impulses do not (docs/decisions/028-second-engine.md)
  std::printf("resting height, mujoco − bullet: %.2f mm\n", 1e3 * (j.z_mean - b.z_mean));
  EXPECT_LT(std::abs(j.z_mean - b.z_mean), 0.003);
}

// The same open-loop flight on both engines: jet forces near hover with an asymmetry, joint torques of a PD
// towards a moving reference, limits off (they are soft on MuJoCo), 0.5 s in the air.
TEST(CrossEngine, TheSameOpenLoopFlightAgrees) {
  const model::RobotModel& m = test::defaultRobot();
  auto fly = [&](Engine e) {
    WorldSettings s = on(e);
    s.ground = false;
    s.joint_limits = false;
    const auto engine = sim::makePhysicsEngine(m, s);
    Configuration q = Configuration::zero(m.dofs());
    q.s = test::initialPosture(m);
    q.p_WB.z() = 1.0;
    engine->setState(q, Velocity::Zero(m.nv()));
    const Eigen::VectorXd s0 = q.s;
    Velocity nu;
    const double share = m.totalMass() * s.gravity / static_cast<double>(m.jets.size());
    for (int k = 0; k < 500; ++k) {
      const double t = k * s.dt;
      engine->getState(q, nu);
      const Eigen::VectorXd s_ref = s0 + Eigen::VectorXd::Constant(m.dofs(), 0.2 * std::sin(4.0 * t));
      engine->setJointTorques(200.0 * (s_ref - q.s) - 2.0 * nu.tail(m.dofs()));
      for (std::size_t i = 0; i < m.jets.size(); ++i) {
        const SE3& X = engine->bodyPose(m.frames[static_cast<std::size_t>(m.jets[i].frame)].body);
        const Vec3 up = X.R.col(2);  // along the jet body's z: turns with the robot
        engine->addForceAtFrame(m.jets[i].frame, share * (1.0 + 0.05 * static_cast<double>(i)) * up);
      }
      engine->step();
    }
    engine->getState(q, nu);
    return std::pair{q, nu};
  };
  const auto [qb, nub] = fly(Engine::Bullet);
  const auto [qj, nuj] = fly(Engine::Mujoco);
  const double dp = (qj.p_WB - qb.p_WB).norm(), dR = (qj.R_WB - qb.R_WB).norm(),
               ds = (qj.s - qb.s).cwiseAbs().maxCoeff();
  const double moved = (qb.p_WB - Vec3(0, 0, 1)).norm();
  std::printf(
      "0.5 s open loop: base moved %.3f m; mujoco − bullet: base %.2e m, attitude %.2e, joints %.2e rad (max), base "
      "velocity %.2e m/s\n",
      moved, dp, dR, ds, (nuj.head<3>() - nub.head<3>()).norm());
  EXPECT_GT(moved, 0.01);  // the flight is not trivial
  // the engines differ only in how damping enters the step (implicit on MuJoCo) and in round-off
  EXPECT_LT(dp, 1e-3 * moved);
  EXPECT_LT(dR, 1e-3);
  EXPECT_LT(ds, 1e-3);
}

TEST(Mujoco, ModelXmlCarriesTheTreeTheLimitsAndTheSoles) {
  const model::RobotModel& m = test::defaultRobot();
  const std::string xml = sim::mujocoXml(m, WorldSettings{});
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = xml.find(what); p != std::string::npos; p = xml.find(what, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<freejoint"), 1u);
  EXPECT_EQ(count("type=\"hinge\""), static_cast<std::size_t>(m.dofs()));
  EXPECT_EQ(count("<body "), m.bodies.size());
  std::size_t limited = 0, boxes = 0;
  for (const model::Joint& j : m.joints) limited += std::isfinite(j.lower) && j.lower > -1e299;
  for (const model::Body& b : m.bodies) boxes += b.collisions.size();
  EXPECT_EQ(count("limited=\"true\""), limited);
  EXPECT_EQ(count("type=\"box\""), boxes);
  EXPECT_EQ(count("type=\"plane\""), 1u);
  WorldSettings no_ground;
  no_ground.ground = false;
  EXPECT_EQ(sim::mujocoXml(m, no_ground).find("type=\"plane\""), std::string::npos);
}

TEST(Mujoco, BadSettingsAndInputsAreNamedErrors) {
  const model::RobotModel& m = test::defaultRobot();
  WorldSettings s = on(Engine::Mujoco);
  s.dt = -1.0;
  EXPECT_THROW(sim::MujocoRobot(m, s), InputError);
  sim::MujocoRobot robot(m);
  EXPECT_THROW(robot.setJointTorques(Eigen::VectorXd::Zero(3)), InputError);
  EXPECT_THROW(robot.addForceAtFrame(-1, Vec3::Zero()), InputError);
  EXPECT_THROW(robot.bodyPose(static_cast<int>(m.bodies.size())), InputError);
  Configuration q = Configuration::zero(m.dofs());
  q.p_WB.x() = std::nan("");
  try {
    robot.setState(q, Velocity::Zero(m.nv()));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("MujocoRobot::setState"), std::string::npos) << e.what();
  }
}

TEST(Mujoco, StepsAllocateNothing) {
  const model::RobotModel& m = test::defaultRobot();
  sim::MujocoRobot robot(m);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  q.p_WB.z() = 0.7;
  robot.setState(q, Velocity::Zero(m.nv()));
  Velocity nu(m.nv()), nu_dot(m.nv());
  Eigen::VectorXd tau(m.dofs());
  const Eigen::VectorXd s_ref = q.s;
  for (int k = 0; k < 50; ++k) robot.step();
  const long before = test::heapAllocations();
  for (int k = 0; k < 300; ++k) {  // falls onto the ground inside the window: contacts too
    robot.getState(q, nu);
    tau = 100.0 * (s_ref - q.s) - 2.0 * nu.tail(m.dofs());
    robot.setJointTorques(tau);
    robot.addForceAtFrame(m.jets[0].frame, Vec3(0.0, 0.0, 10.0));
    robot.generalizedAcceleration(nu_dot);
    robot.step();
  }
  robot.setState(q, nu);
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_GT(robot.contactCount(), 0);
}

// A step MuJoCo cannot take (here a finite force too large for its arithmetic: non-finite accelerations, after
// which MuJoCo resets its whole state) throws PhysicsError every time, leaves the state as it was before the step,
// and writes no log file; the next sound step goes on from there.
TEST(Mujoco, ADivergedStepIsUndoneAndThrowsEveryTime) {
  const model::RobotModel& m = test::defaultRobot();
  const std::filesystem::path log = std::filesystem::current_path() / "MUJOCO_LOG.TXT";
  const bool log_before = std::filesystem::exists(log);
  sim::MujocoRobot robot(m);
  Configuration q = Configuration::zero(m.dofs()), q_after;
  q.s = test::initialPosture(m);
  q.p_WB.z() = 3.0;
  robot.setState(q, Velocity::Zero(m.nv()));
  robot.step();
  Velocity nu, nu_after;
  robot.getState(q, nu);
  for (int attempt = 0; attempt < 3; ++attempt) {
    robot.addForceAtFrame(m.jets[0].frame, Vec3(0.0, 0.0, 1e300));
    EXPECT_THROW(robot.step(), sim::PhysicsError) << "attempt " << attempt;
    robot.getState(q_after, nu_after);
    EXPECT_EQ(q_after.p_WB, q.p_WB) << "attempt " << attempt;  // not MuJoCo's reset pose at the origin
    EXPECT_EQ(q_after.s, q.s);
    EXPECT_EQ(nu_after, nu);
    EXPECT_EQ(robot.bodyPose(0).p, q.p_WB);
  }
  EXPECT_NO_THROW(robot.step());
  robot.getState(q_after, nu_after);
  EXPECT_LT(q_after.p_WB.z(), q.p_WB.z());  // falling again from where it was
  EXPECT_GT(q_after.p_WB.z(), 2.9);
  EXPECT_EQ(std::filesystem::exists(log), log_before);
}
