// The campaign runner on tiny runs (1.2 s timelines, fault at 0.3 s): run directories and campaign.json,
// recorded errors, resume skipping exactly the completed runs, refusal of a different campaign, shards
// merged equal to the unsharded campaign, the report's statistics, and the CLI's bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/campaign/report.hpp"
#include "jetsim/common/error.hpp"
#include "test_support.hpp"

using namespace jetsim;
using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

const char* kTiny = R"({"format": "jetsim-campaign/1", "name": "tiny",
  "cases": [{"name": "arm", "variants": [
      {"name": "without", "scenario": "scenarios/paper-right-arm-fault.json"},
      {"name": "with", "scenario": "scenarios/paper-right-arm-fault-with-references.json"}]},
    {"name": "back", "variants": [{"name": "without", "scenario": "scenarios/paper-left-back-fault.json"}]}],
  "seeds": [1, 2], "set": ["duration_s=1.2", "faults.0.t_s=0.3"],
  "report": {"post_fault_window_s": 0.5}})";

campaign::Campaign tiny(const std::vector<std::string>& extra = {}) {
  return campaign::parseCampaign(kTiny, "tiny.json", test::sourcePath(""), extra);
}

campaign::RunnerOptions quiet(int jobs = 2) {
  campaign::RunnerOptions o;
  o.jobs = jobs;
  o.progress = false;
  return o;
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string fresh(const std::string& name) {
  const std::string dir = test::binaryPath(name);
  fs::remove_all(dir);
  return dir;
}

/// A summary or aggregate without what depends on the machine's speed.
json withoutTimings(json j) {
  if (j.is_object()) {
    for (const char* k :
         {"wall_time_s", "realtime_factor", "median_us", "p99_us", "controller_step_median_us", "throughput"})
      j.erase(k);
    for (auto& item : j.items()) item.value() = withoutTimings(item.value());
  } else if (j.is_array()) {
    for (auto& e : j) e = withoutTimings(e);
  }
  return j;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(CampaignRunner, WritesARunDirectoryPerRunAndTheStatus) {
  const std::string out = fresh("test-campaign-runner-basic");
  const campaign::CampaignResult r = campaign::runCampaign(tiny(), out, quiet());
  ASSERT_EQ(r.runs.size(), 6u);
  EXPECT_EQ(r.executed, 6);
  EXPECT_EQ(r.skipped, 0);
  EXPECT_EQ(r.errors, 0);
  EXPECT_EQ(r.survived + r.failed, 6);
  for (const campaign::Run& run : r.runs) {
    const fs::path d = fs::path(out) / "runs" / run.name;
    EXPECT_TRUE(fs::exists(d / "log.csv")) << run.name;
    ASSERT_TRUE(fs::exists(d / "summary.json")) << run.name;
    const json s = readJson(d / "summary.json");
    EXPECT_EQ(s["seed"].get<int>(), static_cast<int>(run.seed));
    EXPECT_NEAR(s["sim_duration_s"].get<double>(), 1.2, 0.011);
    EXPECT_EQ(readJson(d / "run.json")["name"], run.name);
    for (const auto& e : fs::directory_iterator(d))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  const json state = readJson(fs::path(out) / "campaign.json");
  EXPECT_EQ(state["total_runs"], 6);
  EXPECT_EQ(state["counts"]["pending"], 0);
  EXPECT_EQ(state["counts"]["survived"].get<int>() + state["counts"]["failed"].get<int>(), 6);
  EXPECT_EQ(state["runs"][0]["name"], "arm--without--seed01");
  // Same seed, same scenario → the same simulated result whichever worker ran it.
  const auto seed1 = readJson(fs::path(out) / "runs/arm--without--seed01/summary.json");
  const auto seed2 = readJson(fs::path(out) / "runs/arm--without--seed02/summary.json");
  EXPECT_NE(withoutTimings(seed1).dump(), withoutTimings(seed2).dump()) << "seeds should differ (sensor noise)";
}

TEST(CampaignRunner, AnExceptionIsRecordedAndTheCampaignGoesOn) {
  const std::string out = fresh("test-campaign-runner-error");
  campaign::RunnerOptions o = quiet();
  o.before_run = [](const campaign::Run& run) {
    if (run.name == "arm--with--seed02") throw std::runtime_error("injected crash");
  };
  const campaign::CampaignResult r = campaign::runCampaign(tiny(), out, o);
  EXPECT_EQ(r.errors, 1);
  EXPECT_EQ(r.executed, 6);
  const fs::path bad = fs::path(out) / "runs/arm--with--seed02";
  EXPECT_TRUE(fs::exists(bad / "error.txt"));
  EXPECT_FALSE(fs::exists(bad / "summary.json"));
  EXPECT_THAT(readText(bad / "error.txt"), HasSubstr("injected crash"));
  const json state = readJson(fs::path(out) / "campaign.json");
  EXPECT_EQ(state["counts"]["error"], 1);
  for (const json& run : state["runs"])
    if (run["name"] == "arm--with--seed02") {
      EXPECT_EQ(run["status"], "error");
      EXPECT_THAT(run["message"].get<std::string>(), HasSubstr("injected crash"));
    }
  // Resuming retries only the run that threw.
  const campaign::CampaignResult again = campaign::runCampaign(tiny(), out, quiet());
  EXPECT_EQ(again.skipped, 5);
  EXPECT_EQ(again.executed, 1);
  EXPECT_EQ(again.errors, 0);
  EXPECT_FALSE(fs::exists(bad / "error.txt"));
  EXPECT_TRUE(fs::exists(bad / "summary.json"));
}

TEST(CampaignRunner, ResumeSkipsExactlyTheCompletedRuns) {
  const std::string out = fresh("test-campaign-runner-resume");
  campaign::RunnerOptions o = quiet(1);
  o.max_runs = 2;  // as if interrupted after two runs
  const campaign::CampaignResult first = campaign::runCampaign(tiny(), out, o);
  EXPECT_EQ(first.executed, 2);
  std::map<std::string, fs::file_time_type> stamps;
  int complete = 0;
  for (const campaign::Run& run : first.runs) {
    const fs::path s = fs::path(out) / "runs" / run.name / "summary.json";
    if (fs::exists(s)) {
      ++complete;
      stamps[run.name] = fs::last_write_time(s);
    }
  }
  EXPECT_EQ(complete, 2);
  EXPECT_EQ(readJson(fs::path(out) / "campaign.json")["counts"]["pending"], 4);
  // A run killed half-way leaves a log without a summary: it is not complete and is redone.
  const campaign::Run& partial = first.runs[3];
  fs::create_directories(fs::path(out) / "runs" / partial.name);
  std::ofstream(fs::path(out) / "runs" / partial.name / "log.csv") << "t_s\n0\n";

  std::vector<std::string> started;
  std::mutex m;
  campaign::RunnerOptions o2 = quiet(2);
  o2.before_run = [&](const campaign::Run& run) {
    std::lock_guard<std::mutex> lock(m);
    started.push_back(run.name);
  };
  const campaign::CampaignResult second = campaign::runCampaign(tiny(), out, o2);
  EXPECT_EQ(second.skipped, 2);
  EXPECT_EQ(second.executed, 4);
  EXPECT_EQ(started.size(), 4u);
  for (const auto& name : started) EXPECT_EQ(stamps.count(name), 0u) << name << " was complete and ran again";
  for (const auto& [name, t] : stamps)
    EXPECT_EQ(fs::last_write_time(fs::path(out) / "runs" / name / "summary.json"), t) << name;
  EXPECT_EQ(readJson(fs::path(out) / "campaign.json")["counts"]["pending"], 0);
  EXPECT_GT(fs::file_size(fs::path(out) / "runs" / partial.name / "log.csv"), 100u);
  // each invocation appended its throughput: 2 runs on 1 job, then 4 on 2
  const json tp = readJson(fs::path(out) / "throughput.json");
  ASSERT_EQ(tp["invocations"].size(), 2u);
  EXPECT_EQ(tp["invocations"][0]["executed"], 2);
  EXPECT_EQ(tp["invocations"][0]["jobs"], 1);
  EXPECT_EQ(tp["invocations"][1]["executed"], 4);
  EXPECT_EQ(tp["invocations"][1]["jobs"], 2);
}

TEST(CampaignRunner, RefusesADirectoryOfAnotherCampaignOrShard) {
  const std::string out = fresh("test-campaign-runner-other");
  campaign::RunnerOptions o = quiet(1);
  o.max_runs = 0;
  campaign::runCampaign(tiny(), out, o);
  try {
    campaign::runCampaign(tiny({"controller.weight_momentum=2"}), out, o);
    ADD_FAILURE() << "a different campaign was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds a different campaign"));
  }
  o.shard = {1, 2};
  EXPECT_THROW(campaign::runCampaign(tiny(), out, o), InputError);
}

TEST(CampaignRunner, ShardedThenMergedEqualsUnsharded) {
  const std::string whole = fresh("test-campaign-shard-whole"), s0 = fresh("test-campaign-shard-0"),
                    s1 = fresh("test-campaign-shard-1"), s2 = fresh("test-campaign-shard-2"),
                    merged = fresh("test-campaign-shard-merged");
  campaign::runCampaign(tiny(), whole, quiet(2));
  std::set<std::string> names;
  for (const auto& [dir, i] : {std::pair{s0, 0}, std::pair{s1, 1}, std::pair{s2, 2}}) {
    campaign::RunnerOptions o = quiet(1);
    o.shard = {i, 3};
    const auto r = campaign::runCampaign(tiny(), dir, o);
    EXPECT_EQ(r.runs.size(), 2u);
    for (const auto& run : r.runs) names.insert(run.name);
  }
  EXPECT_EQ(names.size(), 6u);
  const campaign::MergeResult m = campaign::mergeShards({s0, s1, s2}, merged);
  EXPECT_EQ(m.runs, 6);
  EXPECT_EQ(m.complete, 6);
  EXPECT_EQ(m.missing, 0);

  campaign::ReportOptions ro;
  ro.figures = false;
  campaign::writeReport(whole, ro);
  campaign::writeReport(merged, ro);
  const json a = withoutTimings(readJson(fs::path(whole) / "report/aggregate.json"));
  const json b = withoutTimings(readJson(fs::path(merged) / "report/aggregate.json"));
  EXPECT_EQ(a.dump(1), b.dump(1));
  ASSERT_EQ(a["groups"].size(), 2u);
  for (const char* g : {"arm", "back"})
    EXPECT_EQ(readText(fs::path(whole) / "report/data" / (std::string(g) + ".dat")),
              readText(fs::path(merged) / "report/data" / (std::string(g) + ".dat")))
        << g;
  const json sa = readJson(fs::path(whole) / "campaign.json"), sb = readJson(fs::path(merged) / "campaign.json");
  EXPECT_EQ(sa["campaign"], sb["campaign"]);
  EXPECT_EQ(sa["counts"], sb["counts"]);
  for (const auto& name : names)
    EXPECT_EQ(withoutTimings(readJson(fs::path(whole) / "runs" / name / "summary.json")),
              withoutTimings(readJson(fs::path(merged) / "runs" / name / "summary.json")))
        << name;
  // An incomplete merge says what is missing; shards of another campaign are refused.
  const campaign::MergeResult part = campaign::mergeShards({s0, s2}, fresh("test-campaign-shard-part"));
  EXPECT_EQ(part.complete, 4);
  EXPECT_EQ(part.missing, 2);
  const std::string other = fresh("test-campaign-shard-other");
  campaign::RunnerOptions o = quiet(1);
  o.max_runs = 0;
  campaign::runCampaign(tiny({"controller.weight_momentum=2"}), other, o);
  EXPECT_THROW(campaign::mergeShards({s0, other}, fresh("test-campaign-shard-bad")), InputError);
}

TEST(CampaignReport, StatisticsComeFromTheRuns) {
  const std::string out = fresh("test-campaign-report-stats");
  campaign::runCampaign(tiny(), out, quiet(2));
  campaign::ReportOptions ro;
  ro.figures = false;
  const campaign::Report rep = campaign::writeReport(out, ro);
  ASSERT_EQ(rep.groups.size(), 2u);
  const campaign::GroupStats& arm = rep.groups[0];
  EXPECT_EQ(arm.case_name, "arm");
  ASSERT_EQ(arm.variants.size(), 2u);
  ASSERT_TRUE(arm.fault_t_s.has_value());
  EXPECT_DOUBLE_EQ(*arm.fault_t_s, 0.3);
  EXPECT_EQ(arm.faulty_jet, 1);
  for (const auto& v : arm.variants) {
    EXPECT_EQ(v.runs, 2);
    EXPECT_EQ(v.complete, 2);
    // each statistic equals what the summaries say
    campaign::Stat expect;
    for (int seed = 1; seed <= 2; ++seed) {
      const json s =
          readJson(fs::path(out) / "runs" / ("arm--" + v.variant + "--seed0" + std::to_string(seed)) / "summary.json");
      if (s["detection"][0]["latency_s"].is_number()) expect.add(s["detection"][0]["latency_s"].get<double>());
    }
    expect.finish();
    EXPECT_EQ(v.detection_latency_s.n, expect.n);
    EXPECT_DOUBLE_EQ(v.detection_latency_s.mean, expect.mean);
    EXPECT_DOUBLE_EQ(v.detection_latency_s.min, expect.min);
    EXPECT_EQ(v.momentum_error_mean.n, 2);
    EXPECT_GT(v.momentum_error_mean.mean, 0.0);
  }
  for (const char* f : {"aggregate.json", "aggregate.csv", "summary.md", "index.html", "data/arm.dat", "figures.gp"})
    EXPECT_TRUE(fs::exists(fs::path(out) / "report" / f)) << f;
  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, HasSubstr("| detection latency [s] | 0.30 |"));
  EXPECT_THAT(md, HasSubstr("## arm"));
  // data/arm.dat: one row per 10 ms from 0 to 1.2 s, plus two header lines
  std::ifstream dat(fs::path(out) / "report/data/arm.dat");
  int rows = 0;
  for (std::string line; std::getline(dat, line);) rows += !line.empty() && line[0] != '#';
  EXPECT_EQ(rows, 121);
}

