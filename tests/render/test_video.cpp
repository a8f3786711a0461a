// `jetsim render`: the CI clip around the fault of paper-right-arm-fault.json (H.264, yuv420p, frame count,
// duration, frames that change), replay of a run directory, the run-log reader, and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "jetsim/common/error.hpp"
#include "jetsim/render/replay.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/telemetry/csv_log.hpp"
#include "jetsim/telemetry/summary.hpp"
#include "jetsim/session/session.hpp"
#include "render_test_support.hpp"

namespace jetsim::render {
namespace {

using test::binaryPath;
using test::runJetsim;
using test::sourcePath;

std::string capture(const std::string& cmd, int* status = nullptr) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[65536];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int st = pclose(p);
  if (status) *status = st;
  return out;
}

int exitCode(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// ffprobe's key=value report of the first video stream and the container.
std::map<std::string, std::string> probe(const std::string& file) {
  const std::string out = capture(
      "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
      "stream=codec_name,pix_fmt,width,height,nb_read_frames,avg_frame_rate:format=duration,format_name "
      "-of default=noprint_wrappers=1 '" +
      file + "' 2>&1");
  std::map<std::string, std::string> kv;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

/// One decoded RGB frame at time t (seconds into the file).
std::string frameAt(const std::string& file, double t) {
  char cmd[1024];
  std::snprintf(cmd, sizeof cmd,
                "ffmpeg -v error -ss %.3f -i '%s' -frames:v 1 -f rawvideo -pix_fmt rgb24 - 2>/dev/null", t,
                file.c_str());
  return capture(cmd);
}

long differentPixels(const std::string& a, const std::string& b) {
  long n = 0;
  for (std::size_t i = 0; i + 2 < a.size() && i + 2 < b.size(); i += 3) {
    int d = 0;
    for (int c = 0; c < 3; ++c)
      d = std::max(d, std::abs(static_cast<int>(static_cast<unsigned char>(a[i + c])) -
                               static_cast<int>(static_cast<unsigned char>(b[i + c]))));
    n += d > 24 ? 1 : 0;
  }
  return n;
}

TEST(RenderCli, ClipAroundTheRightArmFault) {
  std::filesystem::create_directories(binaryPath("artifacts"));
  const std::string out = binaryPath("artifacts/right-arm-fault.mp4");
  std::filesystem::remove(out);
  const test::CliRun r = runJetsim("render " + sourcePath("scenarios/paper-right-arm-fault.json") + " --out " + out +
                                   " --fps 30 --size 640x480 --camera chase --from 13 --to 17");
  ASSERT_EQ(exitCode(r.status), 0) << r.out;
  EXPECT_THAT(r.out, testing::HasSubstr("120 frames"));
  const auto kv = probe(out);
  EXPECT_EQ(kv.at("codec_name"), "h264");
  EXPECT_EQ(kv.at("pix_fmt"), "yuv420p");
  EXPECT_EQ(kv.at("width"), "640");
  EXPECT_EQ(kv.at("height"), "480");
  EXPECT_EQ(kv.at("nb_read_frames"), "120");
  EXPECT_EQ(kv.at("avg_frame_rate"), "30/1");
  EXPECT_NEAR(std::stod(kv.at("duration")), 4.0, 0.05);
  EXPECT_THAT(kv.at("format_name"), testing::HasSubstr("mp4"));
  // frames differ over time: the shutdown at 15 s (video 2 s) changes the plumes and the overlay
  const std::string a = frameAt(out, 0.5), b = frameAt(out, 3.5);
  ASSERT_EQ(a.size(), 640u * 480u * 3u);
  ASSERT_EQ(b.size(), a.size());
  EXPECT_GT(differentPixels(a, b), 640 * 480 / 200);
}

/// A run directory written the way `jetsim run` does, from a Session of hover.json lasting `seconds`.
std::string recordRun(const std::string& name, double seconds) {
  const std::string dir = test::scratchDir(name);
  const scenario::Scenario sc =
      scenario::loadScenario(sourcePath("scenarios/hover.json"), {"duration_s=" + std::to_string(seconds)});
  session::Session run(sc);
  {
    telemetry::CsvLog log(dir + "/log.csv", run.robot(), sc.plant.world.gravity);
    run.run([&](const telemetry::TelemetryFrame& f) { log.write(f); });
  }
  std::ofstream(dir + "/summary.json") << telemetry::summaryJson(run.summary());
  return dir;
}

TEST(RenderCli, ReplaysARunDirectory) {
  const std::string dir = recordRun("replay", 1.5);
  const std::string out = dir + "/replay.mp4";
  // the robot comes from the scenario named in summary.json (found under the project's scenarios/)
  const test::CliRun r = runJetsim("render " + dir + " --out " + out + " --size 320x240 --fps 10 --camera side");
  ASSERT_EQ(exitCode(r.status), 0) << r.out;
  const auto kv = probe(out);
  EXPECT_EQ(kv.at("codec_name"), "h264");
  EXPECT_EQ(kv.at("nb_read_frames"), "15");
  // an explicit window and scenario
  const test::CliRun w = runJetsim("render " + dir + " --scenario " + sourcePath("scenarios/hover.json") + " --out " +
                                   out + " --size 320x240 --fps 10 --from 0.5 --to 1.0");
  ASSERT_EQ(exitCode(w.status), 0) << w.out;
  EXPECT_EQ(probe(out).at("nb_read_frames"), "5");
}

TEST(RunLog, ReadsColumnsByNameInAnyOrder) {
  const model::RobotModel& robot = test::defaultRobot();
  const std::string dir = test::scratchDir("runlog");
  // a hand-written log: shuffled columns, joints by 1-based index in degrees, no true thrust
  std::ofstream log(dir + "/log.csv");
  std::vector<std::string> cols = {"status_4", "yaw_deg", "base_z_m", "t_s"};
  for (int j = robot.dofs(); j >= 1; --j) cols.push_back("s_" + std::to_string(j) + "_deg");
  for (const char* c : {"roll_deg", "pitch_deg", "base_x_m", "base_y_m", "thrust_N_1", "thrust_N_2", "thrust_N_3",
                        "thrust_N_4", "status_1", "status_2", "status_3"})
    cols.push_back(c);
  for (std::size_t i = 0; i < cols.size(); ++i) log << (i ? "," : "") << cols[i];
  log << "\n";
  for (int row = 0; row < 3; ++row) {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const std::string& c = cols[i];
      double v = 0.0;
      if (c == "t_s") v = 0.01 * row;
      if (c == "base_z_m") v = 5.0;
      if (c == "yaw_deg") v = 90.0;
      if (c == "s_2_deg") v = 10.0;
      if (c == "status_2") v = row;
      if (c.rfind("thrust_N_", 0) == 0) v = 100.0 + row;
      log << (i ? "," : "") << v;
    }
    log << "\n";
  }
  log.close();
  std::ofstream(dir + "/summary.json")
      << R"({"scenario": "x", "faults": [{"jet": 1, "kind": "shutdown", "t_s": 0.015}]})";
  const RunLog r = readRunLog(dir, robot);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.scenario_name, "x");
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_EQ(r.faults[0].jet, 1);
  EXPECT_FALSE(r.has_true_thrust);
  const telemetry::TelemetryFrame& f = r.frames[2];
  EXPECT_DOUBLE_EQ(f.t, 0.02);
  EXPECT_EQ(f.base_position, Vec3(0, 0, 5));
  EXPECT_NEAR(f.rpy.z(), 3.14159265358979 / 2, 1e-12);
  EXPECT_NEAR(f.joint_positions[1], 10.0 * 3.14159265358979 / 180, 1e-12);
  EXPECT_EQ(f.status[1], 2);
  EXPECT_DOUBLE_EQ(f.thrust_N[3], 102.0);

  // the columns of the session's own log are found too
  const std::string rec = recordRun("runlog-session", 0.3);
  const RunLog s = readRunLog(rec, robot);
  EXPECT_EQ(s.frames.size(), 30u);
  EXPECT_TRUE(s.has_true_thrust);
  EXPECT_GT(s.frames.back().base_position.z(), 1.0);

  // a log without the redraw columns says which are missing
  std::ofstream(dir + "/log.csv") << "t_s,thrust_N_1\n0,1\n";
  try {
    readRunLog(dir, robot);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("base_x_m"));
    EXPECT_THAT(e.what(), testing::HasSubstr("torso_pitch"));
  }
  EXPECT_THROW(readRunLog(dir + "/missing", robot), InputError);
}

