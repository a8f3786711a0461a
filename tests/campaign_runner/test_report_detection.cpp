// The report's detection section (docs/campaign.md "Detection"): report.roc in the campaign file, and the ROC and
// latency tables computed from summaries written here by hand into a campaign directory whose runs are all pending
// (runCampaign with max_runs = 0 writes its campaign.json), so every expected number is counted in this file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/campaign/rates.hpp"
#include "jetsim/campaign/report.hpp"
#include "jetsim/common/error.hpp"
#include "planned_campaign.hpp"
#include "test_support.hpp"

using namespace jetsim;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace {

// calm: a healthy hover; arm: the right-arm fault at 0.3 s, as a shutdown ("off") and a 40 % partial loss ("half").
// Three thresholds × 4 seeds: 12 healthy runs, 24 fault runs.
const char* kCampaignHead = R"({"format": "jetsim-campaign/1", "name": "det",
  "cases": [{"name": "calm", "variants": [{"name": "v", "scenario": "scenarios/hover.json"}]},
            {"name": "arm", "variants": [
              {"name": "off", "scenario": "scenarios/paper-right-arm-fault.json", "set": ["faults.0.t_s=0.3"]},
              {"name": "half", "scenario": "scenarios/paper-right-arm-fault.json",
               "set": ["faults.0.t_s=0.3", "faults.0.kind=partial", "faults.0.fraction=0.4"]}]}],
  "seeds": [1, 2, 3, 4], "set": ["duration_s=1.2"],
  "sweeps": [{"name": "thr", "key": "detector.rpm_threshold", "values": [2000, 3750, 6000]}])";

const char* kRoc = R"(, "report": {"group_figures": false,
  "roc": {"sweep": "thr", "healthy_cases": ["calm"], "detect_within_s": 0.5}}})";
const char* kNoRoc = R"(, "report": {"group_figures": false}})";

constexpr double kNull = std::numeric_limits<double>::quiet_NaN();
constexpr int kMissing = -1;

/// The first detection entry of a fault run (status kMissing: no summary.json at all).
struct Fault {
  double latency_s;
  int status;
  double capacity = kNull;
};

const char* kPoints[] = {"2000", "3750", "6000"};
// false_alarms of the calm runs, seeds 1-4 at each point (kMissing: no summary.json)
const int kFalseAlarms[3][4] = {{3, 0, 1, kMissing}, {0, 0, 2, 0}, {0, 0, 0, 0}};
// the arm runs: [point][variant off, half][seed]
const Fault kFaults[3][2][4] = {
    {{{0.1, 1}, {0.2, 1}, {0.3, 2}, {0.4, 1}}, {{0.5, 4, 0.5}, {0.6, 4, 0.7}, {kNull, 0}, {kNull, kMissing}}},
    {{{0.2, 1}, {0.3, 5}, {kNull, 0}, {0.45, 1}}, {{0.35, 4, 0.4}, {0.7, 3}, {0.9, 1}, {1.1, 4, 0.45}}},
    {{{kNull, 0}, {kNull, 0}, {0.8, 1}, {kNull, kMissing}}, {{0.95, 4, 0.3}, {kNull, 0}, {kNull, 0}, {kNull, 0}}}};

json optionalNumber(double v) {
  return std::isnan(v) ? json(nullptr) : json(v);
}

/// A summary.json in the form `jetsim run` writes, with the keys the report reads.
json summary(long false_alarms, const json& faults, const json& detection) {
  return {{"seed", 1},
          {"survived", true},
          {"failure_reason", nullptr},
          {"realtime_factor", 10.0},
          {"faults", faults},
          {"detection", detection},
          {"false_alarms", false_alarms},
          {"momentum_error", {{"max_after_fault", 1.0}, {"mean_last_10s", 0.5}}},
          {"joint_error", {{"max_after_fault", 0.1}, {"mean_last_10s", 0.05}}},
          {"qp", {{"solves", 120}, {"failures", 0}, {"median_us", 10.0}, {"p99_us", 20.0}}}};
}

