// Ground phases of a session (issue: from the ground and back): standing start, the contact QP's take-off,
// the landing descent with the feet-levelling task, and the ground checks of the scenario and the loop.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/telemetry/csv_log.hpp"
#include "jetsim/telemetry/summary.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

scenario::Scenario load(const std::string& name, const std::vector<std::string>& overrides) {
  return scenario::loadScenario(test::sourcePath("scenarios/" + name), overrides);
}

constexpr const char* kFromGround = "paper-right-arm-fault-from-ground.json";

}  // namespace

// Standing still until the take-off button (1 s), lift-off inside the button's window with the soles not
// slipping, then the climb: the contact QP's rows hold on every commanded wrench while both feet stand.
TEST(SessionGround, TakesOffFromStandingAndClimbs) {
  for (const char* seed : {"seed=1", "seed=4"}) {
    SCOPED_TRACE(seed);
    session::Session s(load(kFromGround, {"duration_s=9", "faults=[]", seed}));
    const double z_standing = s.frame().com.z();
    double max_thrust_standing = 0.0, max_row_violation_standing = -1e9;
    bool contact_qp_before_liftoff = true;
    long standing_frames = 0;
    s.run([&](const telemetry::TelemetryFrame& f) {
      if (f.t < 1.0) {
        ++standing_frames;
        EXPECT_EQ(f.contact_phase, 2) << "t = " << f.t;
        max_thrust_standing = std::max(max_thrust_standing, f.thrust_N.maxCoeff());
        max_row_violation_standing =
            std::max(max_row_violation_standing,
                     s.controller().contactConstraints().worstViolation(Mat3::Identity(), f.foot_wrench_cmd.head<6>()));
      }
      if (f.t < 3.0 && f.contact_phase == 2)
        contact_qp_before_liftoff = contact_qp_before_liftoff && f.takeoff == (f.t > 1.0);
    });
    const telemetry::Summary sum = s.summary();
    ASSERT_TRUE(sum.survived) << sum.failure_reason.value_or("");
    ASSERT_TRUE(sum.ground.enabled && sum.ground.started_on_ground);
    EXPECT_EQ(standing_frames, 100);
    EXPECT_LT(max_thrust_standing, 1.0);  // the feet carry the robot, the jets idle
    EXPECT_LE(max_row_violation_standing, 1e-6);
    EXPECT_TRUE(contact_qp_before_liftoff);
    ASSERT_TRUE(sum.ground.liftoff_t_s.has_value());
    EXPECT_GT(*sum.ground.liftoff_t_s, 1.0);
    EXPECT_LT(*sum.ground.liftoff_t_s, 5.0);
    EXPECT_LT(sum.ground.feet_slip_before_liftoff_m, 0.02);
    EXPECT_GT(s.frame().com.z(), z_standing + 1.0);  // climbing since 5 s
    EXPECT_LT(std::abs(s.frame().rpy[0]), 5.0 * M_PI / 180.0);
  }
}

// A landing from a hover 1 m up: the CoM reference descends no faster than landing_speed_max, the soles
// are levelled before the touchdown and the touchdown is slow.
TEST(SessionGround, LandingDescendsSlowlyWithLevelSoles) {
  session::Session s(load(kFromGround, {"duration_s=20", "faults=[]",
                                        R"(maneuvers=[{"start_s":1,"end_s":5,"maneuver":"takeoff"},)"
                                        R"({"start_s":5,"end_s":6,"maneuver":"up"},)"
                                        R"({"start_s":10,"end_s":10.5,"maneuver":"land"}])"}));
  const double v_max = s.scenario().references.landing_speed_max;
  double max_descent = 0.0, tilt_low = -1.0, prev_z = 0.0, prev_t = -1.0;
  bool touched = false;
  while (s.tick()) {
    const telemetry::TelemetryFrame& f = s.frame();
    if (f.t > 10.0 && !touched && prev_t > 0.0) {
      max_descent = std::max(max_descent, -(f.com_ref.z() - prev_z) / (f.t - prev_t));
      if (f.sole_clearance_m < 0.3 && tilt_low < 0.0) tilt_low = std::max(f.sole_tilt_deg[0], f.sole_tilt_deg[1]);
    }
    prev_z = f.com_ref.z();
    prev_t = f.t;
    if (s.summary().ground.touchdown_t_s) touched = true;
    if (touched) break;
  }
  const telemetry::Summary sum = s.summary();
  ASSERT_TRUE(touched);
  EXPECT_FALSE(s.finished()) << sum.failure_reason.value_or("");  // stopped at the touchdown, not by a failure
  EXPECT_TRUE(s.frame().landing);
  EXPECT_GT(max_descent, 0.05);          // it did descend
  EXPECT_LE(max_descent, v_max + 0.02);  // the smoothed reference is no faster than the raw one
  ASSERT_GE(tilt_low, 0.0);
  EXPECT_LT(tilt_low, 3.0);  // soles levelled by 0.3 m above the ground
  EXPECT_LT(sum.ground.touchdown_speed_mps, 0.5);
  EXPECT_LT(std::max(sum.ground.touchdown_sole_tilt_deg[0], sum.ground.touchdown_sole_tilt_deg[1]), 3.0);
}

