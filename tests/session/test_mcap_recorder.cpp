// run.mcap's recorder (session/mcap_recorder.hpp, docs/mcap.md "Recordings") on a real session: one /telemetry
// message per step, /tf and /scene at their periods, the scenario's fault and the detector's declarations as
// events, nothing allocated per step, and a size cap that rotates the file into <name>.1.mcap, each part a whole
// MCAP file (the magic at both ends). The files' contents are read back by @mcap/core in tests/web/mcap_run.test.mjs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/mcap_recorder.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;
using telemetry::Channel;

namespace {

bool wholeMcap(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string magic("\x89MCAP0\r\n", 8);
  return bytes.size() > 16 && bytes.compare(0, 8, magic) == 0 && bytes.compare(bytes.size() - 8, 8, magic) == 0;
}

std::size_t index(Channel c) {
  return static_cast<std::size_t>(c);
}

}  // namespace

TEST(McapRecorder, RecordsEveryStepAtTheChannelsPeriodsWithTheFaultEvents) {
  const scenario::Scenario sc = scenario::loadScenario(test::sourcePath("scenarios/paper-right-arm-fault.json"),
                                                       {"duration_s=3", "faults[0].t_s=1"});
  session::Session s(sc);
  const std::string dir = test::scratchDir("mcap-recorder");
  session::McapRecorder recorder(dir + "/run.mcap", s.robot(), {7, sc.name}, sc.faults);
  long steps = 0, before = 0;
  s.run([&](const telemetry::TelemetryFrame& f) {
    recorder.write(f);
    if (++steps == 150) before = test::heapAllocations();
  });
  const long allocated = test::heapAllocations() - before;
  recorder.close();
  EXPECT_EQ(steps, 300);
  const auto& n = recorder.messages();
  EXPECT_EQ(n[index(Channel::Telemetry)], 300u);
  EXPECT_EQ(n[index(Channel::Tf)], 30u);     // every 10th step
  EXPECT_EQ(n[index(Channel::Scene)], 6u);   // every 50th
  EXPECT_GE(n[index(Channel::Events)], 3u);  // the shutdown, then status 1 and 2 of the right arm
  EXPECT_LE(allocated, 2);                   // the writer's chunk index may grow once (docs/mcap.md "Cost")
  EXPECT_TRUE(wholeMcap(dir + "/run.mcap"));
}

TEST(McapRecorder, ASizeCapRotatesTheFileIntoWholeParts) {
  const scenario::Scenario sc =
      scenario::loadScenario(test::sourcePath("scenarios/hover-until-stopped.json"), {"duration_s=10"});
  session::Session s(sc);
  const std::string dir = test::scratchDir("mcap-recorder-cap");
  session::McapRecorderOptions o;
  o.size_limit_bytes = 600 * 1024;
  session::McapRecorder recorder(dir + "/run.mcap", s.robot(), {1, sc.name}, {}, o);
  s.run([&](const telemetry::TelemetryFrame& f) { recorder.write(f); });
  recorder.close();
  EXPECT_GE(recorder.rotations(), 1);
  EXPECT_EQ(recorder.messages()[index(Channel::Telemetry)], 1000u);  // none lost at a rotation
  for (const char* part : {"/run.mcap", "/run.1.mcap"}) {
    SCOPED_TRACE(part);
    EXPECT_TRUE(wholeMcap(dir + part));
    EXPECT_LE(std::filesystem::file_size(dir + part), o.size_limit_bytes);
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/run.2.mcap"));
}

TEST(McapRecorder, AnUnwritablePathIsAnInputErrorNamingIt) {
  const scenario::Scenario sc = scenario::loadScenario(test::sourcePath("scenarios/hover.json"), {"duration_s=1"});
  session::Session s(sc);
  try {
    session::McapRecorder recorder(test::binaryPath("no/such/dir/run.mcap"), s.robot(), {1, sc.name});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/dir/run.mcap"), std::string::npos) << e.what();
  }
}