// The envelope from real (tiny) runs: on the axis "limit", the point at 2 makes every run fail (a CoM error
// limit no flight meets), the others survive; with 2 seeds and a promise of 0.3 (2/2 has a lower bound of
// 0.34) the inside range is [-1, 1], and the categorical axis keeps only its surviving point.
TEST(CampaignReport, TheEnvelopeIsTheRangeAroundTheNominalThatKeepsThePromise) {
  const char* text = R"({"format": "jetsim-campaign/1", "name": "env",
    "cases": [{"name": "arm", "variants": [{"name": "v", "scenario": "scenarios/paper-right-arm-fault.json"}]}],
    "seeds": [1, 2], "set": ["duration_s=1.2", "faults.0.t_s=0.3"],
    "sweeps": [{"name": "p", "points": [
      {"label": "none", "nominal": true, "set": {"plant.mass_scale": 1}},
      {"label": "minus", "axis": "limit", "value": -1, "set": {"plant.mass_scale": 0.999}},
      {"label": "plus", "axis": "limit", "value": 1, "set": {"plant.mass_scale": 1.001}},
      {"label": "far", "axis": "limit", "value": 2, "set": {"survival.com_error_m": 1e-6}},
      {"label": "early", "axis": "when", "set": {"faults.0.t_s": 0.2}},
      {"label": "broken", "axis": "when", "set": {"survival.com_error_m": 1e-6}}]}],
    "report": {"post_fault_window_s": 0.5, "group_figures": false,
               "envelope": {"promise": 0.3, "axes": [{"name": "limit", "unit": "u", "nominal": 0},
                                                     {"name": "when", "categorical": true}]}}})";
  const std::string out = fresh("test-campaign-report-envelope");
  campaign::runCampaign(campaign::parseCampaign(text, "env.json", test::sourcePath("")), out, quiet(2));
  campaign::ReportOptions ro;
  ro.figures = false;
  const campaign::Report rep = campaign::writeReport(out, ro);
  ASSERT_EQ(rep.envelope.size(), 2u);
  const campaign::EnvelopeCurve& limit = rep.envelope[0];
  EXPECT_EQ(limit.axis, "limit");
  ASSERT_EQ(limit.points.size(), 4u);
  std::vector<double> values;
  for (const auto& p : limit.points) values.push_back(p.value);
  EXPECT_EQ(values, (std::vector<double>{-1, 0, 1, 2}));
  EXPECT_EQ(limit.points[3].survived, 0);
  EXPECT_EQ(limit.points[3].runs, 2);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(limit.points[static_cast<std::size_t>(i)].survived, 2) << i;
  ASSERT_TRUE(limit.inside_from && limit.inside_to);
  EXPECT_DOUBLE_EQ(*limit.inside_from, -1.0);
  EXPECT_DOUBLE_EQ(*limit.inside_to, 1.0);
  const campaign::EnvelopeCurve& when = rep.envelope[1];
  ASSERT_EQ(when.points.size(), 3u);
  EXPECT_TRUE(when.points[0].nominal);
  EXPECT_EQ(when.inside_labels, (std::vector<std::string>{"none", "early"}));
  const json agg = readJson(fs::path(out) / "report/aggregate.json");
  EXPECT_EQ(agg["envelope"]["axes"][0]["curves"][0]["inside"]["to"], 1.0);
  EXPECT_EQ(agg["envelope"]["axes"][0]["curves"][0]["points"][3]["survival_wilson95"][0], 0.0);
  const std::string md = readText(fs::path(out) / "report/summary.md");
  EXPECT_THAT(md, HasSubstr("| limit [u] | -1 … 1 |"));
  EXPECT_THAT(md, HasSubstr("| when | none, early |"));
  // throughput: one invocation of 12 runs on 2 jobs
  ASSERT_TRUE(rep.throughput);
  EXPECT_EQ(rep.throughput->executed, 12);
  EXPECT_EQ(rep.throughput->max_jobs, 2);
  EXPECT_GT(rep.throughput->run_cpu_s, 0.0);
  EXPECT_LE(rep.throughput->run_cpu_s, rep.throughput->run_wall_s * 1.05);
  EXPECT_GT(rep.throughput->runsPerCoreMinute(), 0.0);
  EXPECT_GT(rep.throughput->scalingEfficiency(), 0.0);
  EXPECT_LE(rep.throughput->scalingEfficiency(), 1.05);
  EXPECT_THAT(md, HasSubstr("## Throughput"));
}

