// Campaign files (core/campaign): schema and key-path errors, deterministic expansion into named runs,
// sweeps, shards. No simulation runs here.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/common/error.hpp"
#include "test_support.hpp"

using namespace jetsim;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::string kRoot = test::sourcePath("");

campaign::Campaign parse(const std::string& text, bool check = true) {
  return campaign::parseCampaign(text, "c.json", kRoot, {}, check);
}

/// The InputError message of parsing `text` ("" when it parses).
std::string parseError(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal = R"({"format": "jetsim-campaign/1", "name": "m",
  "cases": [{"name": "arm", "variants": [
    {"name": "a", "scenario": "scenarios/paper-right-arm-fault.json"},
    {"name": "b", "scenario": "scenarios/paper-right-arm-fault-with-references.json"}]}],
  "seeds": [3, 1]})";

/// kMinimal with the first occurrence of `what` replaced by `with`.
std::string replaced(const std::string& what, const std::string& with) {
  std::string s = kMinimal;
  s.replace(s.find(what), what.size(), with);
  return s;
}

/// kMinimal with `extra` top-level keys added before its closing brace.
std::string extended(const std::string& extra) {
  std::string s = kMinimal;
  s.insert(s.size() - 1, extra);
  return s;
}

}  // namespace

TEST(CampaignSpec, Icra2023ExpandsToFortyNamedRuns) {
  const campaign::Campaign c = campaign::loadCampaign(test::sourcePath("scenarios/campaigns/icra2023.json"));
  const std::vector<campaign::Run> runs = campaign::expand(c);
  ASSERT_EQ(runs.size(), 40u);
  std::set<std::string> names;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].index, static_cast<int>(i));
    names.insert(runs[i].name);
    EXPECT_EQ(runs[i].overrides.back(), "seed=" + std::to_string(runs[i].seed));
  }
  EXPECT_EQ(names.size(), 40u) << "run names must be unique";
  EXPECT_EQ(runs.front().name, "right-arm--without-references--seed01");
  EXPECT_EQ(runs[10].name, "right-arm--with-references--seed01");
  EXPECT_EQ(runs.back().name, "left-back--with-references--seed10");
  EXPECT_THAT(runs.back().scenario, HasSubstr("paper-left-back-fault-with-references.json"));
  // Deterministic: the same file expands the same way.
  const auto again = campaign::expand(campaign::loadCampaign(test::sourcePath("scenarios/campaigns/icra2023.json")));
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(again[i].name, runs[i].name);
}

TEST(CampaignSpec, SmokeCampaignKeepsTheFault) {
  const campaign::Campaign c = campaign::loadCampaign(test::sourcePath("scenarios/campaigns/smoke.json"));
  const auto runs = campaign::expand(c);
  EXPECT_EQ(runs.size(), 8u);  // 2 cases x 2 variants x 2 seeds
  EXPECT_EQ(runs.front().overrides.front(), "duration_s=20");
}

TEST(CampaignSpec, SimToSimFliesEveryCaseOnBothEngines) {
  const campaign::Campaign c = campaign::loadCampaign(test::sourcePath("scenarios/campaigns/sim-to-sim.json"));
  ASSERT_EQ(c.cases.size(), 12u);  // 2 faults x {without, with references, from the ground}, 6 landings
  for (const campaign::Case& k : c.cases) {
    ASSERT_EQ(k.variants.size(), 2u) << k.name;
    EXPECT_EQ(k.variants[0].name, "bullet") << k.name;
    EXPECT_EQ(k.variants[1].name, "mujoco") << k.name;
    EXPECT_EQ(k.variants[0].scenario, k.variants[1].scenario) << k.name;
    EXPECT_EQ(k.variants[0].set, std::vector<std::string>{"world.engine=bullet"}) << k.name;
    EXPECT_EQ(k.variants[1].set, std::vector<std::string>{"world.engine=mujoco"}) << k.name;
  }
  EXPECT_EQ(campaign::expand(c).size(), 12u * 2u * c.seeds.size());
}

