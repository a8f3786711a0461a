// Reports (not yet assertions) on Bullet's integrator: drift of the centroidal momentum over 5 s of
// free flight under internal joint torques (joint limits and damping on, as in the plant; also dt/2 and
// limits off), semi-implicit Euler vs Bullet's RK4 option, and the free-fall
// error after 1 s with and without a leapfrog start. The numbers are printed and recorded as test
// properties; the only assertions are that the runs stay finite and the quantities are not trivial.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/sim/bullet_robot.hpp"
#include "test_support.hpp"

using namespace jetsim;
using dynamics::FloatingBaseDynamics;
using sim::BulletRobot;
using sim::WorldSettings;

namespace {

struct Drift {
  double linear = 0.0, angular = 0.0;  // max_t |L(t) − L(0)| / |L(0)|, linear and angular parts
  double l0 = 0.0, k0 = 0.0;           // |l(0)| [kg m/s], |k_G(0)| [kg m²/s]
};

Drift momentumDrift(bool rk4, double dt, double duration_s, bool joint_limits = true) {
  const model::RobotModel& m = test::defaultRobot();
  WorldSettings s;
  s.gravity = 0.0;
  s.ground = false;
  s.rk4 = rk4;
  s.dt = dt;
  s.joint_limits = joint_limits;
  BulletRobot bullet(m, s);
  FloatingBaseDynamics dyn(m, 0.0);
  std::mt19937 rng(23);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  Velocity nu = 0.5 * test::randomVelocity(m, rng);
  bullet.setState(q, nu);
  std::uniform_real_distribution<double> u(0.0, 2.0 * M_PI);
  Eigen::VectorXd phase(m.dofs()), tau(m.dofs());
  for (int i = 0; i < m.dofs(); ++i) phase[i] = u(rng);
  auto momentum = [&](const Configuration& qq, const Velocity& vv) {
    dyn.setConfiguration(qq);
    dyn.computeCentroidal();
    return Vec6(dyn.centroidalMomentumMatrix() * vv);
  };
  const Vec6 L0 = momentum(q, nu);
  Drift d;
  d.l0 = L0.head<3>().norm();
  d.k0 = L0.tail<3>().norm();
  const int steps = static_cast<int>(std::lround(duration_s / s.dt));
  for (int k = 0; k < steps; ++k) {
    const double t = bullet.time();
    for (int i = 0; i < m.dofs(); ++i) tau[i] = 5.0 * std::sin(2.0 * t + phase[i]);
    bullet.setJointTorques(tau);
    bullet.step();
    bullet.getState(q, nu);
    if (!nu.allFinite()) {
      d.linear = d.angular = std::nan("");
      return d;
    }
    const Vec6 L = momentum(q, nu);
    d.linear = std::max(d.linear, (L.head<3>() - L0.head<3>()).norm() / d.l0);
    d.angular = std::max(d.angular, (L.tail<3>() - L0.tail<3>()).norm() / d.k0);
  }
  return d;
}

/// Free fall from rest for 1 s; returns the error of the base height against −½ g t².
double freeFallError(bool leapfrog) {
  const model::RobotModel& m = test::defaultRobot();
  WorldSettings s;
  s.ground = false;
  BulletRobot bullet(m, s);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  Velocity nu = Velocity::Zero(m.nv());
  bullet.setState(q, nu);
  if (leapfrog) {
    Velocity nu_dot(m.nv());
    bullet.generalizedAcceleration(nu_dot);
    bullet.setState(q, nu - 0.5 * s.dt * nu_dot);
  }
  for (int k = 0; k < 1000; ++k) bullet.step();
  bullet.getState(q, nu);
  const double t = bullet.time();
  return q.p_WB.z() - (-0.5 * s.gravity * t * t);
}

}  // namespace

TEST(BulletReport, CentroidalMomentumDriftOver5sSemiImplicitAndRk4) {
  const Drift euler = momentumDrift(false, 1e-3, 5.0);
  const Drift euler_half = momentumDrift(false, 0.5e-3, 5.0);
  const Drift rk4 = momentumDrift(true, 1e-3, 5.0);
  const Drift euler_no_limits = momentumDrift(false, 1e-3, 5.0, false);
  std::printf(
      "centroidal momentum over 5 s, no gravity/ground, tau_i = 5 sin(2t + phase_i) N m, dt = 1 ms, "
      "|l(0)| = %.3f kg m/s, |k_G(0)| = %.3f kg m^2/s\n",
      euler.l0, euler.k0);
  std::printf("  semi-implicit Euler: max relative drift linear %.3e, angular %.3e\n", euler.linear, euler.angular);
  std::printf("  semi-implicit Euler, dt = 0.5 ms: linear %.3e, angular %.3e\n", euler_half.linear, euler_half.angular);
  std::printf("  Bullet RK4         : max relative drift linear %.3e, angular %.3e\n", rk4.linear, rk4.angular);
  std::printf("  semi-implicit Euler, joint limits off: linear %.3e, angular %.3e\n", euler_no_limits.linear,
              euler_no_limits.angular);
  RecordProperty("euler_linear_drift", std::to_string(euler.linear));
  RecordProperty("euler_angular_drift", std::to_string(euler.angular));
  RecordProperty("euler_half_dt_linear_drift", std::to_string(euler_half.linear));
  RecordProperty("euler_half_dt_angular_drift", std::to_string(euler_half.angular));
  RecordProperty("rk4_linear_drift", std::to_string(rk4.linear));
  RecordProperty("rk4_angular_drift", std::to_string(rk4.angular));
  EXPECT_GT(euler.l0, 0.1);
  EXPECT_GT(euler.k0, 0.01);
  EXPECT_TRUE(std::isfinite(euler.linear) && std::isfinite(euler.angular));
  EXPECT_TRUE(std::isfinite(rk4.linear) && std::isfinite(rk4.angular));
  EXPECT_TRUE(std::isfinite(euler_half.linear) && std::isfinite(euler_no_limits.angular));
}

TEST(BulletReport, FreeFallErrorAfter1sPlainAndLeapfrogStart) {
  const double plain = freeFallError(false);
  const double leapfrog = freeFallError(true);
  std::printf(
      "free fall 1 s, dt = 1 ms: base z error vs -g t^2/2: plain start %.3e m (g dt t/2 = %.3e m), leapfrog "
      "start %.3e m\n",
      plain, 0.5 * 9.81 * 0.001 * 1.0, leapfrog);
  RecordProperty("free_fall_error_plain_m", std::to_string(plain));
  RecordProperty("free_fall_error_leapfrog_m", std::to_string(leapfrog));
  EXPECT_TRUE(std::isfinite(plain) && std::isfinite(leapfrog));
}
