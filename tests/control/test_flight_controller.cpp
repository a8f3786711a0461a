// Flight controller (controller-spec §4.2–§4.9): the QP's u realises the momentum task computed
// independently from our dynamics, the bounds and the fault schedule follow §4.7–§4.8, no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/control/flight_controller.hpp"
#include "test_support.hpp"

using namespace jetsim;
using control::FlightController;
using control::FlightControllerSettings;
using control::FlightDiagnostics;
using control::FlightReferences;

namespace {

struct Fixture {
  const model::RobotModel& m = test::defaultRobot();
  Configuration q;
  Velocity nu;
  Eigen::VectorXd T;
  signals::SensorReadings readings;
  FlightReferences ref;
  signals::ActuatorCommand cmd;
  FlightDiagnostics diag;
  Eigen::VectorXi status;

  explicit Fixture(unsigned seed, double velocity_scale = 0.3)
      : readings(m.dofs(), static_cast<int>(m.jets.size())), cmd(m.dofs(), static_cast<int>(m.jets.size())) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    q = Configuration::zero(m.dofs());
    q.s = test::initialPosture(m);
    q.p_WB = Vec3(0.1, -0.2, 5.0);
    q.R_WB = rotationFromRpy(Vec3(0.05, -0.08, 0.3));
    nu = velocity_scale * test::randomVelocity(m, rng);
    T = Eigen::Vector4d(102.9, 102.4, 125.5, 125.2);
    ref.s_d = q.s + 0.05 * Eigen::VectorXd::Ones(m.dofs());
    ref.p_d = Vec3(0.2, -0.1, 5.3);
    ref.p_d_dot = Vec3(0.1, 0.2, -0.1);
    ref.p_d_ddot = Vec3(-0.3, 0.1, 0.2);
    ref.p_d_dddot = Vec3(0.5, -0.4, 0.3);
    ref.R_d = rotationFromRpy(Vec3(-0.02, 0.04, 0.25));
    ref.omega_d = Vec3(0.05, -0.1, 0.02);
    status = Eigen::VectorXi::Zero(static_cast<int>(m.jets.size()));
    fillReadings();
  }

  void fillReadings() {
    readings.p_WB = q.p_WB;
    readings.R_WB = q.R_WB;
    readings.v_WB = nu.head<3>();
    readings.omega_WB = nu.segment<3>(3);
    readings.s = q.s;
    readings.s_dot = nu.tail(m.dofs());
    readings.thrust_N = T;
  }
};

FlightControllerSettings wideBoundsSettings() {
  FlightControllerSettings s;
  s.tasks.weight_momentum = 1e6;
  s.bounds.thrust_rate_max_Nps = 1e6;
  s.bounds.joint_velocity_max_radps = 1e4;
  for (auto& l : s.bounds.joint_limits_deg) {
    l.lower_deg = -1e4;
    l.upper_deg = 1e4;
  }
  s.bounds.thrust_max_N = Eigen::Vector4d::Constant(1e4);
  return s;
}

/// |§4.2 linear law| for the controller's last solution u at the fixture's state, with the CoM gain K_P (and the
/// spec's K_D, K_O): zero when the solution realises the law with that gain.
double linearLawResidual(const Fixture& f, const Eigen::VectorXd& u, double K_P) {
  const int K = 4, nj = f.m.dofs();
  Velocity nu_cmd = f.nu;
  nu_cmd.tail(nj) = u.tail(nj);
  dynamics::FloatingBaseDynamics dyn(f.m);
  dyn.update(f.q, f.T);
  const double m = dyn.totalMass(), g = 9.81;
  const Vec3 L_ddot = (dyn.jetMap() * u.head(K) + dyn.jetMapDerivative() * nu_cmd).head<3>();
  const Vec3 l_cmd = (dyn.centroidalMomentumMatrix() * nu_cmd).head<3>();
  Vec3 l_dot_est = (dyn.jetMap() * f.T).head<3>();
  l_dot_est.z() -= m * g;
  const double K_D = 2.0 * std::sqrt(15.0), K_tilde = K_P + K_D + 0.1;
  return (L_ddot - m * f.ref.p_d_dddot + (K_D + 1.0) * (l_dot_est - m * f.ref.p_d_ddot) +
          K_tilde * (l_cmd - m * f.ref.p_d_dot) + K_P * m * (dyn.com() - f.ref.p_d))
      .norm();
}

}  // namespace

