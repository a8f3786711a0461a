// The controller's answer to the isolation statuses and the engine's rate envelope (docs/architecture.md
// "Engine-aware detection and control"): a failed RPM sensor is flown as healthy, a degraded jet at its capacity
// (bounds in delivered thrust, the command divided by the capacity), a stuck jet is not commanded, and with the
// envelope every thrust-rate bound lies inside what the engine can hold.
#include <gtest/gtest.h>

#include <cmath>

#include "jetsim/common/error.hpp"
#include "jetsim/control/flight_controller.hpp"
#include "jetsim/signals/engine_model.hpp"
#include "test_support.hpp"

using namespace jetsim;
using control::FlightController;
using control::FlightControllerSettings;

namespace {

struct Hover {
  const model::RobotModel& m = test::defaultRobot();
  signals::SensorReadings readings;
  control::FlightReferences ref;
  signals::ActuatorCommand cmd;
  control::FlightDiagnostics diag;
  Eigen::VectorXi status = Eigen::VectorXi::Zero(4);
  Hover() : readings(m.dofs(), 4), cmd(m.dofs(), 4) {
    Configuration q = Configuration::zero(m.dofs());
    q.s = test::initialPosture(m);
    q.p_WB = Vec3(0.0, 0.0, 5.0);
    readings.p_WB = q.p_WB;
    readings.R_WB = q.R_WB;
    readings.v_WB.setZero();
    readings.omega_WB.setZero();
    readings.s = q.s;
    readings.s_dot.setZero();
    readings.thrust_N = Eigen::Vector4d(100.0, 100.0, 125.0, 125.0);
    ref.s_d = q.s;
    ref.p_d = Vec3(0.0, 0.0, 5.6);  // a climb: every jet is asked for more
    ref.p_d_dot.setZero();
    ref.p_d_ddot.setZero();
    ref.p_d_dddot.setZero();
    ref.R_d = Mat3::Identity();
    ref.omega_d.setZero();
  }
};

TEST(JetCapabilities, ASensorFaultIsFlownAsHealthy) {
  Hover a, b;
  FlightController ca(a.m), cb(b.m);
  b.status[1] = static_cast<int>(signals::JetStatus::SensorFault);
  for (int k = 0; k < 5; ++k) {
    ca.step(0.01 * k, a.readings, a.status, a.ref, a.cmd, a.diag);
    cb.step(0.01 * k, b.readings, b.status, b.ref, b.cmd, b.diag);
  }
  EXPECT_EQ(a.cmd.thrust_rate_Nps, b.cmd.thrust_rate_Nps);
  EXPECT_EQ(a.cmd.joint_velocity, b.cmd.joint_velocity);
  EXPECT_DOUBLE_EQ(cb.faultTimer(), 0.0);
  EXPECT_DOUBLE_EQ(cb.effectiveThrustMax()[1], 160.0);
}

TEST(JetCapabilities, ADegradedJetIsPlannedInDeliveredThrustAndCommandedInItsOwn) {
  Hover f;
  const double c = 0.4;
  f.readings.thrust_N[1] = 60.0;  // delivered: 0.4 × 150 N of the healthy model
  FlightController ctl(f.m);
  Eigen::VectorXd capacity = Eigen::Vector4d(1.0, c, 1.0, 1.0);
  ctl.setJetCapacity(capacity);
  f.status[1] = static_cast<int>(signals::JetStatus::Degraded);
  ctl.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  ASSERT_EQ(f.diag.qp_status, qp::Status::Solved);
  EXPECT_DOUBLE_EQ(ctl.effectiveThrustMax()[1], c * 160.0);
  // the bounds of the delivered rate: c·Ṫ_max·tanh(ε (c T_max − T))
  const double ub = c * 100.0 * std::tanh(2.0 * (c * 160.0 - 60.0));
  EXPECT_NEAR(ctl.problem().ub[1], ub, 1e-9);
  EXPECT_NEAR(ctl.problem().lb[1], -c * 100.0 * std::tanh(2.0 * 60.0), 1e-9);
  // the planned delivered rate, commanded to the healthy model: divided by c
  const double planned = ctl.solution()[1];
  EXPECT_GT(std::abs(planned), 1e-3);
  EXPECT_NEAR(f.cmd.thrust_rate_Nps[1], planned / c, 1e-9);
  EXPECT_NEAR(f.cmd.thrust_rate_Nps[0], ctl.solution()[0], 1e-12);  // healthy jets unscaled
  // a degraded jet starts the post-fault schedule (§4.8's timer, the softer CoM loop) but is not lost: its bound
  // does not decay
  EXPECT_DOUBLE_EQ(ctl.faultTimer(), 0.01);
  f.status[1] = static_cast<int>(signals::JetStatus::Degraded);
  for (int k = 1; k < 50; ++k) ctl.step(0.01 * k, f.readings, f.status, f.ref, f.cmd, f.diag);
  EXPECT_DOUBLE_EQ(ctl.effectiveThrustMax()[1], c * 160.0);
  EXPECT_LT(f.diag.weight_momentum, 10.0);
}

TEST(JetCapabilities, AStuckJetIsNotCommanded) {
  Hover f;
  FlightController ctl(f.m);
  f.status[2] = static_cast<int>(signals::JetStatus::Stuck);
  ctl.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  ASSERT_EQ(f.diag.qp_status, qp::Status::Solved);
  EXPECT_DOUBLE_EQ(ctl.problem().lb[2], 0.0);
  EXPECT_DOUBLE_EQ(ctl.problem().ub[2], 0.0);
  EXPECT_DOUBLE_EQ(f.cmd.thrust_rate_Nps[2], 0.0);
  EXPECT_GT(f.cmd.thrust_rate_Nps[3], 0.0);  // the others climb
  // the same step with the jet healthy does command it: the bound is what holds it
  Hover g;
  FlightController healthy(g.m);
  healthy.step(0.0, g.readings, g.status, g.ref, g.cmd, g.diag);
  EXPECT_GT(std::abs(g.cmd.thrust_rate_Nps[2]), 1e-3);
}

TEST(JetCapabilities, TheEngineEnvelopeBoundsEveryRate) {
  Hover f;
  FlightControllerSettings s;
  s.bounds.engine_rate_envelope = true;
  FlightController ctl(f.m, s);
  ctl.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  ASSERT_EQ(f.diag.qp_status, qp::Status::Solved);
  const signals::ThrustRateTracker tracker;
  int binding = 0;
  for (int k = 0; k < 4; ++k) {
    const auto coeff = f.m.jets[static_cast<std::size_t>(k)].engine == model::EngineClass::Arm
                           ? signals::EngineCoefficients::keroseneArm()
                           : signals::EngineCoefficients::keroseneBack();
    const signals::RateEnvelope e = signals::rateEnvelope(coeff, tracker, f.readings.thrust_N[k]);
    const double tanh_ub = 100.0 * std::tanh(2.0 * (f.m.jets[static_cast<std::size_t>(k)].max_thrust_N - f.readings.thrust_N[k]));
    EXPECT_NEAR(ctl.problem().ub[k], std::min(tanh_ub, e.upper), 1e-9) << k;
    EXPECT_NEAR(ctl.problem().lb[k], std::max(-100.0 * std::tanh(2.0 * f.readings.thrust_N[k]), e.lower), 1e-9) << k;
    EXPECT_LE(f.cmd.thrust_rate_Nps[k], e.upper + 1e-9) << k;
    binding += e.upper < tanh_ub;
  }
  EXPECT_GT(binding, 0);  // at these thrusts the envelope is the tighter bound
}

TEST(JetCapabilities, CapacityOfTheWrongSizeIsAnInputError) {
  Hover f;
  FlightController ctl(f.m);
  EXPECT_THROW(ctl.setJetCapacity(Eigen::VectorXd::Ones(3)), InputError);
}

}  // namespace
