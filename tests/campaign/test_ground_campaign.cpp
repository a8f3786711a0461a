// Ground phases on test seeds (docs/ground.md; label campaign, ./test.sh runs it), judged with the first wave's
// survival limits, each outcome a promised rate (see each test):
//   - the paper's fault scenarios from the ground, seeds 1001-1010: fly the paper's timeline to their landing at
//     45 s, lift off between 1 and 5 s with the soles slipping < 2 cm, no false alarm, status 1 within 0.30 ± 0.06 s
//     of the fault (the hover campaign's window; hover gives 0.28 s for the right arm and 0.31 s for the left
//     back), status 2 within 1.0 s; the landing after the failure;
//   - takeoff-hover-land.json, seeds 1001-1020: touchdown slower than 0.5 m/s with both soles within 3° of level;
//     every jet at idle (≤ 2 N) within 3 s of the touchdown, and at the end 3 s standing on both feet, still (the
//     CoM moves < 1 cm), with every jet at idle and no body but the feet on the ground;
//   - land-after-failure-*.json (each of the four jets), test seeds 1001-1010: the criteria (touchdown
//     slower than 0.7 m/s, both soles within 5° of level, no fall for 5 s after the touchdown) as a promised rate
//     checked by its lower Wilson bound (see the test), with the time after each touchdown by contact phase printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "campaign_support.hpp"
#include "jetsim/campaign/rates.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

using Case = test::CampaignCase;

/// The case's scenario at its seed, with one more `--set`-style override when `extra` is not empty.
session::Session* makeSession(const Case& c, const std::string& extra = "") {
  std::vector<std::string> overrides{"seed=" + std::to_string(c.seed)};
  if (!extra.empty()) overrides.push_back(extra);
  return new session::Session(
      scenario::loadScenario(test::sourcePath("scenarios/" + c.scenario), test::withFirstWaveSurvival(overrides)));
}

/// A finished landing after a failure against the criteria: touchdown slower than 0.7 m/s with both
/// soles within 5° of level, no fall for 5 s after it. `text` tells the touchdown and where the time after it went.
struct FailureLanding {
  bool touched_down = false, touchdown_ok = false, met = false, standing_at_end = false;
  std::string text;
};

FailureLanding judgeFailureLanding(const session::Session& s) {
  const telemetry::Summary sum = s.summary();
  const telemetry::Summary::Ground& g = sum.ground;
  FailureLanding out;
  char line[512];
  if (!g.touchdown_t_s) {
    std::snprintf(line, sizeof line, "no touchdown (%s)", sum.failure_reason.value_or("").c_str());
    out.text = line;
    return out;
  }
  out.touched_down = true;
  const double t_d = *g.touchdown_t_s;
  const double stood = (sum.survived ? s.scenario().duration_s : sum.sim_duration_s) - t_d;
  const double tilt = std::max(g.touchdown_sole_tilt_deg[0], g.touchdown_sole_tilt_deg[1]);
  out.touchdown_ok = g.touchdown_speed_mps < 0.7 && tilt < 5.0;
  out.met = out.touchdown_ok && stood >= 5.0;
  out.standing_at_end = sum.survived;
  const double* phase_s = g.after_touchdown_phase_s;
  std::snprintf(line, sizeof line,
                "touchdown %.2f s at %.3f m/s, soles within %.1f deg, CoM %.3f / %.3f m from the left / right sole, "
                "no fall for %.2f s (both feet %.2f s, one foot %.2f s, flight %.2f s): %s",
                t_d, g.touchdown_speed_mps, tilt, g.touchdown_com_sole_distance_m[0],
                g.touchdown_com_sole_distance_m[1], stood, phase_s[2], phase_s[1], phase_s[0],
                out.met ? "met" : "NOT MET");
  out.text = line;
  return out;
}

}  // namespace