// The feet-centring task of a landing moves the soles under the CoM before the touchdown: hovering, the CoM
// sits about 3 cm behind the soles' centre. Without the task (its default, weight 0: the check's counter-case)
// it touches down there; weight 200 takes a quarter of that off; weight 1000 with gain 3 puts the CoM within a
// few millimetres of the centre.
TEST(SessionGround, LandingCentresTheSolesUnderTheCoM) {
  const char* settings[3][2] = {{"seed=1", "seed=1"},
                                {"controller.weight_feet_centring=200", "controller.feet_centring_gain=2"},
                                {"controller.weight_feet_centring=1000", "controller.feet_centring_gain=3"}};
  double offset[3] = {-1.0, -1.0, -1.0};
  for (int i = 0; i < 3; ++i) {
    session::Session s(load(kFromGround, {"duration_s=20", "faults=[]",
                                          R"(maneuvers=[{"start_s":1,"end_s":5,"maneuver":"takeoff"},)"
                                          R"({"start_s":5,"end_s":6,"maneuver":"up"},)"
                                          R"({"start_s":10,"end_s":10.5,"maneuver":"land"}])",
                                          settings[i][0], settings[i][1]}));
    while (s.tick() && !s.summary().ground.touchdown_t_s) {
    }
    ASSERT_TRUE(s.summary().ground.touchdown_t_s) << s.summary().failure_reason.value_or("");
    EXPECT_LT(std::max(s.summary().ground.touchdown_sole_tilt_deg[0], s.summary().ground.touchdown_sole_tilt_deg[1]),
              3.0);
    offset[i] = s.summary().ground.touchdown_com_offset_m;
  }
  EXPECT_GT(offset[0], 0.02);
  EXPECT_LT(offset[1], 0.85 * offset[0]);
  EXPECT_LT(offset[2], 0.01);  // within a centimetre (docs/decisions/021-softer-com-loop-after-a-fault.md)
}

TEST(SessionGround, StandingStartNeedsTheGround) {
  try {
    load(kFromGround, {"world.ground=false"});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("initial_state.on_ground"), std::string::npos) << e.what();
  }
}

// House rule on the ground: standing, taking off, lifting off and flying do not allocate.
TEST(SessionGround, TickDoesNotAllocateOnTheGround) {
  session::Session s(load(kFromGround, {"duration_s=9", "faults=[]"}));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(s.tick());
  const long before = test::heapAllocations();
  for (int i = 0; i < 650; ++i) ASSERT_TRUE(s.tick());  // 0.5–7 s: standing, take-off, lift-off, climb
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_EQ(s.frame().contact_phase, 0);
}

// Nor does a landing: descent with the feet levelling and centring, touchdown, settling.
TEST(SessionGround, TickDoesNotAllocateWhileLanding) {
  session::Session s(load(kFromGround, {"duration_s=16", "faults=[]", "controller.weight_feet_centring=200",
                                        R"(maneuvers=[{"start_s":1,"end_s":5,"maneuver":"takeoff"},)"
                                        R"({"start_s":5,"end_s":6,"maneuver":"up"},)"
                                        R"({"start_s":8,"end_s":8.5,"maneuver":"land"}])"}));
  for (int i = 0; i < 790; ++i) ASSERT_TRUE(s.tick());  // to 7.9 s
  const long before = test::heapAllocations();
  while (s.tick()) {
  }
  EXPECT_EQ(test::heapAllocations() - before, 0);
  ASSERT_TRUE(s.summary().ground.touchdown_t_s);
  EXPECT_FALSE(s.summary().failure_reason) << *s.summary().failure_reason;
  EXPECT_EQ(s.frame().contact_phase, 2);  // standing at the end
}

