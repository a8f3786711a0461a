// The plant against the laws of motion: free fall, momentum conservation, momentum rate under thrust,
// standing on the ground; determinism; faults through the whole plant.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/sim/bullet_robot.hpp"
#include "jetsim/sim/plant.hpp"
#include "servoed_plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

sim::PlantSettings airSettings(double gravity, sim::Engine engine = sim::Engine::Bullet) {
  sim::PlantSettings s;
  s.world.engine = engine;
  s.world.gravity = gravity;
  s.world.ground = false;
  return s;
}

Configuration hoverPosture(const model::RobotModel& m, double z) {
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  q.p_WB = Vec3(0, 0, z);
  return q;
}

/// Configuration halfway between two consecutive physics states. The plant integrates with leapfrog
/// (velocities live at half steps), so momentum J(q)ν is consistent when J is taken at the half step.
Configuration midpoint(const Configuration& a, const Configuration& b) {
  Configuration q = a;
  q.p_WB = 0.5 * (a.p_WB + b.p_WB);
  q.R_WB = expSO3(0.5 * logSO3(b.R_WB * a.R_WB.transpose())) * a.R_WB;
  q.s = 0.5 * (a.s + b.s);
  return q;
}

/// The plant's ν read after a step (q_end) holds the engine's half-step velocity, with v_B taken from the
/// velocity of the point C the engine integrates (Bullet: the base CoM, MuJoCo: the base origin) with the END
/// orientation: v_B = v_C − ω × R_end c_0. At the half step (q_mid) the base origin velocity is v_C − ω × R_mid c_0.
Velocity midpointVelocity(const Vec3& c0, const Velocity& nu, const Configuration& q_end, const Configuration& q_mid) {
  Velocity v = nu;
  v.segment<3>(0) += nu.segment<3>(3).cross((q_end.R_WB - q_mid.R_WB) * c0);
  return v;
}

/// Lowest point of the robot's collision boxes and spheres at configuration q (world z).
double lowestCollisionZ(const model::RobotModel& m, const Configuration& q) {
  dynamics::FloatingBaseDynamics dyn(m);
  dyn.setConfiguration(q);
  double z_min = 1e300;
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b)
    for (const model::Geometry& g : m.bodies[b].collisions) {
      const SE3 X = dyn.bodyPose(b) * g.X_BG;
      if (g.type == model::Geometry::Type::Sphere) z_min = std::min(z_min, X.p.z() - g.radius);
      if (g.type != model::Geometry::Type::Box) continue;
      for (int c = 0; c < 8; ++c) {
        const Vec3 corner(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
        z_min = std::min(z_min, X.act(corner.cwiseProduct(g.box_size)).z());
      }
    }
  return z_min;
}

signals::ActuatorCommand zeroCommand(const model::RobotModel& m) {
  return signals::ActuatorCommand(m.dofs(), static_cast<int>(m.jets.size()));
}

struct Drift {
  double linear = 0, angular = 0, joint_travel = 0, L0_lin = 0, L0_ang = 0;
  Configuration q_end;
};

/// 5 s without gravity or thrust, joints driven by sinusoidal velocity commands through the servo (at
/// 1 kHz whatever the physics step): worst relative drift of the centroidal momentum (our dynamics, from
/// the plant's state, leapfrog-consistent) for a physics step dt, with or without the projection.
Drift momentumDrift(double dt, bool projection, sim::Engine engine = sim::Engine::Bullet) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s = airSettings(0.0, engine);
  s.world.dt = dt;
  control::JointServoSettings servo;
  servo.period_s = 1e-3;
  s.momentum_projection = projection;
  test::ServoedPlant plant(m, s, servo);
  std::mt19937 rng(51);
  const Velocity nu0 = test::randomVelocity(m, rng) * 0.5;
  const Configuration q0 = hoverPosture(m, 0.0);
  plant.reset(q0, nu0, Eigen::VectorXd::Zero(4));
  dynamics::FloatingBaseDynamics dyn(m);
  Configuration q, q_prev;
  Velocity nu;
  plant.state(q_prev, nu);
  auto stepAndMeasure = [&] {  // after a step: ν_{n+½} with J at q_{n+½}
    plant.step();
    plant.state(q, nu);
    const Configuration q_mid = midpoint(q_prev, q);
    dyn.setConfiguration(q_mid);
    q_prev = q;
    dyn.computeCentroidal();
    return Vec6(dyn.centroidalMomentumMatrix() * midpointVelocity(plant.engine().integratedBasePoint(), nu, q, q_mid));
  };
  const Vec6 L0 = stepAndMeasure();
  Drift d;
  d.L0_lin = L0.head<3>().norm();
  d.L0_ang = L0.tail<3>().norm();
  signals::ActuatorCommand cmd = zeroCommand(m);
  const int steps = static_cast<int>(std::lround(5.0 / dt));
  const int per_command = static_cast<int>(std::lround(1e-3 / dt));
  for (int k = 0; k < steps; ++k) {
    if (k % per_command == 0) {
      for (int j = 0; j < m.dofs(); ++j) cmd.joint_velocity[j] = 0.6 * std::sin(2.0 * plant.time() + 0.7 * j);
      plant.apply(cmd);
    }
    const Vec6 L = stepAndMeasure();
    d.linear = std::max(d.linear, (L - L0).head<3>().norm() / d.L0_lin);
    d.angular = std::max(d.angular, (L - L0).tail<3>().norm() / d.L0_ang);
    d.joint_travel = std::max(d.joint_travel, (q.s - q0.s).cwiseAbs().maxCoeff());
  }
  d.q_end = q;
  return d;
}

