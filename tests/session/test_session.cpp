// Session (core/session): the Appendix C loop built from a scenario file — hover, the paper's arm-turbine
// shutdown with the real detector, and the runtime command queue.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

scenario::Scenario load(const std::string& name, const std::vector<std::string>& overrides) {
  return scenario::loadScenario(test::sourcePath("scenarios/" + name), overrides);
}

}  // namespace

TEST(Session, HoverFiveSecondsSurvives) {
  session::Session s(load("hover.json", {"duration_s=5"}));
  long frames = 0;
  double last_t = -1.0;
  s.run([&](const telemetry::TelemetryFrame& f) {
    ++frames;
    EXPECT_GT(f.t, last_t);
    last_t = f.t;
  });
  const telemetry::Summary sum = s.summary();
  std::printf(
      "[hover 5 s] survived %d, CoM err max %.4f m, attitude err max %.3f deg, realtime x%.2f, QP median %.0f us\n",
      sum.survived, sum.com_error_max_m, sum.attitude_error_max_deg, sum.realtime_factor, sum.qp_median_us);
  EXPECT_EQ(frames, 500);
  EXPECT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  EXPECT_FALSE(sum.failure_reason.has_value());
  EXPECT_DOUBLE_EQ(sum.sim_duration_s, 5.0);
  EXPECT_EQ(sum.false_alarms, 0);
  EXPECT_TRUE(sum.faults.empty());
  EXPECT_LT(sum.com_error_max_m, 0.05);
  EXPECT_LT(sum.attitude_error_max_deg, 5.0);
  EXPECT_EQ(sum.qp_failures, 0);
  EXPECT_EQ(sum.qp_solves, 500);
  EXPECT_NEAR(s.time(), 5.0, 1e-9);
}

TEST(Session, RightArmShutdownIsDetectedAndSurvived) {
  session::Session s(load("paper-right-arm-fault.json", {"duration_s=20"}));
  s.run();
  const telemetry::Summary sum = s.summary();
  ASSERT_EQ(sum.detection.size(), 1u);
  const telemetry::DetectionRecord& d = sum.detection[0];
  ASSERT_TRUE(d.status1_t_s.has_value());
  std::printf(
      "[right arm, 20 s] survived %d, status 1 latency %.3f s, status 2 latency %.3f s, false alarms %ld, "
      "CoM err max %.3f m, attitude err max %.2f deg, realtime x%.2f\n",
      sum.survived, *d.status1_t_s - d.onset_s, d.status2_t_s.value_or(-1.0) - d.onset_s, sum.false_alarms,
      sum.com_error_max_m, sum.attitude_error_max_deg, sum.realtime_factor);
  RecordProperty("status1_latency_s", std::to_string(*d.status1_t_s - d.onset_s));
  EXPECT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  EXPECT_EQ(d.jet, 1);
  EXPECT_DOUBLE_EQ(d.onset_s, 15.0);
  EXPECT_NEAR(*d.status1_t_s - d.onset_s, 0.30, 0.06);
  EXPECT_TRUE(d.status2_t_s.has_value());
  EXPECT_EQ(sum.false_alarms, 0);
  ASSERT_EQ(sum.faults.size(), 1u);
  EXPECT_EQ(sum.faults[0].kind, "shutdown");
  EXPECT_LT(sum.com_error_max_m, 1.0);
}

