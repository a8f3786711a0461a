// Closed loop (controller-spec §4, Appendix C): the flight controller at 100 Hz flying the plant (ideal
// turbines, no ground, 1 ms physics). Hover at the initial posture, then the loss of a turbine.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "jetsim/control/flight_controller.hpp"
#include "jetsim/dynamics/static_balance.hpp"
#include "jetsim/sim/plant.hpp"
#include "servoed_plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct FlightRecord {
  double max_com_error_after_settling = 0.0;
  double max_roll_pitch_deg = 0.0;
  double max_com_error = 0.0;
  double min_thrust = 1e9, max_thrust_ratio = 0.0;  // min T, max T/T_max
  long qp_failures = 0;
  int max_qp_iterations = 0;
  double max_solve_time_us = 0.0;
  double final_com_error = 0.0;
  double max_linear_momentum_error = 0.0;
  double max_angular_momentum_error = 0.0;
};

/// Runs the loop from t0 to t1. status_of(t) gives the per-jet status the controller is told.
template <typename StatusOf>
void fly(test::ServoedPlant& plant, control::FlightController& controller, const control::FlightReferences& ref, double t1,
         double settle_time, StatusOf status_of, FlightRecord& rec) {
  const model::RobotModel& m = plant.model();
  const int K = static_cast<int>(m.jets.size());
  signals::SensorReadings readings(m.dofs(), K);
  signals::ActuatorCommand cmd(m.dofs(), K);
  control::FlightDiagnostics diag;
  Eigen::VectorXi status = Eigen::VectorXi::Zero(K);
  const Eigen::VectorXd& T_max = controller.effectiveThrustMax();
  Eigen::VectorXd T_max_nominal(K);
  for (int k = 0; k < K; ++k) T_max_nominal[k] = m.jets[static_cast<std::size_t>(k)].max_thrust_N;
  (void)T_max;
  while (plant.time() < t1 - 1e-9) {
    const double t = plant.time();
    plant.sense(readings);
    status_of(t, status);
    controller.step(t, readings, status, ref, cmd, diag);
    plant.apply(cmd);
    plant.step(10);

    const Vec3 rpy = rpyFromRotation(readings.R_WB);
    rec.max_roll_pitch_deg =
        std::max({rec.max_roll_pitch_deg, std::abs(rpy[0]) * kRadToDeg, std::abs(rpy[1]) * kRadToDeg});
    rec.max_com_error = std::max(rec.max_com_error, diag.com_error);
    if (t >= settle_time) rec.max_com_error_after_settling = std::max(rec.max_com_error_after_settling, diag.com_error);
    rec.final_com_error = diag.com_error;
    rec.min_thrust = std::min(rec.min_thrust, readings.thrust_N.minCoeff());
    rec.max_thrust_ratio =
        std::max(rec.max_thrust_ratio, (readings.thrust_N.array() / T_max_nominal.array()).maxCoeff());
    rec.qp_failures = diag.qp_failures;
    rec.max_qp_iterations = std::max(rec.max_qp_iterations, diag.qp_iterations);
    rec.max_solve_time_us = std::max(rec.max_solve_time_us, diag.qp_solve_time_us);
    rec.max_linear_momentum_error = std::max(rec.max_linear_momentum_error, diag.linear_momentum_error);
    rec.max_angular_momentum_error = std::max(rec.max_angular_momentum_error, diag.angular_momentum_error);
  }
}

struct HoverSetup {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings plant_settings;
  Configuration q0;
  Eigen::VectorXd T0;
  control::FlightReferences ref;

  HoverSetup() {
    plant_settings.world.ground = false;
    plant_settings.turbine.model = sim::TurbineModel::Ideal;
    q0 = Configuration::zero(m.dofs());
    q0.s = test::initialPosture(m);
    q0.p_WB = Vec3(0.0, 0.0, 5.0);
    T0 = dynamics::staticBalanceThrusts(m, q0);
    dynamics::FloatingBaseDynamics dyn(m);
    dyn.update(q0, T0);
    ref.p_d = dyn.com();
    ref.R_d = q0.R_WB;
    ref.s_d = q0.s;
  }
};

