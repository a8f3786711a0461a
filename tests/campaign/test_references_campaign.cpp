// Acceptance campaign of the offline post-fault references (issue "Offline reference generator", closed-loop
// part): the paper's two fault scenarios with the references of scenarios/references/jet-humanoid, test seeds
// 1001–1010 (docs/testing.md "Seeded acceptance tests") with each scenario's default sensor noise. Per run:
//   - zero false alarms, true thrusts within [0, T_max];
//   - detection as in the paper campaign: status 1 within 0.30 ± 0.06 s of the fault, status 2 when the
//     faulty jet's thrust reaches zero (T(t_fault)/150 N/s after the fault) within one control step;
//   - the references are really in use after the detection (post-fault roll/pitch references of the file), in
//     the runs that fly to 28.5 s.
// Survival (the default criteria) is a promised rate over the 20 runs: at least 75 %, checked by the lower Wilson
// bound (docs/testing.md "Where the promises come from").
// Comparison (the paper's claim for the left-back fault): the momentum error norm ‖(l̃, k̃)‖ averaged over the
// 20 s after the fault (15 ≤ t < 35 s) and over seeds 1001–1010 is lower with references than without; the
// without-references runs of the same seeds are part of this test. The right-arm numbers are printed too. One
// test, so that each run is flown once (a test in another ctest process could not reuse them).
// Label campaign: ./test.sh runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "campaign_support.hpp"
#include "jetsim/campaign/rates.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "paper_run_checks.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

constexpr double kWindowStart = 15.0, kWindowEnd = 35.0;  // the 20 s after the fault [s]
constexpr double kCheckT = 28.5;  // references settled (13 s after the detection), before the yaw maneuver [s]

using Case = test::CampaignCase;

constexpr int kFirstSeed = 1001, kSeeds = 10;

/// Mean momentum error over the window and survival, per scenario and seed, kept by checkRun and read by the
/// comparison (which flies what is missing: the runs without references).
struct Outcome {
  double mean_error = 0.0;
  bool survived = false;
};
std::map<std::pair<std::string, int>, Outcome>& outcomes() {
  static std::map<std::pair<std::string, int>, Outcome> m;
  return m;
}

struct RunResult {
  telemetry::Summary summary;
  double mean_error = 0.0;               // over [kWindowStart, kWindowEnd)
  test::FaultyJetTrace jet;              // its jets pointer is the session's, used only while it flies
  Vec3 rpy_ref = Vec3::Zero();           // smoothed attitude reference at kCheckT [rad]
  Eigen::VectorXd s_ref;                 // smoothed postural reference at kCheckT [rad]
  std::vector<std::string> joint_names;  // of the robot, controlled-joint order
};

RunResult runScenario(const std::string& scenario, int seed) {
  const scenario::Scenario sc =
      scenario::loadScenario(test::sourcePath("scenarios/" + scenario), {"seed=" + std::to_string(seed)});
  session::Session s(sc);
  const bool has_fault = !sc.faults.empty();
  RunResult r;
  r.jet = {&s.robot().jets, has_fault ? sc.faults[0].jet : -1, has_fault ? sc.faults[0].t : 1e9};
  double sum = 0.0;
  long n = 0;
  s.run([&](const telemetry::TelemetryFrame& f) {
    r.jet.observe(f);
    if (f.t >= kWindowStart && f.t < kWindowEnd) {
      sum += std::hypot(f.linear_momentum_error, f.angular_momentum_error);
      ++n;
    }
    if (r.s_ref.size() == 0 && f.t >= kCheckT - 1e-9) {
      r.rpy_ref = f.rpy_ref;
      r.s_ref = f.joint_references;
    }
  });
  r.summary = s.summary();
  r.mean_error = sum / static_cast<double>(std::max(1L, n));
  for (const auto& j : s.robot().joints) r.joint_names.push_back(j.name);
  return r;
}

Outcome outcome(const std::string& scenario, int seed) {
  auto& m = outcomes();
  const auto key = std::make_pair(scenario, seed);
  auto it = m.find(key);
  if (it == m.end()) {
    const RunResult r = runScenario(scenario, seed);
    it = m.emplace(key, Outcome{r.mean_error, r.summary.survived}).first;
  }
  return it->second;
}