TEST(Session, AClearedJetIsReArmedAndFliesAgain) {
  // shutdown at 2 s, clear at 8 s: off (and staying off) in between, healthy and carrying thrust again after
  session::Session s(load("hover.json", {"duration_s=20", R"(faults=[{"t_s": 2, "jet": 1, "kind": "shutdown"},
                                                   {"t_s": 8, "jet": 1, "kind": "clear"}])"}));
  bool off_before_clear = false, flapped = false;
  int status_at_end = -1;
  double thrust_late = 0.0;
  while (s.tick()) {
    const double t = s.time();
    const int st = s.frame().status[1];
    if (t > 3.5 && t < 8.0) {
      off_before_clear = off_before_clear || st == 2;
      flapped = flapped || (off_before_clear && st != 2);
    }
    if (t > 18.0) thrust_late = std::max(thrust_late, s.frame().thrust_true_N[1]);
    status_at_end = st;
  }
  const telemetry::Summary sum = s.summary();
  EXPECT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  EXPECT_TRUE(off_before_clear);
  EXPECT_FALSE(flapped);
  EXPECT_EQ(status_at_end, 0);
  EXPECT_GT(thrust_late, 20.0);  // the controller uses the restored jet again (0 N while it was off)
  EXPECT_EQ(sum.false_alarms, 0);
}

TEST(Session, CommandQueuePausesInjectsAndStops) {
  session::Session s(load("hover.json", {"duration_s=2"}));
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(s.tick());
  s.commands().push(session::SessionCommand::pause());
  ASSERT_TRUE(s.tick());
  EXPECT_TRUE(s.paused());
  EXPECT_EQ(s.steps(), 10);  // paused: no step
  signals::FaultEvent e;
  e.jet = 0;
  e.kind = signals::FaultKind::Stuck;
  s.commands().push(session::SessionCommand::injectFault(e));
  s.commands().push(session::SessionCommand::resume());
  ASSERT_TRUE(s.tick());
  EXPECT_EQ(s.steps(), 11);
  EXPECT_EQ(s.plant().truth().fault[0], signals::FaultKind::Stuck);
  std::thread producer([&] { s.commands().push(session::SessionCommand::stop()); });
  producer.join();
  EXPECT_FALSE(s.tick());
  EXPECT_TRUE(s.finished());
  const telemetry::Summary sum = s.summary();
  EXPECT_FALSE(sum.survived);
  ASSERT_TRUE(sum.failure_reason.has_value());
  EXPECT_NE(sum.failure_reason->find("stopped"), std::string::npos);
  ASSERT_EQ(sum.faults.size(), 1u);
  EXPECT_NEAR(sum.faults[0].t_s, 0.10, 1e-9);
  EXPECT_EQ(sum.faults[0].kind, "stuck");
}

// An open-ended scenario (the service's default) has no last step: it flies until a stop, which ends it as
// survived (a stop interrupts a run with a timeline, the test above), and a tick still allocates nothing.
TEST(Session, OpenEndedRunFliesUntilStoppedAndSurvives) {
  const scenario::Scenario sc = load("hover-until-stopped.json", {});
  ASSERT_TRUE(sc.openEnded());
  session::Session s(sc);
  EXPECT_GT(s.totalSteps(), 1000000000L);
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(s.tick());
  const long before = test::heapAllocations();
  for (int i = 0; i < 250; ++i) ASSERT_TRUE(s.tick());
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_FALSE(s.finished());
  s.commands().push(session::SessionCommand::stop());
  EXPECT_FALSE(s.tick());
  EXPECT_TRUE(s.finished());
  const telemetry::Summary sum = s.summary();
  EXPECT_TRUE(sum.survived);
  EXPECT_FALSE(sum.failure_reason.has_value());
  EXPECT_NEAR(sum.sim_duration_s, 3.0, 1e-9);
  EXPECT_GT(sum.momentum_error_mean_last_10s, 0.0);  // the last 10 s of an open-ended run: what it flew
}

// House rule: after warm-up, a control tick (sense, detector, controller, plant, telemetry, metrics)
// does not allocate — also across a fault onset.
TEST(Session, TickDoesNotAllocateAfterWarmUp) {
  session::Session s(load("paper-right-arm-fault.json", {"duration_s=3", "faults[0].t_s=1"}));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(s.tick());
  const long before = test::heapAllocations();
  for (int i = 0; i < 150; ++i) ASSERT_TRUE(s.tick());
  EXPECT_EQ(test::heapAllocations() - before, 0);
}

// The paper's scenarios (both faults and the nominal flight, full timeline) on the real iRonCub-Mk1_1 URDF,
// by a scenario override of the robot.
TEST(Session, PaperScenariosSurviveOnTheRealUrdf) {
  if (!test::sharedExists("models/iRonCub-Mk1_1/model.urdf"))
    GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1/model.urdf not present: skipped";
  const std::vector<std::string> real = {
      "robot.urdf=" + test::sharedPath("models/iRonCub-Mk1_1/model.urdf"),
      "robot.jets=" + test::sourcePath("scenarios/robots/iRonCub-Mk1_1/jets.json"),
      "robot.controlled_joints=" + test::sourcePath("scenarios/robots/iRonCub-Mk1_1/joints.json")};
  for (const char* name : {"paper-right-arm-fault.json", "paper-left-back-fault.json", "nominal-flight.json"}) {
    SCOPED_TRACE(name);
    session::Session s(load(name, real));
    s.run();
    const telemetry::Summary sum = s.summary();
    EXPECT_TRUE(sum.survived) << sum.failure_reason.value_or("");
    EXPECT_EQ(sum.false_alarms, 0);
    if (std::string(name) == "nominal-flight.json") {
      EXPECT_TRUE(sum.detection.empty());
      continue;
    }
    ASSERT_EQ(sum.detection.size(), 1u);
    ASSERT_TRUE(sum.detection[0].status1_t_s.has_value());
    EXPECT_NEAR(*sum.detection[0].status1_t_s - sum.detection[0].onset_s, 0.30, 0.06);
    EXPECT_LT(sum.com_error_max_m, 1.0);
  }
}

TEST(Session, AYawTurnFasterThanTheRateLimitFailsByItsNamedCriterion) {
  // nominal flight turns left from 29 s to 31 s at about 0.5 rad/s: a 0.3 rad/s limit ends the run in that turn
  session::Session s(load("nominal-flight.json", {"survival.angular_rate_radps=0.3"}));
  s.run();
  const telemetry::Summary sum = s.summary();
  ASSERT_FALSE(sum.survived);
  ASSERT_TRUE(sum.failure_reason);
  EXPECT_EQ(sum.failure_reason->rfind("angular_rate_radps: |omega| reached 0.3 rad/s", 0), 0u) << *sum.failure_reason;
  ASSERT_TRUE(sum.survival.failed_criterion);
  EXPECT_EQ(*sum.survival.failed_criterion, "angular_rate_radps");
  ASSERT_TRUE(sum.survival.failed_at_s);
  EXPECT_GT(*sum.survival.failed_at_s, 29.0);
  EXPECT_LT(*sum.survival.failed_at_s, 31.5);
  EXPECT_GE(sum.survival.angular_rate_radps, 0.3);
  EXPECT_LT(sum.survival.attitude_error_deg, sum.survival.limits.attitude_error_deg);
  // the same flight under the default limits survives, every criterion's worst value under its limit
  session::Session d(load("nominal-flight.json", {}));
  d.run();
  const telemetry::Summary ok = d.summary();
  EXPECT_TRUE(ok.survived) << ok.failure_reason.value_or("");
  EXPECT_LT(ok.survival.angular_rate_radps, ok.survival.limits.angular_rate_radps);
  EXPECT_GT(ok.survival.angular_rate_radps, 0.3);
  EXPECT_LT(ok.survival.com_error_m, ok.survival.limits.com_error_m);
}

TEST(Session, AYawSpinFailsByTheAttitudeErrorWhileTheTiltStaysSmall) {
  // both back nozzles tilted 5 deg about their x axes: a yaw moment the controller does not model; with the spec's
  // controller (no wrench estimate) the robot turns away in yaw while staying level, which the first wave's
  // roll/pitch criteria never caught
  session::Session s(load("hover.json", {"plant.jet_axis_tilt_deg=[0,0,5,5]", "controller.wrench_observer_gain=0"}));
  s.run();
  const telemetry::Summary sum = s.summary();
  ASSERT_FALSE(sum.survived);
  ASSERT_TRUE(sum.failure_reason);
  EXPECT_EQ(sum.failure_reason->rfind("attitude_error_deg:", 0), 0u) << *sum.failure_reason;
  ASSERT_TRUE(sum.survival.failed_criterion);
  EXPECT_EQ(*sum.survival.failed_criterion, "attitude_error_deg");
  EXPECT_GE(sum.survival.attitude_error_deg, sum.survival.limits.attitude_error_deg);
  EXPECT_LT(sum.survival.tilt_deg, 15.0);  // level: the error is yaw
  EXPECT_LT(sum.survival.com_error_m, sum.survival.limits.com_error_m);
  EXPECT_GT(std::abs(s.frame().rpy[2]), 45.0 * control::kDegToRad);
  // the scenarios' wrench estimate learns the moment and holds the yaw (docs/architecture.md "The wrench estimate")
  session::Session held(load("hover.json", {"plant.jet_axis_tilt_deg=[0,0,5,5]"}));
  held.run();
  const telemetry::Summary ok = held.summary();
  EXPECT_TRUE(ok.survived) << ok.failure_reason.value_or("");
  EXPECT_LT(std::abs(held.frame().rpy[2]), 10.0 * control::kDegToRad);  // at the end of the hover
}

// docs/architecture.md "The wrench estimate": on a plant 5 % lighter than the controller's model the estimate
// recovers the missing weight, 0.05 m g upwards, and no moment; the CoM stays on its reference.
TEST(Session, WrenchEstimateRecoversTheWeightOfALighterPlant) {
  session::Session s(load("hover.json", {"duration_s=10", "plant.mass_scale=0.95"}));
  s.run();
  const Vec6& d = s.frame().wrench_estimate;
  const double expected = 0.05 * s.robot().totalMass() * s.scenario().plant.world.gravity;
  EXPECT_NEAR(d[2], expected, 0.02 * expected);
  EXPECT_LT(d.head<2>().norm(), 0.5);                           // [N]
  EXPECT_LT(d.tail<3>().norm(), 0.1);                           // [N m]
  EXPECT_LT((s.frame().com - s.frame().com_ref).norm(), 0.02);  // [m]: no standing error
  EXPECT_TRUE(s.summary().survived) << s.summary().failure_reason.value_or("");
}

TEST(Session, DelayedSensorsShowTheControllerTheReadingsOfKStepsAgo) {
  // the plant starts identical in both runs (the same noise draws): with a 3-step delay the frames hold the start
  // reading for 3 steps, then show the undelayed run's first reading; after that the commands differ
  std::vector<Vec3> now, delayed;
  for (const char* delay : {"sensors.delay_steps=0", "sensors.delay_steps=3"}) {
    session::Session s(load("hover.json", {"duration_s=0.1", delay, "sensor_noise.base_position_m=0.001"}));
    std::vector<Vec3>& out = std::string(delay).back() == '0' ? now : delayed;
    s.run([&](const telemetry::TelemetryFrame& f) { out.push_back(f.base_position); });
    EXPECT_EQ(s.summary().perturbation.sensor_delay_steps, std::string(delay).back() - '0');
  }
  ASSERT_GE(now.size(), 6u);
  ASSERT_EQ(now.size(), delayed.size());
  EXPECT_EQ(delayed[1], delayed[0]);
  EXPECT_EQ(delayed[2], delayed[0]);
  EXPECT_EQ(delayed[3], now[0]);
  EXPECT_NE(delayed[0], now[0]);  // the start reading is a draw of its own
  EXPECT_NE(now[1], now[0]);      // the noise moves the readings each step: the equalities above are not trivial
}

TEST(Session, PlantPerturbationsReachThePlantOnlyAndTheSummary) {
  session::Session s(load("hover.json", {"duration_s=0.05", "plant.mass_scale=1.2", "plant.com_offset_m=[0.01,0,0]",
                                         "plant.jet_thrust_gain=[1,0.9,1,1]", "plant.jet_axis_tilt_deg=[0,0,2,0]",
                                         "sensors.gyro_bias_radps=[0,0,0.01]"}));
  s.run();
  const double m_controller = s.robot().totalMass(), m_plant = s.plant().model().totalMass();
  EXPECT_NEAR(m_plant, 1.2 * m_controller, 1e-9);
  EXPECT_NEAR(s.controller().dynamics().totalMass(), m_controller, 1e-9);
  const telemetry::Summary::Perturbation& p = s.summary().perturbation;
  EXPECT_DOUBLE_EQ(p.mass_scale, 1.2);
  EXPECT_DOUBLE_EQ(p.com_offset_m[0], 0.01);
  EXPECT_EQ(p.jet_thrust_gain, (std::vector<double>{1.0, 0.9, 1.0, 1.0}));
  EXPECT_EQ(p.jet_axis_tilt_deg, (std::vector<double>{0.0, 0.0, 2.0, 0.0}));
  EXPECT_DOUBLE_EQ(p.gyro_bias_radps[2], 0.01);
  EXPECT_THROW(load("hover.json", {"plant.jet_thrust_gain=[1,2.5,1,1]"}), jetsim::InputError);
  EXPECT_THROW(session::Session(load("hover.json", {"plant.jet_thrust_gain=[1,1]"})), jetsim::InputError);
}

// A partial loss on the engine model reaches every output: the frame's capacity (log.csv capacity_k), the
// detection record and summary.json's detection[] (status 4, final_status, estimated_capacity_fraction).
TEST(Session, APartialLossIsReportedWithItsCapacityEstimate) {
  session::Session s(load("paper-right-arm-fault.json", {"turbine.model=engine", "faults.0.kind=partial",
                                                         "faults.0.fraction=0.6", "faults.0.t_s=2", "duration_s=5"}));
  double capacity_before = 0.0;
  s.run([&](const telemetry::TelemetryFrame& f) {
    if (f.t < 2.0 - 1e-9) capacity_before = f.capacity[1];
  });
  EXPECT_DOUBLE_EQ(capacity_before, 1.0);
  EXPECT_NEAR(s.frame().capacity[1], 0.6, 0.01);
  EXPECT_EQ(s.frame().status[1], 4);
  const telemetry::Summary sum = s.summary();
  ASSERT_EQ(sum.detection.size(), 1u);
  EXPECT_EQ(sum.detection[0].first_status, 4);
  EXPECT_EQ(sum.detection[0].final_status, 4);
  ASSERT_TRUE(sum.detection[0].estimated_capacity_fraction.has_value());
  EXPECT_NEAR(*sum.detection[0].estimated_capacity_fraction, 0.6, 0.01);
  const std::string json = telemetry::summaryJson(sum);
  EXPECT_NE(json.find("\"status\": 4"), std::string::npos) << json;
  const std::string key = "\"estimated_capacity_fraction\": ";
  const std::size_t at = json.find(key);
  ASSERT_NE(at, std::string::npos) << json;
  EXPECT_NEAR(std::strtod(json.c_str() + at + key.size(), nullptr), 0.6, 0.01) << json;
  EXPECT_EQ(sum.false_alarms, 0);
}