void print(const char* name, const FlightRecord& r) {
  std::printf(
      "[%s] max CoM err %.4f m (after settling %.4f m, final %.4f m), max |roll|,|pitch| %.3f deg, T in [%.2f N, "
      "%.3f T_max], QP failures %ld, max QP iterations %d, max solve %.0f us, max |l~| %.3f, max |w~| %.3f\n",
      name, r.max_com_error, r.max_com_error_after_settling, r.final_com_error, r.max_roll_pitch_deg, r.min_thrust,
      r.max_thrust_ratio, r.qp_failures, r.max_qp_iterations, r.max_solve_time_us, r.max_linear_momentum_error,
      r.max_angular_momentum_error);
}

}  // namespace

TEST(FlightControllerClosedLoop, HoversAtTheInitialPosture) {
  HoverSetup h;
  ASSERT_TRUE((h.T0.array() > 0.0).all()) << h.T0.transpose();
  test::ServoedPlant plant(h.m, h.plant_settings);
  plant.reset(h.q0, Velocity::Zero(h.m.nv()), h.T0);
  control::FlightController controller(h.m);
  FlightRecord rec;
  fly(
      plant, controller, h.ref, 5.0, 1.0, [](double, Eigen::VectorXi&) {}, rec);
  print("hover", rec);
  RecordProperty("max_com_error_after_settling_m", std::to_string(rec.max_com_error_after_settling));
  RecordProperty("max_roll_pitch_deg", std::to_string(rec.max_roll_pitch_deg));
  EXPECT_LT(rec.max_com_error_after_settling, 0.05);
  EXPECT_LT(rec.max_roll_pitch_deg, 10.0);
  EXPECT_EQ(rec.qp_failures, 0);
  EXPECT_GE(rec.min_thrust, 0.0);
  EXPECT_LE(rec.max_thrust_ratio, 1.0 + 1e-9);
}

// Shutdown of jet 2 (index 1, right arm) at 2 s; the controller is told "fault" from 2.3 s (about the
// detector's delay, spec §3.3). The robot must survive 5 s after the fault.
TEST(FlightControllerClosedLoop, SurvivesTheLossOfAnArmTurbine) {
  HoverSetup h;
  test::ServoedPlant plant(h.m, h.plant_settings);
  plant.reset(h.q0, Velocity::Zero(h.m.nv()), h.T0);
  signals::FaultEvent fault;
  fault.t = 2.0;
  fault.jet = 1;
  fault.kind = signals::FaultKind::Shutdown;
  plant.schedule(fault);
  control::FlightController controller(h.m);
  FlightRecord before, after;
  const auto status_of = [](double t, Eigen::VectorXi& status) { status[1] = t >= 2.3 - 1e-9 ? 1 : 0; };
  fly(plant, controller, h.ref, 2.0, 1.0, status_of, before);
  fly(plant, controller, h.ref, 7.0, 7.0, status_of, after);
  print("before fault", before);
  print("after fault", after);
  RecordProperty("fault_max_com_error_m", std::to_string(after.max_com_error));
  RecordProperty("fault_max_roll_pitch_deg", std::to_string(after.max_roll_pitch_deg));
  EXPECT_LT(after.max_roll_pitch_deg, 45.0);
  EXPECT_LT(after.max_com_error, 1.0);
  EXPECT_EQ(after.qp_failures, 0);
  EXPECT_GE(after.min_thrust, 0.0);
  EXPECT_LE(after.max_thrust_ratio, 1.0 + 1e-9);
}

// Appendix C loop with the real detector: readings → detector (RPM residual, previous QP command) →
// controller → plant. Shutdown of each of the four jets in hover at 3 s.
#include "jetsim/fault/rpm_fault_detector.hpp"

