// Bad URDFs, jets files and controlled-joint lists give an InputError naming the file, element and problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "jetsim/common/error.hpp"
#include "jetsim/model/loader.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

std::string link(const std::string& name, const std::string& mass = "1",
                 const std::string& inertia = "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"") {
  return "<link name=\"" + name + "\"><inertial><mass value=\"" + mass + "\"/><inertia " + inertia +
         "/></inertial></link>";
}
std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type = "revolute") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
}
std::string robot(const std::string& body) {
  return "<robot name=\"r\">" + body + "</robot>";
}

/// Runs f and returns the InputError message; fails the test if nothing (or something else) is thrown.
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception";
  return {};
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "jetsim_bad_input";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

using ::testing::HasSubstr;
using ::testing::Not;

TEST(BadInput, NegativeMass) {
  const std::string msg = errorOf(
      [] { model::buildRobotModel(robot(link("a") + link("b", "-2") + joint("j", "a", "b")), "neg.urdf", {}, {}); });
  EXPECT_THAT(msg, HasSubstr("neg.urdf"));
  EXPECT_THAT(msg, HasSubstr("link 'b'"));
  EXPECT_THAT(msg, HasSubstr("negative mass"));
}

TEST(BadInput, NonPositiveDefiniteInertia) {
  const std::string msg = errorOf([] {
    model::buildRobotModel(
        robot(link("a") + link("b", "1", "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"-0.01\" iyz=\"0\" izz=\"0.01\"") +
              joint("j", "a", "b")),
        "npd.urdf", {}, {});
  });
  EXPECT_THAT(msg, HasSubstr("npd.urdf"));
  EXPECT_THAT(msg, HasSubstr("link 'b'"));
  EXPECT_THAT(msg, HasSubstr("not positive-definite"));
}

TEST(BadInput, JointToMissingLink) {
  const std::string msg =
      errorOf([] { model::buildRobotModel(robot(link("a") + joint("j", "a", "ghost")), "missing.urdf", {}, {}); });
  EXPECT_THAT(msg, HasSubstr("missing.urdf"));
  EXPECT_THAT(msg, HasSubstr("ghost"));
}

TEST(BadInput, CycleHasNoRoot) {
  const std::string msg = errorOf([] {
    model::buildRobotModel(robot(link("a") + link("b") + joint("j1", "a", "b") + joint("j2", "b", "a")), "cycle.urdf",
                           {}, {});
  });
  EXPECT_THAT(msg, HasSubstr("cycle.urdf"));
  EXPECT_THAT(msg, HasSubstr("cycle"));
}

TEST(BadInput, MalformedXml) {
  const std::string msg =
      errorOf([] { model::buildRobotModel("<robot name=\"r\"><link name=", "broken.urdf", {}, {}); });
  EXPECT_THAT(msg, HasSubstr("broken.urdf"));
  EXPECT_THAT(msg, HasSubstr("not a valid URDF"));
}

TEST(BadInput, UnknownControlledJoint) {
  model::ControlledJoints c;
  c.where = "joints.json";
  c.joints = {"j", "elbow"};
  const std::string msg =
      errorOf([&] { model::buildRobotModel(robot(link("a") + link("b") + joint("j", "a", "b")), "ok.urdf", c, {}); });
  EXPECT_THAT(msg, HasSubstr("joints.json"));
  EXPECT_THAT(msg, HasSubstr("unknown joint 'elbow'"));
}

TEST(BadInput, ControlledJointThatIsFixed) {
  model::ControlledJoints c;
  c.where = "joints.json";
  c.joints = {"j"};
  const std::string msg = errorOf(
      [&] { model::buildRobotModel(robot(link("a") + link("b") + joint("j", "a", "b", "fixed")), "ok.urdf", c, {}); });
  EXPECT_THAT(msg, HasSubstr("'j' is not revolute"));
}

TEST(BadInput, UnknownBaseLink) {
  model::ControlledJoints c;
  c.where = "joints.json";
  c.base_link = "pelvis";
  const std::string msg =
      errorOf([&] { model::buildRobotModel(robot(link("a") + link("b") + joint("j", "a", "b")), "ok.urdf", c, {}); });
  EXPECT_THAT(msg, HasSubstr("base link 'pelvis'"));
}

TEST(BadInput, JetOnMissingFrame) {
  model::JetSpec s;
  s.frame = "no_such_frame";
  s.max_thrust_N = 100;
  s.where = "jets.json: jets[0]";
  const std::string msg =
      errorOf([&] { model::buildRobotModel(robot(link("a") + link("b") + joint("j", "a", "b")), "ok.urdf", {}, {s}); });
  EXPECT_THAT(msg, HasSubstr("jets.json: jets[0]"));
  EXPECT_THAT(msg, HasSubstr("'no_such_frame'"));
}