// Settling after a touchdown, the command asks the plant's joint servo to let its integral leak; in the air and
// before the take-off it does not; with controller.settle.settle_joint_integral_leak=false it never does.
TEST(SessionGround, SettlingLetsTheJointIntegralLeak) {
  for (const bool leak : {true, false}) {
    SCOPED_TRACE(leak ? "leak" : "no leak");
    session::Session s(
        load(kFromGround, {"duration_s=14", "faults=[]",
                           std::string("controller.settle_joint_integral_leak=") + (leak ? "true" : "false"),
                           R"(maneuvers=[{"start_s":1,"end_s":5,"maneuver":"takeoff"},)"
                           R"({"start_s":5,"end_s":6,"maneuver":"up"},)"
                           R"({"start_s":8,"end_s":8.5,"maneuver":"land"}])"}));
    int before_touchdown = 0, after_touchdown = 0, ticks_after = 0;
    while (s.tick()) {
      const bool asked = s.command().joint_integral_leak;
      if (!s.summary().ground.touchdown_t_s) {
        before_touchdown += asked;
      } else {
        after_touchdown += asked;
        ++ticks_after;
      }
    }
    ASSERT_TRUE(s.summary().ground.touchdown_t_s);
    ASSERT_GT(ticks_after, 100);
    EXPECT_EQ(before_touchdown, 0);
    if (leak)
      EXPECT_GT(after_touchdown, ticks_after / 2);  // settling from the first loaded foot on
    else
      EXPECT_EQ(after_touchdown, 0);
  }
}

// The summary's time after the touchdown, by contact phase, counts every control step from the touchdown on
// (checked against the frames' own contact phases); after a healthy landing nearly all of it is on both feet.
TEST(SessionGround, SummaryCountsTheTimeAfterTheTouchdownByContactPhase) {
  session::Session s(load(kFromGround, {"duration_s=14", "faults=[]",
                                        R"(maneuvers=[{"start_s":1,"end_s":5,"maneuver":"takeoff"},)"
                                        R"({"start_s":5,"end_s":6,"maneuver":"up"},)"
                                        R"({"start_s":8,"end_s":8.5,"maneuver":"land"}])"}));
  int steps[3] = {0, 0, 0};
  s.run([&](const telemetry::TelemetryFrame& f) {
    if (s.summary().ground.touchdown_t_s && f.t >= *s.summary().ground.touchdown_t_s - 1e-9) ++steps[f.contact_phase];
  });
  const telemetry::Summary sum = s.summary();
  ASSERT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  ASSERT_TRUE(sum.ground.touchdown_t_s);
  const double dt = 1.0 / s.scenario().rates.control_hz;
  for (int p = 0; p < 3; ++p) EXPECT_NEAR(sum.ground.after_touchdown_phase_s[p], steps[p] * dt, 1e-9) << p;
  const double total = sum.ground.after_touchdown_phase_s[0] + sum.ground.after_touchdown_phase_s[1] +
                       sum.ground.after_touchdown_phase_s[2];
  EXPECT_NEAR(total, s.scenario().duration_s - *sum.ground.touchdown_t_s + dt, 1.5 * dt);
  EXPECT_GT(sum.ground.after_touchdown_phase_s[2], 0.9 * total);
  const auto j = nlohmann::json::parse(telemetry::summaryJson(sum));
  EXPECT_DOUBLE_EQ(j["ground"]["after_touchdown_s"]["both_feet"].get<double>(), sum.ground.after_touchdown_phase_s[2]);
  EXPECT_DOUBLE_EQ(j["ground"]["after_touchdown_s"]["one_foot"].get<double>(), sum.ground.after_touchdown_phase_s[1]);
  EXPECT_DOUBLE_EQ(j["ground"]["after_touchdown_s"]["flight"].get<double>(), sum.ground.after_touchdown_phase_s[0]);

  // no touchdown, no time after it
  session::Session air(load(kFromGround, {"duration_s=3", "faults=[]"}));
  air.run();
  EXPECT_TRUE(nlohmann::json::parse(telemetry::summaryJson(air.summary()))["ground"]["after_touchdown_s"].is_null());
}

