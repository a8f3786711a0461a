// Acceptance campaign of the paper's scenarios (issue "fault-tolerant flight"): test seeds 1001–1010 with each
// scenario's default sensor noise, default robot, ideal turbines, no post-fault references, the default survival
// criteria, each run once (one test: a rate test in its own ctest process could not reuse the per-seed runs).
// Survival is a promised rate over the 30 runs (at least 80 %, checked by the lower Wilson bound; docs/testing.md
// "Where the promises come from"). Per run:
//   - zero false alarms; status 1 within 0.30 ± 0.06 s of the fault; status 2 when the faulty jet's
//     thrust reaches zero, i.e. T(t_fault)/150 N/s after the fault, within one control step;
//   - the faulty jet's true thrust is 0 from then on; every jet's true thrust stays in [0, T_max];
//   - right arm: the momentum error norm ‖(l̃, k̃)‖, averaged over 1 s, returns below 3× its mean over
//     10–15 s within 10 s of the fault (the paper's arm case converges without references), in the runs that fly
//     that long.
// nominal-flight.json: zero false alarms and survival. Label campaign: ./test.sh runs it too.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "campaign_support.hpp"
#include "jetsim/campaign/rates.hpp"
#include "paper_run_checks.hpp"

using namespace jetsim;

namespace {

using Case = test::CampaignCase;

const char* const kScenarios[] = {"paper-right-arm-fault.json", "paper-left-back-fault.json", "nominal-flight.json"};

}  // namespace

TEST(PaperCampaign, TestSeedsAndTheSurvivalRate) {
  long survived = 0, runs = 0;
  for (const char* scenario : kScenarios)
    for (const Case& c : test::testSeeds(scenario)) {
      SCOPED_TRACE(c.scenario + " seed " + std::to_string(c.seed));
      survived += test::flyAndCheckPaperRun(c).survived;
      ++runs;
    }
  const campaign::Rate r = campaign::wilson(survived, runs);
  std::printf("[paper campaign] survived %ld/%ld [%.3f, %.3f], promised 0.80\n", r.k, r.n, r.lo, r.hi);
  EXPECT_GE(r.lo, 0.80);
}