TEST(FlightController, DefaultSettingsAreTheSpecNumbersAndValidate) {
  FlightControllerSettings s;
  EXPECT_NO_THROW(s.validate());
  EXPECT_DOUBLE_EQ(s.tasks.K_D.x(), 2.0 * std::sqrt(15.0));
  EXPECT_NEAR(s.bounds.joint_velocity_max_radps, 0.785398, 1e-6);
  EXPECT_EQ(s.bounds.joint_limits_deg.size(), 23u);
  FlightControllerSettings bad;
  bad.tasks.weight_postural = -1.0;
  EXPECT_THROW(bad.validate(), InputError);
  bad = {};
  bad.Ts = 0.0;
  EXPECT_THROW(bad.validate(), InputError);
  bad = {};
  bad.bounds.joint_limits_deg[0].lower_deg = 100.0;
  EXPECT_THROW(bad.validate(), InputError);
  EXPECT_EQ(s.fault.K_P_after_fault_scale, 1.0);  // the spec keeps K_P after a fault
  EXPECT_EQ(s.tasks.weight_joint_velocity_change, 0.0);
  EXPECT_EQ(s.estimation.wrench_observer_gain, 0.0);  // no wrench estimate
  for (const double K_o : {-1.0, 100.0}) {
    bad = {};
    bad.estimation.wrench_observer_gain = K_o;
    EXPECT_THROW(bad.validate(), InputError) << K_o;
  }
  for (const double scale : {0.0, -0.5, 1.5}) {
    bad = {};
    bad.fault.K_P_after_fault_scale = scale;
    EXPECT_THROW(bad.validate(), InputError) << scale;
  }
  bad = {};
  bad.tasks.weight_joint_velocity_change = -1.0;
  EXPECT_THROW(bad.validate(), InputError);

  FlightController c(test::defaultRobot());
  const auto& model = test::defaultRobot();
  const int knee = *model.jointIndex("l_knee"), torso = *model.jointIndex("torso_pitch");
  EXPECT_NEAR(c.jointLowerLimits()[knee], -20.0 * control::kDegToRad, 1e-12);
  EXPECT_NEAR(c.jointUpperLimits()[torso], 49.0 * control::kDegToRad, 1e-12);
  EXPECT_DOUBLE_EQ(c.effectiveThrustMax()[2], 220.0);
}