TEST(CampaignSpec, SweepsAreACartesianProductInOrder) {
  const campaign::Campaign c = parse(R"({"format": "jetsim-campaign/1",
    "cases": [{"name": "arm", "variants": [{"name": "a", "scenario": "scenarios/paper-right-arm-fault.json",
                                            "set": ["controller.weight_momentum=1"]}]}],
    "seeds": {"from": 1, "to": 2}, "set": ["duration_s=20"],
    "sweeps": [{"name": "fault_t", "key": "faults.0.t_s", "values": [14, 15.5]},
               {"name": "kind", "points": [{"label": "off", "set": {"faults.0.kind": "shutdown"}},
                                           {"label": "half", "set": {"faults.0.kind": "partial", "faults.0.fraction": 0.5}}]}]})");
  const auto runs = campaign::expand(c);
  ASSERT_EQ(runs.size(), 8u);
  EXPECT_EQ(runs[0].name, "arm--fault_t=14--kind=off--a--seed01");
  EXPECT_EQ(runs[0].group, "arm--fault_t=14--kind=off");
  EXPECT_EQ(runs[2].group, "arm--fault_t=14--kind=half");
  EXPECT_EQ(runs[7].name, "arm--fault_t=15.5--kind=half--a--seed02");
  // campaign set, sweep points (in sweep order), variant set, seed
  EXPECT_EQ(runs[7].overrides,
            (std::vector<std::string>{"duration_s=20", "faults.0.t_s=15.5", "faults.0.fraction=0.5",
                                      "faults.0.kind=partial", "controller.weight_momentum=1", "seed=2"}));
  EXPECT_EQ(runs[7].sweep_labels, (std::vector<std::string>{"fault_t=15.5", "kind=half"}));
}

TEST(CampaignSpec, BadInputNamesTheKeyPath) {
  EXPECT_THAT(parseError("{"), HasSubstr("c.json: invalid JSON"));
  EXPECT_THAT(parseError(R"({"format": "jetsim-campaign/1" secret})"), Not(HasSubstr("secret")));  // no echo
  EXPECT_THAT(parseError(R"({"format": "jetsim-campaign/1", "seeds": [1e400]})"), HasSubstr("c.json: invalid JSON"));
  EXPECT_THAT(parseError(R"({"cases": [], "seeds": [1]})"), HasSubstr("c.json: format: missing"));
  EXPECT_THAT(parseError(R"({"format": "jetsim-campaign/2", "cases": [], "seeds": [1]})"),
              HasSubstr("format: expected \"jetsim-campaign/1\""));
  EXPECT_THAT(parseError(R"({"format": "jetsim-campaign/1", "cases": [], "seeds": [1]})"),
              HasSubstr("cases: expected at least one element"));
  EXPECT_THAT(parseError(replaced("\"scenario\"", "\"scenari\"")),
              HasSubstr("c.json: cases[0].variants[0].scenari: unknown key"));
  EXPECT_THAT(parseError(replaced("[3, 1]", "[1, -2]")), HasSubstr("seeds[1]: expected an integer"));
  EXPECT_THAT(parseError(replaced("[3, 1]", "[1, 1]")), HasSubstr("seeds: duplicate seeds"));
  EXPECT_THAT(parseError(replaced("\"name\": \"b\"", "\"name\": \"a\"")),
              HasSubstr("cases[0].variants[1].name: duplicate variant name 'a'"));
  EXPECT_THAT(parseError(replaced("paper-right-arm-fault.json", "no-such-scenario.json")),
              HasSubstr("cases[0].variants[0].scenario: file not found"));
  EXPECT_THAT(parseError(replaced("\"arm\"", "\"arm--x\"")), HasSubstr("cases[0].name: expected a name"));
  EXPECT_THAT(parseError(extended(R"(, "set": ["duration_s"])")), HasSubstr("set[0]: expected \"key.path=value\""));
  EXPECT_THAT(parseError(extended(R"(, "sweeps": [{"name": "x", "key": "faults.0.t_s"}])")),
              HasSubstr("sweeps[0].values: missing"));
  EXPECT_THAT(parseError(extended(R"(, "sweeps": [{"name": "x"}])")), HasSubstr("sweeps[0]: expected either"));
  EXPECT_THAT(parseError(extended(R"(, "report": {"post_fault_window_s": -1})")),
              HasSubstr("report.post_fault_window_s: value -1 out of range"));
}

