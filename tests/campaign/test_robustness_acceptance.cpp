// Issue 28's robustness acceptance on test seeds 1001-1040 (docs/testing.md "Seeded acceptance tests"): the
// paper's two faults flown by the paper's method (the right arm by the fault-aware controller alone, the left
// back with the post-fault references, as the paper's §VI says a back-jet loss needs), each on the real
// iRonCub-Mk1_1 URDF and with the noisier sensors (gyro and joint velocities 0.01 rad/s, thrust 0.5 N, 500 RPM),
// under the default survival criteria. Each case states the rate it promises and checks the lower 95 % Wilson
// bound over its 40 runs; the promises were fixed from tuning seeds before these seeds were run (docs/testing.md
// "Where the promises come from").
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "jetsim/campaign/rates.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

constexpr int kFirstTestSeed = 1001, kSeeds = 40;

struct AcceptanceCase {
  const char* name;
  const char* scenario;
  bool real_urdf;  ///< else the noisier sensors
  double promise;  ///< the rate promised (lower Wilson bound over the seeds)
};

void PrintTo(const AcceptanceCase& c, std::ostream* os) {
  *os << c.name;
}

std::vector<std::string> overridesOf(const AcceptanceCase& c, int seed) {
  std::vector<std::string> o{"seed=" + std::to_string(seed)};
  if (c.real_urdf) {
    o.push_back("robot.urdf=" + test::sharedPath("models/iRonCub-Mk1_1/model.urdf"));
    o.push_back("robot.jets=" + test::sourcePath("scenarios/robots/iRonCub-Mk1_1/jets.json"));
    o.push_back("robot.controlled_joints=" + test::sourcePath("scenarios/robots/iRonCub-Mk1_1/joints.json"));
  } else {
    for (const char* s : {"sensor_noise.base_angular_velocity_radps=0.01", "sensor_noise.joint_velocity_radps=0.01",
                          "sensor_noise.thrust_N=0.5", "sensor_noise.rpm=500"})
      o.push_back(s);
  }
  return o;
}

class RobustnessAcceptance : public testing::TestWithParam<AcceptanceCase> {};

TEST_P(RobustnessAcceptance, SurvivalRateOnTestSeeds) {
  const AcceptanceCase& c = GetParam();
  if (c.real_urdf && !test::sharedExists("models/iRonCub-Mk1_1/model.urdf"))
    GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1/model.urdf not present: skipped";
  long survived = 0;
  for (int seed = kFirstTestSeed; seed < kFirstTestSeed + kSeeds; ++seed) {
    session::Session s(scenario::loadScenario(test::sourcePath(std::string("scenarios/") + c.scenario), overridesOf(c, seed)));
    s.run();
    const telemetry::Summary sum = s.summary();
    survived += sum.survived;
    if (!sum.survived) std::printf("[%s] seed %d: %s\n", c.name, seed, sum.failure_reason.value_or("").c_str());
  }
  const campaign::Rate r = campaign::wilson(survived, kSeeds);
  std::printf("[%s] survived %ld/%ld [%.3f, %.3f], promised %.2f\n", c.name, r.k, r.n, r.lo, r.hi, c.promise);
  RecordProperty("survived", static_cast<int>(survived));
  EXPECT_GE(r.lo, c.promise) << survived << " of " << kSeeds << " survived";
}

std::string caseName(const testing::TestParamInfo<AcceptanceCase>& info) {
  return info.param.name;
}

// Every case promises the 0.90 (docs/testing.md "Where the promises come from").
INSTANTIATE_TEST_SUITE_P(
    PaperFaults, RobustnessAcceptance,
    testing::Values(AcceptanceCase{"right_arm_real_urdf", "paper-right-arm-fault.json", true, 0.90},
                    AcceptanceCase{"right_arm_noisy_sensors", "paper-right-arm-fault.json", false, 0.90},
                    AcceptanceCase{"left_back_with_references_real_urdf", "paper-left-back-fault-with-references.json",
                                   true, 0.90},
                    AcceptanceCase{"left_back_with_references_noisy_sensors",
                                   "paper-left-back-fault-with-references.json", false, 0.90}),
    caseName);

}  // namespace