TEST(Plant, MomentumConservedWithoutGravityAndThrust) {
  // Internal joint torques cannot change the momentum. Bullet alone drifts (first order in dt); the
  // plant's momentum projection (plant.hpp) removes that drift.
  const Drift projected = momentumDrift(1e-3, true);
  ASSERT_GT(projected.L0_lin, 1.0);
  ASSERT_GT(projected.L0_ang, 0.1);
  EXPECT_GT(projected.joint_travel, 0.2);  // the joints really moved
  EXPECT_LT(projected.linear, 1e-6);
  EXPECT_LT(projected.angular, 1e-6);
  // without the projection, the same run shows Bullet's first-order drift
  const Drift coarse = momentumDrift(1e-3, false), fine = momentumDrift(2.5e-4, false);
  EXPECT_GT(coarse.linear, 1e-5);
  EXPECT_GT(coarse.angular, 1e-4);
  EXPECT_GT(std::log2(coarse.linear / fine.linear) / 2.0, 0.8);
  EXPECT_GT(std::log2(coarse.angular / fine.angular) / 2.0, 0.8);
  RecordProperty("projected_linear_drift_1ms", std::to_string(projected.linear));
  RecordProperty("projected_angular_drift_1ms", std::to_string(projected.angular));
  RecordProperty("bullet_linear_drift_1ms", std::to_string(coarse.linear));
  RecordProperty("bullet_angular_drift_1ms", std::to_string(coarse.angular));
  std::printf(
      "momentum drift over 5 s: projected %.2e / %.2e, Bullet alone %.2e / %.2e (1 ms), "
      "%.2e / %.2e (0.25 ms) [linear / angular]\n",
      projected.linear, projected.angular, coarse.linear, coarse.angular, fine.linear, fine.angular);
}

TEST(Plant, MomentumProjectionKeepsTheTrajectoryAccurate) {
  // The projection must not buy conservation with a wrong motion. Reference: Bullet alone at dt = 1/16 ms
  // (its first-order error 16 times smaller than at 1 ms). With the projection, the base pose after 5 s
  // converges to it at first order as dt shrinks (the motion is the same physics), and at 1 ms it is
  // within twice the error Bullet alone makes at 1 ms.
  const model::RobotModel& m = test::defaultRobot();
  const Drift reference = momentumDrift(1e-3 / 16.0, false);
  const Drift plain = momentumDrift(1e-3, false);
  auto poseError = [&](const Configuration& q) {
    return (q.p_WB - reference.q_end.p_WB).norm() + logSO3(q.R_WB * reference.q_end.R_WB.transpose()).norm() * 0.5;
  };
  double e[3];
  const double dts[3] = {1e-3, 0.5e-3, 0.25e-3};
  for (int i = 0; i < 3; ++i) e[i] = poseError(momentumDrift(dts[i], true).q_end);
  const double e_plain = poseError(plain.q_end);
  std::printf(
      "base pose error after 5 s vs dt = 1/16 ms (m + 0.5 m x rad): projected %.2e (1 ms), %.2e (0.5 ms), "
      "%.2e (0.25 ms); Bullet alone %.2e (1 ms)\n",
      e[0], e[1], e[2], e_plain);
  EXPECT_GT((reference.q_end.p_WB - hoverPosture(m, 0.0).p_WB).norm(), 0.5);  // the base really travelled
  EXPECT_LT(e[0], 2.0 * e_plain);
  EXPECT_GT(std::log2(e[0] / e[1]), 0.7);  // first order (the reference's own error is 1/16 of e[0]'s)
  EXPECT_GT(std::log2(e[1] / e[2]), 0.5);
}