// The paper's timeline from the ground, then a landing from 45 s, on test seeds 1001-1010 (docs/testing.md "Seeded
// acceptance tests"). Per run that lands: lift-off between 1 and 5 s with the soles slipping < 2 cm, no false
// alarm, the fault detected as in hover. Both landings go through the optimizer's landing posture for the lost jet,
// whose blend waits while the healthy jets lack thrust headroom (after the paper's flight they sit at T_max, so
// the blends take about 8 s; docs/decisions/017-blend-waits-for-headroom.md); after the left-back jet loss it is
// the one-sole posture (the CoM a tenth of the way from the left sole to the right one). The landing criteria:
// slower than 0.7 m/s, both soles within 5°, no fall for 5 s after the touchdown, and still up at 66 s. Rates over
// the 20 runs, each promising 75 % by its lower Wilson bound (docs/testing.md "Where the promises come from"):
// touchdowns within the
// limits, runs meeting the criteria, runs standing at the end. Every run is printed.
TEST(PaperFromGround, TestSeeds) {
  long touchdowns_ok = 0, met = 0, standing_at_end = 0, runs = 0;
  for (const char* file : {"paper-right-arm-fault-from-ground.json", "paper-left-back-fault-from-ground.json"})
    for (const Case& c : test::testSeeds(file)) {
      SCOPED_TRACE(c.scenario + " seed " + std::to_string(c.seed));
      ++runs;
      std::unique_ptr<session::Session> s(makeSession(c));
      s->run();
      const telemetry::Summary sum = s->summary();
      const telemetry::Summary::Ground& g = sum.ground;
      ASSERT_TRUE(g.liftoff_t_s.has_value());
      EXPECT_GT(*g.liftoff_t_s, 1.0);
      EXPECT_LT(*g.liftoff_t_s, 5.0);
      EXPECT_LT(g.feet_slip_before_liftoff_m, 0.02);
      EXPECT_EQ(sum.false_alarms, 0);
      ASSERT_EQ(sum.detection.size(), 1u);
      const telemetry::DetectionRecord& d = sum.detection[0];
      ASSERT_TRUE(d.status1_t_s && d.status2_t_s);
      EXPECT_NEAR(*d.status1_t_s - d.onset_s, 0.30, 0.06 + 1e-9);
      EXPECT_LT(*d.status2_t_s - d.onset_s, 1.0);
      if (g.touchdown_t_s) {
        EXPECT_GT(*g.touchdown_t_s, 45.0);  // a fall before the landing leaves no touchdown
      }
      const FailureLanding landing = judgeFailureLanding(*s);
      touchdowns_ok += landing.touchdown_ok;
      met += landing.met;
      standing_at_end += landing.standing_at_end;
      std::printf("[%s seed %d] lift-off %.2f s, slip %.4f m, status 1 after %.2f s, status 2 after %.2f s; %s\n",
                  c.scenario.c_str(), c.seed, *g.liftoff_t_s, g.feet_slip_before_liftoff_m,
                  d.status1_t_s.value_or(-1.0) - d.onset_s, d.status2_t_s.value_or(-1.0) - d.onset_s,
                  landing.text.c_str());
    }
  const campaign::Rate r_touchdown = campaign::wilson(touchdowns_ok, runs), r_met = campaign::wilson(met, runs),
                       r_standing = campaign::wilson(standing_at_end, runs);
  std::printf("[paper from the ground] touchdowns within the limits %ld/%ld [%.3f, %.3f], met %ld/%ld [%.3f, %.3f], "
              "standing at the end %ld/%ld [%.3f, %.3f]; promised 0.75 each\n",
              r_touchdown.k, r_touchdown.n, r_touchdown.lo, r_touchdown.hi, r_met.k, r_met.n, r_met.lo, r_met.hi,
              r_standing.k, r_standing.n, r_standing.lo, r_standing.hi);
  RecordProperty("met", static_cast<int>(met));
  EXPECT_GE(r_touchdown.lo, 0.75);
  EXPECT_GE(r_met.lo, 0.75);
  EXPECT_GE(r_standing.lo, 0.75);
}