// Test 1: with no bound active and W_mom dominant, L̈(u) = A Ṫ + Λ ν_cmd meets the §4.2 linear law and
// the §4.4 angular law (recomputed here from an independent FloatingBaseDynamics).
TEST(FlightController, SolutionRealisesTheMomentumTask) {
  for (unsigned seed : {3u, 17u, 42u}) {
    Fixture f(seed);
    FlightController c(f.m, wideBoundsSettings());
    c.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
    ASSERT_EQ(f.diag.qp_status, qp::Status::Solved);
    const qp::Problem& P = c.problem();
    const Eigen::VectorXd& u = c.solution();
    for (int i = 0; i < P.n(); ++i) {  // no bound active
      EXPECT_GT(u[i] - P.lb[i], 1e-6);
      EXPECT_GT(P.ub[i] - u[i], 1e-6);
    }
    const int K = 4, nj = f.m.dofs();
    const Eigen::VectorXd T_dot = u.head(K);
    Velocity nu_cmd = f.nu;
    nu_cmd.tail(nj) = u.tail(nj);

    dynamics::FloatingBaseDynamics dyn(f.m);
    dyn.update(f.q, f.T);
    const double m = dyn.totalMass(), g = 9.81;
    const Vec6 L_ddot = dyn.jetMap() * T_dot + dyn.jetMapDerivative() * nu_cmd;
    {  // L̈ = d/dt (A(q) T) by central differences along (ν_cmd, Ṫ): Λ is right in our dynamics
      const double eps = 1e-6;
      dynamics::FloatingBaseDynamics fd(f.m);
      fd.update(test::integrate(f.q, nu_cmd, eps), f.T);
      const Vec6 plus = fd.jetMap() * (f.T + eps * T_dot);
      fd.update(test::integrate(f.q, nu_cmd, -eps), f.T);
      const Vec6 minus = fd.jetMap() * (f.T - eps * T_dot);
      const Vec6 L_ddot_fd = (plus - minus) / (2.0 * eps);
      EXPECT_LT((L_ddot_fd - L_ddot).norm(), 1e-5 * (1.0 + L_ddot.norm())) << "seed " << seed;
    }
    Vec6 L_dot_est = dyn.jetMap() * f.T;
    L_dot_est[2] -= m * g;

    // linear rows, closed-loop form of §4.2
    const double lin = linearLawResidual(f, u, 15.0);
    const double lin_scale = (L_ddot.head<3>()).norm() + m * g;
    EXPECT_LT(lin, 1e-5 * lin_scale) << "seed " << seed;

    // angular rows: ᵇL̈(u) = ᵇR_w (L̈_ang − σ) equals ᵇL̈* of §4.4
    const Mat3 R = f.q.R_WB, bRw = R.transpose();
    const Mat3 I0 = bRw * dyn.lockedCentroidalInertia() * R;
    EXPECT_LT((I0 - c.frozenInertia()).norm(), 1e-12);
    const Mat3 I0inv = I0.inverse();
    const Vec3 w = bRw * f.nu.segment<3>(3);
    const Vec3 bL = I0 * w;
    const Vec3 bL_dot = bRw * L_dot_est.tail<3>() - w.cross(bL);
    const Mat3 E = f.ref.R_d.transpose() * R;
    const Vec3 psi = skv(E), psi_dot = skv(E * skew(w) - skew(f.ref.omega_d) * E);
    const Vec3 star = -psi_dot - (Mat3::Identity() + 50.0 * I0inv) * bL_dot - 50.0 * I0inv * psi -
                      125.0 * I0inv * (bL - I0 * f.ref.omega_d);
    EXPECT_LT((star - c.desiredBodyAngularMomentumAcceleration()).norm(), 1e-9 * (1.0 + star.norm()));
    const Vec3 w_dot = I0inv * bL_dot;
    const Vec3 sigma = R * (w.cross(w.cross(bL)) + 2.0 * w.cross(bL_dot) + w_dot.cross(bL));
    const Vec3 bL_ddot = bRw * (L_ddot.tail<3>() - sigma);
    EXPECT_LT((bL_ddot - star).norm(), 1e-5 * (1.0 + star.norm() + L_ddot.tail<3>().norm()))
        << "seed " << seed << " got " << bL_ddot.transpose() << " want " << star.transpose();
    EXPECT_LT(f.diag.task_residual, 1e-5 * lin_scale);
    std::printf("seed %u: linear-law residual %.3e (scale %.1f), angular-law residual %.3e (|L~ddot*| %.2f)\n", seed,
                lin, lin_scale, (bL_ddot - star).norm(), star.norm());
  }
}

// Test 2a: a jet at T_max may not increase its thrust, even when the task asks for more.
TEST(FlightController, JetAtMaximumThrustCannotIncrease) {
  Fixture f(5, 0.0);
  f.T[0] = 160.0;
  f.fillReadings();
  f.ref.p_d = Vec3(0.0, 0.0, 8.0);  // climb: the task wants more thrust from every jet
  FlightController c(f.m);
  c.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  ASSERT_EQ(f.diag.qp_status, qp::Status::Solved);
  EXPECT_NEAR(c.problem().ub[0], 0.0, 1e-12);
  EXPECT_LE(f.cmd.thrust_rate_Nps[0], 1e-9);
  EXPECT_GT(f.cmd.thrust_rate_Nps[2], 0.0);  // others push
  for (int i = 0; i < c.problem().n(); ++i) {
    EXPECT_GE(c.solution()[i], c.problem().lb[i] - 1e-9);
    EXPECT_LE(c.solution()[i], c.problem().ub[i] + 1e-9);
  }
}

