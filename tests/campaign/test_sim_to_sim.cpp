// Issue 32's acceptance: the paper's two faults on MuJoCo, test seeds 2001-2040 each, survival promised per fault by
// the lower Wilson bound, every run checked as in test_paper_campaign.cpp (docs/testing.md "Seeded acceptance tests").
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <string>

#include "campaign_support.hpp"
#include "jetsim/campaign/rates.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

using Case = test::CampaignCase;

constexpr int kFirstTestSeed = 2001, kSeeds = 40;
constexpr double kPromise = 0.90;  // issue 32's lower bound, per fault scenario

/// One run on MuJoCo with the per-run checks of test_paper_campaign.cpp; returns whether it survived.
bool checkRun(const Case& c) {
  const scenario::Scenario sc = scenario::loadScenario(test::sourcePath("scenarios/" + c.scenario),
                                                       {"world.engine=mujoco", "seed=" + std::to_string(c.seed)});
  session::Session s(sc);
  const auto& jets = s.robot().jets;
  const int K = static_cast<int>(jets.size());
  const int faulty = sc.faults.at(0).jet;
  const double t_fault = sc.faults.at(0).t;
  const double Ts = 1.0 / sc.rates.control_hz;

  double T_at_fault = -1.0, first_zero_t = -1.0;
  double pre_sum = 0.0, window_sum = 0.0, returned_t = -1.0, peak = 0.0;
  long pre_n = 0;
  std::deque<double> window;
  int out_of_limits = 0, nonzero_after_off = 0;
  s.run([&](const telemetry::TelemetryFrame& f) {
    for (int k = 0; k < K; ++k) {
      const double T = f.thrust_true_N[k];
      if (T < -1e-12 || T > jets[static_cast<std::size_t>(k)].max_thrust_N + 1e-9) ++out_of_limits;
    }
    if (T_at_fault < 0.0 && f.t >= t_fault - 1e-9) T_at_fault = f.thrust_true_N[faulty];
    if (f.t >= t_fault && first_zero_t < 0.0 && f.thrust_true_N[faulty] <= 0.0) first_zero_t = f.t;
    if (first_zero_t >= 0.0 && f.thrust_true_N[faulty] != 0.0) ++nonzero_after_off;
    const double mom = std::hypot(f.linear_momentum_error, f.angular_momentum_error);
    if (f.t >= 10.0 && f.t < 15.0) {
      pre_sum += mom;
      ++pre_n;
    }
    if (f.t >= t_fault && f.t <= t_fault + 10.0) {
      peak = std::max(peak, mom);
      window.push_back(mom);
      window_sum += mom;
      if (window.size() > 100) {
        window_sum -= window.front();
        window.pop_front();
      }
      const double mean_pre = pre_n > 0 ? pre_sum / static_cast<double>(pre_n) : 0.0;
      if (returned_t < 0.0 && window.size() == 100 && peak > 3.0 * mean_pre && window_sum / 100.0 < 3.0 * mean_pre)
        returned_t = f.t;
    }
  });
  const telemetry::Summary sum = s.summary();
  const double mean_pre = pre_sum / static_cast<double>(std::max(1L, pre_n));
  std::printf("[%s seed %d] engine %s, survived %d, false alarms %ld, CoM err max %.3f m, attitude err max %.1f deg",
              c.scenario.c_str(), c.seed, sum.engine.c_str(), sum.survived, sum.false_alarms, sum.com_error_max_m,
              sum.attitude_error_max_deg);
  if (!sum.detection.empty())
    std::printf(
        ", status 1 after %.2f s, status 2 after %.2f s (T/150 = %.2f s), momentum error: mean 10-15 s %.3f, "
        "peak %.2f, back below 3x at %.2f s",
        sum.detection[0].status1_t_s.value_or(-1.0) - t_fault, sum.detection[0].status2_t_s.value_or(-1.0) - t_fault,
        T_at_fault / 150.0, mean_pre, peak, returned_t);
  std::printf("\n");
  if (!sum.survived) std::printf("  not survived: %s\n", sum.failure_reason.value_or("").c_str());

  EXPECT_EQ(sum.engine, "mujoco");
  EXPECT_EQ(sum.false_alarms, 0);
  EXPECT_EQ(out_of_limits, 0) << "true thrust left [0, T_max]";
  EXPECT_EQ(sum.detection.size(), 1u);
  if (sum.detection.size() == 1) {
    const telemetry::DetectionRecord& d = sum.detection[0];
    EXPECT_TRUE(d.status1_t_s.has_value()) << "the fault was not detected";
    EXPECT_TRUE(d.status2_t_s.has_value()) << "the jet was not declared off";
    EXPECT_NEAR(d.status1_t_s.value_or(-1.0) - t_fault, 0.30, 0.06);
    EXPECT_GT(T_at_fault, 0.0);
    EXPECT_NEAR(d.status2_t_s.value_or(-1.0) - t_fault, T_at_fault / 150.0, Ts + 1e-9);
  }
  EXPECT_GE(first_zero_t, 0.0);
  EXPECT_EQ(nonzero_after_off, 0) << "the faulty jet's thrust came back after it reached 0";
  if (c.scenario == "paper-right-arm-fault.json" && sum.sim_duration_s >= t_fault + 10.0) {
    EXPECT_GT(peak, 3.0 * mean_pre) << "the fault should raise the momentum error";
    EXPECT_GT(returned_t, 0.0) << "momentum error did not return below 3x its 10-15 s mean within 10 s";
  }
  return sum.survived;
}

class SimToSim : public testing::TestWithParam<const char*> {};

// One test per fault scenario: its 40 runs, each flown once, and the rate over them.
TEST_P(SimToSim, PaperFaultSurvivesOnMujocoOnTestSeeds) {
  const auto start = std::chrono::steady_clock::now();
  long survived = 0, runs = 0;
  for (const Case& c : test::testSeeds(GetParam(), kFirstTestSeed, kSeeds)) {
    SCOPED_TRACE(c.scenario + " seed " + std::to_string(c.seed));
    survived += checkRun(c);
    ++runs;
  }
  const campaign::Rate r = campaign::wilson(survived, runs);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[%s on mujoco] survived %ld/%ld = %.3f [%.3f, %.3f], promised %.2f (%.0f s)\n", GetParam(), r.k, r.n,
              r.p, r.lo, r.hi, kPromise, wall);
  RecordProperty("survived", static_cast<int>(survived));
  EXPECT_GE(r.lo, kPromise) << survived << " of " << runs << " survived";
}

std::string scenarioName(const testing::TestParamInfo<const char*>& info) {
  std::string name = std::string(info.param).substr(0, std::string(info.param).find('.'));
  for (char& ch : name)
    if (ch == '-') ch = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(PaperFaults, SimToSim,
                         testing::Values("paper-right-arm-fault.json", "paper-left-back-fault.json"), scenarioName);

}  // namespace