namespace {

/// Ticks a landing after a failure to touchdown + 5 s; returns the seconds it stood after the touchdown (< 0:
/// no touchdown).
double secondsStandingAfterTouchdown(session::Session& s) {
  while (s.tick() && !s.summary().ground.touchdown_t_s) {
  }
  if (!s.summary().ground.touchdown_t_s) return -1.0;
  const double t_d = *s.summary().ground.touchdown_t_s;
  while (s.frame().t < t_d + 5.0 && s.tick()) {
  }
  return s.frame().t - t_d;
}

}  // namespace

// With the right-arm jet lost the robot touches down through its landing posture, the CoM about 1 cm from the
// soles' centre, but with the base pitched by 22° on jets carrying nearly all the weight. The healthy settle's
// uniform throttle-down tips it over within 5 s (seeds 1 and 2: 4.9 and 1.3 s); the shared settle (the default) keeps
// the jets' moment about the soles' centre equal to the weight's and stops the throttle-down as a sole's CoP nears its
// edge, and the robot stands through the issue's 5 s. Two seeds, each against its counter-case.
TEST(SessionGround, SharedSettleStandsAfterAFailure) {
  for (const char* seed : {"seed=1", "seed=2"}) {
    SCOPED_TRACE(seed);
    session::Session shared(load("land-after-failure-right-arm.json", {seed}));
    const double t_shared = secondsStandingAfterTouchdown(shared);
    EXPECT_GE(t_shared, 5.0) << shared.summary().failure_reason.value_or("");
    EXPECT_LT(std::max(shared.summary().ground.touchdown_sole_tilt_deg[0],
                       shared.summary().ground.touchdown_sole_tilt_deg[1]),
              5.0);
    EXPECT_LT(shared.summary().ground.touchdown_speed_mps, 0.7);
    EXPECT_TRUE(shared.frame().shared_settle);       // 5 s after the touchdown the jets still share the load
    EXPECT_FALSE(shared.command().joint_balancing);  // ... with every joint held by the closed-form servo
    EXPECT_GE(shared.frame().settle_sigma, 0.0);
    EXPECT_LE(shared.frame().settle_sigma, 1.0);

    session::Session uniform(
        load("land-after-failure-right-arm.json", {seed, "controller.settle_share_after_fault=false"}));
    const double t_uniform = secondsStandingAfterTouchdown(uniform);
    EXPECT_GT(t_uniform, 0.0);
    EXPECT_LT(t_uniform, 5.0);  // the run ended before the issue's 5 s: the robot fell
    EXPECT_FALSE(uniform.frame().shared_settle);
  }
}

// Standing after a healthy landing, the plant's joint servo balances (picks the feet wrenches inside the contact
// rows with the torques): the rows hold on the measured and the planned wrenches from 1 s after the touchdown
// to the end. Counter-case: with world.servo_balancing=false the closed-form servo carries the measured wrenches
// and the legs squeeze the ground with internal forces outside the contact rows. The command allows
// the balancing while standing, never during the take-off.
TEST(SessionGround, BalancingKeepsTheStandingWrenchesInsideTheRows) {
  for (const bool balancing : {true, false}) {
    double worst_meas = -1e300, worst_cmd = -1e300;  // over both seeds
    for (const char* seed : {"seed=1", "seed=2"}) {
      SCOPED_TRACE(std::string(balancing ? "balancing " : "closed form ") + seed);
      session::Session s(load("takeoff-hover-land.json",
                              {seed, std::string("world.servo_balancing=") + (balancing ? "true" : "false")}));
      int standing_ticks = 0, balancing_in_takeoff = 0, balancing_standing = 0;
      while (s.tick()) {
        const telemetry::TelemetryFrame& f = s.frame();
        if (f.takeoff) balancing_in_takeoff += s.command().joint_balancing;
        const auto& td = s.summary().ground.touchdown_t_s;
        if (!td || f.t < *td + 1.0 || f.contact_phase != 2) continue;
        ++standing_ticks;
        balancing_standing += s.command().joint_balancing;
        worst_meas = std::max(worst_meas, f.row_violation_meas);
        worst_cmd = std::max(worst_cmd, f.row_violation_cmd);
      }
      ASSERT_FALSE(s.summary().failure_reason) << *s.summary().failure_reason;
      ASSERT_GT(standing_ticks, 1000);  // the landing's last 10 s and more
      EXPECT_EQ(balancing_in_takeoff, 0);
      EXPECT_EQ(balancing_standing, standing_ticks);  // the command allows it; the plant setting decides
    }
    RecordProperty(balancing ? "balancing_worst_row" : "closed_worst_row", std::to_string(worst_meas));
    if (balancing) {
      EXPECT_LT(worst_meas, 0.0);  // every row holds on the measured wrenches
    } else {
      EXPECT_GT(worst_meas, 1.0);  // the rows break by more than the feet wrenches' noise
    }
    EXPECT_LT(worst_cmd, 1e-6);  // the planned wrenches keep them in both (projection, test below)
  }
}

