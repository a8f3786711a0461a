// The run's metric units (telemetry/metrics.hpp) on hand-made frames: detection latencies and false alarms,
// error statistics, the ground phases' touchdown record, and each survival criterion with its reason.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "jetsim/telemetry/metrics.hpp"

using namespace jetsim;
using namespace jetsim::telemetry;

TEST(DetectionTracker, LatenciesFromOnsetAndFalseAlarmsBeforeIt) {
  DetectionTracker d(2, 8);
  d.recordFault(1, "shutdown", 15.0, true);
  d.recordFault(1, "clear", 30.0, false);
  EXPECT_DOUBLE_EQ(d.firstFaultTime(), 15.0);
  Eigen::VectorXi status(2);
  status << 1, 0;  // jet 0 never faulted: a false alarm
  d.observe(10.0, status);
  status << 0, 1;  // jet 1 flagged before its onset: another
  d.observe(14.0, status);
  status << 0, 1;
  d.observe(15.2, status);
  status << 0, 2;
  d.observe(15.5, status);
  Summary s;
  d.fill(s);
  EXPECT_EQ(s.false_alarms, 2);
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[1].kind, "clear");
  ASSERT_EQ(s.detection.size(), 1u);  // a clear is not detected
  EXPECT_EQ(s.detection[0].status1_t_s, 15.2);
  EXPECT_EQ(s.detection[0].status2_t_s, 15.5);
}

TEST(ErrorStatistics, MaximaAfterTheFaultAndMeansOfTheLastTenSeconds) {
  ErrorStatistics e(30.0, 4, 100.0);
  TelemetryFrame f;
  auto at = [&](double lin, double ang, double joint) {
    f.linear_momentum_error = lin;
    f.angular_momentum_error = ang;
    f.joint_error = joint;
  };
  at(30.0, 40.0, 9.0);  // before the fault: counts only for the CoM and attitude maxima
  f.com_error = 0.2;
  e.record(f, 5.0, 15.0);
  at(3.0, 4.0, 1.0);
  f.com_error = 0.1;
  e.record(f, 16.0, 15.0);
  at(0.6, 0.8, 0.5);
  e.record(f, 25.0, 15.0);
  at(0.0, 0.0, 0.1);
  e.record(f, 29.0, 15.0);
  Summary s;
  e.fill(s);
  EXPECT_DOUBLE_EQ(s.momentum_error_max_after_fault, 5.0);
  EXPECT_DOUBLE_EQ(s.joint_error_max_after_fault, 1.0);
  EXPECT_DOUBLE_EQ(s.momentum_error_mean_last_10s, 0.5);  // (1 + 0) / 2
  EXPECT_DOUBLE_EQ(s.joint_error_mean_last_10s, 0.3);
  EXPECT_DOUBLE_EQ(s.com_error_max_m, 0.2);
}

// An open-ended run (no duration) keeps its last 10 s in a ring: its means equal those of a run whose timeline
// ends at the same step, and its timing percentiles cover only its last kTimingSamples steps.
TEST(ErrorStatistics, OpenEndedRunKeepsTheLastTenSecondsAndBoundedTimings) {
  const long steps = 2000;
  ErrorStatistics finite(20.0, steps, 100.0), open(std::numeric_limits<double>::infinity(), 0, 100.0);
  TelemetryFrame f;
  for (long k = 1; k <= steps; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    f.linear_momentum_error = std::sin(t);
    f.angular_momentum_error = t < 12.0 ? 1.0 : 3.0;
    f.joint_error = 0.001 * static_cast<double>(k % 7);
    finite.record(f, t, -1.0);
    open.record(f, t, -1.0);
  }
  Summary a, b;
  finite.fill(a);
  open.fill(b);
  EXPECT_GT(a.momentum_error_mean_last_10s, 2.0);  // the window is the last 10 s, mostly after t = 12 s
  EXPECT_NEAR(b.momentum_error_mean_last_10s, a.momentum_error_mean_last_10s, 1e-12);
  EXPECT_NEAR(b.joint_error_mean_last_10s, a.joint_error_mean_last_10s, 1e-12);

  ErrorStatistics timing(std::numeric_limits<double>::infinity(), 0, 100.0);
  const long n = 360000;  // ErrorStatistics::kTimingSamples
  for (long k = 0; k < 2 * n; ++k) {
    f.qp_solve_time_us = k < n + n / 2 ? 1.0 : 5.0;  // the last half of the kept samples are slow
    f.controller_step_us = f.qp_solve_time_us;
    timing.record(f, 0.01 * static_cast<double>(k), -1.0);
  }
  Summary c;
  timing.fill(c);
  EXPECT_DOUBLE_EQ(c.qp_p99_us, 5.0);
  EXPECT_GE(c.qp_median_us, 1.0);
  EXPECT_LE(c.qp_median_us, 5.0);
  f.qp_solve_time_us = 5.0;
  for (long k = 0; k < n / 2 + 1; ++k) timing.record(f, 0.0, -1.0);  // now every kept sample is slow
  timing.fill(c);
  EXPECT_DOUBLE_EQ(c.qp_median_us, 5.0);
}