struct RateErrors {
  double rms = 0, rms_linear = 0, final_rate = 0;
};

/// 5 s of random thrust commands in the air: RMS of (momentum rate from the states − (A T − m g e3)),
/// relative to the wrench, with or without the momentum projection.
RateErrors momentumRateErrors(bool projection, sim::Engine engine = sim::Engine::Bullet) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings settings = airSettings(9.81, engine);
  settings.momentum_projection = projection;
  test::ServoedPlant plant(m, settings);
  plant.reset(hoverPosture(m, 50.0), Velocity::Zero(m.nv()), 1.3 * Eigen::Vector4d(102.9, 102.4, 125.5, 125.2));
  dynamics::FloatingBaseDynamics dyn(m);
  std::mt19937 rng(52);
  std::uniform_real_distribution<double> common(-60.0, 60.0), differential(-8.0, 8.0);
  // moment-balanced hover split at this posture (controller-spec §1.4) scaled up for a net climb, so that
  // the random commands push and turn the robot without spinning it up (the error of a first-order
  // integrator grows with the spin rate times dt)
  const Eigen::Vector4d T_ref = 1.3 * Eigen::Vector4d(102.9, 102.4, 125.5, 125.2);
  signals::ActuatorCommand cmd = zeroCommand(m);
  Configuration q, q_start, q_prev;
  Velocity nu;
  plant.state(q_prev, nu);
  bool have_prev = false;
  Vec6 L_prev = Vec6::Zero();
  double sq_err = 0, sq_ref = 0, sq_err_lin = 0, sq_ref_lin = 0;
  const double dt = plant.settings().world.dt;
  for (int k = 0; k < 5000; ++k) {
    if (k % 10 == 0) {
      const double c = common(rng);
      for (int i = 0; i < 4; ++i)
        cmd.thrust_rate_Nps[i] = c + differential(rng) + 5.0 * (T_ref[i] - plant.truth().thrust_N[i]);
      // the legs move (the CoM and inertia change); arms and torso carry the jets and stay put
      for (int j = 11; j < m.dofs(); ++j) cmd.joint_velocity[j] = 0.2 * std::sin(0.002 * k + j);
      plant.apply(cmd);
    }
    // wrench acting during this step: thrusts after the turbines integrate, at the state of the step start
    plant.state(q_start, nu);
    plant.step();
    const Eigen::VectorXd& T = plant.truth().thrust_N;
    dyn.update(q_start, T);
    Vec6 wrench = dyn.jetMap() * T;
    wrench[2] -= dyn.totalMass() * 9.81;
    plant.state(q, nu);
    const Configuration q_mid = midpoint(q_start, q);
    dyn.setConfiguration(q_mid);
    dyn.computeCentroidal();
    const Vec6 L = dyn.centroidalMomentumMatrix() *
                   midpointVelocity(plant.engine().integratedBasePoint(), nu, q, q_mid);  // L_{n+½}
    const Vec6 L_dot = (L - L_prev) / dt;  // rate at t_n, the step's start
    L_prev = L;
    if (!have_prev) {
      have_prev = true;
      continue;
    }
    sq_err += (L_dot - wrench).squaredNorm();
    sq_ref += wrench.squaredNorm();
    sq_err_lin += (L_dot - wrench).head<3>().squaredNorm();
    sq_ref_lin += wrench.head<3>().squaredNorm();
  }
  EXPECT_GT(sq_ref, 1.0);
  plant.state(q, nu);
  return {std::sqrt(sq_err / sq_ref), std::sqrt(sq_err_lin / sq_ref_lin), nu.segment<3>(3).norm()};
}