TEST(BadInput, JetsFileErrors) {
  EXPECT_THAT(errorOf([] { model::readJets(writeTemp("j1.json", "{\"jets\": [ {\"frame\": 3} ]}")); }),
              HasSubstr("jets[0]: 'frame' must be a string"));
  EXPECT_THAT(errorOf([] { model::readJets(writeTemp("j2.json", "{\"jets\": [ {\"frame\": \"f\"} ]}")); }),
              HasSubstr("missing 'max_thrust_n'"));
  EXPECT_THAT(
      errorOf([] {
        model::readJets(writeTemp("j3.json", R"({"jets": [{"frame": "f", "max_thrust_n": 1, "engine": "rocket"}]})"));
      }),
      HasSubstr("'engine' must be \"arm\" or \"back\""));
  EXPECT_THAT(
      errorOf([] {
        model::readJets(writeTemp("j4.json", R"({"jets": [{"frame": "f", "max_thrust_n": 1, "axis": [0, 0]}]})"));
      }),
      HasSubstr("'axis' must be an array of 3 numbers"));
  EXPECT_THAT(errorOf([] { model::readJets(writeTemp("j5.json", "{\"jets\": [ ")); }), HasSubstr("invalid JSON"));
  EXPECT_THAT(errorOf([] { model::readJets("/nonexistent/jets.json"); }),
              HasSubstr("/nonexistent/jets.json: cannot open"));
}

TEST(BadInput, ControlledJointsFileErrors) {
  EXPECT_THAT(errorOf([] { model::readControlledJoints(writeTemp("c1.json", R"({"joints": [1]})")); }),
              HasSubstr("joints[0] must be a string"));
  EXPECT_THAT(errorOf([] { model::readControlledJoints(writeTemp("c2.json", R"({"jionts": []})")); }),
              HasSubstr("unknown key 'jionts'"));
}

TEST(BadInput, MissingUrdfFile) {
  EXPECT_THAT(errorOf([] { model::loadRobotModel("/nonexistent/robot.urdf"); }),
              HasSubstr("/nonexistent/robot.urdf: cannot open URDF file"));
}

TEST(BadInput, PostureWithUnknownJoint) {
  const std::string p = writeTemp("p.json", R"({"joint_positions_deg": {"tail": 3}})");
  EXPECT_THAT(errorOf([&] { model::readPosture(p, test::defaultRobot()); }),
              HasSubstr("'tail' is not a controlled joint"));
}

// Inputs that broke the contract of the fuzz target tests/fuzz/fuzz_model.cpp (kept in tests/fuzz/corpus/fuzz_model/).

TEST(BadInputFuzzFindings, ANumberNoDoubleHoldsIsInvalidJson) {
  // nlohmann::json reports it as out_of_range, not as a parse error
  const std::string big = R"({"jets": [{"frame": "a", "max_thrust_n": 1e999}]})";
  EXPECT_THAT(errorOf([&] { model::readJets(writeTemp("big1.json", big)); }), HasSubstr("invalid JSON in jets file"));
  EXPECT_THAT(errorOf([&] { model::readControlledJoints(writeTemp("big2.json", big)); }),
              HasSubstr("invalid JSON in controlled-joints file"));
  const std::string p = writeTemp("big3.json", R"({"joint_positions_rad": {"torso_pitch": -1e999}})");
  EXPECT_THAT(errorOf([&] { model::readPosture(p, test::defaultRobot()); }), HasSubstr("invalid JSON in posture file"));
}

TEST(BadInputFuzzFindings, JointCyclesAreRejectedBeforeUrdfdomLinksThem) {
  // urdfdom leaked the links of a cycle (its children are shared_ptrs); a joint may not be its link's own parent
  EXPECT_THAT(
      errorOf([] {
        model::buildRobotModel(
            R"(<robot name=""> <link name="l_hip_2"></link><joint name="" type="fixed"><parent link="l_hip_2"/>)"
            R"(<child link="l_hip_2"/></joint></robot>)",
            "self.urdf", {}, {});
      }),
      HasSubstr("self.urdf: not a valid URDF: the joints form a cycle (l_hip_2 → l_hip_2)"));
  EXPECT_THAT(errorOf([] {
                model::buildRobotModel(robot(link("r") + link("a") + link("b") + link("c") + joint("j0", "r", "a") +
                                             joint("j1", "a", "b") + joint("j2", "b", "c") + joint("j3", "c", "a")),
                                       "loop.urdf", {}, {});
              }),
              HasSubstr("the joints form a cycle (a → b → c → a)"));
  // two parents of one link are no cycle: urdfdom's own message stands
  EXPECT_THAT(errorOf([] {
                model::buildRobotModel(
                    robot(link("a") + link("b") + link("c") + joint("j1", "a", "c") + joint("j2", "b", "c")),
                    "two.urdf", {}, {});
              }),
              Not(HasSubstr("the joints form a cycle (")));
}

}  // namespace
