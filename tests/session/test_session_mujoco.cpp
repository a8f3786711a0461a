// The whole loop on the second physics engine (world.engine = mujoco, docs/architecture.md "Physics engines"):
// the paper's left-back timeline flies, the summary names the engine, and a tick standing on the ground
// allocates nothing.
#include <gtest/gtest.h>

#include <cstdio>

#include "allocation_counter.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {
scenario::Scenario load(const std::string& name, std::vector<std::string> overrides) {
  overrides.push_back("world.engine=mujoco");
  return scenario::loadScenario(test::sourcePath("scenarios/" + name), overrides);
}
}  // namespace

TEST(SessionMujoco, PaperLeftBackFaultFliesThePaperTimeline) {
  session::Session s(load("paper-left-back-fault.json", {}));
  s.run();
  const telemetry::Summary sum = s.summary();
  EXPECT_EQ(sum.engine, "mujoco");
  EXPECT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  EXPECT_DOUBLE_EQ(sum.sim_duration_s, s.scenario().duration_s);
  ASSERT_EQ(sum.detection.size(), 1u);
  const telemetry::DetectionRecord& d = sum.detection[0];
  ASSERT_TRUE(d.status1_t_s.has_value());
  std::printf("[mujoco, left back] survived %d, status 1 latency %.3f s, CoM err max %.3f m, realtime x%.1f\n",
              sum.survived, *d.status1_t_s - d.onset_s, sum.com_error_max_m, sum.realtime_factor);
  EXPECT_EQ(d.jet, 2);
  EXPECT_NEAR(*d.status1_t_s - d.onset_s, 0.30, 0.06);  // the paper's detection (controller-spec §3)
  EXPECT_EQ(sum.false_alarms, 0);
  EXPECT_EQ(sum.qp_failures, 0);
}

TEST(SessionMujoco, BulletIsTheDefaultAndIsNamed) {
  session::Session s(scenario::loadScenario(test::sourcePath("scenarios/hover.json"), {"duration_s=0.1"}));
  s.run();
  EXPECT_EQ(s.summary().engine, "bullet");
}

TEST(SessionMujoco, TickOnTheGroundAllocatesNothing) {
  session::Session s(load("takeoff-hover-land.json", {}));
  const model::RobotModel& m = s.robot();
  const int sole = m.frames[static_cast<std::size_t>(*m.frameIndex("l_sole"))].body;
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(s.tick());
  ASSERT_GT(s.plant().engine().contact(sole).points, 0) << "not standing";
  const long before = test::heapAllocations();
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(s.tick());  // 0.3-0.8 s: standing, before the take-off at 1 s
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_GT(s.plant().engine().contact(sole).points, 0) << "not standing any more";
}