// Test 2b: a faulty jet (status 1) gets T_max·exp(−10 τ_f) with τ_f incremented first; W_mom follows the
// schedule (τ_f used before the increment); healthy jets keep T_max.
TEST(FlightController, FaultDecaysTheBoundAndSchedulesTheMomentumWeight) {
  Fixture f(6, 0.0);
  f.ref.p_d = Vec3(0.0, 0.0, 5.0);
  FlightController c(f.m);
  c.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  EXPECT_DOUBLE_EQ(f.diag.weight_momentum, 10.0);
  EXPECT_DOUBLE_EQ(c.faultTimer(), 0.0);

  f.status[1] = 1;
  control::WeightSchedule schedule;
  for (int k = 0; k < 700; ++k) {
    const double tau_used = 0.01 * k;
    c.step(0.01 * (k + 1), f.readings, f.status, f.ref, f.cmd, f.diag);
    ASSERT_NEAR(f.diag.weight_momentum, schedule.weight(true, tau_used), 1e-9) << k;
    const double tau = tau_used + 0.01;
    ASSERT_NEAR(c.faultTimer(), tau, 1e-9);
    ASSERT_NEAR(c.effectiveThrustMax()[1], 160.0 * std::exp(-10.0 * tau), 1e-9);
    ASSERT_DOUBLE_EQ(c.effectiveThrustMax()[0], 160.0);
    ASSERT_DOUBLE_EQ(c.effectiveThrustMax()[3], 220.0);
    ASSERT_NEAR(c.problem().ub[1], 100.0 * std::tanh(2.0 * (c.effectiveThrustMax()[1] - f.T[1])), 1e-9);
    if (k == 0) {
      EXPECT_NEAR(c.effectiveThrustMax()[1], 160.0 * std::exp(-0.1), 1e-9);  // spec: first step e^−0.1
    }
  }
  // spot values of the schedule: 10 → 1 over 0.5 s, held, back to 10 by 5.5 s
  EXPECT_NEAR(schedule.weight(true, 0.25), 5.5, 1e-12);
  EXPECT_NEAR(schedule.weight(true, 3.0), 1.0, 1e-12);
  EXPECT_NEAR(f.diag.weight_momentum, 10.0, 1e-12);  // τ = 6.99 s
  EXPECT_LT(c.problem().ub[1], 0.0);                 // T_max^eff ≪ T measured: must decrease
  EXPECT_LE(f.cmd.thrust_rate_Nps[1], c.problem().ub[1] + 1e-9);
}

