// `jetsim run` end to end (via popen on the built program): log.csv and summary.json, and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "test_support.hpp"

using namespace jetsim;
using ::testing::HasSubstr;

namespace {

using test::CliRun;

CliRun run(const std::string& args) {
  return test::runJetsim(args);
}

}  // namespace

TEST(RunCli, WritesTheLogAndTheSummary) {
  const std::string out = test::binaryPath("test-run-cli-out");
  std::filesystem::remove_all(out);
  const CliRun r = run("run " + test::sourcePath("scenarios/paper-right-arm-fault.json") + " --out " + out +
                       " --seed 3 --set duration_s=1.5 --set faults[0].t_s=1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("survived"));
  EXPECT_EQ(r.out.find('\r'), std::string::npos);  // no progress bar without a TTY

  std::ifstream log(out + "/log.csv");
  ASSERT_TRUE(log.good());
  std::string header, line;
  std::getline(log, header);
  EXPECT_EQ(header.rfind("t_s,thrust_N_1,thrust_rate_cmd_Nps_1,rpm_meas_1,rpm_ref_1,window_mean_rpm_1,status_1", 0),
            0u);
  for (const char* column : {"linear_momentum_error", "angular_momentum_error", "joint_error_rad", "com_ref_z_m",
                             "roll_ref_deg", "yaw_deg", "weight_momentum", "qp_status", "qp_iterations", "qp_solve_us",
                             "landing_posture_jet", "wrench_est_fz_N", "wrench_est_tz_Nm"})
    EXPECT_THAT(header, HasSubstr(column));
  // last: one capacity per jet, then the soles' load share
  const std::string last =
      ",capacity_1,capacity_2,capacity_3,capacity_4,sole_load_fraction_left,sole_load_fraction_right";
  ASSERT_GE(header.size(), last.size());
  EXPECT_EQ(header.substr(header.size() - last.size()), last);
  const auto columns = std::count(header.begin(), header.end(), ',');
  long rows = 0;
  while (std::getline(log, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns);
    EXPECT_THAT(line, ::testing::EndsWith(",1,0,0"));  // a healthy jet delivers all of its thrust; no ground
  }
  EXPECT_EQ(rows, 150);

  std::ifstream summary_file(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(summary_file);
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  const std::set<std::string> expected = {"scenario",
                                          "seed",
                                          "engine",
                                          "sim_duration_s",
                                          "wall_time_s",
                                          "realtime_factor",
                                          "survived",
                                          "failure_reason",
                                          "survival",
                                          "perturbation",
                                          "faults",
                                          "detection",
                                          "false_alarms",
                                          "momentum_error",
                                          "joint_error",
                                          "com_error_max_m",
                                          "attitude_error_max_deg",
                                          "qp",
                                          "controller_step_median_us"};
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(j["scenario"], "paper-right-arm-fault");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_DOUBLE_EQ(j["sim_duration_s"].get<double>(), 1.5);
  EXPECT_TRUE(j["survived"].get<bool>());
  EXPECT_TRUE(j["failure_reason"].is_null());
  for (const char* criterion : {"attitude_error_deg", "angular_rate_radps", "com_error_m", "tilt_deg", "com_drop_m"}) {
    ASSERT_TRUE(j["survival"].contains(criterion)) << criterion;
    EXPECT_LT(j["survival"][criterion]["worst"].get<double>(), j["survival"][criterion]["limit"].get<double>());
  }
  EXPECT_EQ(j["survival"]["angular_rate_radps"]["limit"], 3.0);
  EXPECT_TRUE(j["survival"]["failed_criterion"].is_null());
  ASSERT_EQ(j["faults"].size(), 1u);
  EXPECT_EQ(j["faults"][0]["jet"], 1);
  EXPECT_EQ(j["faults"][0]["kind"], "shutdown");
  ASSERT_EQ(j["detection"].size(), 1u);
  for (const char* k : {"jet", "status1_t_s", "status2_t_s", "latency_s", "off_latency_s"})
    EXPECT_TRUE(j["detection"][0].contains(k)) << k;
  EXPECT_NEAR(j["detection"][0]["latency_s"].get<double>(), 0.30, 0.06);
  EXPECT_EQ(j["false_alarms"], 0);
  EXPECT_TRUE(j["momentum_error"].contains("max_after_fault") && j["momentum_error"].contains("mean_last_10s"));
  EXPECT_TRUE(j["joint_error"].contains("max_after_fault") && j["joint_error"].contains("mean_last_10s"));
  for (const char* k : {"solves", "failures", "median_us", "p99_us"}) EXPECT_TRUE(j["qp"].contains(k)) << k;
  EXPECT_EQ(j["qp"]["solves"], 150);
  EXPECT_GT(j["realtime_factor"].get<double>(), 0.0);
  std::filesystem::remove_all(out);
}

// Issue 30's landing measurements of a real run: the ground block's keys and log.csv's sole load share, which sums
// to about 1 while the robot stands before its take-off (the maneuver starts at 1 s) and averages, over the last
// second, to the summary's final_sole_load_fraction.
TEST(RunCli, TakeoffHoverLandWritesTheLandingMeasurements) {
  const std::string out = test::binaryPath("test-run-cli-landing");
  std::filesystem::remove_all(out);
  const CliRun r = run("run " + test::sourcePath("scenarios/takeoff-hover-land.json") + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;

  std::ifstream log(out + "/log.csv");
  ASSERT_TRUE(log.good());
  std::string header, line;
  std::getline(log, header);
  std::map<std::string, std::size_t> column;
  {
    std::stringstream h(header);
    std::string name;
    for (std::size_t i = 0; std::getline(h, name, ','); ++i) column[name] = i;
  }
  ASSERT_TRUE(column.count("sole_load_fraction_left") && column.count("sole_load_fraction_right")) << header;
  std::vector<double> t, share;
  while (std::getline(log, line)) {
    std::vector<std::string> cells;
    std::stringstream l(line);
    for (std::string c; std::getline(l, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), column.size());
    t.push_back(std::stod(cells[column["t_s"]]));
    share.push_back(std::stod(cells[column["sole_load_fraction_left"]]) +
                    std::stod(cells[column["sole_load_fraction_right"]]));
  }
  ASSERT_EQ(t.size(), 3200u);
  long standing = 0;
  for (std::size_t i = 0; i < t.size() && t[i] < 1.0 - 1e-9; ++i, ++standing)
    EXPECT_NEAR(share[i], 1.0, 0.1) << "t = " << t[i];
  EXPECT_EQ(standing, 100);
  EXPECT_LT(*std::min_element(share.begin() + 400, share.begin() + 1000), 0.01);  // 4-10 s: flying

  std::ifstream summary_file(out + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(summary_file);
  ASSERT_TRUE(j.contains("ground"));
  const nlohmann::json& g = j["ground"];
  ASSERT_TRUE(g["touchdown_t_s"].is_number());
  for (const char* key : {"final_sole_load_fraction", "final_jet_thrust_fraction_max", "final_com_speed_mps",
                          "airborne_after_touchdown_s"})
    EXPECT_TRUE(g.contains(key) && g[key].is_number()) << key;
  ASSERT_TRUE(g["sole_load_split"].is_object());
  EXPECT_TRUE(g["sole_load_split"]["left"].is_number() && g["sole_load_split"]["right"].is_number());
  EXPECT_TRUE(g["landed"].is_boolean());
  ASSERT_TRUE(g["landed_window_s"].is_array() && g["landed_window_s"].size() == 2u);
  EXPECT_NEAR(g["landed_window_s"][0].get<double>(), g["touchdown_t_s"].get<double>() + 4.0, 1e-9);
  EXPECT_DOUBLE_EQ(g["airborne_after_touchdown_s"].get<double>(), g["after_touchdown_s"]["flight"].get<double>());
  // the summary's last second lags the log's by one control step (docs/ground.md "Landing measurements")
  double mean = 0.0;
  for (std::size_t i = t.size() - 100; i < t.size(); ++i) mean += share[i] / 100.0;
  EXPECT_NEAR(g["final_sole_load_fraction"].get<double>(), mean, 0.01);
  EXPECT_NEAR(g["sole_load_split"]["left"].get<double>() + g["sole_load_split"]["right"].get<double>(),
              g["final_sole_load_fraction"].get<double>(), 1e-9);
  std::filesystem::remove_all(out);
}

TEST(RunCli, BadInputExitsNonZeroWithAClearMessage) {
  const std::string hover = test::sourcePath("scenarios/hover.json");
  const std::string out = " --out " + test::binaryPath("test-run-cli-bad");
  CliRun r = run("run " + hover + out + " --set faults=[{\\\"t_s\\\":1,\\\"jet\\\":0,\\\"kind\\\":\\\"boom\\\"}]");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("faults[0].kind: unknown fault kind \"boom\""));
  r = run("run " + hover + out + " --set no.such.key=1");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("no: unknown key"));
  r = run("run " + hover + out + " --set duration_s");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("expected path.to.key=value"));
  r = run("run " + hover + out + " --seed x");
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("--seed"));
  r = run("run " + test::binaryPath("missing.json"));
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("missing.json: cannot open"));
  // an open-ended scenario would never end: `jetsim run` asks for a duration, and takes one by --set
  const std::string open_ended = test::sourcePath("scenarios/hover-until-stopped.json");
  r = run("run " + open_ended + out);
  EXPECT_NE(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("duration_s: the scenario is open-ended"));
  r = run("run " + open_ended + out + " --set duration_s=0.5");
  EXPECT_EQ(r.status, 0) << r.out;
  std::filesystem::remove_all(test::binaryPath("test-run-cli-bad"));
}
