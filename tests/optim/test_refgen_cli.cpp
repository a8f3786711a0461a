// `jetsim refgen` end to end: regenerates one pre-computed reference (the generator is deterministic), checks
// the output contract, and rejects bad arguments with a clear message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using namespace jetsim;
using nlohmann::json;
using ::testing::HasSubstr;

namespace {

json readJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

/// Every number in `a` equals the one at the same place in `b` within tol (relative for large values).
void expectSameNumbers(const json& a, const json& b, const std::string& where, double tol) {
  ASSERT_EQ(a.type(), b.type()) << where;
  if (a.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), tol * std::max(1.0, std::abs(y))) << where;
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < a.size(); ++i)
      expectSameNumbers(a[i], b[i], where + "[" + std::to_string(i) + "]", tol);
  } else if (a.is_object()) {
    for (const auto& [k, v] : b.items()) {
      ASSERT_TRUE(a.contains(k)) << where << "." << k;
      expectSameNumbers(a[k], v, where + "." + k, tol);
    }
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

/// Runs `jetsim refgen` for `failed_jet` with `options` and compares its output with the stored file (relative
/// to the project root) in everything but the timing and the robot path (absolute here).
void expectRegenerates(const std::string& stored_file, const std::string& failed_jet, const std::string& options) {
  const std::string out = test::binaryPath("test-refgen-" + failed_jet + (options.empty() ? "" : "-options") + ".json");
  std::filesystem::remove(out);
  const json stored = readJson(test::sourcePath(stored_file));
  const test::CliRun r = test::runJetsim("refgen --robot " + test::sourcePath("scenarios/robots/jet-humanoid") +
                                         " --failed-jet " + failed_jet + options + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("Solve_Succeeded"));
  json fresh = readJson(out);
  fresh["ipopt"].erase("solve_time_s");
  fresh.erase("robot");
  json expected = stored;
  expected["ipopt"].erase("solve_time_s");
  expected.erase("robot");
  expectSameNumbers(fresh, expected, stored_file, 1e-6);
}

}  // namespace

TEST(RefgenCli, RegeneratesThePrecomputedReference) {
  expectRegenerates("scenarios/references/jet-humanoid/chest_l_jet_turbine.json", "chest_l_jet_turbine", "");
}

// The shipped landing postures (scenarios/references/jet-humanoid/landing/) are what `refgen --landing`
// computes: after an arm-jet loss with the CoM over the soles' mid-point, after a back-jet loss over the point
// 0.3 of the way from the sole on the lost jet's side to the other (--landing-com-over-sole with
// --landing-com-sole-weight 0.7, roll and pitch within 20° of the initial guess, the healthy jets within 0.96 T_max).
TEST(RefgenCli, RegeneratesThePrecomputedLandingPostures) {
  struct Case {
    std::string jet, options;
    double w_left;
  };
  for (const Case& c : {Case{"l_arm_jet_turbine", " --landing", 0.5}, Case{"r_arm_jet_turbine", " --landing", 0.5},
                        Case{"chest_l_jet_turbine",
                             " --landing --landing-com-over-sole l_sole --landing-com-sole-weight 0.7 --tilt-range-deg "
                             "20 --thrust-margin 0.04",
                             0.7},
                        Case{"chest_r_jet_turbine",
                             " --landing --landing-com-over-sole r_sole --landing-com-sole-weight 0.7 --tilt-range-deg "
                             "20 --thrust-margin 0.04",
                             1.0 - 0.7}}) {
    const std::string file = "scenarios/references/jet-humanoid/landing/" + c.jet + ".json";
    expectRegenerates(file, c.jet, c.options);
    const json stored = readJson(test::sourcePath(file));
    ASSERT_TRUE(stored.contains("landing")) << file;
    EXPECT_EQ(stored["failed_jet"], c.jet);
    EXPECT_EQ(stored["landing"]["soles"], json::array({"l_sole", "r_sole"})) << file;
    ASSERT_EQ(stored["landing"]["com_sole_weights"].size(), 2u) << file;
    EXPECT_NEAR(stored["landing"]["com_sole_weights"][0].get<double>(), c.w_left, 1e-12) << file;
    EXPECT_NEAR(stored["landing"]["com_sole_weights"][1].get<double>(), 1.0 - c.w_left, 1e-12) << file;
    for (int i = 0; i < 2; ++i)
      EXPECT_LE(std::abs(stored["landing"]["com_offset_m"][i].get<double>()), 0.01 + 1e-6) << file;
  }
}