TEST(GroundMetrics, TouchdownSpeedIsTheFastestOfTheLastStepsBeforeContact) {
  GroundMetrics g;
  const Vec3 start[2] = {Vec3(0.0, 0.1, 0.5), Vec3(0.0, -0.1, 0.5)};
  g.start(false, start, 0.5, 100.0, 440.0, Eigen::VectorXd::Constant(4, 200.0));
  TelemetryFrame f;
  f.sole_tilt_deg[0] = 2.0;
  f.com_sole_offset_m[0] = 0.03;
  f.com_sole_offset_m[1] = 0.04;
  f.com_sole_offset_m[2] = 0.03;
  f.com_sole_offset_m[3] = -0.04;
  const double heights[] = {0.5, 0.49, 0.475, 0.46, 0.455};  // 1, 1.5, 1.5, 0.5 m/s
  double t = 0.0;
  for (double h : heights) g.record(t += 0.01, 0, true, Vec3(0, 0.1, h), Vec3(0, -0.1, h), h, f, false);
  EXPECT_FALSE(g.summary().touchdown_t_s);
  g.record(t += 0.01, 2, true, Vec3(0, 0.1, 0.454), Vec3(0, -0.1, 0.454), 0.454, f, true);
  ASSERT_TRUE(g.summary().touchdown_t_s);
  EXPECT_DOUBLE_EQ(*g.summary().touchdown_t_s, t);
  EXPECT_NEAR(g.summary().touchdown_speed_mps, 1.5, 1e-9);
  EXPECT_DOUBLE_EQ(g.summary().touchdown_sole_tilt_deg[0], 2.0);
  EXPECT_NEAR(g.summary().touchdown_com_offset_m, 0.03, 1e-12);  // mean of the two offsets
  EXPECT_NEAR(g.summary().touchdown_com_sole_distance_m[0], 0.05, 1e-12);
  EXPECT_NEAR(g.summary().after_touchdown_phase_s[2], 0.01, 1e-12);
  EXPECT_FALSE(g.summary().liftoff_t_s);  // it did not start on the ground
}

TEST(GroundMetrics, FeetSlipIsMeasuredUntilLiftOff) {
  GroundMetrics g;
  const Vec3 start[2] = {Vec3(0.0, 0.1, 0.0), Vec3(0.0, -0.1, 0.0)};
  g.start(true, start, 0.0, 100.0, 440.0, Eigen::VectorXd::Constant(4, 200.0));
  TelemetryFrame f;
  g.record(0.01, 2, false, Vec3(0.003, 0.104, 0.0), Vec3(0.0, -0.1, 0.0), 0.0, f, true);
  g.record(0.02, 0, false, Vec3(0.3, 0.1, 0.1), Vec3(0.3, -0.1, 0.1), 0.1, f, false);  // lift-off
  g.record(0.03, 1, false, Vec3(0.9, 0.1, 0.0), Vec3(0.0, -0.1, 0.0), 0.0, f, true);   // after it: not slip
  ASSERT_TRUE(g.summary().liftoff_t_s);
  EXPECT_DOUBLE_EQ(*g.summary().liftoff_t_s, 0.02);
  EXPECT_NEAR(g.summary().feet_slip_before_liftoff_m, 0.005, 1e-12);
  EXPECT_FALSE(g.summary().touchdown_t_s);  // contact again, but not in a landing
}