TEST(Plant, MomentumRateIsJetWrenchMinusWeight) {
  // Bullet alone: the 1 % RMS. With the projection the rate is imposed from the jet wrench the
  // plant computes (its lever arms at the jet frames): checked against the test's own A(q)T much tighter,
  // so that a wrong lever arm or a wrench taken at the wrong time would show.
  const RateErrors plain = momentumRateErrors(false), projected = momentumRateErrors(true);
  std::printf(
      "momentum rate vs A T - m g e3, RMS relative: Bullet alone %.2e (linear %.2e), projected %.2e "
      "(linear %.2e)\n",
      plain.rms, plain.rms_linear, projected.rms, projected.rms_linear);
  for (const RateErrors* e : {&plain, &projected}) EXPECT_GT(e->final_rate, 0.2);  // the thrusts turned it
  EXPECT_LT(plain.rms, 1e-4);         // the issue asks 1 %; measured 1.5e-6
  EXPECT_LT(plain.rms_linear, 1e-4);  // m·a_G = total force
  EXPECT_LT(projected.rms, 3e-7);     // measured 2.9e-8
  EXPECT_LT(projected.rms_linear, 1e-8);
  RecordProperty("rms_relative_error", std::to_string(plain.rms));
  RecordProperty("rms_relative_error_projected", std::to_string(projected.rms));
}

// The plant's physics checks on each engine behind it (docs/architecture.md "Physics engines"): the momentum
// projection conserves the momentum and imposes the jet wrench on MuJoCo as on Bullet.
class PlantOnEachEngine : public ::testing::TestWithParam<sim::Engine> {};
INSTANTIATE_TEST_SUITE_P(Engines, PlantOnEachEngine, ::testing::Values(sim::Engine::Bullet, sim::Engine::Mujoco),
                         [](const ::testing::TestParamInfo<sim::Engine>& i) { return sim::engineName(i.param); });

TEST_P(PlantOnEachEngine, FreeFallFollowsHalfGTSquared) {
  const model::RobotModel& m = test::defaultRobot();
  test::ServoedPlant plant(m, airSettings(9.81, GetParam()));
  const Configuration q0 = hoverPosture(m, 10.0);
  plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
  plant.apply(zeroCommand(m));
  dynamics::FloatingBaseDynamics dyn(m);
  dyn.setConfiguration(q0);
  const Vec3 com0 = dyn.com();
  plant.step(1000);
  Configuration q;
  Velocity nu;
  plant.state(q, nu);
  dyn.setConfiguration(q);
  EXPECT_NEAR(plant.time(), 1.0, 1e-12);
  EXPECT_NEAR(dyn.com().z() - com0.z(), -0.5 * 9.81 * plant.time() * plant.time(), 1e-4);
  EXPECT_LT((dyn.com() - com0).head<2>().norm(), 1e-6);
  EXPECT_LT((q.s - q0.s).norm(), 1e-3);  // the servo holds the posture in free fall
}

TEST_P(PlantOnEachEngine, MomentumConservedAndItsRateIsTheJetWrench) {
  const Drift projected = momentumDrift(1e-3, true, GetParam()), plain = momentumDrift(1e-3, false, GetParam());
  const RateErrors rate = momentumRateErrors(true, GetParam());
  std::printf("[%s] momentum drift over 5 s: projected %.2e / %.2e, engine alone %.2e / %.2e; rate RMS %.2e\n",
              sim::engineName(GetParam()), projected.linear, projected.angular, plain.linear, plain.angular, rate.rms);
  EXPECT_GT(projected.joint_travel, 0.2);
  EXPECT_GT(plain.angular, 1e-5);  // the engine alone drifts: the projection has work to do
  EXPECT_LT(projected.linear, 1e-6);
  EXPECT_LT(projected.angular, 1e-6);
  EXPECT_GT(rate.final_rate, 0.2);
  EXPECT_LT(rate.rms, 3e-7);
}

