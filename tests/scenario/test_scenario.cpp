// Scenario files (core/scenario): the shipped scenarios load, every class of bad input is reported with the
// file and the key path, and --set overrides are applied and checked like the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "test_support.hpp"

using namespace jetsim;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kSource = "scenarios/x.json";

/// A valid minimal scenario with `extra` spliced into the top-level object.
std::string withTopLevel(const std::string& extra) {
  return R"({"duration_s": 2, "robot": {"urdf": "scenarios/robots/jet-humanoid/model.urdf",
            "jets": "scenarios/robots/jet-humanoid/jets.json",
            "controlled_joints": "scenarios/robots/jet-humanoid/joints.json"})" +
         (extra.empty() ? std::string() : ", " + extra) + "}";
}

scenario::Scenario parse(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return scenario::parseScenario(text, kSource, test::sourcePath("scenarios"), overrides);
}

std::string errorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse(text, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Scenario, LoadsTheShippedHover) {
  const scenario::Scenario s = scenario::loadScenario(test::sourcePath("scenarios/hover.json"));
  EXPECT_EQ(s.name, "hover");
  EXPECT_DOUBLE_EQ(s.duration_s, 20.0);
  EXPECT_TRUE(s.faults.empty());
  EXPECT_EQ(s.plant.turbine.model, sim::TurbineModel::Ideal);
  EXPECT_FALSE(s.plant.world.ground);
  EXPECT_EQ(s.rates.physicsStepsPerControl(), 10);
  EXPECT_DOUBLE_EQ(s.controller.Ts, 0.01);
  EXPECT_DOUBLE_EQ(s.detector.Ts, 0.01);
  EXPECT_DOUBLE_EQ(s.initial.base_position_m.z(), 5.0);
  EXPECT_THAT(s.robot.urdf, HasSubstr("scenarios/robots/jet-humanoid/model.urdf"));
  EXPECT_THAT(s.initial.posture, HasSubstr("initial_posture.json"));
}

// duration_s absent or null: open-ended (the service flies it until stopped); a --set can make either.
TEST(Scenario, AbsentOrNullDurationIsOpenEnded) {
  const std::string robot = R"("robot": {"urdf": "scenarios/robots/jet-humanoid/model.urdf",
            "jets": "scenarios/robots/jet-humanoid/jets.json",
            "controlled_joints": "scenarios/robots/jet-humanoid/joints.json"})";
  EXPECT_TRUE(parse("{" + robot + "}").openEnded());
  EXPECT_TRUE(parse(R"({"duration_s": null, )" + robot + "}").openEnded());
  EXPECT_TRUE(parse(withTopLevel(""), {"duration_s=null"}).openEnded());
  const scenario::Scenario finite = parse(withTopLevel(""));
  EXPECT_FALSE(finite.openEnded());
  EXPECT_DOUBLE_EQ(finite.duration_s, 2.0);
  const scenario::Scenario shipped = scenario::loadScenario(test::sourcePath("scenarios/hover-until-stopped.json"));
  EXPECT_TRUE(shipped.openEnded());
  EXPECT_FALSE(
      scenario::loadScenario(test::sourcePath("scenarios/hover-until-stopped.json"), {"duration_s=5"}).openEnded());
  // a fault of an open-ended run may come at any time
  EXPECT_TRUE(parse("{" + robot + R"(, "faults": [{"t_s": 90000, "jet": 1, "kind": "shutdown"}]})").openEnded());
}

TEST(Scenario, LoadsThePaperFaultScenarios) {
  const scenario::Scenario right = scenario::loadScenario(test::sourcePath("scenarios/paper-right-arm-fault.json"));
  ASSERT_EQ(right.faults.size(), 1u);
  EXPECT_EQ(right.faults[0].jet, 1);
  EXPECT_EQ(right.faults[0].kind, signals::FaultKind::Shutdown);
  EXPECT_DOUBLE_EQ(right.faults[0].t, 15.0);
  EXPECT_DOUBLE_EQ(right.duration_s, 45.0);
  const scenario::Scenario left = scenario::loadScenario(test::sourcePath("scenarios/paper-left-back-fault.json"));
  ASSERT_EQ(left.faults.size(), 1u);
  EXPECT_EQ(left.faults[0].jet, 2);
  EXPECT_DOUBLE_EQ(left.faults[0].t, 15.0);
  EXPECT_DOUBLE_EQ(left.duration_s, 45.0);
}

