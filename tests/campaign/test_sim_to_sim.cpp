// Issue 32's acceptance: the paper's two faults on MuJoCo, test seeds 2001-2040 each, survival promised per fault by
// the lower Wilson bound, every run checked as in test_paper_campaign.cpp (docs/testing.md "Seeded acceptance tests").
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "campaign_support.hpp"
#include "jetsim/campaign/rates.hpp"
#include "paper_run_checks.hpp"

using namespace jetsim;

namespace {

using Case = test::CampaignCase;

constexpr int kFirstTestSeed = 2001, kSeeds = 40;
constexpr double kPromise = 0.90;  // issue 32's lower bound, per fault scenario

/// One run on MuJoCo with the paper campaign's per-run checks (paper_run_checks.hpp); whether it survived.
bool checkRun(const Case& c) {
  const telemetry::Summary sum = test::flyAndCheckPaperRun(c, {"world.engine=mujoco"});
  EXPECT_EQ(sum.engine, "mujoco");
  EXPECT_EQ(sum.detection.size(), 1u);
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
