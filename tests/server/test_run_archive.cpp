// The run browser's archive (service/runs.hpp, docs/server.md "Run browser") on a scratch runs directory: the
// list newest first with each run's outcome from its summary (an unreadable summary leaves nulls), a name that is
// anything but a plain directory name is refused before the file system is asked, and the recorded frame at a
// time is the last row at or before it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "jetsim/telemetry/csv_log.hpp"
#include "service/runs.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

}  // namespace

TEST(RunArchive, ListsRunsNewestFirstWithTheirOutcome) {
  const std::string runs = test::scratchDir("run-archive-list");
  for (const char* d : {"20261201-100000-1-001-hover", "20261202-100000-1-001-paper", "junk dir", "20261203-x"})
    std::filesystem::create_directories(runs + "/" + d);
  write(runs + "/20261201-100000-1-001-hover/summary.json",
        R"({"scenario": "hover", "sim_duration_s": 20.0, "survived": true, "failure_reason": null, "faults": []})");
  write(runs + "/20261202-100000-1-001-paper/summary.json", "{not json");
  write(runs + "/20261202-100000-1-001-paper/log.csv", "t_s\n0\n");
  const service::RunArchive archive(runs);
  const nlohmann::json list = archive.list(runs + "/20261202-100000-1-001-paper")["runs"];
  ASSERT_EQ(list.size(), 3u);  // "junk dir" is not a run name
  EXPECT_EQ(list[0]["name"], "20261203-x");
  EXPECT_EQ(list[1]["name"], "20261202-100000-1-001-paper");
  EXPECT_TRUE(list[1]["current"].get<bool>());
  EXPECT_TRUE(list[1]["survived"].is_null());  // its summary does not parse
  EXPECT_EQ(list[1]["log_bytes"], 6);          // "t_s\n0\n"
  EXPECT_EQ(list[2]["scenario"], "hover");
  EXPECT_EQ(list[2]["started"], "2026-12-01T10:00:00");
  EXPECT_TRUE(list[2]["survived"].get<bool>());
  EXPECT_FALSE(list[2]["current"].get<bool>());
}

TEST(RunArchive, OnlyPlainNamesOfExistingRunsResolve) {
  const std::string runs = test::scratchDir("run-archive-names");
  std::filesystem::create_directories(runs + "/20261201-100000-1-001-hover");
  const service::RunArchive archive(runs);
  std::string why;
  EXPECT_TRUE(archive.dirOf("20261201-100000-1-001-hover", &why).has_value());
  for (const char* bad : {"..", ".", "", "a/b", "../etc", "x y", "a\\b", "%2e%2e"}) {
    SCOPED_TRACE(bad);
    EXPECT_FALSE(archive.dirOf(bad, &why).has_value());
    EXPECT_NE(why.find("only letters"), std::string::npos) << why;
  }
  EXPECT_FALSE(archive.dirOf("20261201-nosuch", &why).has_value());
  EXPECT_EQ(why, "no such run");
}

TEST(RunArchive, TheFrameAtATimeIsTheLastRowAtOrBeforeIt) {
  const std::string runs = test::scratchDir("run-archive-frames");
  const std::string dir = runs + "/20261201-100000-1-001-hover";
  std::filesystem::create_directories(dir);
  const scenario::Scenario sc = scenario::loadScenario(test::sourcePath("scenarios/hover.json"), {"duration_s=1"});
  session::Session s(sc);
  {
    telemetry::CsvLog log(dir + "/log.csv", s.robot(), sc.plant.world.gravity);
    s.run([&](const telemetry::TelemetryFrame& f) { log.write(f); });
  }
  service::RunArchive archive(runs);
  EXPECT_NEAR(archive.frameAt(dir, 0.555, s.robot())->t, 0.55, 1e-9);
  EXPECT_NEAR(archive.frameAt(dir, -5.0, s.robot())->t, 0.0, 1e-9);   // before the log: its first row
  EXPECT_NEAR(archive.frameAt(dir, 99.0, s.robot())->t, 0.99, 1e-9);  // after it: its last
  const auto f = archive.frameAt(dir, 0.5, s.robot());
  EXPECT_EQ(f->joint_positions.size(), s.robot().dofs());

  const std::string empty = runs + "/20261202-100000-1-001-empty";
  std::filesystem::create_directories(empty);
  write(empty + "/log.csv", "t_s,thrust_N_1\n");
  EXPECT_THROW(archive.frameAt(empty, 1.0, s.robot()), InputError);  // not this robot's columns
}