/// A two-row log.csv with the columns the report resamples.
void writeLog(const fs::path& dir) {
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

void writeSummary(const std::string& out, const std::string& run, const json& s) {
  const fs::path dir = fs::path(out) / "runs" / run;
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << s.dump(2) << "\n";
  writeLog(dir);
}

/// A campaign directory of `text` with the summaries of the tables above.
std::string fakeCampaign(const std::string& name, const std::string& text) {
  const std::string out = test::plannedCampaign(text.c_str(), "det.json", name);
  for (int p = 0; p < 3; ++p)
    for (int seed = 1; seed <= 4; ++seed) {
      const std::string sfx = std::string("thr=") + kPoints[p];
      const int fa = kFalseAlarms[p][seed - 1];
      if (fa != kMissing)
        writeSummary(out, "calm--" + sfx + "--v--seed0" + std::to_string(seed),
                     summary(fa, json::array(), json::array()));
      for (int v = 0; v < 2; ++v) {
        const Fault& f = kFaults[p][v][seed - 1];
        if (f.status == kMissing) continue;
        const double onset = 0.3;
        const json faults = json::array({{{"jet", 1}, {"kind", v == 0 ? "shutdown" : "partial"}, {"t_s", onset}}});
        const json detection = json::array({{{"jet", 1},
                                             {"status1_t_s", optionalNumber(onset + f.latency_s)},
                                             {"status2_t_s", nullptr},
                                             {"latency_s", optionalNumber(f.latency_s)},
                                             {"off_latency_s", nullptr},
                                             {"status", f.status},
                                             {"final_status", f.status},
                                             {"estimated_capacity_fraction", optionalNumber(f.capacity)}}});
        writeSummary(out, "arm--" + sfx + (v == 0 ? "--off" : "--half") + "--seed0" + std::to_string(seed),
                     summary(0, faults, detection));
      }
    }
  return out;
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream s(line);
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(std::move(cells));
  }
  return rows;
}

campaign::Report report(const std::string& dir, bool figures = false, const std::string& gnuplot = "") {
  campaign::ReportOptions ro;
  ro.figures = figures;
  ro.gnuplot = gnuplot;
  return campaign::writeReport(dir, ro);
}

/// The InputError of parsing the campaign with `report` as its report block ("" when it parses).
std::string rocError(const std::string& report_block) {
  try {
    campaign::parseCampaign(std::string(kCampaignHead) + ", \"report\": " + report_block + "}", "c.json",
                            test::sourcePath(""), {}, false);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CampaignDetectionSpec, RocBlockIsParsedWithItsDefault) {
  const campaign::Campaign c = campaign::parseCampaign(
      std::string(kCampaignHead) + R"(, "report": {"roc": {"sweep": "thr", "healthy_cases": ["calm"]}}})", "c.json",
      test::sourcePath(""), {}, false);
  EXPECT_EQ(c.report.roc.sweep, "thr");
  EXPECT_EQ(c.report.roc.healthy_cases, (std::vector<std::string>{"calm"}));
  EXPECT_DOUBLE_EQ(c.report.roc.detect_within_s, 1.0);
  const campaign::Campaign d =
      campaign::parseCampaign(std::string(kCampaignHead) + kRoc, "c.json", test::sourcePath(""), {}, false);
  EXPECT_DOUBLE_EQ(d.report.roc.detect_within_s, 0.5);
  const campaign::Campaign none =
      campaign::parseCampaign(std::string(kCampaignHead) + kNoRoc, "c.json", test::sourcePath(""), {}, false);
  EXPECT_TRUE(none.report.roc.sweep.empty());
}

TEST(CampaignDetectionSpec, BadRocBlocksNameTheKeyPath) {
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thresh", "healthy_cases": ["calm"]}})"),
              HasSubstr("c.json: report.roc.sweep: 'thresh' is not a sweep of the campaign (sweeps: thr)"));
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thr", "healthy_cases": ["calm", "nope"]}})"),
              HasSubstr("c.json: report.roc.healthy_cases[1]: 'nope' is not a case of the campaign"));
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thr", "healthy_cases": ["calm"], "within_s": 1}})"),
              HasSubstr("c.json: report.roc.within_s: unknown key"));
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thr", "healthy_cases": []}})"),
              HasSubstr("c.json: report.roc.healthy_cases: expected at least one element"));
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thr", "healthy_cases": ["calm", "calm"]}})"),
              HasSubstr("report.roc.healthy_cases[1]: duplicate case 'calm'"));
  EXPECT_THAT(rocError(R"({"roc": {"healthy_cases": ["calm"]}})"), HasSubstr("c.json: report.roc.sweep: missing"));
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thr", "healthy_cases": ["calm"], "detect_within_s": 0}})"),
              HasSubstr("c.json: report.roc.detect_within_s: value 0 out of range"));
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thr", "healthy_cases": ["calm"], "detect_within_s": 1001}})"),
              HasSubstr("report.roc.detect_within_s: value 1001 out of range"));
  EXPECT_THAT(rocError(R"({"roc": {"sweep": "thr", "healthy_cases": ["calm"], "detect_within_s": 1000}})"), "");
}