// The contact QP plans from the measured wrenches projected onto the sole rows, so every planned wrench of a loaded
// foot keeps them through the whole flight: standing, take-off, scuffs after the lift-off, touchdown impacts and
// (after a failure) the shared settle. Counter-case: without the projection a row the measurement breaks may only not
// get worse, and the planned wrenches break them at the take-off and the touchdown.
TEST(SessionGround, PlannedWrenchesKeepTheContactRows) {
  for (const char* name : {"takeoff-hover-land.json", "land-after-failure-right-back.json"})
    for (const bool projection : {true, false}) {
      SCOPED_TRACE(std::string(name) + (projection ? " projected" : " as measured"));
      session::Session s(load(
          name, {"seed=1", std::string("controller.contact_wrench_projection=") + (projection ? "true" : "false")}));
      double worst = -1e300;
      int planned = 0;
      while (s.tick()) {
        if (!s.summary().ground.touchdown_t_s && s.frame().t > 32.0) break;  // only runs that land
        if (s.frame().row_violation_cmd == 0.0) continue;                    // no loaded foot / no contact QP
        worst = std::max(worst, s.frame().row_violation_cmd);
        ++planned;
      }
      ASSERT_TRUE(s.summary().ground.touchdown_t_s);
      ASSERT_GT(planned, 500);
      RecordProperty(std::string(name) + (projection ? "_projected" : "_measured"), std::to_string(worst));
      if (projection)
        EXPECT_LT(worst, 1e-6);  // N
      else
        EXPECT_GT(worst, 2.0);
    }
}

// Nor does the shared settle of a landing after a failure.
TEST(SessionGround, TickDoesNotAllocateWhileSharingTheLoad) {
  session::Session s(load("land-after-failure-left-arm.json", {"duration_s=30"}));
  // to 15 s: the fault, the post-fault hover; then the landing posture, the descent and the shared settle
  for (int i = 0; i < 1500; ++i) ASSERT_TRUE(s.tick());
  const long before = test::heapAllocations();
  while (s.tick()) {
  }
  EXPECT_EQ(test::heapAllocations() - before, 0);
  ASSERT_TRUE(s.summary().ground.touchdown_t_s);
  EXPECT_FALSE(s.summary().failure_reason) << *s.summary().failure_reason;
  EXPECT_GT(s.frame().thrust_N.maxCoeff(), 20.0);  // the jets still carry part of the weight
}

// A healthy landing raises no alarm: settling, a jet throttled below 10 N leaves the detector's watch as on a
// standing start (at idle the thrust noise would flag healthy jets: docs/decisions/005-detector-deviations.md). A
// jet lost in flight stays flagged through its landing.
TEST(SessionGround, LandingRaisesNoFalseAlarmAtIdle) {
  for (const char* seed : {"seed=1", "seed=2"}) {
    SCOPED_TRACE(seed);
    session::Session s(load("takeoff-hover-land.json", {seed}));
    while (s.tick()) {
    }
    ASSERT_TRUE(s.summary().ground.touchdown_t_s);
    EXPECT_EQ(s.summary().false_alarms, 0);
    EXPECT_LT(s.frame().thrust_N.maxCoeff(), 2.0);  // at idle
  }
  session::Session lost(load("land-after-failure-right-arm.json", {"duration_s=32"}));  // touchdown at about 30 s
  while (lost.tick()) {
  }
  ASSERT_TRUE(lost.summary().ground.touchdown_t_s);
  EXPECT_EQ(lost.summary().false_alarms, 0);
  EXPECT_EQ(lost.frame().status[1], 2);  // the right arm jet, shut down at 9 s
}
