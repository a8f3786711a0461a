// The report's engine section (docs/campaign.md "Sim-to-sim") from summaries written here by hand into a campaign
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

// arm: the right-arm fault at 15 s on both engines; land: the healthy landing on both engines; seeds 1-4.
const char* kCampaign = R"({"format": "jetsim-campaign/1", "name": "s2s",
  "cases": [{"name": "arm", "variants": [
              {"name": "bullet", "title": "Bullet", "scenario": "scenarios/paper-right-arm-fault.json",
               "set": ["world.engine=bullet"]},
              {"name": "mujoco", "title": "MuJoCo", "scenario": "scenarios/paper-right-arm-fault.json",
               "set": ["world.engine=mujoco"]}]},
            {"name": "land", "variants": [
              {"name": "bullet", "title": "Bullet", "scenario": "scenarios/takeoff-hover-land.json",
               "set": ["world.engine=bullet"]},
              {"name": "mujoco", "title": "MuJoCo", "scenario": "scenarios/takeoff-hover-land.json",
               "set": ["world.engine=mujoco"]}]}],
  "seeds": [1, 2, 3, 4], "set": ["duration_s=20"], "report": {"group_figures": false}})";

constexpr double kNull = std::numeric_limits<double>::quiet_NaN();

/// One run of the arm case (missing: no summary.json at all).
struct ArmRun {
  bool missing = false, survived = true;
  double latency_s = kNull;
  double momentum = 0.0;  ///< ‖(l̃, k̃)‖ of every row of its log.csv (l̃ = 0.6 of it, k̃ = 0.8 of it)
};

// [bullet, mujoco][seed 1-4]
const ArmRun kArm[2][4] = {
    {{false, true, 0.28, 0.5}, {false, true, 0.29, 0.5}, {false, true, 0.30, 0.5}, {false, true, 0.31, 0.5}},
    {{false, true, 0.27, 1.0},
     {false, true, 0.40, 2.0},  // detected outside 0.30 ± 0.06 s
     {false, false, 0.29, 1.5},
     {true}}};

json summary(const std::string& engine, bool survived, const json& faults, const json& detection,
             const json* ground = nullptr) {
  json s = {{"seed", 1},
            {"engine", engine},
            {"survived", survived},
            {"failure_reason", survived ? json(nullptr) : json("attitude_error_deg at 16.2 s")},
            {"realtime_factor", 10.0},
            {"faults", faults},
            {"detection", detection},
            {"false_alarms", 0},
            {"momentum_error", {{"max_after_fault", 1.0}, {"mean_last_10s", 0.5}}},
            {"joint_error", {{"max_after_fault", 0.1}, {"mean_last_10s", 0.05}}},
            {"qp", {{"solves", 120}, {"failures", 0}, {"median_us", 10.0}, {"p99_us", 20.0}}}};
  if (ground) s["ground"] = *ground;
  return s;
}

json armSummary(const std::string& engine, const ArmRun& r) {
  const json faults = json::array({{{"jet", 1}, {"kind", "shutdown"}, {"t_s", 15.0}}});
  const json detection = json::array({{{"jet", 1},
                                       {"status1_t_s", 15.0 + r.latency_s},
                                       {"status2_t_s", 15.7},
                                       {"latency_s", r.latency_s},
                                       {"off_latency_s", 0.7},
                                       {"status", 1},
                                       {"final_status", 2},
                                       {"estimated_capacity_fraction", nullptr}}});
  return summary(engine, r.survived, faults, detection);
}

void writeRun(const std::string& out, const std::string& run, const json& s, double momentum) {
  const fs::path dir = fs::path(out) / "runs" / run;
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << s.dump(2) << "\n";
  std::ofstream log(dir / "log.csv");
  log << "t_s,linear_momentum_error,angular_momentum_error,joint_error_rad";
  for (int k = 1; k <= 4; ++k) log << ",thrust_N_" << k << ",rpm_meas_" << k << ",rpm_ref_" << k << ",status_" << k;
  log << "\n";
  for (double t : {0.0, 20.0}) {
    log << t << ',' << 0.6 * momentum << ',' << 0.8 * momentum << ",0.01";
    for (int k = 1; k <= 4; ++k) log << ",100,50000,50000,0";
    log << "\n";
  }
}

std::string plannedCampaign(const std::string& name) {
  return test::plannedCampaign(kCampaign, "s2s.json", name);
}

