// The log writer's bound for open-ended runs (CsvLog::rotateAt, docs/server.md "Open-ended runs"): the file is
// rotated to <name>.1.csv near its cap, both parts start with the header, no row is split or lost at a
// rotation, and the two files together stay within about twice the cap.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "jetsim/telemetry/csv_log.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

telemetry::TelemetryFrame frame(int n_jets) {
  telemetry::TelemetryFrame f;
  f.thrust_N = f.thrust_rate_cmd_Nps = f.rpm_meas = f.rpm_ref = f.window_mean_rpm = f.thrust_true_N =
      Eigen::VectorXd::Constant(n_jets, 1.5);
  f.capacity = Eigen::VectorXd::Ones(n_jets);
  f.status = Eigen::VectorXi::Zero(n_jets);
  return f;
}

}  // namespace

TEST(CsvLog, RotatesNearItsCapAndKeepsEveryRowOfTheLastTwoParts) {
  const std::string dir = test::scratchDir("csv-log-rotation");
  const std::string path = dir + "/log.csv", rotated = dir + "/log.1.csv";
  telemetry::TelemetryFrame f = frame(4);
  const std::size_t cap = 64 * 1024;
  int rows = 0;
  {
    telemetry::CsvLog log(path, 4, 440.0, {"j1", "j2"});
    log.rotateAt(cap);
    for (; rows < 5000; ++rows) {
      f.t = 0.01 * rows;
      log.write(f);
    }
    EXPECT_GE(log.rotations(), 2);
  }
  const auto now = lines(path), before = lines(rotated);
  ASSERT_GE(now.size(), 2u);
  ASSERT_GE(before.size(), 2u);
  EXPECT_EQ(now[0], before[0]);  // each part has the header
  EXPECT_EQ(now[0].rfind("t_s,", 0), 0u);
  EXPECT_LE(std::filesystem::file_size(path), cap + 4096);
  EXPECT_LE(std::filesystem::file_size(rotated), cap + 4096);
  EXPECT_GE(std::filesystem::file_size(rotated), cap - 4096);
  // the rotated part ends where the current one begins, and the current one ends with the last row
  auto time = [](const std::string& row) { return std::stod(row.substr(0, row.find(','))); };
  EXPECT_NEAR(time(now[1]) - time(before.back()), 0.01, 1e-9);
  EXPECT_NEAR(time(now.back()), 0.01 * (rows - 1), 1e-9);
  const std::size_t columns = static_cast<std::size_t>(std::count(now[0].begin(), now[0].end(), ','));
  for (const auto* part : {&now, &before})
    for (const std::string& row : *part)
      ASSERT_EQ(static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')), columns) << row.substr(0, 40);
}

TEST(CsvLog, WithoutACapNothingRotates) {
  const std::string dir = test::scratchDir("csv-log-unbounded");
  telemetry::TelemetryFrame f = frame(2);
  {
    telemetry::CsvLog log(dir + "/log.csv", 2, 440.0);
    for (int i = 0; i < 3000; ++i) log.write(f);
    EXPECT_EQ(log.rotations(), 0);
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/log.1.csv"));
  EXPECT_EQ(lines(dir + "/log.csv").size(), 3001u);
}