TEST(RefgenCli, OutputFollowsTheContract) {
  const json j = readJson(test::sourcePath("scenarios/references/jet-humanoid/r_arm_jet_turbine.json"));
  for (const char* key : {"format", "robot", "failed_jet", "failed_jet_index", "joint_names", "joint_positions_rad",
                          "joints", "rpy_rad", "base_position_m", "jet_names", "thrusts_N", "balance_residual",
                          "clearance", "manipulability", "ipopt", "spheres", "cone_lines"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["format"], "jetsim-references/1");
  EXPECT_EQ(j["failed_jet"], "r_arm_jet_turbine");
  EXPECT_EQ(j["failed_jet_index"], 1);
  ASSERT_EQ(j["joint_names"].size(), 23u);
  EXPECT_EQ(j["joint_names"][0], "torso_pitch");
  for (std::size_t i = 0; i < 23; ++i)
    EXPECT_EQ(j["joints"][j["joint_names"][i].get<std::string>()], j["joint_positions_rad"][i]);
  EXPECT_EQ(j["thrusts_N"][1], 0.0);
  for (const char* key : {"norm", "squared", "epsilon"}) EXPECT_TRUE(j["balance_residual"].contains(key));
  for (const char* key : {"self_collision_min_m", "exhaust_cone_min_m"}) EXPECT_TRUE(j["clearance"].contains(key));
  for (const char* key : {"status", "success", "iterations", "objective_evaluations", "gradient_evaluations",
                          "constraint_evaluations", "solve_time_s"})
    EXPECT_TRUE(j["ipopt"].contains(key)) << key;
  EXPECT_TRUE(j["ipopt"]["success"].get<bool>());
  EXPECT_EQ(j["spheres"].size(), 37u);
  EXPECT_EQ(j["cone_lines"].size(), 24u);  // 3 healthy jets × 8 lines
  EXPECT_EQ(j["spheres"][0]["radius_m"], 0.05);
  const json& u = j["cone_lines"][0]["direction"];
  EXPECT_NEAR(std::hypot(u[0].get<double>(), u[1].get<double>(), u[2].get<double>()), 1.0, 1e-12);
  // The thrust margin (a documented deviation from spec §6.4) is recorded with the settings.
  EXPECT_EQ(j["settings"]["thrust_margin"], 0.1);
  EXPECT_TRUE(j["settings"].contains("deviations_from_spec"));
  // The no-failure file has null failed jet.
  const json none = readJson(test::sourcePath("scenarios/references/jet-humanoid/none.json"));
  EXPECT_TRUE(none["failed_jet"].is_null());
  EXPECT_TRUE(none["failed_jet_index"].is_null());
}

TEST(RefgenCli, BadArgumentsGiveAClearError) {
  const std::string robot = test::sourcePath("scenarios/robots/jet-humanoid");
  const std::string out = test::binaryPath("test-refgen-bad.json");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"refgen --robot " + robot + " --failed-jet left_wing --out " + out,
       "'left_wing' is not a jet of the robot (expected none or one of: l_arm_jet_turbine"},
      {"refgen --robot " + robot + " --out " + out, "missing --failed-jet"},
      {"refgen --failed-jet none --out " + out, "missing --robot"},
      {"refgen --robot " + robot + " --failed-jet none", "missing --out"},
      {"refgen --robot /nonexistent/robot --failed-jet none --out " + out, "no such robot directory or scenario file"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --epsilon abc", "expected a number"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --epsilon -1",
       "epsilon must be finite and > 0"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --bogus", "unknown argument '--bogus'"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --thrust-margin 1",
       "thrust_margin must be in [0, 1)"},
      {"refgen --robot " + test::sourcePath("scenarios/robots/iRonCub-Mk1_1") + " --failed-jet none --out " + out,
       "no URDF"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --landing-com-box-m 0.03",
       "--landing-com-box-m applies to a landing posture only: add --landing"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --landing-com-over-sole l_sole",
       "--landing-com-over-sole applies to a landing posture only: add --landing"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --landing --landing-com-over-sole l_foot",
       "--landing-com-over-sole: 'l_foot' is not a landing sole (l_sole or r_sole)"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out +
           " --landing --landing-com-over-sole l_sole --landing-com-sole-weight 1.5",
       "--landing-com-sole-weight: expected a weight in [0, 1], got '1.5'"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out +
           " --landing --landing-com-over-sole l_sole --landing-com-sole-weight -0.1",
       "--landing-com-sole-weight: expected a weight in [0, 1], got '-0.1'"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out +
           " --landing --landing-com-over-sole l_sole --landing-com-sole-weight half",
       "--landing-com-sole-weight: expected a number, got 'half'"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --landing --landing-com-sole-weight 1",
       "--landing-com-sole-weight needs --landing-com-over-sole"},
      {"refgen --robot " + robot + " --failed-jet none --out " + out + " --landing-com-sole-weight 0.9",
       "--landing-com-sole-weight applies to a landing posture only: add --landing"},
  };
  for (const Case& c : cases) {
    const test::CliRun r = test::runJetsim(c.args);
    EXPECT_EQ(WEXITSTATUS(r.status), 1) << c.args << "\n" << r.out;
    EXPECT_THAT(r.out, HasSubstr(c.message)) << c.args;
  }
}

TEST(RefgenCli, AcceptsAScenario) {
  const std::string out = test::binaryPath("test-refgen-scenario.json");
  const test::CliRun r = test::runJetsim("refgen --robot " + test::sourcePath("scenarios/paper-right-arm-fault.json") +
                                         " --failed-jet r_arm_jet_turbine --out " + out + " --max-iter 0");
  // Zero iterations: only the loading path is exercised (exit 4: not solved), the file is still written.
  EXPECT_EQ(WEXITSTATUS(r.status), 4) << r.out;
  const json j = readJson(out);
  EXPECT_EQ(j["failed_jet"], "r_arm_jet_turbine");
  EXPECT_THAT(j["robot"].get<std::string>(), HasSubstr("scenarios/robots/jet-humanoid/model.urdf"));
}