// docs/architecture.md "The thrust estimate": a plant that integrates the commanded rates exactly, read with
// 0.5 N of Gaussian noise. κ = 1 is the reading itself; κ = 0.1 cuts the error to about √(κ/(2−κ)) ≈ 0.23 of
// the noise; a jet that stops following its command (shut down: its thrust falls at 1000 N/s) leaves the gate
// and is followed at once.
TEST(FlightController, ThrustEstimateFiltersTheReadingAndFollowsAShutdown) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (const double kappa : {1.0, 0.1}) {
    SCOPED_TRACE(kappa);
    Fixture f(7, 0.0);
    f.ref.p_d = f.q.p_WB;  // hover near the start
    FlightControllerSettings s;
    s.estimation.thrust_observer_gain = kappa;
    FlightController c(f.m, s);
    Eigen::VectorXd T_true = f.T;
    double sq_error = 0.0;
    int n = 0;
    for (int k = 0; k < 400; ++k) {
      for (int j = 0; j < 4; ++j) f.readings.thrust_N[j] = T_true[j] + noise(rng);
      c.step(0.01 * k, f.readings, f.status, f.ref, f.cmd, f.diag);
      ASSERT_EQ(f.diag.qp_status, qp::Status::Solved) << k;
      if (k >= 100) {
        sq_error += (c.thrustEstimate() - T_true).squaredNorm() / 4.0;
        ++n;
      }
      if (k == 0 || kappa == 1.0) {
        ASSERT_EQ(c.thrustEstimate(), f.readings.thrust_N) << k;  // the first step, or κ = 1: the reading
      }
      T_true = (T_true + 0.01 * f.cmd.thrust_rate_Nps).cwiseMax(0.0);  // the ideal turbine
    }
    const double rms = std::sqrt(sq_error / n);
    if (kappa == 1.0) {
      EXPECT_NEAR(rms, 0.5, 0.05);
    } else {
      EXPECT_NEAR(rms, 0.5 * std::sqrt(0.1 / 1.9), 0.05);
      // jet 1 shuts down: its thrust falls at 1000 N/s whatever the controller commands
      ASSERT_GT(T_true[1], 80.0);
      for (int k = 400; k < 408; ++k) {  // falling, not yet at 0
        T_true[1] -= 10.0;
        for (int j = 0; j < 4; ++j) f.readings.thrust_N[j] = T_true[j] + noise(rng);
        c.step(0.01 * k, f.readings, f.status, f.ref, f.cmd, f.diag);
        EXPECT_EQ(c.thrustEstimate()[1], f.readings.thrust_N[1]) << k;  // out of the gate: the reading
        const double shut = T_true[1];
        T_true = (T_true + 0.01 * f.cmd.thrust_rate_Nps).cwiseMax(0.0);
        T_true[1] = shut;  // the shut-down jet ignores its command
      }
    }
  }
}

// docs/architecture.md "After a fault: the softer CoM loop": the step a fault is first declared still uses K_P;
// from the next step the solution realises the §4.2 law with K_P·scale, and not with K_P.
TEST(FlightController, AfterAFaultTheCoMGainIsScaled) {
  Fixture f(8);
  FlightControllerSettings s = wideBoundsSettings();
  s.fault.K_P_after_fault_scale = 0.25;
  FlightController c(f.m, s);
  const double scale_lin = 44.0 * 9.81;
  c.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  EXPECT_LT(linearLawResidual(f, c.solution(), 15.0), 1e-5 * scale_lin);  // healthy: the spec's K_P
  f.status[1] = 1;
  c.step(0.01, f.readings, f.status, f.ref, f.cmd, f.diag);  // declared this step: τ_f was 0 when the task was built
  EXPECT_LT(linearLawResidual(f, c.solution(), 15.0), 1e-5 * scale_lin);
  for (int k = 2; k < 5; ++k) {
    c.step(0.01 * k, f.readings, f.status, f.ref, f.cmd, f.diag);
    ASSERT_EQ(f.diag.qp_status, qp::Status::Solved);
    const double with_scaled = linearLawResidual(f, c.solution(), 15.0 * 0.25);
    const double with_spec = linearLawResidual(f, c.solution(), 15.0);
    EXPECT_LT(with_scaled, 1e-5 * scale_lin) << k;
    EXPECT_GT(with_spec, 1e3 * with_scaled + 1e-3) << k;  // the gain did change (the CoM is off its reference)
  }
}