TEST(RenderCli, RejectsBadInput) {
  const std::string scen = sourcePath("scenarios/hover.json");
  const std::string out = binaryPath("test-scratch/render/bad.mp4");
  const std::pair<std::string, std::string> cases[] = {
      {"render /nonexistent/run --out " + out, "no such run directory"},
      {"render " + scen + " --out " + out + " --size 12x", "size '12x'"},
      {"render " + scen + " --out " + out + " --size 641x480", "even"},
      {"render " + scen + " --out " + out + " --camera sideways", "unknown camera"},
      {"render " + scen + " --out " + out + " --from 3 --to 2", "--to must be greater"},
      {"render " + scen + " --out " + out + " --to 1000", "the scenario lasts"},
      {"render " + scen, "missing --out"},
      {"render " + scen + " --out " + out + " --fps 0", "--fps"},
      {"render " + scen + " --out " + out + " --bogus", "unknown option"},
  };
  for (const auto& [args, message] : cases) {
    const test::CliRun r = runJetsim(args);
    EXPECT_EQ(exitCode(r.status), 1) << args << "\n" << r.out;
    EXPECT_THAT(r.out, testing::HasSubstr(message)) << args;
  }
}

// Found by reviewing the fuzz target tests/fuzz/fuzz_replay.cpp's reach (inputs in tests/fuzz/corpus/fuzz_replay/).
TEST(RunLogFuzzFindings, SummaryFaultsWithoutNumbersAreSkipped) {
  // a jet that is text threw nlohmann's type_error; one no int holds was undefined behaviour
  const std::string path = test::scratchDir("runlog-summary") + "/summary.json";
  std::ofstream(path) << R"({"faults": [{"jet": "x", "t_s": 1}, {"jet": 1e300, "t_s": 1}, {"jet": -1, "t_s": 1},
      {"jet": 9999999999, "t_s": 1}, {"jet": 2, "t_s": "soon"}, {"jet": 3, "kind": "stuck", "t_s": 4.5}]})";
  const std::vector<FaultMark> faults = readSummaryFaults(path);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].jet, 3);
  EXPECT_EQ(faults[0].kind, "stuck");
  EXPECT_DOUBLE_EQ(faults[0].t_s, 4.5);
}

}  // namespace
}  // namespace jetsim::render