TEST(SurvivalJudge, EachCriterionNamesItselfAndTheTime) {
  TelemetryFrame f;
  f.com = Vec3(0.0, 0.0, 1.0);
  auto judged = [&](auto&& change, const char* criterion, const char* text) {
    SurvivalJudge judge(1.0);
    TelemetryFrame g = f;
    change(g);
    const auto r = judge.judge(g, 2.5);
    ASSERT_TRUE(r) << criterion;
    EXPECT_EQ(r->rfind(std::string(criterion) + ": ", 0), 0u) << *r;
    EXPECT_NE(r->find(text), std::string::npos) << *r;
    EXPECT_NE(r->find("at t = 2.5"), std::string::npos) << *r;
    ASSERT_TRUE(judge.summary().failed_criterion);
    EXPECT_EQ(*judge.summary().failed_criterion, criterion);
    EXPECT_EQ(judge.summary().failed_at_s, 2.5);
  };
  judged([](TelemetryFrame& g) { g.rpy = Vec3(0.0, 46.0 * M_PI / 180.0, 0.0); }, "tilt_deg", "reached 45 deg");
  judged([](TelemetryFrame& g) { g.attitude_error_rad = 61.0 * M_PI / 180.0; }, "attitude_error_deg", "60 deg");
  judged([](TelemetryFrame& g) { g.angular_rate_radps = 3.2; }, "angular_rate_radps", "3 rad/s (3.2)");
  judged([](TelemetryFrame& g) { g.com_error = 0.5; }, "com_error_m", "0.5 m");
  judged([](TelemetryFrame& g) { g.com.z() = -1.01; }, "com_drop_m", "2 m below");
  judged([](TelemetryFrame& g) { g.com_error = std::nan(""); }, "finite_state", "non-finite");
  SurvivalJudge judge(1.0);
  EXPECT_FALSE(judge.judge(f, 1.0));
  EXPECT_EQ(judge.bodyTouched("chest", 4.0), "body_contact: body 'chest' touched the ground at t = 4.000000 s");
  EXPECT_EQ(judge.summary().body_contact, "chest");
}

TEST(SurvivalJudge, KeepsEachCriterionsWorstValue) {
  SurvivalJudge judge(1.0);
  TelemetryFrame f;
  f.com = Vec3(0.0, 0.0, 0.9);
  f.angular_rate_radps = 1.5;
  f.attitude_error_rad = 0.2;
  f.rpy = Vec3(-0.1, 0.05, 1.0);  // a yaw error does not tilt
  EXPECT_FALSE(judge.judge(f, 0.0));
  f.angular_rate_radps = 0.5;
  f.com_error = 0.3;
  EXPECT_FALSE(judge.judge(f, 0.01));
  const auto& s = judge.summary();
  EXPECT_DOUBLE_EQ(s.angular_rate_radps, 1.5);
  EXPECT_DOUBLE_EQ(s.com_error_m, 0.3);
  EXPECT_NEAR(s.attitude_error_deg, 0.2 * 180.0 / M_PI, 1e-12);
  EXPECT_NEAR(s.tilt_deg, 0.1 * 180.0 / M_PI, 1e-12);
  EXPECT_NEAR(s.com_drop_m, 0.1, 1e-12);
  EXPECT_FALSE(s.failed_criterion);
}

TEST(SurvivalJudge, LimitsComeFromTheSettings) {
  SurvivalLimits limits;
  limits.tilt_deg = 10.0;
  SurvivalJudge strict(0.0, limits), loose(0.0);
  TelemetryFrame f;
  f.rpy = Vec3(11.0 * M_PI / 180.0, 0.0, 0.0);
  const auto r = strict.judge(f, 0.0);
  ASSERT_TRUE(r);
  EXPECT_NE(r->find("reached 10 deg"), std::string::npos) << *r;
  EXPECT_FALSE(loose.judge(f, 0.0));
}