/// One run with references and its checks (the header's list).
void checkRun(const Case& c) {
  const scenario::Scenario sc = scenario::loadScenario(test::sourcePath("scenarios/" + c.scenario));
  const double t_fault = sc.faults.empty() ? 1e9 : sc.faults[0].t;
  const double Ts = 1.0 / sc.rates.control_hz;
  const RunResult r = runScenario(c.scenario, c.seed);
  outcomes()[{c.scenario, c.seed}] = Outcome{r.mean_error, r.summary.survived};
  const telemetry::Summary& sum = r.summary;
  std::printf("[%s seed %d] survived %d, false alarms %ld, CoM err max %.3f m, attitude err max %.1f deg",
              c.scenario.c_str(), c.seed, sum.survived, sum.false_alarms, sum.com_error_max_m,
              sum.attitude_error_max_deg);
  if (!sum.detection.empty())
    std::printf(", status 1 after %.2f s, status 2 after %.2f s (T/150 = %.2f s)",
                sum.detection[0].status1_t_s.value_or(-1.0) - t_fault,
                sum.detection[0].status2_t_s.value_or(-1.0) - t_fault, r.jet.T_at_fault / 150.0);
  std::printf(", momentum error mean %.0f-%.0f s %.3f, roll/pitch ref at %.1f s %.1f/%.1f deg\n", kWindowStart,
              kWindowEnd, r.mean_error, kCheckT, r.rpy_ref[0] * 180.0 / M_PI, r.rpy_ref[1] * 180.0 / M_PI);

  if (!sum.survived)
    std::printf("[%s seed %d] not survived: %s\n", c.scenario.c_str(), c.seed, sum.failure_reason.value_or("").c_str());
  EXPECT_EQ(sum.false_alarms, 0);
  EXPECT_EQ(r.jet.out_of_limits, 0) << "true thrust left [0, T_max]";
  ASSERT_FALSE(sc.faults.empty());
  ASSERT_EQ(sc.post_fault_references.size(), 1u) << "the scenario should name one references file";
  ASSERT_EQ(sum.detection.size(), 1u);
  const telemetry::DetectionRecord& d = sum.detection[0];
  ASSERT_TRUE(d.status1_t_s.has_value());
  ASSERT_TRUE(d.status2_t_s.has_value());
  EXPECT_NEAR(*d.status1_t_s - t_fault, 0.30, 0.06);
  ASSERT_GT(r.jet.T_at_fault, 0.0);
  EXPECT_NEAR(*d.status2_t_s - t_fault, r.jet.T_at_fault / 150.0, Ts + 1e-9);
  EXPECT_GE(r.jet.first_zero_t, 0.0);
  EXPECT_EQ(r.jet.nonzero_after_off, 0) << "the faulty jet's thrust came back after it reached 0";
  // The file's roll/pitch and posture are the (smoothed, settled) references after the detection.
  if (sum.sim_duration_s < kCheckT) return;  // fell before: counted in the survival rate
  const scenario::PostFaultReferenceFile& f = sc.post_fault_references[0];
  EXPECT_NEAR(r.rpy_ref[0], f.rpy_rad[0], 0.5 * M_PI / 180.0);
  EXPECT_NEAR(r.rpy_ref[1], f.rpy_rad[1], 0.5 * M_PI / 180.0);
  ASSERT_EQ(r.s_ref.size(), static_cast<Eigen::Index>(r.joint_names.size()));
  for (std::size_t i = 0; i < f.joint_names.size(); ++i)
    for (std::size_t j = 0; j < r.joint_names.size(); ++j)
      if (r.joint_names[j] == f.joint_names[i]) {
        EXPECT_NEAR(r.s_ref[static_cast<Eigen::Index>(j)], f.joint_positions_rad[i], 0.01) << f.joint_names[i];
      }
}

}  // namespace

TEST(ReferencesCampaign, TestSeedsSurvivalAndTheMomentumErrorComparison) {
  for (const char* scenario :
       {"paper-right-arm-fault-with-references.json", "paper-left-back-fault-with-references.json"})
    for (const Case& c : test::testSeeds(scenario)) {
      SCOPED_TRACE(c.scenario + " seed " + std::to_string(c.seed));
      checkRun(c);
    }

  // the promised survival rate over both scenarios' test seeds
  long survived = 0, runs = 0;
  for (const char* scenario :
       {"paper-right-arm-fault-with-references.json", "paper-left-back-fault-with-references.json"})
    for (int seed = kFirstSeed; seed < kFirstSeed + kSeeds; ++seed) {
      survived += outcome(scenario, seed).survived;
      ++runs;
    }
  const campaign::Rate r = campaign::wilson(survived, runs);
  std::printf("[with references] survived %ld/%ld [%.3f, %.3f], promised 0.75\n", r.k, r.n, r.lo, r.hi);
  EXPECT_GE(r.lo, 0.75);

  // the paper's claim for the left-back fault: the seed average of the momentum error is lower with references;
  // the paper makes none for the right arm, printed for the record
  for (const char* jet : {"left-back", "right-arm"}) {
    double with = 0.0, without = 0.0;
    for (int seed = kFirstSeed; seed < kFirstSeed + kSeeds; ++seed) {
      with += outcome(std::string("paper-") + jet + "-fault-with-references.json", seed).mean_error / kSeeds;
      without += outcome(std::string("paper-") + jet + "-fault.json", seed).mean_error / kSeeds;
    }
    std::printf("[%s] momentum error mean %.0f-%.0f s over seeds 1001-1010: with references %.3f, without %.3f\n", jet,
                kWindowStart, kWindowEnd, with, without);
    if (std::string(jet) == "left-back") {
      EXPECT_LT(with, without);
    }
  }
}