TEST(Plant, StandsOnTheGroundWithJetsOff) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s;  // ground on, gravity 9.81
  test::ServoedPlant plant(m, s);
  Configuration q0 = hoverPosture(m, 0.0);
  dynamics::FloatingBaseDynamics dyn(m);
  q0.p_WB.z() = -lowestCollisionZ(m, q0) + 0.002;  // feet 2 mm above the ground
  plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
  plant.apply(zeroCommand(m));
  plant.step(500);  // settle
  Configuration q;
  Velocity nu;
  plant.state(q, nu);
  dyn.setConfiguration(q);
  const Vec3 com_settled = dyn.com();
  signals::SensorReadings r;
  double max_tilt_deg = 0.0;
  for (int i = 0; i < 50; ++i) {
    plant.step(100);
    plant.state(q, nu);
    const Vec3 rpy = rpyFromRotation(q.R_WB);
    max_tilt_deg = std::max(max_tilt_deg, std::max(std::abs(rpy.x()), std::abs(rpy.y())) * 180.0 / M_PI);
  }
  plant.state(q, nu);
  dyn.setConfiguration(q);
  const double drift = (dyn.com() - com_settled).norm();
  RecordProperty("com_drift_m", std::to_string(drift));
  EXPECT_LT(drift, 0.01);
  EXPECT_LT(max_tilt_deg, 2.0);
  EXPECT_GT(dyn.com().z(), 0.5);  // standing, not fallen
  plant.sense(r);
  const double fz = r.wrench_feet_W[0][2] + r.wrench_feet_W[1][2];
  EXPECT_NEAR(fz, m.totalMass() * 9.81, 0.02 * m.totalMass() * 9.81);  // the feet carry the weight
  EXPECT_GT(r.wrench_feet_W[0][2], 50.0);
  EXPECT_GT(r.wrench_feet_W[1][2], 50.0);
}

/// Standing with the jets off, 2 mm drop, and the hip rolls commanded apart at `spread` rad/s each: the soles
/// cannot follow (the ground holds them), so the legs push them apart. Returns the worst contact-row value of
/// the measured feet wrenches after the first 0.5 s and the largest |f_y| of a foot; `balance` lets the
/// servo balance (ActuatorCommand::joint_balancing).
struct SpreadResult {
  double worst_row = -1e300, max_fy = 0.0, com_drop = 0.0;
  double max_wrench_mismatch = 0.0;  // |measured − chosen| of the feet forces one step after a balancing update
  int balanced_updates = 0;
};
/// Puts the robot 2 mm above the ground with the jets off and lets it settle on its soles for 0.3 s under a
/// zero command that lets the servo balance or not; returns that command.
signals::ActuatorCommand standOnTheSoles(test::ServoedPlant& plant, bool balance) {
  const model::RobotModel& m = plant.model();
  Configuration q0 = hoverPosture(m, 0.0);
  q0.p_WB.z() = -lowestCollisionZ(m, q0) + 0.002;
  plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
  signals::ActuatorCommand command = zeroCommand(m);
  command.joint_balancing = balance;
  plant.apply(command);
  plant.step(300);
  return command;
}

SpreadResult standWithSpreadHips(bool balance, double spread, int steps) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s;
  test::ServoedPlant plant(m, s);
  signals::ActuatorCommand command = standOnTheSoles(plant, balance);
  command.joint_velocity[*m.jointIndex("l_hip_roll")] = spread;
  command.joint_velocity[*m.jointIndex("r_hip_roll")] = spread;  // both roll "outwards" by the model's axes
  plant.apply(command);
  const signals::ContactWrenchConstraints rows(plant.servo().settings().contact);
  dynamics::FloatingBaseDynamics dyn(m);
  const int soles[2] = {*m.frameIndex("l_sole"), *m.frameIndex("r_sole")};
  SpreadResult out;
  Configuration q;
  Velocity nu;
  signals::SensorReadings r;
  plant.state(q, nu);
  dyn.setConfiguration(q);
  const double com_z0 = dyn.com().z();
  for (int k = 0; k < steps; ++k) {
    plant.step();
    plant.sense(r);
    if (plant.servo().balanced()) {
      ++out.balanced_updates;
      for (int i = 0; i < 2; ++i)
        out.max_wrench_mismatch =
            std::max(out.max_wrench_mismatch,
                     (r.wrench_feet_W[i].head<3>() - plant.servo().balancingWrench(i).head<3>()).norm());
    }
    if (k < 500) continue;
    plant.state(q, nu);
    dyn.setConfiguration(q);
    for (int i = 0; i < 2; ++i) {
      out.worst_row = std::max(out.worst_row, rows.worstViolation(dyn.framePose(soles[i]).R, r.wrench_feet_W[i]));
      out.max_fy = std::max(out.max_fy, std::abs(r.wrench_feet_W[i][1]));
    }
    out.com_drop = std::max(out.com_drop, com_z0 - dyn.com().z());
  }
  return out;
}

}  // namespace