// ROC at each threshold, counted by hand from kFalseAlarms and kFaults (detection within 0.5 s; a missing summary
// is a false alarm and a missed detection, and stays in the denominator):
//   2000: false alarms {3, 0, 1, missing} → 3/4; detected off {0.1 0.2 0.3 0.4} + half {0.5} → 5/8
//   3750: false alarms {0, 0, 2, 0} → 1/4;       detected off {0.2 0.3 0.45} + half {0.35} → 4/8
//   6000: no false alarm → 0/4;                  nothing within 0.5 s → 0/8
TEST(CampaignDetection, RocCountsEveryRunAtEachPoint) {
  const std::string out = fakeCampaign("test-campaign-detection-roc", std::string(kCampaignHead) + kRoc);
  const campaign::Report rep = report(out);
  const long fa[3] = {3, 1, 0}, det[3] = {5, 4, 0};
  const double value[3] = {2000, 3750, 6000};
  ASSERT_EQ(rep.roc.size(), 3u);
  for (std::size_t p = 0; p < 3; ++p) {
    EXPECT_EQ(rep.roc[p].label, kPoints[p]);
    ASSERT_TRUE(rep.roc[p].value.has_value()) << p;
    EXPECT_DOUBLE_EQ(*rep.roc[p].value, value[p]);
    EXPECT_EQ(rep.roc[p].healthy_runs, 4) << p;
    EXPECT_EQ(rep.roc[p].false_alarm_runs, fa[p]) << p;
    EXPECT_EQ(rep.roc[p].fault_runs, 8) << p;
    EXPECT_EQ(rep.roc[p].detected, det[p]) << p;
  }

  const json agg = readJson(fs::path(out) / "report/aggregate.json");
  ASSERT_TRUE(agg.contains("roc"));
  ASSERT_EQ(agg["roc"].size(), 3u);
  EXPECT_EQ(agg["roc_settings"]["sweep"], "thr");
  EXPECT_EQ(agg["roc_settings"]["detect_within_s"], 0.5);
  for (std::size_t p = 0; p < 3; ++p) {
    const json& j = agg["roc"][p];
    EXPECT_EQ(j["label"], kPoints[p]);
    EXPECT_EQ(j["value"], value[p]);
    EXPECT_EQ(j["false_alarm_runs"], fa[p]);
    EXPECT_EQ(j["healthy_runs"], 4);
    EXPECT_EQ(j["detected"], det[p]);
    EXPECT_EQ(j["fault_runs"], 8);
    EXPECT_DOUBLE_EQ(j["false_alarm_rate"].get<double>(), static_cast<double>(fa[p]) / 4.0);
    EXPECT_DOUBLE_EQ(j["detection_rate"].get<double>(), static_cast<double>(det[p]) / 8.0);
    const campaign::Rate f = campaign::wilson(fa[p], 4), d = campaign::wilson(det[p], 8);
    EXPECT_DOUBLE_EQ(j["false_alarm_wilson95"][0].get<double>(), f.lo);
    EXPECT_DOUBLE_EQ(j["false_alarm_wilson95"][1].get<double>(), f.hi);
    EXPECT_DOUBLE_EQ(j["detection_wilson95"][0].get<double>(), d.lo);
    EXPECT_DOUBLE_EQ(j["detection_wilson95"][1].get<double>(), d.hi);
  }
  // 0/4 and 5/8 at their tabulated 95 % Wilson bounds: the interval is not a normal approximation
  EXPECT_DOUBLE_EQ(agg["roc"][2]["false_alarm_wilson95"][0].get<double>(), 0.0);
  EXPECT_NEAR(agg["roc"][2]["false_alarm_wilson95"][1].get<double>(), 0.4899, 5e-4);
  EXPECT_NEAR(agg["roc"][0]["detection_wilson95"][0].get<double>(), 0.3057, 5e-4);
  EXPECT_NEAR(agg["roc"][0]["detection_wilson95"][1].get<double>(), 0.8632, 5e-4);

  const auto csv = readCsv(fs::path(out) / "report/roc.csv");
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[0],
            (std::vector<std::string>{"label", "value", "healthy_runs", "false_alarm_runs", "false_alarm_rate", "fa_lo",
                                      "fa_hi", "fault_runs", "detected", "detection_rate", "det_lo", "det_hi"}));
  for (std::size_t p = 0; p < 3; ++p) {
    const auto& row = csv[p + 1];
    ASSERT_EQ(row.size(), 12u) << p;
    EXPECT_EQ(row[0], kPoints[p]);
    EXPECT_DOUBLE_EQ(std::stod(row[1]), value[p]);
    EXPECT_EQ(row[2], "4");
    EXPECT_EQ(row[3], std::to_string(fa[p]));
    EXPECT_EQ(row[7], "8");
    EXPECT_EQ(row[8], std::to_string(det[p]));
    const campaign::Rate f = campaign::wilson(fa[p], 4), d = campaign::wilson(det[p], 8);
    EXPECT_NEAR(std::stod(row[4]), f.p, 1e-6);
    EXPECT_NEAR(std::stod(row[5]), f.lo, 1e-6);
    EXPECT_NEAR(std::stod(row[6]), f.hi, 1e-6);
    EXPECT_NEAR(std::stod(row[9]), d.p, 1e-6);
    EXPECT_NEAR(std::stod(row[10]), d.lo, 1e-6);
    EXPECT_NEAR(std::stod(row[11]), d.hi, 1e-6);
  }

  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, HasSubstr("## Detection ROC"));
  EXPECT_THAT(md, HasSubstr("| 2000 | 2000 | 3/4 = 0.75 ["));
  EXPECT_THAT(md, HasSubstr("| 5/8 = 0.62 ["));
  EXPECT_THAT(md, HasSubstr("| 6000 | 6000 | 0/4 = 0.00 [0.00, 0.49] | 0/8 = 0.00 [0.00, 0.32] |"));
  const std::string html = readText(fs::path(out) / "report/index.html");
  EXPECT_THAT(html, HasSubstr("<h2>Detection ROC</h2>"));
  EXPECT_THAT(html, HasSubstr("<td>3/4 = 0.75 ["));
}

