// The plant against the laws of motion: free fall, momentum conservation, momentum rate under thrust,
// standing on the ground; determinism; faults through the whole plant.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/sim/plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

sim::PlantSettings airSettings(double gravity) {
  sim::PlantSettings s;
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

TEST(Plant, FreeFallFollowsHalfGTSquared) {
  const model::RobotModel& m = test::defaultRobot();
  sim::Plant plant(m, airSettings(9.81));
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
  const double t = plant.time();
  EXPECT_NEAR(t, 1.0, 1e-12);
  EXPECT_NEAR(dyn.com().z() - com0.z(), -0.5 * 9.81 * t * t, 1e-4);
  EXPECT_LT((dyn.com() - com0).head<2>().norm(), 1e-6);
  EXPECT_LT((q.s - q0.s).norm(), 1e-3);  // the servo holds the posture in free fall
}

struct Drift {
  double linear = 0, angular = 0, joint_travel = 0, L0_lin = 0, L0_ang = 0;
};

/// 5 s without gravity or thrust, joints driven by sinusoidal velocity commands: worst relative drift of
/// the centroidal momentum (our dynamics, from the plant's state) for a physics step dt.
Drift momentumDrift(double dt) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s = airSettings(0.0);
  s.world.dt = dt;
  s.servo.period_s = dt;
  sim::Plant plant(m, s);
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
    dyn.setConfiguration(midpoint(q_prev, q));
    q_prev = q;
    dyn.computeCentroidal();
    return Vec6(dyn.centroidalMomentumMatrix() * nu);
  };
  const Vec6 L0 = stepAndMeasure();
  Drift d;
  d.L0_lin = L0.head<3>().norm();
  d.L0_ang = L0.tail<3>().norm();
  signals::ActuatorCommand cmd = zeroCommand(m);
  const int steps = static_cast<int>(std::lround(5.0 / dt));
  for (int k = 0; k < steps; ++k) {
    for (int j = 0; j < m.dofs(); ++j) cmd.joint_velocity[j] = 0.6 * std::sin(2.0 * plant.time() + 0.7 * j);
    plant.apply(cmd);
    const Vec6 L = stepAndMeasure();
    d.linear = std::max(d.linear, (L - L0).head<3>().norm() / d.L0_lin);
    d.angular = std::max(d.angular, (L - L0).tail<3>().norm() / d.L0_ang);
    d.joint_travel = std::max(d.joint_travel, (q.s - q0.s).cwiseAbs().maxCoeff());
  }
  return d;
}

TEST(Plant, MomentumConservedWithoutGravityAndThrust) {
  // Internal joint torques cannot change the momentum; what drift there is comes from Bullet's first-order
  // (semi-implicit Euler) integration of the velocity-dependent terms, so it must shrink in proportion to dt.
  // The 1e-6 over 5 s is not reachable at dt = 1 ms (see the issue note): at 1 ms we bound it and
  // check the first-order convergence that shows it is truncation, not physics.
  const Drift coarse = momentumDrift(1e-3), fine = momentumDrift(2.5e-4);
  ASSERT_GT(coarse.L0_lin, 1.0);
  ASSERT_GT(coarse.L0_ang, 0.1);
  EXPECT_GT(coarse.joint_travel, 0.2);  // the joints really moved
  EXPECT_LT(coarse.linear, 3e-4);
  EXPECT_LT(coarse.angular, 3e-3);
  const double order_lin = std::log2(coarse.linear / fine.linear) / 2.0;
  const double order_ang = std::log2(coarse.angular / fine.angular) / 2.0;
  EXPECT_GT(order_lin, 0.8);
  EXPECT_GT(order_ang, 0.8);
  RecordProperty("linear_drift_1ms", std::to_string(coarse.linear));
  RecordProperty("angular_drift_1ms", std::to_string(coarse.angular));
  RecordProperty("linear_drift_0.25ms", std::to_string(fine.linear));
  RecordProperty("angular_drift_0.25ms", std::to_string(fine.angular));
}

TEST(Plant, MomentumRateIsJetWrenchMinusWeight) {
  const model::RobotModel& m = test::defaultRobot();
  sim::Plant plant(m, airSettings(9.81));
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
    dyn.setConfiguration(midpoint(q_start, q));
    dyn.computeCentroidal();
    const Vec6 L = dyn.centroidalMomentumMatrix() * nu;  // L_{n+½}
    const Vec6 L_dot = (L - L_prev) / dt;                // rate at t_n, the step's start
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
  ASSERT_GT(sq_ref, 1.0);
  plant.state(q, nu);
  RecordProperty("final_base_rate_radps", std::to_string(nu.segment<3>(3).norm()));
  EXPECT_GT(nu.segment<3>(3).norm(), 0.2);              // the thrusts really turned the robot
  EXPECT_LT(std::sqrt(sq_err / sq_ref), 0.01);          // 1 % RMS
  EXPECT_LT(std::sqrt(sq_err_lin / sq_ref_lin), 1e-3);  // m·a_G = total force
  RecordProperty("rms_relative_error", std::to_string(std::sqrt(sq_err / sq_ref)));
  RecordProperty("rms_relative_error_linear", std::to_string(std::sqrt(sq_err_lin / sq_ref_lin)));
}

TEST(Plant, StandsOnTheGroundWithJetsOff) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s;  // ground on, gravity 9.81
  sim::Plant plant(m, s);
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

std::vector<double> trace(std::uint64_t seed) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s = airSettings(9.81);
  s.seed = seed;
  s.noise.base_position_m = 0.001;
  s.noise.joint_velocity_radps = 0.01;
  s.noise.thrust_N = 0.5;
  s.rpm.noise_std_rpm = 200.0;
  sim::Plant plant(m, s);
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
  sim::Plant plant(m, airSettings(9.81));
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