TEST(Scenario, ReadsEverySection) {
  const scenario::Scenario s = parse(withTopLevel(R"(
    "seed": 7, "turbine": {"model": "engine", "K_P": 40},
    "initial_state": {"base_position_m": [1, 2, 3], "base_rpy_deg": [0, 5, 90]},
    "faults": [{"t_s": 1.5, "jet": 3, "kind": "partial", "fraction": 0.4},
               {"t_s": 0.5, "jet": 0, "kind": "rpm_sensor", "rpm_mode": "zero"}],
    "sensor_noise": {"rpm": 50, "thrust_N": 0.5},
    "rates": {"control_hz": 50, "physics_hz": 1000}, "world": {"ground": true, "gravity_mps2": 9.8, "momentum_projection": false,
              "servo_period_s": 0.005, "servo_contact_period_s": 0.002, "servo_balancing": false,
              "servo_balancing_feet_weight": 20, "servo_balancing_wrench_weight": 0.01},
    "detector": {"rpm_threshold": 4000, "window": 10},
    "controller": {"weight_momentum": 20, "K_P": [10, 11, 12], "schedule": {"alpha": 5},
                   "contact_wrench_projection": false, "contact_load_N": 5})"));
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.plant.seed, 7u);
  EXPECT_EQ(s.plant.turbine.model, sim::TurbineModel::Engine);
  EXPECT_DOUBLE_EQ(s.plant.turbine.tracker.K_P, 40.0);
  EXPECT_DOUBLE_EQ(s.initial.base_rpy_deg.z(), 90.0);
  ASSERT_EQ(s.faults.size(), 2u);  // sorted by time
  EXPECT_EQ(s.faults[0].kind, signals::FaultKind::RpmSensor);
  EXPECT_EQ(s.faults[0].rpm_mode, signals::RpmSensorMode::Zero);
  EXPECT_DOUBLE_EQ(s.faults[1].fraction, 0.4);
  EXPECT_DOUBLE_EQ(s.plant.rpm.noise_std_rpm, 50.0);
  EXPECT_DOUBLE_EQ(s.plant.noise.thrust_N, 0.5);
  EXPECT_EQ(s.rates.physicsStepsPerControl(), 20);
  EXPECT_FALSE(s.plant.momentum_projection);
  EXPECT_DOUBLE_EQ(s.joint_servo.period_s, 0.005);
  EXPECT_DOUBLE_EQ(s.joint_servo.contact_period_s, 0.002);
  EXPECT_FALSE(s.joint_servo.balancing);
  EXPECT_DOUBLE_EQ(s.joint_servo.balancing_feet_weight, 20.0);
  EXPECT_DOUBLE_EQ(s.joint_servo.balancing_wrench_weight, 0.01);
  EXPECT_DOUBLE_EQ(s.controller.Ts, 0.02);
  EXPECT_TRUE(s.plant.world.ground);
  EXPECT_DOUBLE_EQ(s.controller.gravity, 9.8);
  EXPECT_EQ(s.detector.window, 10);
  EXPECT_DOUBLE_EQ(s.controller.tasks.weight_momentum, 20.0);
  EXPECT_DOUBLE_EQ(s.controller.tasks.K_P.z(), 12.0);
  EXPECT_FALSE(s.controller.contact.contact_wrench_projection);
  EXPECT_DOUBLE_EQ(s.controller.contact.contact_load_N, 5.0);
  EXPECT_DOUBLE_EQ(s.controller.fault.schedule.alpha, 5.0);
}

TEST(ScenarioBadInput, UnknownFaultKindNamesFileAndKeyPath) {
  EXPECT_EQ(errorOf(withTopLevel(R"("faults": [{"t_s": 1, "jet": 0, "kind": "boom"}])")),
            "scenarios/x.json: faults[0].kind: unknown fault kind \"boom\" (expected shutdown, partial, stuck, "
            "rpm_sensor, clear)");
}