TEST(CampaignCli, BadInputGetsAClearError) {
  const std::string camp = test::sourcePath("scenarios/campaigns/smoke.json");
  auto r = test::runJetsim("campaign " + camp);
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("missing --out DIR"));
  r = test::runJetsim("campaign " + camp + " --out /tmp/x --shard 2/2");
  EXPECT_THAT(r.out, HasSubstr("--shard: expected 0 ≤ I < N"));
  r = test::runJetsim("campaign " + camp + " --out /tmp/x --jobs 0");
  EXPECT_THAT(r.out, HasSubstr("--jobs: expected a positive integer"));
  r = test::runJetsim("campaign " + camp + " --out /tmp/x --set duration_s=-1");
  EXPECT_THAT(r.out, HasSubstr("duration_s"));
  EXPECT_EQ(WEXITSTATUS(r.status), 1);
  r = test::runJetsim("campaign /no/such.json --out /tmp/x");
  EXPECT_THAT(r.out, HasSubstr("/no/such.json: cannot open"));
  r = test::runJetsim("campaign --merge --out " + test::binaryPath("test-campaign-cli-merge"));
  EXPECT_THAT(r.out, HasSubstr("no shard directories"));
  r = test::runJetsim("campaign --merge /no/such/dir --out " + test::binaryPath("test-campaign-cli-merge"));
  EXPECT_THAT(r.out, HasSubstr("campaign.json: cannot open"));
  EXPECT_EQ(WEXITSTATUS(r.status), 1);
}
