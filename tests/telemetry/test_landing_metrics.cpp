// Issue 30's landing measurements (telemetry::GroundMetrics, docs/ground.md "Landing measurements") on synthetic
// frames whose answers follow by hand: a 400 N robot with jets of T_max 100, 100, 200, 200 N lands at t = 1.01 s,
// so `landed` is judged on [5.01 s, 6.01 s); and summary.json's keys for them.
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "jetsim/telemetry/metrics.hpp"

using namespace jetsim;
using namespace jetsim::telemetry;

namespace {

constexpr double kWeight_N = 400.0;
constexpr double kTouchdown_s = 1.01;

/// What the robot does at one control step after the touchdown.
struct Step {
  int phase = 2;
  double load[2] = {0.45, 0.45};                      // F_z / (m g) per sole
  double jet_fraction[4] = {0.05, 0.05, 0.05, 0.05};  // thrust / T_max
  int status[4] = {0, 0, 0, 0};
  double com_speed_mps = 0.0;  // along x
};

/// Flies 1 s of a landing (phase 0), touches down at kTouchdown_s and records `after(t)` every 10 ms up to `end_s`.
Summary::Ground land(double end_s, const std::function<void(double, Step&)>& after = {}) {
  const Eigen::Vector4d thrust_max(100.0, 100.0, 200.0, 200.0);
  GroundMetrics g;
  const Vec3 start[2] = {Vec3(0.0, 0.1, 0.5), Vec3(0.0, -0.1, 0.5)};
  g.start(false, start, 0.5, 100.0, kWeight_N, thrust_max);
  TelemetryFrame f;
  f.thrust_N = Eigen::VectorXd::Zero(4);
  f.status = Eigen::VectorXi::Zero(4);
  for (int k = 1; k <= static_cast<int>(std::lround(end_s * 100.0)); ++k) {
    const double t = 0.01 * k;
    Step s;
    if (t < kTouchdown_s - 1e-9) {
      s.phase = 0;
      s.load[0] = s.load[1] = 0.0;
      for (double& j : s.jet_fraction) j = 0.6;
    } else if (after) {
      after(t, s);
    }
    for (int i = 0; i < 2; ++i) f.foot_wrench[static_cast<std::size_t>(i)][2] = s.load[i] * kWeight_N;
    for (int j = 0; j < 4; ++j) {
      f.thrust_N[j] = s.jet_fraction[j] * thrust_max[j];
      f.status[j] = s.status[j];
    }
    f.com = Vec3(s.com_speed_mps * t, 0.0, 0.8);
    const double h = s.phase == 0 ? 0.5 - 0.3 * t : 0.0;
    g.record(t, s.phase, true, Vec3(0, 0.1, h), Vec3(0, -0.1, h), h, f, s.phase != 0);
  }
  return g.summary();
}

}  // namespace