namespace {

struct LandingOutcome {
  bool touched_down = false, touchdown_ok = false, stood = false;
  std::string text;
};

/// One ground-to-ground flight and the healthy-landing criteria: touchdown slower than 0.5 m/s with
/// both soles within 3° of level; every jet at idle (true thrust ≤ 2 N) within 3 s of the touchdown; over the
/// last 3 s standing on both feet, the CoM moving < 1 cm, every jet ≤ 2 N.
LandingOutcome landing(const test::CampaignCase& c) {
  std::unique_ptr<session::Session> s(makeSession(c));
  const double t_end = s->scenario().duration_s;
  bool standing = true;
  double max_thrust_end = 0.0;
  Vec3 com_start = Vec3::Zero();
  bool have_start = false;
  double drift = 0.0;
  std::vector<std::pair<double, double>> max_true_thrust;  // (t, max_k T_k) of every frame
  s->run([&](const telemetry::TelemetryFrame& f) {
    max_true_thrust.emplace_back(f.t, f.thrust_true_N.maxCoeff());
    if (f.t < t_end - 3.0) return;
    standing = standing && f.contact_phase == 2;
    max_thrust_end = std::max(max_thrust_end, f.thrust_N.maxCoeff());
    if (!have_start) {
      com_start = f.com;
      have_start = true;
    }
    drift = std::max(drift, (f.com - com_start).norm());
  });
  const telemetry::Summary sum = s->summary();
  LandingOutcome out;
  out.touched_down = sum.ground.touchdown_t_s.has_value();
  char line[400];
  if (!out.touched_down) {
    std::snprintf(line, sizeof line, "seed %d: no touchdown (%s)", c.seed, sum.failure_reason.value_or("").c_str());
    out.text = line;
    return out;
  }
  out.touchdown_ok = sum.ground.touchdown_speed_mps < 0.5 && sum.ground.touchdown_sole_tilt_deg[0] < 3.0 &&
                     sum.ground.touchdown_sole_tilt_deg[1] < 3.0;
  const double t_d = *sum.ground.touchdown_t_s;
  double idle_after = -1.0;  // seconds from the touchdown until every jet is at idle (< 0: never)
  for (const auto& [t, T] : max_true_thrust)
    if (t > t_d && T <= 2.0) {
      idle_after = t - t_d;
      break;
    }
  out.stood =
      sum.survived && standing && drift < 0.01 && max_thrust_end <= 2.0 && idle_after >= 0.0 && idle_after <= 3.0;
  std::snprintf(line, sizeof line,
                "seed %d: touchdown %.2f s at %.3f m/s, soles %.2f / %.2f deg; jets idle %.2f s later; %s; last 3 s: "
                "CoM moves %.4f m, thrust <= %.2f N%s%s",
                c.seed, t_d, sum.ground.touchdown_speed_mps, sum.ground.touchdown_sole_tilt_deg[0],
                sum.ground.touchdown_sole_tilt_deg[1], idle_after, out.stood ? "stands" : "DOES NOT STAND", drift,
                max_thrust_end, sum.survived ? "" : "; ", sum.failure_reason.value_or("").c_str());
  out.text = line;
  return out;
}

}  // namespace

// takeoff-hover-land.json on test seeds 1001-1020. Rates over the 20 runs, by their lower Wilson bounds: touchdowns
// within the limits promise 75 %, standing still with the jets at idle within 3 s 70 % (docs/testing.md
// "Where the promises come from"; the settle is not robust yet: docs/decisions/008-settle-throttle-down.md).
TEST(HealthyLanding, TestSeeds) {
  long touchdowns_ok = 0, stood = 0;
  const long n = 20;
  for (const Case& c : test::testSeeds("takeoff-hover-land.json", 1001, static_cast<int>(n))) {
    const LandingOutcome o = landing(c);
    std::printf("[takeoff-hover-land] %s\n", o.text.c_str());
    touchdowns_ok += o.touched_down && o.touchdown_ok;
    stood += o.stood;
  }
  const campaign::Rate r_touchdown = campaign::wilson(touchdowns_ok, n), r_stood = campaign::wilson(stood, n);
  std::printf("[takeoff-hover-land] touchdowns within the limits %ld/%ld [%.3f, %.3f], stand %ld/%ld [%.3f, %.3f]\n",
              r_touchdown.k, r_touchdown.n, r_touchdown.lo, r_touchdown.hi, r_stood.k, r_stood.n, r_stood.lo,
              r_stood.hi);
  RecordProperty("stood", static_cast<int>(stood));
  EXPECT_GE(r_touchdown.lo, 0.75);
  EXPECT_GE(r_stood.lo, 0.70);
}

