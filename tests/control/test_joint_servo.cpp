// The joint servo: the velocity-error integral leaks with its time constant when the command asks for
// it and a body touches the ground, and is kept otherwise (joint_servo.hpp, step 1).
#include <gtest/gtest.h>

#include <cmath>

#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/control/joint_servo.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

/// The integral after one step with joint velocity error `error` on every joint, then `steps` steps without
/// error, every step `Ts` long and `in_contact`, `leak` as given.
Eigen::VectorXd integralAfter(const control::JointServoSettings& settings, double error, int steps, bool in_contact,
                              bool leak, double Ts) {
  const model::RobotModel& m = test::defaultRobot();
  dynamics::FloatingBaseDynamics dyn(m);
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  dyn.setConfiguration(q);
  control::JointServo servo(m, settings);
  const Eigen::VectorXd s_dot_ref = Eigen::VectorXd::Zero(m.dofs());
  const Eigen::VectorXd Q_ext = Eigen::VectorXd::Zero(m.nv());
  Velocity nu = Velocity::Zero(m.nv());
  nu.tail(m.dofs()).setConstant(error);
  servo.update(dyn, nu, s_dot_ref, Q_ext, Ts, in_contact, leak);  // the error of this step enters the next one
  nu.setZero();
  for (int k = 0; k < steps; ++k) servo.update(dyn, nu, s_dot_ref, Q_ext, Ts, in_contact, leak);
  return servo.velocityErrorIntegral();
}

}  // namespace

TEST(JointServo, IntegralLeaksOnTheGroundWhenAsked) {
  const control::JointServoSettings settings;  // τ_leak = 2 s
  ASSERT_GT(settings.integral_leak_contact_s, 0.0);
  const double Ts = 0.001, error = 0.1;
  const int steps = 1000;  // 1 s
  const Eigen::VectorXd air = integralAfter(settings, error, steps, false, true, Ts);
  const Eigen::VectorXd ground = integralAfter(settings, error, steps, true, true, Ts);
  const Eigen::VectorXd not_asked = integralAfter(settings, error, steps, true, false, Ts);
  const double kept = 1.0 - Ts / settings.integral_leak_contact_s;
  for (Eigen::Index j = 0; j < air.size(); ++j) {
    EXPECT_DOUBLE_EQ(air[j], Ts * error) << "joint " << j;        // no leak in the air
    EXPECT_DOUBLE_EQ(not_asked[j], Ts * error) << "joint " << j;  // nor when the command does not ask
    // the first of the steps integrates the error, then every one of them leaks
    EXPECT_NEAR(ground[j], Ts * error * std::pow(kept, steps), 1e-15) << "joint " << j;
  }
  EXPECT_NEAR(ground[0] / air[0], std::exp(-1.0 / settings.integral_leak_contact_s), 1e-3);  // ≈ e^(−t/τ)

  control::JointServoSettings no_leak = settings;
  no_leak.integral_leak_contact_s = 0.0;
  const Eigen::VectorXd kept_all = integralAfter(no_leak, error, steps, true, true, Ts);
  EXPECT_DOUBLE_EQ(kept_all[0], Ts * error);

  control::JointServoSettings bad = settings;
  bad.integral_leak_contact_s = -1.0;
  EXPECT_THROW(bad.validate(), InputError);
}