// The balancing servo (joint_servo.hpp, spec §4.10 balancing version) picks the feet wrenches with the torques,
// inside the friction cone, torsional and CoP rows of each sole. Counter-case: the closed-form servo carries the
// measured wrenches, and legs commanded against the stance squeeze the ground far beyond the rows (the plant's
// ground, μ = 1, holds it).
TEST(Plant, BalancingServoKeepsTheGroundWrenchesInsideTheRows) {
  const int steps = 3000;  // 3 s
  const SpreadResult closed = standWithSpreadHips(false, 0.05, steps);
  const SpreadResult balanced = standWithSpreadHips(true, 0.05, steps);
  RecordProperty("closed_worst_row", std::to_string(closed.worst_row));
  RecordProperty("balanced_worst_row", std::to_string(balanced.worst_row));
  RecordProperty("balanced_wrench_mismatch_N", std::to_string(balanced.max_wrench_mismatch));
  EXPECT_EQ(closed.balanced_updates, 0);
  EXPECT_GT(closed.worst_row, 10.0);  // N: internal forces the rows forbid
  EXPECT_EQ(balanced.balanced_updates, steps);
  // every row holds on the measured wrenches to within the model's mismatch with the physics below (the chosen
  // wrench sits on an active row; measured: 0.8 N, against 29000 N for the closed form)
  EXPECT_LT(balanced.worst_row, 1.5);
  EXPECT_LT(balanced.max_fy, 0.2 * closed.max_fy);
  EXPECT_LT(balanced.com_drop, 0.02);  // still standing
  // Bullet's contact solver answers with about the wrenches our dynamics model chose (an independent check of
  // M, h and the sole Jacobians against the physics): within 1 % of the weight on every foot force (0.85 N)
  const double weight = test::defaultRobot().totalMass() * 9.81;
  EXPECT_LT(balanced.max_wrench_mismatch, 0.01 * weight);
}

TEST(Plant, BalancingServoDoesNotAllocate) {
  const model::RobotModel& m = test::defaultRobot();
  test::ServoedPlant plant(m, sim::PlantSettings{});
  const signals::ActuatorCommand command = standOnTheSoles(plant, true);
  ASSERT_TRUE(plant.servo().balanced());
  signals::SensorReadings r;
  plant.sense(r);
  const long before = test::heapAllocations();
  for (int k = 0; k < 200; ++k) {
    plant.apply(command);
    plant.step();
    plant.sense(r);
  }
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_TRUE(plant.servo().balanced());
  EXPECT_EQ(plant.servo().balancingFailures(), 0);
}

namespace {

/// Steps (1-based) after which the servo's torque command changed, over `steps` steps.
std::vector<int> torqueChangeSteps(test::ServoedPlant& plant, int steps) {
  std::vector<int> out;
  Eigen::VectorXd before = plant.jointTorques();
  for (int i = 1; i <= steps; ++i) {
    plant.step();
    if (plant.jointTorques() != before) out.push_back(i);
    before = plant.jointTorques();
  }
  return out;
}

TEST(Plant, ServoRunsAt100HzInTheAirAnd1kHzOnTheGround) {
  const model::RobotModel& m = test::defaultRobot();
  signals::ActuatorCommand cmd = zeroCommand(m);
  for (int j = 0; j < m.dofs(); ++j) cmd.joint_velocity[j] = 0.3 * std::sin(1.0 + j);  // keeps torques moving
  {  // in the air: the torque is held for 10 steps; the first step after reset updates
    test::ServoedPlant plant(m, airSettings(9.81));
    plant.reset(hoverPosture(m, 5.0), Velocity::Zero(m.nv()), Eigen::VectorXd::Constant(4, 110.0));
    plant.apply(cmd);
    const std::vector<int> changes = torqueChangeSteps(plant, 100);
    ASSERT_GE(changes.size(), 9u);  // the commands really move the torques
    for (int k : changes) EXPECT_EQ((k - 1) % 10, 0) << "torque changed after step " << k;
  }
  {  // standing on the ground: every step
    sim::PlantSettings s;
    test::ServoedPlant plant(m, s);
    Configuration q0 = hoverPosture(m, 0.0);
    q0.p_WB.z() = -lowestCollisionZ(m, q0) + 0.001;
    plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
    plant.apply(zeroCommand(m));
    plant.step(300);  // standing, feet in contact
    ASSERT_GE(plant.engine().contact(m.frames[*m.frameIndex("l_sole")].body).points, 1);
    plant.apply(cmd);
    const std::vector<int> changes = torqueChangeSteps(plant, 50);
    EXPECT_GE(changes.size(), 45u);
    int held_for_10 = 0;
    for (std::size_t i = 1; i < changes.size(); ++i) held_for_10 += changes[i] - changes[i - 1] >= 10;
    EXPECT_EQ(held_for_10, 0);
  }
}

/// Base pose, joint positions and both feet wrenches over a drop onto the ground with the joints moving.
std::vector<double> dropTrace(bool predict_motion, double residual_threshold, bool skip_far_collision = true,
                              double fall_m = 0.03, long* detections_skipped = nullptr) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s;
  s.world.predict_motion = predict_motion;
  s.world.solver_residual_threshold = residual_threshold;
  s.world.skip_far_collision = skip_far_collision;
  test::ServoedPlant plant(m, s);
  Configuration q0 = hoverPosture(m, 0.0);
  q0.p_WB.z() = -lowestCollisionZ(m, q0) + fall_m;
  plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
  signals::ActuatorCommand cmd = zeroCommand(m);
  for (int j = 0; j < m.dofs(); ++j) cmd.joint_velocity[j] = 0.2 * std::sin(2.0 + j);
  plant.apply(cmd);
  signals::SensorReadings r;
  std::vector<double> out;
  Configuration q;
  Velocity nu;
  for (int c = 0; c < 100; ++c) {
    plant.step(10);
    plant.state(q, nu);
    plant.sense(r);
    for (int i = 0; i < 3; ++i) out.push_back(q.p_WB[i]);
    for (int i = 0; i < m.dofs(); ++i) out.push_back(q.s[i]);
    for (int f = 0; f < 2; ++f)
      for (int i = 0; i < 6; ++i) out.push_back(r.wrench_feet_W[f][i]);
  }
  if (detections_skipped)
    *detections_skipped = dynamic_cast<sim::BulletRobot&>(plant.engine()).collisionDetectionsSkipped();
  return out;
}