// The joint-velocity change task adds w to the ṡ diagonal and −w ṡ*_prev to the gradient, nothing else; with a
// weight far above the other tasks' the joint command stays at the previous one (within this step's bounds).
TEST(FlightController, JointVelocityChangeTaskPullsTowardsThePreviousCommand) {
  Fixture f(9);
  const int nj = f.m.dofs(), K = 4;
  FlightControllerSettings with;
  with.tasks.weight_joint_velocity_change = 40.0;
  FlightController spec(f.m), smooth(f.m, with);
  signals::ActuatorCommand cmd_spec = f.cmd, cmd_smooth = f.cmd;
  spec.step(0.0, f.readings, f.status, f.ref, cmd_spec, f.diag);
  smooth.step(0.0, f.readings, f.status, f.ref, cmd_smooth, f.diag);  // first step: ṡ*_prev = 0
  f.ref.s_d.array() += 0.2;                                            // the postural task now asks for more
  spec.step(0.01, f.readings, f.status, f.ref, cmd_spec, f.diag);
  const Eigen::VectorXd previous = cmd_smooth.joint_velocity;
  smooth.step(0.01, f.readings, f.status, f.ref, cmd_smooth, f.diag);
  const qp::Problem &P0 = spec.problem(), &P1 = smooth.problem();
  const Eigen::VectorXd dg = P1.g - P0.g;
  EXPECT_LT(dg.head(K).norm(), 1e-9);
  EXPECT_LT((dg.tail(nj) + 40.0 * previous).norm(), 1e-9 * (1.0 + 40.0 * previous.norm()));
  const Eigen::MatrixXd dH = P1.H - P0.H;
  EXPECT_LT((dH - 40.0 * (Eigen::VectorXd(K + nj) << Eigen::VectorXd::Zero(K), Eigen::VectorXd::Ones(nj))
                            .finished()
                            .asDiagonal()
                            .toDenseMatrix())
                .norm(),
            1e-9);

  FlightControllerSettings heavy;
  heavy.tasks.weight_joint_velocity_change = 1e11;  // the momentum task alone puts ~1e6 on the ṡ diagonal
  FlightController held(f.m, heavy);
  signals::ActuatorCommand cmd_held = f.cmd;
  // each step the joint command is the previous one clamped to this step's rate bounds (ṡ*_prev = 0 at the first)
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(nj);
  for (int k = 0; k < 3; ++k) {
    f.nu.tail(nj) *= -1.0;  // the measured joint velocities flip: the momentum task asks for another ṡ
    f.fillReadings();
    held.step(0.01 * k, f.readings, f.status, f.ref, cmd_held, f.diag);
    const qp::Problem& P = held.problem();
    const Eigen::VectorXd clamped = prev.cwiseMax(P.lb.tail(nj)).cwiseMin(P.ub.tail(nj));
    EXPECT_LT((cmd_held.joint_velocity - clamped).norm(), 1e-3) << k;
    prev = cmd_held.joint_velocity;
  }
}

