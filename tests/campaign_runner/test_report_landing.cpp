// The report's landing section (docs/campaign.md "Landing") from summaries written here by hand into a campaign
// directory whose runs are all pending (runCampaign with max_runs = 0 writes its campaign.json), so every expected
// number is counted in this file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/campaign/rates.hpp"
#include "jetsim/campaign/report.hpp"
#include "planned_campaign.hpp"
#include "test_support.hpp"

using namespace jetsim;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace {

// air: a hover without a ground (no row); land: two variants of the healthy landing, seeds 1-5.
const char* kCampaign = R"({"format": "jetsim-campaign/1", "name": "landing",
  "cases": [{"name": "air", "variants": [{"name": "v", "scenario": "scenarios/hover.json"}]},
            {"name": "land", "variants": [{"name": "a", "scenario": "scenarios/takeoff-hover-land.json"},
                                          {"name": "b", "scenario": "scenarios/takeoff-hover-land.json"}]}],
  "seeds": [1, 2, 3, 4, 5], "set": ["duration_s=1.2"], "report": {"group_figures": false}})";

constexpr double kNull = std::numeric_limits<double>::quiet_NaN();

/// One run's ground block (touchdown false: touchdown_t_s null; missing: no summary.json at all).
struct Landing {
  bool missing = false, touchdown = true, landed = false;
  double load = 0.0, jet = 0.0, com = 0.0, airborne = 0.0;
};

// [variant a, b][seed 1-5]
const Landing kRuns[2][5] = {{{false, true, true, 0.95, 0.04, 0.004, 0.0},
                              {false, true, true, 0.90, 0.06, 0.010, 0.05},
                              {false, true, false, 0.60, 0.35, 0.030, 0.40},
                              {false, false, false, 1.00, 0.01, 0.001, kNull},  // standing, never landed: no touchdown
                              {true}},
                             {{false, true, true, 1.00, 0.01, 0.001, 0.0},
                              {false, true, true, 0.98, 0.02, 0.002, 0.0},
                              {false, true, true, 0.97, kNull, 0.003, 0.0},  // no healthy jet
                              {false, true, true, 0.99, 0.03, 0.004, 0.0},
                              {false, true, false, 0.96, 0.05, 0.005, 0.02}}};

json optionalNumber(double v) {
  return std::isnan(v) ? json(nullptr) : json(v);
}

json summary(const json* ground) {
  json s = {{"seed", 1},
            {"survived", true},
            {"failure_reason", nullptr},
            {"realtime_factor", 10.0},
            {"faults", json::array()},
            {"detection", json::array()},
            {"false_alarms", 0},
            {"momentum_error", {{"max_after_fault", 1.0}, {"mean_last_10s", 0.5}}},
            {"joint_error", {{"max_after_fault", 0.1}, {"mean_last_10s", 0.05}}},
            {"qp", {{"solves", 120}, {"failures", 0}, {"median_us", 10.0}, {"p99_us", 20.0}}}};
  if (ground) s["ground"] = *ground;
  return s;
}

void writeRun(const std::string& out, const std::string& run, const json& s) {
  const fs::path dir = fs::path(out) / "runs" / run;
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << s.dump(2) << "\n";
  std::ofstream log(dir / "log.csv");
  log << "t_s,linear_momentum_error,angular_momentum_error,joint_error_rad";
  for (int k = 1; k <= 4; ++k) log << ",thrust_N_" << k << ",rpm_meas_" << k << ",rpm_ref_" << k << ",status_" << k;
  log << "\n";
  for (double t : {0.0, 1.2}) {
    log << t << ",0.1,0.2,0.01";
    for (int k = 1; k <= 4; ++k) log << ",100,50000,50000,0";
    log << "\n";
  }
}

std::string plannedCampaign(const std::string& name) {
  return test::plannedCampaign(kCampaign, "landing.json", name);
}