TEST(Plant, SkippingBulletsMotionPredictionChangesNothing) {
  const auto with = dropTrace(true, 1e-16), without = dropTrace(false, 1e-16);
  ASSERT_EQ(with.size(), without.size());
  EXPECT_EQ(0, std::memcmp(with.data(), without.data(), with.size() * sizeof(double)));
  // the comparison can see a change: the solver's early stop moves the contact forces
  const auto full = dropTrace(false, 0.0);
  EXPECT_NE(0, std::memcmp(full.data(), without.data(), full.size() * sizeof(double)));
  double fz_max = 0.0;  // and the feet really landed (left foot f_z of each sample)
  const std::size_t n = static_cast<std::size_t>(test::defaultRobot().dofs()), stride = 3 + n + 12;
  for (std::size_t i = 3 + n + 2; i < without.size(); i += stride) fz_max = std::max(fz_max, without[i]);
  EXPECT_GT(fz_max, 100.0);
}

TEST(Plant, SkippingFarCollisionDetectionChangesNothing) {
  // a 0.5 m fall (about 0.32 s): the soles are more than 10 cm above the ground for most of it
  long skipped = 0, skipped_never = 0;
  const auto with = dropTrace(false, 1e-16, true, 0.5, &skipped);
  const auto without = dropTrace(false, 1e-16, false, 0.5, &skipped_never);
  EXPECT_EQ(skipped_never, 0);
  EXPECT_GT(skipped, 200);  // the skip happened: about 0.29 s of the fall is above the clearance
  EXPECT_LT(skipped, 400);  // and stopped before touchdown
  ASSERT_EQ(with.size(), without.size());
  EXPECT_EQ(0, std::memcmp(with.data(), without.data(), with.size() * sizeof(double)));
  double fz_max = 0.0;  // the feet really landed (left foot f_z of each sample)
  const std::size_t n = static_cast<std::size_t>(test::defaultRobot().dofs()), stride = 3 + n + 12;
  for (std::size_t i = 3 + n + 2; i < with.size(); i += stride) fz_max = std::max(fz_max, with[i]);
  EXPECT_GT(fz_max, 100.0);
}

TEST(Plant, CollisionDetectionIsSkippedOnlyFarFromTheGround) {
  const model::RobotModel& m = test::defaultRobot();
  test::ServoedPlant plant(m, sim::PlantSettings{});
  Configuration q0 = hoverPosture(m, 0.0);
  const double lowest = lowestCollisionZ(m, q0);
  // 5 cm above the ground: every step detects
  q0.p_WB.z() = -lowest + 0.05;
  plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
  const long before = dynamic_cast<sim::BulletRobot&>(plant.engine()).collisionDetectionsSkipped();
  plant.step(20);
  EXPECT_EQ(dynamic_cast<sim::BulletRobot&>(plant.engine()).collisionDetectionsSkipped(), before);
  // 2 m above: every step skips
  q0.p_WB.z() = -lowest + 2.0;
  plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
  plant.step(20);
  EXPECT_EQ(dynamic_cast<sim::BulletRobot&>(plant.engine()).collisionDetectionsSkipped(), before + 20);
}