namespace {

struct FailureLandings {
  int met = 0;                                 // runs meeting the criteria
  int touchdowns_in_limits = 0;                // runs whose touchdown is slower than 0.7 m/s with both soles within 5°
  int standing_at_end = 0;                     // runs still standing when the scenario ends (40 s)
  int met_arm = 0, standing_at_end_arm = 0;    // the same for the 20 arm-jet runs
  int met_back = 0, standing_at_end_back = 0;  // and for the 20 back-jet runs
  int runs = 0;
  int landed_arm = 0;  ///< arm-jet runs `landed` (summary.json ground.landed: soles take the weight, jets idle)
};

/// land-after-failure-<jet>.json over the four jets and `seeds` consecutive seeds from `first_seed` with
/// `override` (may be empty): how many runs meet the criteria for a landing after a failure; prints every
/// run under `tag`.
FailureLandings failureLandings(const std::string& override, const char* tag, int first_seed, int seeds) {
  FailureLandings result;
  int& met = result.met;
  for (const char* jet : {"left-arm", "right-arm", "left-back", "right-back"}) {
    int met_jet = 0;
    for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
      std::unique_ptr<session::Session> session(
          makeSession({std::string("land-after-failure-") + jet + ".json", seed}, override));
      session::Session& s = *session;
      s.run([](const telemetry::TelemetryFrame&) {});
      const FailureLanding landing = judgeFailureLanding(s);
      result.touchdowns_in_limits += landing.touchdown_ok;
      result.standing_at_end += landing.standing_at_end;
      if (std::string(jet).find("arm") != std::string::npos) {
        result.met_arm += landing.met;
        result.standing_at_end_arm += landing.standing_at_end;
        result.landed_arm += s.summary().ground.landed;
      } else {
        result.met_back += landing.met;
        result.standing_at_end_back += landing.standing_at_end;
      }
      std::printf("[%s] %s seed %d: %s\n", tag, jet, seed, landing.text.c_str());
      met_jet += landing.met;
    }
    std::printf("[%s] %s: %d of %d met\n", tag, jet, met_jet, seeds);
    met += met_jet;
  }
  result.runs = 4 * seeds;
  std::printf("[%s] %d of %d met, %d touchdowns within the limits, %d standing at the end\n", tag, met,
              result.runs, result.touchdowns_in_limits, result.standing_at_end);
  return result;
}

}  // namespace

// land-after-failure-{left-arm,right-arm,left-back,right-back}.json against the criteria for a landing
// after a failure (touchdown slower than 0.7 m/s, both soles within 5°, no fall for 5 s). Every run lands through
// the optimizer's landing posture for the lost jet; the posture's blend waits while the healthy jets lack thrust
// headroom (docs/ground.md "Landing after a failure").
// Rates, not counts (docs/testing.md "Seeded acceptance tests"): on test seeds 1001-1010, which no tuning used
// (the landing was developed on seeds 1-600, docs/decisions/013-017), the test promises that at least 80 % of the
// landings meet the criteria and that 80 % stand at the end, each checked by the lower 95 % Wilson bound over the
// 40 runs. Counter-case: with the healthy landing's uniform settle (settle_share_after_fault=false) on seeds
// 1001-1003, the upper Wilson bound of its rate must lie below the shared settle's lower bound
// (docs/decisions/013-shared-settle.md). After an arm-jet loss the landing also hands the weight to the soles
// (summary.json ground.landed): 75 % of the 20 arm-jet runs promised (tuning seeds 1-10: 30 of 30 arm-jet
// landings, docs/decisions/024-landing-hands-the-weight-to-the-soles.md).
TEST(LandingAfterFailure, FourJetsTestSeeds) {
  constexpr int kFirstTestSeed = 1001;
  const FailureLandings shared = failureLandings("", "land-after-failure", kFirstTestSeed, 10);
  const FailureLandings uniform =
      failureLandings("controller.settle_share_after_fault=false", "uniform settle", kFirstTestSeed, 3);
  const campaign::Rate met = campaign::wilson(shared.met, shared.runs);
  const campaign::Rate standing = campaign::wilson(shared.standing_at_end, shared.runs);
  const campaign::Rate met_uniform = campaign::wilson(uniform.met, uniform.runs);
  const campaign::Rate landed_arm = campaign::wilson(shared.landed_arm, shared.runs / 2);
  std::printf("arm-jet runs landed (soles carry the weight, jets idle) %ld/%ld [%.3f, %.3f]\n", landed_arm.k,
              landed_arm.n, landed_arm.lo, landed_arm.hi);
  std::printf("met %ld/%ld [%.3f, %.3f], standing %ld/%ld [%.3f, %.3f], uniform settle met %ld/%ld [%.3f, %.3f]\n",
              met.k, met.n, met.lo, met.hi, standing.k, standing.n, standing.lo, standing.hi, met_uniform.k,
              met_uniform.n, met_uniform.lo, met_uniform.hi);
  RecordProperty("met", shared.met);
  RecordProperty("met_uniform_settle", uniform.met);
  RecordProperty("standing_at_end", shared.standing_at_end);
  EXPECT_GE(met.lo, 0.80);
  EXPECT_GE(standing.lo, 0.80);
  EXPECT_LT(met_uniform.hi, met.lo);
  EXPECT_GE(landed_arm.lo, 0.75);
}