json ground(bool touchdown, bool landed) {
  return {{"started_on_ground", true},
          {"touchdown_t_s", touchdown ? json(17.0) : json(nullptr)},
          {"final_sole_load_fraction", 0.95},
          {"sole_load_split", {{"left", 0.5}, {"right", 0.45}}},
          {"final_jet_thrust_fraction_max", 0.05},
          {"final_com_speed_mps", 0.005},
          {"airborne_after_touchdown_s", 0.0},
          {"landed", landed},
          {"landed_window_s", touchdown ? json::array({21.0, 22.0}) : json(nullptr)}};
}

/// The arm runs of kArm; the landing: Bullet lands every seed, MuJoCo never touches down (seeds 1-3) or leaves no
/// summary.json (seed 4), so it has no Landing row but its engine row still counts 0 of 4. `engine` overrides every
/// summary's engine when not empty.
std::string fakeCampaign(const std::string& name, const std::string& engine = "") {
  const std::string out = plannedCampaign(name);
  const char* variants[2] = {"bullet", "mujoco"};
  for (int v = 0; v < 2; ++v) {
    const std::string e = engine.empty() ? variants[v] : engine;
    for (int seed = 1; seed <= 4; ++seed) {
      const std::string sfx = std::string("--") + variants[v] + "--seed0" + std::to_string(seed);
      const ArmRun& r = kArm[v][seed - 1];
      if (!r.missing) writeRun(out, "arm" + sfx, armSummary(e, r), r.momentum);
      if (v == 1 && seed == 4) continue;
      const json g = ground(v == 0, v == 0);
      writeRun(out, "land" + sfx, summary(e, true, json::array(), json::array(), &g), 0.1);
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

campaign::Report report(const std::string& out) {
  campaign::ReportOptions ro;
  ro.figures = false;
  return campaign::writeReport(out, ro);
}

}  // namespace

// By hand:
//   arm, Bullet: survived 4/4; detected 4, all within 0.30 ± 0.06 s; latency {0.28 0.29 0.30 0.31} → median 0.295,
//     max 0.31; momentum 0.5 in every run.
//   arm, MuJoCo: survived 2/4 (seed 3 fell, seed 4 has no summary.json); detected 3, within 2 (0.40 is outside);
//     latency {0.27 0.29 0.40} → 0.29 (0.40); momentum {1.0 2.0 1.5} → mean 1.5 (1.0 – 2.0).
//   land: no fault; Bullet landed 4/4; MuJoCo 0/4 (no touchdown, or no summary.json).
TEST(CampaignEngines, EachSectionsVariantsWithTheirEngineRatesAndIntervals) {
  const std::string out = fakeCampaign("test-campaign-engines");
  const campaign::Report rep = report(out);
  ASSERT_EQ(rep.engines.size(), 4u);
  const campaign::EngineRow &ab = rep.engines[0], &am = rep.engines[1], &lb = rep.engines[2], &lm = rep.engines[3];
  EXPECT_EQ(ab.group, "arm");
  EXPECT_EQ(ab.variant, "bullet");
  EXPECT_EQ(am.variant, "mujoco");
  EXPECT_EQ(lb.group, "land");
  EXPECT_EQ(lm.variant, "mujoco");
  EXPECT_EQ(ab.engines, std::vector<std::string>{"bullet"});
  EXPECT_EQ(am.engines, std::vector<std::string>{"mujoco"});
  EXPECT_EQ(lm.engines, std::vector<std::string>{"mujoco"});

  EXPECT_EQ(ab.runs, 4);
  EXPECT_EQ(ab.survived, 4);
  EXPECT_EQ(am.runs, 4);
  EXPECT_EQ(am.survived, 2);
  EXPECT_TRUE(ab.faulty);
  EXPECT_EQ(ab.detected, 4);
  EXPECT_EQ(ab.detection_within, 4);
  EXPECT_NEAR(*ab.latency_median_s, 0.295, 1e-12);
  EXPECT_NEAR(*ab.latency_max_s, 0.31, 1e-12);
  EXPECT_EQ(am.detected, 3);
  EXPECT_EQ(am.detection_within, 2);
  EXPECT_NEAR(*am.latency_median_s, 0.29, 1e-12);
  EXPECT_NEAR(*am.latency_max_s, 0.40, 1e-12);
  EXPECT_EQ(ab.momentum_error_mean.n, 4);
  EXPECT_NEAR(ab.momentum_error_mean.mean, 0.5, 1e-6);
  EXPECT_EQ(am.momentum_error_mean.n, 3);
  EXPECT_NEAR(am.momentum_error_mean.mean, 1.5, 1e-6);
  EXPECT_NEAR(am.momentum_error_mean.min, 1.0, 1e-6);
  EXPECT_NEAR(am.momentum_error_mean.max, 2.0, 1e-6);
  EXPECT_FALSE(ab.landing) << "no run of the arm section touched down";

  EXPECT_FALSE(lb.faulty);
  EXPECT_TRUE(lb.landing);
  EXPECT_TRUE(lm.landing) << "the section has a landing, so MuJoCo's rate counts though it never touched down";
  EXPECT_EQ(lb.landed, 4);
  EXPECT_EQ(lm.landed, 0);
  EXPECT_EQ(lm.runs, 4);
  EXPECT_EQ(rep.landing.size(), 1u) << "the Landing table keeps only rows with a touchdown";

  std::ifstream agg_file(fs::path(out) / "report/aggregate.json");
  const json agg = json::parse(agg_file);
  ASSERT_EQ(agg["engines"].size(), 4u);
  const json& j = agg["engines"][1];
  const campaign::Rate s = campaign::wilson(2, 4);
  EXPECT_EQ(j["variant"], "mujoco");
  EXPECT_EQ(j["engines"], json::array({"mujoco"}));
  EXPECT_EQ(j["runs"], 4);
  EXPECT_EQ(j["survived"], 2);
  EXPECT_DOUBLE_EQ(j["survival_wilson95"][0].get<double>(), s.lo);
  EXPECT_DOUBLE_EQ(j["survival_wilson95"][1].get<double>(), s.hi);
  EXPECT_EQ(j["detected"], 3);
  EXPECT_EQ(j["detection_within_tolerance"], 2);
  EXPECT_NEAR(j["latency_median_s"].get<double>(), 0.29, 1e-12);
  EXPECT_NEAR(j["momentum_error_mean_after_fault"]["mean"].get<double>(), 1.5, 1e-6);
  EXPECT_EQ(j["landed"], nullptr);
  EXPECT_EQ(agg["engines"][3]["landed"], 0);
  EXPECT_DOUBLE_EQ(agg["engines"][3]["landed_wilson95"][1].get<double>(), campaign::wilson(0, 4).hi);

  // 4/4 = 1.00 [0.51, 1.00], 2/4 = 0.50 [0.15, 0.85], 0/4 = 0.00 [0.00, 0.49]
  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, HasSubstr("## Physics engines side by side"));
  EXPECT_THAT(md, HasSubstr("| arm | Bullet | bullet | 4/4 = 1.00 [0.51, 1.00] | 0.295 (0.310) | 4/4 | "
                            "0.500 (0.500 – 0.500) | – |"));
  EXPECT_THAT(md, HasSubstr("| arm | MuJoCo | mujoco | 2/4 = 0.50 [0.15, 0.85] | 0.290 (0.400) | 2/4 | "
                            "1.500 (1.000 – 2.000) | – |"));
  EXPECT_THAT(md, HasSubstr("| land | Bullet | bullet | 4/4 = 1.00 [0.51, 1.00] | – | – | – | "
                            "4/4 = 1.00 [0.51, 1.00] |"));
  EXPECT_THAT(md, HasSubstr("| land | MuJoCo | mujoco | 3/4 = 0.75 [0.30, 0.95] | – | – | – | "
                            "0/4 = 0.00 [0.00, 0.49] |"));
  const std::string html = readText(fs::path(out) / "report/index.html");
  EXPECT_THAT(html, HasSubstr("<h2>Physics engines side by side</h2>"));
  EXPECT_THAT(html, HasSubstr("<td>2/4 = 0.50 [0.15, 0.85]</td>"));
}

TEST(CampaignEngines, EveryRunOnBulletNoSection) {
  const std::string out = fakeCampaign("test-campaign-engines-bullet", "bullet");
  const campaign::Report rep = report(out);
  EXPECT_TRUE(rep.engines.empty());
  std::ifstream agg_file(fs::path(out) / "report/aggregate.json");
  EXPECT_FALSE(json::parse(agg_file).contains("engines"));
  EXPECT_THAT(readText(fs::path(out) / "report/summary.md"), Not(HasSubstr("Physics engines")));
  EXPECT_THAT(readText(fs::path(out) / "report/index.html"), Not(HasSubstr("Physics engines")));
}