TEST(ScenarioBadInput, EachClassNamesFileAndKeyPath) {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"{not json", "scenarios/x.json: invalid JSON"},
      {"[1, 2]", "scenarios/x.json: expected a JSON object"},
      {withTopLevel(R"("dration_s": 3)"), "scenarios/x.json: dration_s: unknown key"},
      {withTopLevel(R"("turbine": {"model": "ideal", "gain": 1})"), "scenarios/x.json: turbine.gain: unknown key"},
      {withTopLevel(R"("turbine": {"model": "rocket"})"), "scenarios/x.json: turbine.model: unknown turbine model"},
      {withTopLevel(R"("faults": [{"t_s": 1, "jet": 0, "kind": "stuck", "when": 2}])"),
       "scenarios/x.json: faults[0].when: unknown key"},
      {withTopLevel(R"("faults": [{"t_s": 1, "jet": 7, "kind": "stuck"}])"),
       "scenarios/x.json: faults[0].jet: jet index 7 out of range"},
      {withTopLevel(R"("faults": [{"t_s": 9, "jet": 0, "kind": "stuck"}])"),
       "scenarios/x.json: faults[0].t_s: value 9 out of range"},
      {withTopLevel(R"("faults": [{"jet": 0, "kind": "stuck"}])"), "scenarios/x.json: faults[0].t_s: missing"},
      {withTopLevel(R"("faults": [{"t_s": 1, "jet": 0, "kind": "partial", "fraction": 1.5}])"),
       "scenarios/x.json: faults[0].fraction: value 1.5 out of range"},
      {withTopLevel(R"("sensor_noise": {"rpm": -1})"), "scenarios/x.json: sensor_noise.rpm: value -1 out of range"},
      {withTopLevel(R"("controller": {"K_P": [1, 2]})"), "scenarios/x.json: controller.K_P: expected an array of 3"},
      {withTopLevel(R"("controller": {"weight_momentum": "high"})"),
       "scenarios/x.json: controller.weight_momentum: expected a number"},
      {withTopLevel(R"("rates": {"control_hz": 300, "physics_hz": 1000})"),
       "scenarios/x.json: rates: physics_hz: must be a whole multiple"},
      {withTopLevel(R"("world": {"servo_period_s": 0.0025})"),
       "scenarios/x.json: joint_servo: period_s (0.002500 s) must be a whole multiple of the physics step"},
      {withTopLevel(R"("world": {"servo_contact_period_s": 0})"),
       "scenarios/x.json: world.servo_contact_period_s: value 0 out of range"},
      {withTopLevel(R"("world": {"servo_balancing": 1})"), "scenarios/x.json: world.servo_balancing: expected"},
      {withTopLevel(R"("world": {"servo_balancing_wrench_weight": -1})"),
       "scenarios/x.json: world.servo_balancing_wrench_weight:"},
      {withTopLevel(R"("seed": -3)"), "scenarios/x.json: seed: value -3 out of range"},
      {withTopLevel(R"("initial_state": {"base_rpy_deg": [95, 0, 0]})"),
       "scenarios/x.json: initial_state.base_rpy_deg[0]: value out of range"},
      {R"({"duration_s": 2, "robot": {"urdf": "nowhere/model.urdf", "jets": "a", "controlled_joints": "b"}})",
       "scenarios/x.json: robot.urdf: file not found: \"nowhere/model.urdf\""},
      {R"({"duration_s": "long", "robot": {}})", "scenarios/x.json: duration_s: expected"},
      {R"({"duration_s": 0, "robot": {}})", "scenarios/x.json: duration_s: value 0 out of range"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_THAT(errorOf(c.text), HasSubstr(c.expected));
  }
}

// A parser error gives the line and column, never the text it read; a number too large for a double is an
// input error too.
TEST(ScenarioBadInput, JsonErrorsDoNotEchoTheFile) {
  const std::string e = errorOf("{\"duration_s\": 2, \"secret_word\" oops}");
  EXPECT_THAT(e, HasSubstr("scenarios/x.json: invalid JSON"));
  EXPECT_THAT(e, HasSubstr("line 1"));
  EXPECT_THAT(e, Not(HasSubstr("oops")));
  EXPECT_THAT(e, Not(HasSubstr("secret_word")));
  EXPECT_THAT(errorOf("{\"duration_s\": 1e400}"), HasSubstr("scenarios/x.json: invalid JSON"));
}

TEST(ScenarioBadInput, MissingFileIsNamed) {
  try {
    scenario::loadScenario("/nonexistent/s.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/s.json: cannot open"));
  }
}