namespace {

struct DetectedFlight {
  double status1_t = -1.0, status2_t = -1.0;
  int false_alarms = 0;
  double thrust_at_fault = 0.0, final_faulty_thrust = -1.0;
  FlightRecord rec;
};

DetectedFlight flyWithDetector(int faulty_jet, double t_fault, double t_end) {
  HoverSetup h;
  test::ServoedPlant plant(h.m, h.plant_settings);
  plant.reset(h.q0, Velocity::Zero(h.m.nv()), h.T0);
  signals::FaultEvent fault;
  fault.t = t_fault;
  fault.jet = faulty_jet;
  fault.kind = signals::FaultKind::Shutdown;
  plant.schedule(fault);
  control::FlightController controller(h.m);
  fault::RpmFaultDetector detector(h.m.jets);
  const int K = static_cast<int>(h.m.jets.size());
  signals::SensorReadings readings(h.m.dofs(), K);
  signals::ActuatorCommand cmd(h.m.dofs(), K);
  control::FlightDiagnostics diag;
  Eigen::VectorXi status = Eigen::VectorXi::Zero(K);
  plant.sense(readings);
  detector.reset(readings.thrust_N);
  DetectedFlight out;
  while (plant.time() < t_end - 1e-9) {
    const double t = plant.time();
    plant.sense(readings);
    if (std::abs(t - t_fault) < 1e-9) out.thrust_at_fault = readings.thrust_N[faulty_jet];
    const auto& health = detector.update(t, readings.rpm, cmd.thrust_rate_Nps);  // cmd: previous QP output
    for (int k = 0; k < K; ++k) {
      status[k] = static_cast<int>(health[static_cast<std::size_t>(k)].status);
      if (status[k] != 0 && (k != faulty_jet || t < t_fault)) ++out.false_alarms;
    }
    if (status[faulty_jet] != 0 && out.status1_t < 0) out.status1_t = t;
    if (status[faulty_jet] == 2 && out.status2_t < 0) out.status2_t = t;
    controller.step(t, readings, status, h.ref, cmd, diag);
    plant.apply(cmd);
    plant.step(10);
    const Vec3 rpy = rpyFromRotation(readings.R_WB);
    out.rec.max_roll_pitch_deg =
        std::max({out.rec.max_roll_pitch_deg, std::abs(rpy[0]) * kRadToDeg, std::abs(rpy[1]) * kRadToDeg});
    out.rec.max_com_error = std::max(out.rec.max_com_error, diag.com_error);
    out.rec.qp_failures = diag.qp_failures;
    for (int k = 0; k < K; ++k)
      out.rec.max_thrust_ratio =
          std::max(out.rec.max_thrust_ratio, readings.thrust_N[k] / h.m.jets[static_cast<std::size_t>(k)].max_thrust_N);
  }
  out.final_faulty_thrust = plant.truth().thrust_N[faulty_jet];
  return out;
}

}  // namespace

TEST(FlightControllerClosedLoop, DetectsAndSurvivesTheShutdownOfEachJet) {
  const double t_fault = 3.0;
  for (int jet = 0; jet < 4; ++jet) {
    SCOPED_TRACE("jet " + std::to_string(jet + 1));
    const DetectedFlight f = flyWithDetector(jet, t_fault, t_fault + 6.0);
    std::printf(
        "[jet %d] status 1 after %.2f s, status 2 after %.2f s (T at fault %.1f N → expected %.2f s), false "
        "alarms %d, max |roll|,|pitch| %.1f deg, max CoM err %.3f m, QP failures %ld, max T/T_max %.3f\n",
        jet + 1, f.status1_t - t_fault, f.status2_t - t_fault, f.thrust_at_fault, f.thrust_at_fault / 150.0,
        f.false_alarms, f.rec.max_roll_pitch_deg, f.rec.max_com_error, f.rec.qp_failures, f.rec.max_thrust_ratio);
    EXPECT_EQ(f.false_alarms, 0);
    EXPECT_NEAR(f.status1_t - t_fault, 0.30, 0.06);                         // paper: detected after 0.3 s
    EXPECT_NEAR(f.status2_t - t_fault, f.thrust_at_fault / 150.0, 0.0101);  // off when its thrust reaches 0
    EXPECT_EQ(f.final_faulty_thrust, 0.0);
    EXPECT_LT(f.rec.max_roll_pitch_deg, 45.0);
    EXPECT_LT(f.rec.max_com_error, 1.0);
    EXPECT_LE(f.rec.max_thrust_ratio, 1.0 + 1e-9);
  }
}
