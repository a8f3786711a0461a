// The settings schema (core/scenario/src/fields.cpp) is the loader's: every key `jetsim keys` lists for a
// value is accepted with its listed default, leaves the scenario as the default does, and, when bounded, refuses
// a value beyond its range naming the key; the newly settable controller keys reach the settings.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "jetsim/common/error.hpp"
#include "jetsim/scenario/keys.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "test_support.hpp"

using namespace jetsim;
using ::testing::HasSubstr;

namespace {

scenario::Scenario hover(const std::vector<std::string>& overrides) {
  return scenario::loadScenario(test::sourcePath("scenarios/hover.json"), overrides);
}

std::string errorOf(const std::vector<std::string>& overrides) {
  try {
    hover(overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool isValue(const scenario::KeyInfo& k) {
  return k.type == "number" || k.type == "integer" || k.type == "boolean" || k.type == "[3 numbers]" ||
         (k.type == "string" && !k.default_value.empty() && k.default_value.front() == '"');
}

}  // namespace

TEST(ScenarioKeys, EveryListedValueKeyIsAcceptedWithItsDefault) {
  const auto keys = scenario::scenarioKeys();
  ASSERT_GT(keys.size(), 150u);
  int checked = 0;
  for (const scenario::KeyInfo& k : keys) {
    if (!isValue(k) || k.path.find('[') != std::string::npos || k.default_value == "required") continue;
    if (k.path.rfind("initial_state.", 0) == 0 || k.path == "seed") continue;  // hover.json sets them
    EXPECT_EQ(errorOf({k.path + "=" + k.default_value}), "") << k.path << " = " << k.default_value;
    ++checked;
  }
  EXPECT_GT(checked, 100);  // not vacuous
}

TEST(ScenarioKeys, BoundedNumbersRefuseValuesOutOfRangeByKey) {
  int checked = 0, open_checked = 0;
  for (const scenario::KeyInfo& k : scenario::scenarioKeys()) {
    if (k.type != "number" || k.path.find('[') != std::string::npos) continue;
    std::string bad;
    if (k.range == "≥ 0" || k.range == "> 0") bad = "-1";
    if (k.range.rfind("[", 0) == 0 || k.range.rfind("(", 0) == 0) bad = "1e9";
    if (bad.empty()) continue;
    if (k.range.rfind("(", 0) == 0) {  // an open lower end refuses the end itself
      const std::string lo = k.range.substr(1, k.range.find(',') - 1);
      EXPECT_THAT(errorOf({k.path + "=" + lo}), HasSubstr(k.path)) << k.path << " = " << lo;
      ++open_checked;
    }
    EXPECT_THAT(errorOf({k.path + "=" + bad}), HasSubstr(k.path)) << k.path << " = " << bad;
    ++checked;
  }
  EXPECT_GT(checked, 80);  // not vacuous
  EXPECT_GE(open_checked, 2);  // controller.thrust_observer_gain, controller.K_P_after_fault_scale
}

TEST(ScenarioKeys, ControllerSettingsOnceFixedInCodeAreSettable) {
  const scenario::Scenario s = hover({"controller.settle_epsilon_step=0.1", "controller.contact_rate_deadzone=1e-4",
                                      "controller.landing_leg_limit_scale=0.8", "controller.left_sole_frame=l_foot",
                                      "controller.contact.mu=0.5", "controller.contact.sides=6",
                                      "controller.qp.max_iterations=50", "controller.K_s=[1,2,3]",
                                      "controller.thrust_max_N=[150,150,220,220]",
                                      R"(controller.joint_limits_deg=[{"joint":"neck_pitch","lower_deg":-5,"upper_deg":5}])",
                                      "references.ground_box_max_m=[0.1,0.1,0.3]"});
  EXPECT_EQ(s.controller.settle.settle_epsilon_step, 0.1);
  EXPECT_EQ(s.controller.contact.contact_rate_deadzone, 1e-4);
  EXPECT_EQ(s.controller.landing.landing_leg_limit_scale, 0.8);
  EXPECT_EQ(s.controller.contact.left_sole_frame, "l_foot");
  EXPECT_EQ(s.controller.contact.rows.mu, 0.5);
  EXPECT_EQ(s.joint_servo.contact.mu, 0.5);  // the balancing servo keeps the controller's rows
  EXPECT_EQ(s.controller.contact.rows.sides, 6);
  EXPECT_EQ(s.controller.qp.max_iterations, 50);
  ASSERT_EQ(s.controller.tasks.K_s.size(), 3);
  EXPECT_EQ(s.controller.tasks.K_s[2], 3.0);
  ASSERT_EQ(s.controller.bounds.thrust_max_N.size(), 4);
  ASSERT_EQ(s.controller.bounds.joint_limits_deg.size(), 1u);
  EXPECT_EQ(s.controller.bounds.joint_limits_deg[0].joint, "neck_pitch");
  EXPECT_EQ(s.controller.bounds.joint_limits_deg[0].upper_deg, 5.0);
  EXPECT_EQ(s.references.ground_box_max_m.x(), 0.1);
  EXPECT_THAT(errorOf({"controller.K_s=[1,-2]"}), HasSubstr("controller.K_s[1]"));
  EXPECT_THAT(errorOf({R"(controller.joint_limits_deg=[{"joint":"x"}])"}),
              HasSubstr("controller.joint_limits_deg[0].lower_deg: missing"));
  EXPECT_THAT(errorOf({"controller.contact.sides=2"}), HasSubstr("controller.contact.sides"));
  EXPECT_THAT(errorOf({"controller.qp.bogus=1"}), HasSubstr("controller.qp.bogus: unknown key"));
}

TEST(ScenarioKeys, TextAndMarkdownListEveryKey) {
  const std::string text = scenario::keysText(), md = scenario::keysMarkdown();
  for (const scenario::KeyInfo& k : scenario::scenarioKeys()) {
    EXPECT_NE(text.find(k.path + "  "), std::string::npos) << k.path;
    EXPECT_NE(md.find("| `" + k.path + "` |"), std::string::npos) << k.path;
    EXPECT_FALSE(k.doc.empty()) << k.path;
  }
}