TEST(LandingMetrics, StandingOnNinetyPercentSplitEvenlyWithTheJetsAtFivePercentHasLanded) {
  const Summary::Ground g = land(8.0, [](double t, Step& s) {
    s.com_speed_mps = 0.01;  // creeping at half the limit
    if (t > 7.0 + 1e-9) {    // the last second
      for (double& j : s.jet_fraction) j = 0.02;
      s.jet_fraction[2] = 0.03;
    }
  });
  ASSERT_TRUE(g.touchdown_t_s);
  EXPECT_NEAR(*g.touchdown_t_s, kTouchdown_s, 1e-12);
  EXPECT_TRUE(g.landed);
  EXPECT_NEAR(g.landed_window_s[0], kTouchdown_s + 4.0, 1e-12);
  EXPECT_NEAR(g.landed_window_s[1], kTouchdown_s + 5.0, 1e-12);
  EXPECT_NEAR(g.final_sole_load_fraction, 0.9, 1e-12);
  EXPECT_NEAR(g.sole_load_split[0], 0.45, 1e-12);
  EXPECT_NEAR(g.sole_load_split[1], 0.45, 1e-12);
  ASSERT_TRUE(g.final_jet_thrust_fraction_max);
  EXPECT_NEAR(*g.final_jet_thrust_fraction_max, 0.03, 1e-12);  // the last second's, not the window's 0.05
  EXPECT_NEAR(g.final_com_speed_mps, 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(g.after_touchdown_phase_s[0], 0.0);
}

TEST(LandingMetrics, OneHealthyJetAtTwentyPercentHasNotLanded) {
  const Summary::Ground g = land(7.0, [](double, Step& s) { s.jet_fraction[3] = 0.2; });
  EXPECT_FALSE(g.landed);
  ASSERT_TRUE(g.final_jet_thrust_fraction_max);
  EXPECT_NEAR(*g.final_jet_thrust_fraction_max, 0.2, 1e-12);
}

TEST(LandingMetrics, OnlyHealthyJetsCountAndAnRpmSensorFaultIsHealthy) {
  for (int status = 0; status <= 5; ++status) {
    const Summary::Ground g = land(7.0, [&](double, Step& s) {
      s.jet_fraction[1] = 0.3;
      s.status[1] = status;
    });
    const bool healthy = status == 0 || status == 3;
    EXPECT_EQ(g.landed, !healthy) << status;
    ASSERT_TRUE(g.final_jet_thrust_fraction_max);
    EXPECT_NEAR(*g.final_jet_thrust_fraction_max, healthy ? 0.3 : 0.05, 1e-12) << status;
  }
}

TEST(LandingMetrics, IdleJetsReadingBelowZeroAreStillMeasuredAndNoHealthyJetIsNull) {
  const Summary::Ground idle = land(7.0, [](double, Step& s) {
    for (double& j : s.jet_fraction) j = -0.001;  // thrust noise around 0 N
  });
  ASSERT_TRUE(idle.final_jet_thrust_fraction_max);
  EXPECT_NEAR(*idle.final_jet_thrust_fraction_max, -0.001, 1e-12);
  EXPECT_TRUE(idle.landed);
  const Summary::Ground none = land(7.0, [](double, Step& s) {
    for (int& status : s.status) status = 2;
  });
  EXPECT_FALSE(none.final_jet_thrust_fraction_max);
  EXPECT_TRUE(none.landed);  // "every healthy jet" of none
}

TEST(LandingMetrics, AirborneAgainInsideTheWindowHasNotLanded) {
  // 0.1 s in the air at touchdown + 4.5 s, with the soles' readings unchanged: only the phase breaks it
  const Summary::Ground g = land(7.0, [](double t, Step& s) {
    if (t > kTouchdown_s + 4.5 - 1e-9 && t < kTouchdown_s + 4.6 - 1e-9) s.phase = 0;
  });
  EXPECT_FALSE(g.landed);
  EXPECT_NEAR(g.after_touchdown_phase_s[0], 0.1, 1e-9);
  // the same hop after the window does not undo the landing
  const Summary::Ground later = land(7.0, [](double t, Step& s) {
    if (t > kTouchdown_s + 5.2 - 1e-9 && t < kTouchdown_s + 5.3 - 1e-9) s.phase = 0;
  });
  EXPECT_TRUE(later.landed);
  EXPECT_NEAR(later.after_touchdown_phase_s[0], 0.1, 1e-9);
}

TEST(LandingMetrics, EachCriterionOnItsOwnBreaksTheLanding) {
  struct Case {
    const char* what;
    std::function<void(Step&)> change;
  };
  const Case cases[] = {
      {"soles at 79 %", [](Step& s) { s.load[0] = s.load[1] = 0.395; }},
      {"one sole at 19 %",
       [](Step& s) {
         s.load[0] = 0.71;
         s.load[1] = 0.19;
       }},
      {"a jet at 11 %", [](Step& s) { s.jet_fraction[0] = 0.11; }},
      {"CoM at 2.5 cm/s", [](Step& s) { s.com_speed_mps = 0.025; }},
      {"on one foot", [](Step& s) { s.phase = 1; }},
  };
  for (const Case& c : cases) {
    const Summary::Ground g = land(7.0, [&](double, Step& s) { c.change(s); });
    EXPECT_FALSE(g.landed) << c.what;
  }
  // and just inside every limit it has landed
  const Summary::Ground edge = land(7.0, [](double, Step& s) {
    s.load[0] = 0.6;
    s.load[1] = 0.205;
    s.jet_fraction[2] = 0.099;
    s.com_speed_mps = 0.019;
  });
  EXPECT_TRUE(edge.landed);
  EXPECT_NEAR(edge.sole_load_split[1], 0.205, 1e-12);
}

TEST(LandingMetrics, ARunEndingBeforeTouchdownPlusFiveSecondsHasNotLanded) {
  const Summary::Ground g = land(kTouchdown_s + 4.9);
  ASSERT_TRUE(g.touchdown_t_s);
  EXPECT_FALSE(g.landed);
  EXPECT_NEAR(g.final_sole_load_fraction, 0.9, 1e-12);  // the last second is still measured
}

TEST(LandingMetrics, WithoutATouchdownNothingHasLanded) {
  GroundMetrics g;
  const Vec3 start[2] = {Vec3(0.0, 0.1, 0.0), Vec3(0.0, -0.1, 0.0)};
  g.start(true, start, 0.0, 100.0, kWeight_N, Eigen::Vector4d(100.0, 100.0, 200.0, 200.0));
  TelemetryFrame f;
  f.thrust_N = Eigen::Vector4d(1.0, 1.0, 2.0, 2.0);  // 1 %
  f.status = Eigen::VectorXi::Zero(4);
  f.foot_wrench[0][2] = 240.0;
  f.foot_wrench[1][2] = 160.0;
  for (int k = 1; k <= 800; ++k) g.record(0.01 * k, 2, false, start[0], start[1], 0.0, f, true);
  const Summary::Ground s = g.summary();
  EXPECT_FALSE(s.touchdown_t_s);
  EXPECT_FALSE(s.landed);
  EXPECT_NEAR(s.final_sole_load_fraction, 1.0, 1e-12);
  EXPECT_NEAR(s.sole_load_split[0], 0.6, 1e-12);
  EXPECT_NEAR(s.sole_load_split[1], 0.4, 1e-12);
  EXPECT_NEAR(*s.final_jet_thrust_fraction_max, 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(s.final_com_speed_mps, 0.0);
  Summary sum;
  sum.ground = s;
  const nlohmann::json j = nlohmann::json::parse(summaryJson(sum))["ground"];
  EXPECT_TRUE(j["airborne_after_touchdown_s"].is_null());
  EXPECT_TRUE(j["landed_window_s"].is_null());
  EXPECT_EQ(j["landed"], false);
}

TEST(LandingMetrics, SummaryJsonHasEveryKeyWithItsType) {
  Summary sum;
  sum.ground = land(7.0, [](double t, Step& s) {
    if (t > 6.5 - 1e-9 && t < 6.55 - 1e-9) s.phase = 0;  // 0.05 s airborne after the window
  });
  const nlohmann::json root = nlohmann::json::parse(summaryJson(sum));
  ASSERT_TRUE(root.contains("ground"));
  const nlohmann::json& j = root["ground"];
  for (const char* key : {"final_sole_load_fraction", "final_jet_thrust_fraction_max", "final_com_speed_mps",
                          "airborne_after_touchdown_s"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j[key].is_number()) << key;
  }
  EXPECT_NEAR(j["final_sole_load_fraction"].get<double>(), 0.9, 1e-12);
  EXPECT_NEAR(j["final_jet_thrust_fraction_max"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(j["airborne_after_touchdown_s"].get<double>(), 0.05, 1e-9);
  ASSERT_TRUE(j["sole_load_split"].is_object());
  EXPECT_EQ(j["sole_load_split"].size(), 2u);
  EXPECT_NEAR(j["sole_load_split"]["left"].get<double>(), 0.45, 1e-12);
  EXPECT_NEAR(j["sole_load_split"]["right"].get<double>(), 0.45, 1e-12);
  ASSERT_TRUE(j["landed"].is_boolean());
  EXPECT_TRUE(j["landed"].get<bool>());
  ASSERT_TRUE(j["landed_window_s"].is_array());
  ASSERT_EQ(j["landed_window_s"].size(), 2u);
  EXPECT_NEAR(j["landed_window_s"][0].get<double>(), 5.01, 1e-12);
  EXPECT_NEAR(j["landed_window_s"][1].get<double>(), 6.01, 1e-12);
}

TEST(LandingMetrics, TheThresholdsAreTheIssuesDefinition) {
  EXPECT_EQ(landed::kWindowStart_s + landed::kWindow_s, 5.0);  // "within 5 s after touchdown"
  EXPECT_EQ(landed::kSoleLoadMin, 0.8);
  EXPECT_EQ(landed::kEachSoleLoadMin, 0.2);
  EXPECT_EQ(landed::kJetThrustFractionMax, 0.1);
  EXPECT_EQ(landed::kComSpeedMax_mps, 0.02);
}
