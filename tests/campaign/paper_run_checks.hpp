// The per-run checks of the paper's scenarios, shared by the paper campaign and the sim-to-sim acceptance
// (test_paper_campaign.cpp's header lists them): false alarms, thrusts within [0, T_max], status 1 and 2
// timing, the faulty jet staying at 0, and the right arm's momentum error returning after the fault.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include "campaign_support.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

namespace jetsim::test {

/// Per frame: every jet's true thrust inside [0, T_max], and the faulty jet's thrust at the fault, when it first
/// reaches 0 and whether it comes back (the shared part of the paper and references campaigns' per-run checks).
struct FaultyJetTrace {
  const std::vector<model::Jet>* jets = nullptr;
  int faulty = -1;  ///< -1: no fault
  double t_fault = 1e9;
  double T_at_fault = -1.0, first_zero_t = -1.0;
  int out_of_limits = 0, nonzero_after_off = 0;

  void observe(const telemetry::TelemetryFrame& f) {
    for (std::size_t k = 0; k < jets->size(); ++k) {
      const double T = f.thrust_true_N[static_cast<Eigen::Index>(k)];
      if (T < -1e-12 || T > (*jets)[k].max_thrust_N + 1e-9) ++out_of_limits;
    }
    if (faulty < 0) return;
    if (T_at_fault < 0.0 && f.t >= t_fault - 1e-9) T_at_fault = f.thrust_true_N[faulty];
    if (f.t >= t_fault && first_zero_t < 0.0 && f.thrust_true_N[faulty] <= 0.0) first_zero_t = f.t;
    if (first_zero_t >= 0.0 && f.thrust_true_N[faulty] != 0.0) ++nonzero_after_off;
  }
};

/// Flies `c` with `overrides` (after its seed), checks it and returns its summary.
inline telemetry::Summary flyAndCheckPaperRun(const CampaignCase& c, const std::vector<std::string>& overrides = {}) {
  std::vector<std::string> set{"seed=" + std::to_string(c.seed)};
  set.insert(set.end(), overrides.begin(), overrides.end());
  const scenario::Scenario sc = scenario::loadScenario(sourcePath("scenarios/" + c.scenario), set);
  session::Session s(sc);
  const bool has_fault = !sc.faults.empty();
  FaultyJetTrace jet{&s.robot().jets, has_fault ? sc.faults[0].jet : -1, has_fault ? sc.faults[0].t : 1e9};
  const double t_fault = jet.t_fault;
  const double Ts = 1.0 / sc.rates.control_hz;

  double pre_sum = 0.0, window_sum = 0.0, returned_t = -1.0, peak = 0.0;
  long pre_n = 0;
  std::deque<double> window;
  s.run([&](const telemetry::TelemetryFrame& f) {
    jet.observe(f);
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
  if (has_fault && !sum.detection.empty())
    std::printf(
        ", status 1 after %.2f s, status 2 after %.2f s (T/150 = %.2f s), momentum error: mean 10-15 s %.3f, "
        "peak %.2f, back below 3x at %.2f s",
        sum.detection[0].status1_t_s.value_or(-1.0) - t_fault, sum.detection[0].status2_t_s.value_or(-1.0) - t_fault,
        jet.T_at_fault / 150.0, mean_pre, peak, returned_t);
  std::printf("\n");
  if (!sum.survived) std::printf("  not survived: %s\n", sum.failure_reason.value_or("").c_str());

  EXPECT_EQ(sum.false_alarms, 0);
  EXPECT_EQ(jet.out_of_limits, 0) << "true thrust left [0, T_max]";
  if (!has_fault) return sum;
  EXPECT_EQ(sum.detection.size(), 1u);
  if (sum.detection.size() != 1) return sum;
  const telemetry::DetectionRecord& d = sum.detection[0];
  EXPECT_TRUE(d.status1_t_s.has_value()) << "the fault was not detected";
  EXPECT_TRUE(d.status2_t_s.has_value()) << "the jet was not declared off";
  EXPECT_NEAR(d.status1_t_s.value_or(-1.0) - t_fault, 0.30, 0.06);
  EXPECT_GT(jet.T_at_fault, 0.0);
  EXPECT_NEAR(d.status2_t_s.value_or(-1.0) - t_fault, jet.T_at_fault / 150.0, Ts + 1e-9);
  EXPECT_GE(jet.first_zero_t, 0.0);
  EXPECT_EQ(jet.nonzero_after_off, 0) << "the faulty jet's thrust came back after it reached 0";
  if (c.scenario == "paper-right-arm-fault.json" && sum.sim_duration_s >= t_fault + 10.0) {
    EXPECT_GT(peak, 3.0 * mean_pre) << "the fault should raise the momentum error";
    EXPECT_GT(returned_t, 0.0) << "momentum error did not return below 3x its 10-15 s mean within 10 s";
  }
  return sum;
}

}  // namespace jetsim::test
