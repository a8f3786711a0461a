// `jetsim model` end to end: the JSON summary for both robots and a clear error for bad input.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using namespace jetsim;

namespace {

using test::CliRun;

CliRun run(const std::string& args) {
  return test::runJetsim(args);
}

std::string robotArgs(const std::string& urdf, const std::string& dir) {
  return urdf + " --jets " + dir + "/jets.json --controlled " + dir + "/joints.json";
}

void checkSummary(const nlohmann::json& j) {
  EXPECT_NEAR(j.at("total_mass_kg").get<double>(), 44.72626, 1e-6);
  EXPECT_EQ(j.at("dofs").get<int>(), 23);
  EXPECT_EQ(j.at("joints").size(), 23u);
  EXPECT_EQ(j.at("joints")[0], "torso_pitch");
  EXPECT_EQ(j.at("joints")[22], "r_ankle_roll");
  ASSERT_EQ(j.at("jets").size(), 4u);
  EXPECT_EQ(j.at("jets")[0].at("frame"), "l_arm_jet_turbine");
  EXPECT_EQ(j.at("jets")[0].at("parent"), "l_elbow_1");
  EXPECT_EQ(j.at("jets")[2].at("parent"), "chest");
  EXPECT_EQ(j.at("jets")[3].at("max_thrust_n").get<double>(), 220.0);
  ASSERT_EQ(j.at("com_m").size(), 3u);
  ASSERT_EQ(j.at("centroidal_inertia").size(), 3u);
}

TEST(Cli, DefaultRobotJson) {
  const std::string dir = test::sourcePath("scenarios/robots/jet-humanoid");
  const CliRun r =
      run("model " + robotArgs(dir + "/model.urdf", dir) + " --posture " + dir + "/initial_posture.json --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  checkSummary(j);
  EXPECT_NEAR(j["com_m"][2].get<double>(), -0.04878, 1e-4);
  EXPECT_NEAR(j["centroidal_inertia"][0][0].get<double>(), 3.3440, 1e-4);
}

TEST(Cli, RealRobotJson) {
  if (!test::sharedExists("models/iRonCub-Mk1_1/model.urdf")) GTEST_SKIP() << "../shared model not present";
  const CliRun r = run("model " +
                       robotArgs(test::sharedPath("models/iRonCub-Mk1_1/model.urdf"),
                                 test::sourcePath("scenarios/robots/iRonCub-Mk1_1")) +
                       " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  checkSummary(j);
  // zero posture CoM, model-notes §0
  EXPECT_NEAR(j["com_m"][0].get<double>(), 0.0249, 1e-4);
  EXPECT_NEAR(j["com_m"][2].get<double>(), -0.0563, 1e-4);
}

TEST(Cli, HumanSummaryAndErrors) {
  const std::string dir = test::sourcePath("scenarios/robots/jet-humanoid");
  const CliRun ok = run("model " + robotArgs(dir + "/model.urdf", dir));
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("total mass 44.72626 kg"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("chest_l_jet_turbine"), std::string::npos);
  const CliRun bad = run("model /nonexistent.urdf --json");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("/nonexistent.urdf: cannot open URDF file"), std::string::npos) << bad.out;
  const CliRun flag = run("model " + dir + "/model.urdf --frobnicate");
  EXPECT_NE(flag.status, 0);
  EXPECT_NE(flag.out.find("unknown option '--frobnicate'"), std::string::npos) << flag.out;
}

TEST(Cli, ExportedUrdfRoundTrips) {
  const std::string dir = test::sourcePath("scenarios/robots/jet-humanoid");
  const std::string out = test::binaryPath("exported_roundtrip.urdf");
  const CliRun a = run("model " + robotArgs(dir + "/model.urdf", dir) + " --export-urdf " + out + " --json");
  ASSERT_EQ(a.status, 0) << a.out;
  const CliRun b = run("model " + robotArgs(out, dir) + " --json");
  ASSERT_EQ(b.status, 0) << b.out;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_NEAR(ja["total_mass_kg"].get<double>(), jb["total_mass_kg"].get<double>(), 1e-12);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(ja["centroidal_inertia"][r][c].get<double>(), jb["centroidal_inertia"][r][c].get<double>(), 1e-12);
}

// The exported MJCF is what world.engine = mujoco loads; MuJoCo's own compiler (mujoco-compile, Debian's
// libmujoco-samples) must accept it.
TEST(Cli, ExportedMjcfCompilesWithMujocosOwnTool) {
  const std::string dir = test::sourcePath("scenarios/robots/jet-humanoid");
  const std::string xml = test::binaryPath("exported_robot.xml"), mjb = test::binaryPath("exported_robot.mjb");
  std::remove(mjb.c_str());
  const CliRun a = run("model " + robotArgs(dir + "/model.urdf", dir) + " --export-mjcf " + xml);
  ASSERT_EQ(a.status, 0) << a.out;
  const int rc = std::system(("mujoco-compile " + xml + " " + mjb + " > /dev/null 2>&1").c_str());
  EXPECT_EQ(rc, 0) << "mujoco-compile refused " << xml;
  std::FILE* f = std::fopen(mjb.c_str(), "rb");
  EXPECT_NE(f, nullptr) << "no compiled model written";
  if (f) std::fclose(f);
  const CliRun bad = run("model " + robotArgs(dir + "/model.urdf", dir) + " --export-mjcf /nonexistent/dir/robot.xml");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("cannot write the exported MJCF"), std::string::npos) << bad.out;
}

}  // namespace