// Latency over the detected runs (latency_s not null), quantiles linear between order statistics:
//   2000/off  {0.1 0.2 0.3 0.4}: median 0.25, p90 0.3 + 0.7·0.1 = 0.37, max 0.4; statuses 1, 1, 2, 1
//   2000/half {0.5 0.6} (a null, a missing run): median 0.55, p90 0.59; two degraded at 0.5 and 0.7 → 0.6
//   3750/off  {0.2 0.3 0.45}: median 0.3, p90 0.3 + 0.8·0.15 = 0.42
//   3750/half {0.35 0.7 0.9 1.1}: median 0.8, p90 0.9 + 0.7·0.2 = 1.04; degraded at 0.4 and 0.45 → 0.425
//   6000/off  {0.8} (two nulls, a missing run); 6000/half {0.95}, degraded at 0.3
TEST(CampaignDetection, LatencyTableGivesTheQuantilesOfTheDetectedRuns) {
  const std::string out = fakeCampaign("test-campaign-detection-latency", std::string(kCampaignHead) + kRoc);
  const campaign::Report rep = report(out);
  struct Expect {
    const char* group;
    const char* variant;
    const char* fault;
    int detected;
    double median, p90, max;
    std::vector<int> status;
    int cap_n;
    double cap_mean;
  };
  const std::vector<Expect> expect = {
      {"arm--thr=2000", "off", "shutdown", 4, 0.25, 0.37, 0.4, {3, 1, 0, 0, 0}, 0, 0.0},
      {"arm--thr=2000", "half", "partial (fraction 0.4)", 2, 0.55, 0.59, 0.6, {0, 0, 0, 2, 0}, 2, 0.6},
      {"arm--thr=3750", "off", "shutdown", 3, 0.3, 0.42, 0.45, {2, 0, 0, 0, 1}, 0, 0.0},
      {"arm--thr=3750", "half", "partial (fraction 0.4)", 4, 0.8, 1.04, 1.1, {1, 0, 1, 2, 0}, 2, 0.425},
      {"arm--thr=6000", "off", "shutdown", 1, 0.8, 0.8, 0.8, {1, 0, 0, 0, 0}, 0, 0.0},
      {"arm--thr=6000", "half", "partial (fraction 0.4)", 1, 0.95, 0.95, 0.95, {0, 0, 0, 1, 0}, 1, 0.3}};
  ASSERT_EQ(rep.detection_latency.size(), expect.size()) << "the healthy sections have no row";
  const json agg = readJson(fs::path(out) / "report/aggregate.json");
  ASSERT_EQ(agg["detection_latency"].size(), expect.size());
  for (std::size_t i = 0; i < expect.size(); ++i) {
    const campaign::DetectionLatencyRow& r = rep.detection_latency[i];
    const Expect& e = expect[i];
    EXPECT_EQ(r.group, e.group) << i;
    EXPECT_EQ(r.variant, e.variant) << i;
    EXPECT_EQ(r.fault, e.fault) << i;
    EXPECT_EQ(r.runs, 4) << i << ": a run without summary.json still counts";
    EXPECT_EQ(r.detected, e.detected) << i;
    ASSERT_TRUE(r.latency_median_s && r.latency_p90_s && r.latency_max_s) << i;
    EXPECT_NEAR(*r.latency_median_s, e.median, 1e-12) << i;
    EXPECT_NEAR(*r.latency_p90_s, e.p90, 1e-12) << i;
    EXPECT_NEAR(*r.latency_max_s, e.max, 1e-12) << i;
    EXPECT_EQ(std::vector<int>(std::begin(r.first_status), std::end(r.first_status)), e.status) << i;
    EXPECT_EQ(r.capacity_fraction.n, e.cap_n) << i;
    if (e.cap_n) {
      EXPECT_NEAR(r.capacity_fraction.mean, e.cap_mean, 1e-12) << i;
    }

    const json& j = agg["detection_latency"][i];
    EXPECT_EQ(j["group"], e.group);
    EXPECT_EQ(j["variant"], e.variant);
    EXPECT_EQ(j["fault"], e.fault);
    EXPECT_EQ(j["runs"], 4);
    EXPECT_EQ(j["detected"], e.detected);
    EXPECT_NEAR(j["latency_median_s"].get<double>(), e.median, 1e-12);
    EXPECT_NEAR(j["latency_p90_s"].get<double>(), e.p90, 1e-12);
    EXPECT_NEAR(j["latency_max_s"].get<double>(), e.max, 1e-12);
    for (int s = 1; s <= 5; ++s) EXPECT_EQ(j["first_status"][std::to_string(s)], e.status[s - 1]) << i << " " << s;
    EXPECT_EQ(j["capacity_fraction"]["n"], e.cap_n);
    if (e.cap_n) {
      EXPECT_NEAR(j["capacity_fraction"]["mean"].get<double>(), e.cap_mean, 1e-12);
    } else {
      EXPECT_TRUE(j["capacity_fraction"]["mean"].is_null());
    }
  }
  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, HasSubstr("## Detection latency"));
  EXPECT_THAT(md,
              HasSubstr("| arm--thr=2000 | off | shutdown | 4 | 4 | 0.250 | 0.370 | 0.400 | 3 | 1 | 0 | 0 | 0 | – |"));
  EXPECT_THAT(md, HasSubstr("| arm--thr=3750 | half | partial (fraction 0.4) | 4 | 4 | 0.800 | 1.040 | 1.100 | 1 | 0 | "
                            "1 | 2 | 0 | 0.425 (2) |"));
  EXPECT_THAT(md, Not(HasSubstr("| calm--thr=")));
  EXPECT_THAT(readText(fs::path(out) / "report/index.html"), HasSubstr("<h2>Detection latency</h2>"));
}