// docs/architecture.md "The wrench estimate": readings whose linear momentum grows by the model's rate plus a constant
// force d (the base translating, so J_CMM ν = (m v, 0)) give d̂_n = d (1 − (1 − K_o Ts)^n) exactly, and the angular
// part tends to minus the jets' moment, which the readings do not show; with K_o = 0
// nothing is estimated and the solution is the spec controller's, bit for bit.
TEST(FlightController, WrenchEstimateFollowsAConstantModelError) {
  Fixture f(10, 0.0);
  FlightControllerSettings s;
  s.estimation.wrench_observer_gain = 2.0;
  FlightController c(f.m, s), spec(f.m);
  signals::ActuatorCommand cmd_spec = f.cmd;
  dynamics::FloatingBaseDynamics dyn(f.m);
  dyn.update(f.q, f.T);
  const double m = dyn.totalMass(), Ts = 0.01;
  const Vec3 d(3.0, -2.0, 8.0);  // [N] e.g. a 0.8 kg lighter plant
  Vec3 v = Vec3::Zero();
  for (int n = 0; n < 200; ++n) {
    f.readings.v_WB = v;
    c.step(Ts * n, f.readings, f.status, f.ref, f.cmd, f.diag);
    const Vec3 expected = d * (1.0 - std::pow(1.0 - 2.0 * Ts, n));
    ASSERT_LT((c.wrenchEstimate().head<3>() - expected).norm(), 1e-9 * (1.0 + d.norm())) << n;
    // the readings' angular momentum stays 0: the missing moment is minus the jets' moment about the CoM
    const Vec3 moment = -(dyn.jetMap() * f.T).tail<3>() * (1.0 - std::pow(1.0 - 2.0 * Ts, n));
    ASSERT_LT((c.wrenchEstimate().tail<3>() - moment).norm(), 1e-9 * (1.0 + moment.norm())) << n;
    Vec3 l_dot = (dyn.jetMap() * f.T).head<3>() + d;
    l_dot.z() -= m * 9.81;
    v += Ts * l_dot / m;
  }
  EXPECT_GT(c.wrenchEstimate().head<3>().norm(), 0.98 * d.norm());  // after 2 s at 2/s: 1 − e^−4
  f.readings.v_WB.setZero();
  FlightController off(f.m);  // K_o = 0 (the spec) against a controller without the estimate in its settings
  FlightControllerSettings zero;
  zero.estimation.wrench_observer_gain = 0.0;
  FlightController off_explicit(f.m, zero);
  signals::ActuatorCommand a = f.cmd, b = f.cmd;
  off.step(0.0, f.readings, f.status, f.ref, a, f.diag);
  off_explicit.step(0.0, f.readings, f.status, f.ref, b, f.diag);
  EXPECT_EQ(off_explicit.wrenchEstimate(), Vec6::Zero());
  EXPECT_EQ(a.thrust_rate_Nps, b.thrust_rate_Nps);
  EXPECT_EQ(a.joint_velocity, b.joint_velocity);
  spec.step(0.0, f.readings, f.status, f.ref, cmd_spec, f.diag);
  EXPECT_EQ(cmd_spec.joint_velocity, a.joint_velocity);
}

// §4.9: a failed solve (NaN in the readings) keeps the previous u and is counted.
TEST(FlightController, FailedSolveKeepsThePreviousSolution) {
  Fixture f(8);
  FlightController c(f.m);
  c.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  ASSERT_EQ(f.diag.qp_failures, 0);
  const Eigen::VectorXd u0 = c.solution();
  f.readings.thrust_N[2] = std::nan("");
  c.step(0.01, f.readings, f.status, f.ref, f.cmd, f.diag);
  EXPECT_NE(f.diag.qp_status, qp::Status::Solved);
  EXPECT_EQ(f.diag.qp_failures, 1);
  EXPECT_EQ((c.solution() - u0).norm(), 0.0);
  EXPECT_EQ((f.cmd.thrust_rate_Nps - u0.head(4)).norm(), 0.0);
}

// I_0 is frozen at the first call; a later reset keeps it.
TEST(FlightController, FrozenInertiaIsTakenAtTheFirstCallOnly) {
  Fixture f(9);
  FlightController c(f.m);
  c.step(0.0, f.readings, f.status, f.ref, f.cmd, f.diag);
  const Mat3 I0 = c.frozenInertia();
  f.q.s[4] += 0.5;  // move an arm
  f.fillReadings();
  c.reset(f.readings);
  c.step(0.01, f.readings, f.status, f.ref, f.cmd, f.diag);
  EXPECT_EQ((c.frozenInertia() - I0).norm(), 0.0);
}

// Test 4: step() allocates nothing after warm-up.
TEST(FlightController, StepDoesNotAllocateAfterWarmUp) {
  Fixture f(11);
  FlightController c(f.m);
  for (int k = 0; k < 3; ++k) c.step(0.01 * k, f.readings, f.status, f.ref, f.cmd, f.diag);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  const long before = test::heapAllocations();
  for (int k = 3; k < 60; ++k) {
    f.readings.thrust_N[k % 4] += 2.0 * d(rng);
    f.readings.s[k % 23] += 0.01 * d(rng);
    if (k == 30) f.status[2] = 1;
    c.step(0.01 * k, f.readings, f.status, f.ref, f.cmd, f.diag);
  }
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_EQ(f.diag.qp_failures, 0);
}