std::string fakeCampaign(const std::string& name) {
  const std::string out = plannedCampaign(name);
  for (int seed = 1; seed <= 5; ++seed) {
    writeRun(out, "air--v--seed0" + std::to_string(seed), summary(nullptr));
    for (int v = 0; v < 2; ++v) {
      const Landing& l = kRuns[v][seed - 1];
      if (l.missing) continue;
      const json ground = {{"started_on_ground", true},
                           {"touchdown_t_s", l.touchdown ? json(17.0) : json(nullptr)},
                           {"final_sole_load_fraction", l.load},
                           {"sole_load_split", {{"left", l.load / 2}, {"right", l.load / 2}}},
                           {"final_jet_thrust_fraction_max", optionalNumber(l.jet)},
                           {"final_com_speed_mps", l.com},
                           {"airborne_after_touchdown_s", optionalNumber(l.airborne)},
                           {"landed", l.landed},
                           {"landed_window_s", l.touchdown ? json::array({21.0, 22.0}) : json(nullptr)}};
      writeRun(out, std::string("land--") + (v == 0 ? "a" : "b") + "--seed0" + std::to_string(seed), summary(&ground));
    }
  }
  return out;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

// By hand, over the runs with a touchdown (medians of sorted values, linear between order statistics):
//   a: 5 runs, 3 touchdowns, landed 2/5 (the run without a touchdown and the missing one count as not landed);
//      load {0.60 0.90 0.95} → 0.90 (lowest 0.60), jet {0.04 0.06 0.35} → 0.06 (0.35),
//      CoM {0.004 0.010 0.030} → 0.010 (0.030), airborne {0 0.05 0.40} → 0.05 (0.40)
//   b: 5 runs, 5 touchdowns, landed 4/5; load {0.96 … 1.00} → 0.98 (0.96), jet {0.01 0.02 0.03 0.05} (one null)
//      → 0.025 (0.05), CoM {0.001 … 0.005} → 0.003 (0.005), airborne {0 0 0 0 0.02} → 0 (0.02)
TEST(CampaignLanding, TableGivesTheLandedRateAndTheMediansAndWorstOfTheTouchdowns) {
  const std::string out = fakeCampaign("test-campaign-landing");
  campaign::ReportOptions ro;
  ro.figures = false;
  const campaign::Report rep = campaign::writeReport(out, ro);
  struct Expect {
    const char* variant;
    int touchdowns, landed;
    double load[2], jet[2], com[2], airborne[2];
    int jet_n;
  };
  const Expect expect[2] = {{"a", 3, 2, {0.90, 0.60}, {0.06, 0.35}, {0.010, 0.030}, {0.05, 0.40}, 3},
                            {"b", 5, 4, {0.98, 0.96}, {0.025, 0.05}, {0.003, 0.005}, {0.0, 0.02}, 4}};
  ASSERT_EQ(rep.landing.size(), 2u) << "the section without a ground has no row";
  std::ifstream agg_file(fs::path(out) / "report/aggregate.json");
  const json agg = json::parse(agg_file);
  ASSERT_EQ(agg["landing"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const campaign::LandingRow& r = rep.landing[static_cast<std::size_t>(i)];
    const Expect& e = expect[i];
    EXPECT_EQ(r.group, "land");
    EXPECT_EQ(r.variant, e.variant);
    EXPECT_EQ(r.runs, 5) << i;
    EXPECT_EQ(r.touchdowns, e.touchdowns) << i;
    EXPECT_EQ(r.landed, e.landed) << i;
    auto check = [&](const campaign::LandingRow::Spread& s, const double* want, const char* what) {
      ASSERT_TRUE(s.median && s.worst) << i << " " << what;
      EXPECT_NEAR(*s.median, want[0], 1e-12) << i << " " << what;
      EXPECT_NEAR(*s.worst, want[1], 1e-12) << i << " " << what;
    };
    check(r.sole_load, e.load, "load");
    check(r.jet_thrust, e.jet, "jet");
    check(r.com_speed_mps, e.com, "com");
    check(r.airborne_s, e.airborne, "airborne");
    EXPECT_EQ(r.jet_thrust.n, e.jet_n) << i;
    EXPECT_EQ(r.sole_load.n, e.touchdowns) << i;

    const json& j = agg["landing"][static_cast<std::size_t>(i)];
    const campaign::Rate w = campaign::wilson(e.landed, 5);
    EXPECT_EQ(j["variant"], e.variant);
    EXPECT_EQ(j["runs"], 5);
    EXPECT_EQ(j["touchdowns"], e.touchdowns);
    EXPECT_EQ(j["landed"], e.landed);
    EXPECT_DOUBLE_EQ(j["landed_rate"].get<double>(), e.landed / 5.0);
    EXPECT_DOUBLE_EQ(j["landed_wilson95"][0].get<double>(), w.lo);
    EXPECT_DOUBLE_EQ(j["landed_wilson95"][1].get<double>(), w.hi);
    EXPECT_NEAR(j["final_sole_load_fraction"]["median"].get<double>(), e.load[0], 1e-12);
    EXPECT_NEAR(j["final_jet_thrust_fraction_max"]["worst"].get<double>(), e.jet[1], 1e-12);
    EXPECT_EQ(j["final_jet_thrust_fraction_max"]["n"], e.jet_n);
    EXPECT_NEAR(j["final_com_speed_mps"]["worst"].get<double>(), e.com[1], 1e-12);
    EXPECT_NEAR(j["airborne_after_touchdown_s"]["median"].get<double>(), e.airborne[0], 1e-12);
  }
  // 2/5 and 4/5 at their 95 % Wilson bounds (0.118, 0.769) and (0.376, 0.964)
  EXPECT_NEAR(agg["landing"][0]["landed_wilson95"][0].get<double>(), 0.1176, 5e-4);
  EXPECT_NEAR(agg["landing"][1]["landed_wilson95"][1].get<double>(), 0.9638, 5e-4);

  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, HasSubstr("## Landing"));
  EXPECT_THAT(md, HasSubstr("| land | a | 5 | 3 | 2/5 = 0.40 [0.12, 0.77] | 0.900 (0.600) | 0.060 (0.350) | "
                            "0.0100 (0.0300) | 0.05 (0.40) |"));
  EXPECT_THAT(md, HasSubstr("| land | b | 5 | 5 | 4/5 = 0.80 [0.38, 0.96] | 0.980 (0.960) | 0.025 (0.050) | "
                            "0.0030 (0.0050) | 0.00 (0.02) |"));
  EXPECT_THAT(md, Not(HasSubstr("| air |")));
  const std::string html = readText(fs::path(out) / "report/index.html");
  EXPECT_THAT(html, HasSubstr("<h2>Landing</h2>"));
  EXPECT_THAT(html, HasSubstr("<td>2/5 = 0.40 [0.12, 0.77]</td>"));
}

TEST(CampaignLanding, NoTouchdownNoSection) {
  const std::string out = plannedCampaign("test-campaign-landing-none");
  const json standing = {{"started_on_ground", true}, {"touchdown_t_s", nullptr}, {"landed", false}};
  for (int seed = 1; seed <= 5; ++seed) {
    writeRun(out, "air--v--seed0" + std::to_string(seed), summary(nullptr));
    for (const char* v : {"a", "b"})
      writeRun(out, std::string("land--") + v + "--seed0" + std::to_string(seed), summary(&standing));
  }
  campaign::ReportOptions ro;
  ro.figures = false;
  const campaign::Report rep = campaign::writeReport(out, ro);
  EXPECT_TRUE(rep.landing.empty());
  std::ifstream agg_file(fs::path(out) / "report/aggregate.json");
  EXPECT_EQ(json::parse(agg_file)["landing"].size(), 0u);
  EXPECT_THAT(readText(fs::path(out) / "report/summary.md"), Not(HasSubstr("## Landing")));
}