TEST(CampaignDetection, WithoutRocOnlyTheLatencyTable) {
  const std::string out = fakeCampaign("test-campaign-detection-noroc", std::string(kCampaignHead) + kNoRoc);
  const campaign::Report rep = report(out, true, "/no/such/gnuplot-program");
  EXPECT_TRUE(rep.roc.empty());
  EXPECT_TRUE(rep.roc_figures.empty());
  EXPECT_EQ(rep.detection_latency.size(), 6u);
  EXPECT_FALSE(rep.figures_drawn);
  const json agg = readJson(fs::path(out) / "report/aggregate.json");
  EXPECT_FALSE(agg.contains("roc"));
  EXPECT_EQ(agg["detection_latency"].size(), 6u);
  EXPECT_FALSE(fs::exists(fs::path(out) / "report/roc.csv"));
  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, Not(HasSubstr("## Detection ROC")));
  EXPECT_THAT(md, HasSubstr("## Detection latency"));
  // group_figures false and no ROC: nothing to draw, so gnuplot is not even started
  EXPECT_THAT(md, Not(HasSubstr("figures not drawn")));
}

TEST(CampaignDetection, RocFigureIsScriptedAndSkippedWithAWarningWithoutGnuplot) {
  const std::string out = fakeCampaign("test-campaign-detection-nognuplot", std::string(kCampaignHead) + kRoc);
  const campaign::Report rep = report(out, true, "/no/such/gnuplot-program");
  EXPECT_EQ(rep.roc_figures, (std::vector<std::string>{"roc"}));
  EXPECT_FALSE(rep.figures_drawn);
  const std::string gp = readText(fs::path(out) / "report/figures.gp");
  EXPECT_THAT(gp, HasSubstr("set output 'roc.png'"));
  EXPECT_THAT(gp, HasSubstr("set output 'roc.svg'"));
  EXPECT_THAT(gp, HasSubstr("with xyerrorbars"));
  // data/roc.dat: x = false-alarm rate, y = detection rate, their Wilson bounds, the threshold's label
  std::vector<std::string> rows;
  {
    std::ifstream in(fs::path(out) / "report/data/roc.dat");
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') rows.push_back(line);
  }
  ASSERT_EQ(rows.size(), 3u);
  std::istringstream first(rows[0]);
  double x, y, xlo, xhi, ylo, yhi;
  std::string label;
  first >> x >> y >> xlo >> xhi >> ylo >> yhi >> label;
  EXPECT_NEAR(x, 0.75, 1e-6);
  EXPECT_NEAR(y, 0.625, 1e-6);
  EXPECT_NEAR(xlo, campaign::wilson(3, 4).lo, 1e-6);
  EXPECT_NEAR(yhi, campaign::wilson(5, 8).hi, 1e-6);
  EXPECT_EQ(label, "2000");
  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, HasSubstr("figures not drawn: cannot start '/no/such/gnuplot-program'"));
  const json agg = readJson(fs::path(out) / "report/aggregate.json");
  EXPECT_EQ(agg["figures_drawn"], false);
}

TEST(CampaignDetection, RocFigureIsDrawnByGnuplot) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  const std::string out = fakeCampaign("test-campaign-detection-figure", std::string(kCampaignHead) + kRoc);
  const campaign::Report rep = report(out, true, "gnuplot");
  EXPECT_TRUE(rep.figures_drawn) << readText(fs::path(out) / "report/gnuplot.log");
  for (const char* f : {"roc.png", "roc.svg"}) {
    ASSERT_TRUE(fs::exists(fs::path(out) / "report" / f)) << f;
    EXPECT_GT(fs::file_size(fs::path(out) / "report" / f), 1000u) << f;
  }
  EXPECT_THAT(readText(fs::path(out) / "report/roc.svg"), HasSubstr("2000"));  // the points' labels
  EXPECT_THAT(readText(fs::path(out) / "report/summary.md"), HasSubstr("![detector ROC"));
}