TEST(ScenarioOverrides, SetValuesOfEveryType) {
  const std::string text = readText(test::sourcePath("scenarios/paper-right-arm-fault.json"));
  const scenario::Scenario s =
      parse(text, {"duration_s=5", "turbine.model=engine", "faults[0].t_s=3", "faults.0.jet=3",
                   "controller.K_P=[1,2,3]", "world.ground=true", "seed=42", "sensor_noise.rpm=25"});
  EXPECT_DOUBLE_EQ(s.duration_s, 5.0);
  EXPECT_EQ(s.plant.turbine.model, sim::TurbineModel::Engine);
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_DOUBLE_EQ(s.faults[0].t, 3.0);
  EXPECT_EQ(s.faults[0].jet, 3);
  EXPECT_DOUBLE_EQ(s.controller.tasks.K_P.y(), 2.0);
  EXPECT_TRUE(s.plant.world.ground);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_DOUBLE_EQ(s.plant.rpm.noise_std_rpm, 25.0);
}

TEST(ScenarioOverrides, BadPathsAndValuesAreReported) {
  const std::string text = readText(test::sourcePath("scenarios/paper-right-arm-fault.json"));
  EXPECT_THAT(errorOf(text, {"duration_s"}), HasSubstr("--set duration_s: expected path.to.key=value"));
  EXPECT_THAT(errorOf(text, {"faults[4].t_s=1"}), HasSubstr("index 4 out of range"));
  EXPECT_THAT(errorOf(text, {"controller.no_such_gain=1"}),
              HasSubstr("scenarios/x.json: controller.no_such_gain: unknown key"));
  EXPECT_THAT(errorOf(text, {"controller.no_such_gain=1"}), HasSubstr("(set by --set controller.no_such_gain)"));
  EXPECT_THAT(errorOf(text, {"duration_s=abc"}), HasSubstr("scenarios/x.json: duration_s: expected a number"));
  EXPECT_THAT(errorOf(text, {"faults[0].kind=boom"}), HasSubstr("faults[0].kind: unknown fault kind \"boom\""));
  EXPECT_THAT(errorOf(text, {"duration_s.x=1"}), HasSubstr("'duration_s' is not an object"));
}

// Inputs that broke the contract of tests/fuzz/fuzz_scenario.cpp (kept in tests/fuzz/corpus/fuzz_scenario/).

TEST(ScenarioFuzzFindings, AFileNameTooLongForTheSystemIsNotFound) {
  const std::string long_name(300, 'a');  // over NAME_MAX: stat() fails with ENAMETOOLONG
  const std::string text = withTopLevel("");
  EXPECT_THAT(errorOf(text, {"robot.urdf=" + long_name + ".urdf"}), HasSubstr("robot.urdf: file not found"));
  EXPECT_THAT(errorOf(text, {"robot.jets=/" + long_name}), HasSubstr("robot.jets: file not found"));
  EXPECT_THAT(errorOf(text, {"initial_state.posture=scenarios/" + long_name + "/posture.json"}),
              HasSubstr("initial_state.posture: file not found"));
}

TEST(ScenarioFuzzFindings, AnOverrideValueThatIsNotUtf8IsReported) {
  // not JSON, so taken as a string; the message quotes it
  const std::string text = withTopLevel("");
  EXPECT_THAT(errorOf(text, {"faults=fr\331action"}), HasSubstr("faults: expected an array, got \"fr\xef\xbf\xbd"));
  EXPECT_THAT(errorOf(text, {"duration_s=\xff"}), HasSubstr("duration_s: expected a number, got \"\xef\xbf\xbd\""));
}

TEST(ScenarioFuzzFindings, DeeplyNestedValuesAreRejectedBeforeTheyArePrinted) {
  // the message quoting a value that nests 30000 arrays overflowed the stack
  const std::string deep = std::string(30000, '[') + std::string(30000, ']');
  EXPECT_THAT(errorOf(R"({"duration_s": )" + deep + "}"),
              HasSubstr("scenarios/x.json: arrays and objects nest deeper"));
  EXPECT_THAT(errorOf(withTopLevel(""), {"faults=" + deep}), HasSubstr("--set faults=[[[["));
  EXPECT_THAT(errorOf(withTopLevel(""), {"faults=" + deep}), HasSubstr("the value nests deeper than 64 levels"));
}

TEST(ScenarioFuzzFindings, ANumberNoDoubleHoldsIsReported) {
  // nlohmann::json reports it as out_of_range, not as a parse error
  EXPECT_THAT(errorOf(R"({"duration_s": 55555555e11111111111111111111111111111})"),
              HasSubstr("scenarios/x.json: invalid JSON"));
  EXPECT_THAT(errorOf(withTopLevel(""), {"duration_s=1e999"}), HasSubstr("duration_s: expected a number"));
}