std::vector<double> trace(std::uint64_t seed) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s = airSettings(9.81);
  s.seed = seed;
  s.noise.base_position_m = 0.001;
  s.noise.joint_velocity_radps = 0.01;
  s.noise.thrust_N = 0.5;
  s.rpm.noise_std_rpm = 200.0;
  test::ServoedPlant plant(m, s);
  plant.reset(hoverPosture(m, 5.0), Velocity::Zero(m.nv()), Eigen::VectorXd::Constant(4, 110.0));
  signals::ActuatorCommand cmd = zeroCommand(m);
  cmd.thrust_rate_Nps << 5, -5, 3, -3;
  plant.apply(cmd);
  signals::SensorReadings r;
  std::vector<double> out;
  for (int c = 0; c < 100; ++c) {
    plant.step(10);
    plant.sense(r);
    out.push_back(r.p_WB.z());
    out.push_back(r.s_dot[3]);
    for (int k = 0; k < 4; ++k) out.push_back(r.thrust_N[k]), out.push_back(r.rpm[k]);
  }
  return out;
}

TEST(Plant, SameSeedBitIdenticalDifferentSeedsDiffer) {
  const auto a = trace(7), b = trace(7), c = trace(8);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  EXPECT_NE(a, c);
}

TEST(Plant, ShutdownThroughThePlantAtTheRightStep) {
  const model::RobotModel& m = test::defaultRobot();
  test::ServoedPlant plant(m, airSettings(9.81));
  plant.reset(hoverPosture(m, 50.0), Velocity::Zero(m.nv()), Eigen::VectorXd::Constant(4, 120.0));
  plant.apply(zeroCommand(m));
  signals::FaultEvent e;
  e.t = 0.0105;
  e.jet = 1;
  e.kind = signals::FaultKind::Shutdown;
  plant.schedule(e);
  plant.step(11);  // steps k = 0..10 start before the event
  EXPECT_DOUBLE_EQ(plant.truth().thrust_N[1], 120.0);
  plant.step();  // k = 11: first step at or after 0.0105 s
  EXPECT_NEAR(plant.truth().thrust_N[1], 120.0 - 0.15, 1e-12);
  EXPECT_EQ(plant.truth().fault[1], signals::FaultKind::Shutdown);
  plant.step(1000);
  EXPECT_EQ(plant.truth().thrust_N[1], 0.0);
  EXPECT_DOUBLE_EQ(plant.truth().thrust_N[0], 120.0);
  signals::SensorReadings r;
  plant.sense(r);
  EXPECT_EQ(r.rpm[1], 0.0);
  EXPECT_GT(r.rpm[0], 100000.0);
}

}  // namespace

namespace {

TEST(Plant, MomentumProjectionRefusesBulletsRk4) {
  sim::PlantSettings s;
  s.world.rk4 = true;
  EXPECT_THROW(sim::Plant(test::defaultRobot(), s), InputError);
  s.momentum_projection = false;
  EXPECT_NO_THROW(sim::Plant(test::defaultRobot(), s));
}

}  // namespace

TEST(Plant, ServoPeriodsMustBeWholeMultiplesOfThePhysicsStep) {
  auto message = [](const control::JointServoSettings& servo) {
    try {
      test::ServoedPlant(test::defaultRobot(), sim::PlantSettings{}, servo);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  control::JointServoSettings s;
  s.period_s = 0.0025;
  EXPECT_NE(message(s).find("period_s (0.002500 s) must be a whole multiple of the physics step"), std::string::npos)
      << message(s);
  s = control::JointServoSettings{};
  s.contact_period_s = 0.0005;
  EXPECT_NE(message(s).find("contact_period_s"), std::string::npos) << message(s);
  s.contact_period_s = -1.0;
  EXPECT_NE(message(s).find("contact_period_s must be > 0"), std::string::npos) << message(s);
  s = control::JointServoSettings{};
  s.period_s = 0.005;
  s.contact_period_s = 0.002;
  EXPECT_EQ(message(s), "no error");
}