TEST(CampaignSpec, EnvelopeAxesAreDeclaredAndEveryPointOnOneIsChecked) {
  const std::string axes =
      R"("axes": [{"name": "mass", "unit": "x", "nominal": 1}, {"name": "when", "categorical": true}])";
  auto withPoints = [&](const std::string& points, const std::string& env_axes) {
    return extended(R"(, "sweeps": [{"name": "p", "points": [)" + points + R"(]}], "report": {"envelope": {)" +
                    env_axes + "}}");
  };
  const std::string good = withPoints(
      R"({"label": "none", "nominal": true, "set": {"plant.mass_scale": 1}},
         {"label": "heavy", "axis": "mass", "value": 1.05, "set": {"plant.mass_scale": 1.05}},
         {"label": "late", "axis": "when", "set": {"faults.0.t_s": 30}})",
      axes);
  const campaign::Campaign c = parse(good);
  ASSERT_EQ(c.report.envelope.axes.size(), 2u);
  EXPECT_DOUBLE_EQ(c.report.envelope.promise, 0.9);
  EXPECT_TRUE(c.report.envelope.axes[1].categorical);
  EXPECT_TRUE(c.sweeps[0].points[0].nominal);
  EXPECT_EQ(c.sweeps[0].points[1].axis, "mass");
  EXPECT_DOUBLE_EQ(c.sweeps[0].points[1].value.value_or(0.0), 1.05);

  const std::string heavy = R"({"label": "heavy", "axis": "mass", "set": {"plant.mass_scale": 1.05}})";
  EXPECT_THAT(parseError(withPoints(heavy, axes)),
              HasSubstr("sweeps[0].points[0].value: a point on the numeric axis 'mass' needs a value"));
  EXPECT_THAT(
      parseError(withPoints(R"({"label": "x", "axis": "size", "value": 1, "set": {"plant.mass_scale": 1}})", axes)),
      HasSubstr("sweeps[0].points[0].axis: 'size' is not in report.envelope.axes"));
  EXPECT_THAT(
      parseError(withPoints(R"({"label": "x", "axis": "when", "value": 1, "set": {"plant.mass_scale": 1}})", axes)),
      HasSubstr("the axis 'when' is categorical: no value"));
  EXPECT_THAT(parseError(withPoints(R"({"label": "x", "value": 1, "set": {"plant.mass_scale": 1}})", axes)),
              HasSubstr("sweeps[0].points[0].value: a value needs an \"axis\""));
  EXPECT_THAT(
      parseError(withPoints(
          R"({"label": "x", "nominal": true, "axis": "mass", "value": 1, "set": {"plant.mass_scale": 1}})", axes)),
      HasSubstr("sweeps[0].points[0].nominal: a nominal point sits on every axis"));
  EXPECT_THAT(parseError(withPoints(heavy, R"("axes": [{"name": "mass"}])")),
              HasSubstr("report.envelope.axes[0]: expected \"nominal\""));
  EXPECT_THAT(parseError(withPoints(heavy, R"("promise": 1.5, "axes": [{"name": "mass", "nominal": 1}])")),
              HasSubstr("report.envelope.promise: value 1.5 out of range"));
}

TEST(CampaignSpec, ScenarioErrorsOfARunNameTheRunAndTheKey) {
  const std::string e = parseError(extended(R"(, "set": ["duration_x=20"])"));
  EXPECT_THAT(e, HasSubstr("c.json: run arm--a--seed03"));
  EXPECT_THAT(e, HasSubstr("duration_x"));
  EXPECT_THAT(parseError(extended(R"(, "sweeps": [{"name": "jet", "key": "faults.0.jet", "values": [1, 9]}])")),
              HasSubstr("run arm--jet=9--a--seed03"));
}

TEST(CampaignSpec, ShardsPartitionTheRuns) {
  const auto runs = campaign::expand(parse(kMinimal));  // 4 runs
  ASSERT_EQ(runs.size(), 4u);
  for (int n = 1; n <= 5; ++n) {
    std::multiset<std::string> seen;
    for (int i = 0; i < n; ++i)
      for (const auto& r : campaign::shardRuns(runs, campaign::parseShard(std::to_string(i) + "/" + std::to_string(n))))
        seen.insert(r.name);
    EXPECT_EQ(seen.size(), runs.size()) << n << " shards";
    for (const auto& r : runs) EXPECT_EQ(seen.count(r.name), 1u) << r.name << " in " << n << " shards";
  }
  const auto s = campaign::parseShard("1/3");
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  for (const char* bad : {"3/3", "1", "a/2", "-1/2", "1/0", "", "1/2/3"})
    EXPECT_THROW(campaign::parseShard(bad), InputError) << bad;
}

TEST(CampaignSpec, AtomicWriteLeavesNoTemporaryFile) {
  const std::string dir = test::binaryPath("test-campaign-atomic");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  campaign::writeFileAtomically(dir + "/a.json", "one");
  campaign::writeFileAtomically(dir + "/a.json", "two");
  std::ifstream in(dir + "/a.json");
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "two");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  EXPECT_THROW(campaign::writeFileAtomically(dir + "/no/such/dir/a.json", "x"), InputError);
}
