// The shared channel set (telemetry/channels.hpp): specs and schemas, the encoders' messages checked against
// their own advertised schemas and against the frame and the poses they came from, bad input, no allocation in
// steady state; and the link poses (session/link_poses.hpp) against a kinematic chain composed here.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <regex>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/session/link_poses.hpp"
#include "jetsim/telemetry/channels.hpp"
#include "test_support.hpp"

using namespace jetsim;
using namespace jetsim::telemetry;
using nlohmann::json;

namespace {

/// The JSON-schema subset the channels use (type, properties, required, items, minimum, maximum), checked
/// here so that a message and its advertised schema cannot drift apart. Returns "" or where it fails.
std::string validate(const json& v, const json& schema, const std::string& at = "$") {
  if (schema.contains("type")) {
    auto is = [&](const std::string& t) {
      if (t == "object") return v.is_object();
      if (t == "array") return v.is_array();
      if (t == "string") return v.is_string();
      if (t == "integer") return v.is_number_integer();
      if (t == "number") return v.is_number();
      if (t == "boolean") return v.is_boolean();
      if (t == "null") return v.is_null();
      return false;
    };
    const json& t = schema["type"];
    bool match = false;
    if (t.is_array()) {
      for (const json& one : t) match = match || is(one.get<std::string>());
    } else {
      match = is(t.get<std::string>());
    }
    if (!match) return at + ": not " + t.dump();
  }
  if (v.is_number() && schema.contains("minimum") && v.get<double>() < schema["minimum"].get<double>())
    return at + ": below minimum";
  if (v.is_number() && schema.contains("maximum") && v.get<double>() > schema["maximum"].get<double>())
    return at + ": above maximum";
  if (v.is_object()) {
    if (schema.contains("required"))
      for (const json& key : schema["required"])
        if (!v.contains(key.get<std::string>())) return at + ": missing " + key.get<std::string>();
    if (schema.contains("properties"))
      for (const auto& [key, sub] : schema["properties"].items())
        if (v.contains(key))
          if (auto e = validate(v[key], sub, at + "." + key); !e.empty()) return e;
  }
  if (v.is_array() && schema.contains("items"))
    for (std::size_t i = 0; i < v.size(); ++i)
      if (auto e = validate(v[i], schema["items"], at + "[" + std::to_string(i) + "]"); !e.empty()) return e;
  return "";
}

bool containsRef(const json& j) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items())
      if (k == "$ref" || containsRef(v)) return true;
  }
  if (j.is_array())
    for (const json& v : j)
      if (containsRef(v)) return true;
  return false;
}

json schemaOf(Channel c) {
  return json::parse(channelSpecs()[static_cast<std::size_t>(c)].schema);
}

/// A frame of the default robot with distinct values, in flight, tilted, joints bent.
TelemetryFrame sampleFrame(const model::RobotModel& m) {
  TelemetryFrame f;
  const auto K = static_cast<Eigen::Index>(m.jets.size());
  f.t = 3.25;
  f.thrust_N = Eigen::VectorXd::LinSpaced(K, 50.0, 120.0);
  f.thrust_true_N = f.thrust_N;
  f.thrust_rate_cmd_Nps = Eigen::VectorXd::Constant(K, -1.5);
  f.rpm_meas = Eigen::VectorXd::Constant(K, 80000.0);
  f.rpm_ref = Eigen::VectorXd::Constant(K, 80100.0);
  f.window_mean_rpm = Eigen::VectorXd::Constant(K, 12.0);
  f.status = Eigen::VectorXi::Zero(K);
  f.status[1] = 2;
  f.capacity = Eigen::VectorXd::Ones(K);
  f.linear_momentum_error = 0.5;
  f.angular_momentum_error = std::numeric_limits<double>::quiet_NaN();
  f.com = Vec3(0.1, -0.2, 1.3);
  f.com_ref = Vec3(0.0, 0.0, 1.3);
  f.rpy = Vec3(0.1, -0.2, 0.3);
  f.rpy_ref = Vec3::Zero();
  f.base_position = Vec3(0.4, 0.5, 1.6);
  f.joint_positions = Eigen::VectorXd::LinSpaced(m.dofs(), -0.3, 0.4);
  f.joint_references = Eigen::VectorXd::Zero(m.dofs());
  f.attitude_error_rad = 0.01;
  return f;
}

}  // namespace

TEST(Channels, SpecsAreTheFourChannelsWithSelfContainedObjectSchemas) {
  const auto& specs = channelSpecs();
  ASSERT_EQ(specs.size(), 4u);
  EXPECT_EQ(specs[0].topic, "/telemetry");
  EXPECT_EQ(specs[1].topic, "/events");
  EXPECT_EQ(specs[2].topic, "/tf");
  EXPECT_EQ(specs[2].schema_name, "foxglove.FrameTransforms");
  EXPECT_EQ(specs[3].topic, "/scene");
  EXPECT_EQ(specs[3].schema_name, "foxglove.SceneUpdate");
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(specs[i].channel), i);
    EXPECT_EQ(specs[i].encoding, "json");
    EXPECT_EQ(specs[i].schema_encoding, "jsonschema");
    const json schema = json::parse(specs[i].schema);
    EXPECT_EQ(schema["type"], "object") << specs[i].topic;
    EXPECT_FALSE(containsRef(schema)) << specs[i].topic;
    EXPECT_EQ(findChannel(specs[i].topic), &specs[i]);
  }
  EXPECT_EQ(findChannel("/nope"), nullptr);
}

TEST(Channels, SimTimeInNanoseconds) {
  EXPECT_EQ(simTimeNs(0.0), 0u);
  EXPECT_EQ(simTimeNs(-1.0), 0u);
  EXPECT_EQ(simTimeNs(std::numeric_limits<double>::quiet_NaN()), 0u);
  EXPECT_EQ(simTimeNs(1.5), 1500000000u);
  EXPECT_EQ(simTimeNs(0.01), 10000000u);
}

TEST(Channels, TelemetryCarriesTheFrameAndMatchesItsSchema) {
  const model::RobotModel& m = test::defaultRobot();
  const ChannelEncoder enc(m, {7, "a \"quoted\" name"});
  const TelemetryFrame f = sampleFrame(m);
  std::string out;
  enc.telemetry(f, out);
  const json j = json::parse(out);
  EXPECT_EQ(validate(j, schemaOf(Channel::Telemetry)), "");
  EXPECT_DOUBLE_EQ(j["t_s"].get<double>(), 3.25);
  EXPECT_EQ(j["run_id"], 7);
  EXPECT_EQ(j["scenario"], "a \"quoted\" name");
  ASSERT_EQ(j["jets"].size(), m.jets.size());
  EXPECT_EQ(j["jets"][0]["name"], m.jets[0].name);
  EXPECT_NEAR(j["jets"][0]["thrust_N"].get<double>(), 50.0, 1e-9);
  EXPECT_EQ(j["jets"][1]["status"], 2);
  EXPECT_EQ(j["jets"][1]["status_name"], "off");
  EXPECT_NEAR(j["jets"][2]["rpm_ref"].get<double>(), 80100.0, 1e-9);
  EXPECT_NEAR(j["jets"][3]["capacity"].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(j["momentum_error"]["angular"].is_null());  // NaN → null, still valid JSON
  EXPECT_NEAR(j["momentum_error"]["linear"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["rpy_deg"]["z"].get<double>(), 0.3 * 180.0 / M_PI, 1e-5);
  EXPECT_NEAR(j["com_ref_m"]["z"].get<double>(), 1.3, 1e-12);
  EXPECT_NEAR(j["errors"]["attitude_deg"].get<double>(), 0.01 * 180.0 / M_PI, 1e-5);
}

TEST(Channels, TelemetryOfAnEmptyFrameIsValid) {
  const model::RobotModel& m = test::defaultRobot();
  const ChannelEncoder enc(m, {1, "hover"});
  std::string out;
  enc.telemetry(TelemetryFrame{}, out);  // vectors the session has not filled read as null
  const json j = json::parse(out);
  EXPECT_EQ(validate(j, schemaOf(Channel::Telemetry)), "");
  EXPECT_TRUE(j["jets"][0]["thrust_N"].is_null());
}

TEST(Channels, FrameTransformsFollowTheUrdfTreeAndComposeToThePoses) {
  const model::RobotModel& m = test::defaultRobot();
  const ChannelEncoder enc(m, {1, "hover"});
  session::LinkPoses poses(m);
  const TelemetryFrame f = sampleFrame(m);
  const std::span<const SE3> X = poses.compute(f);
  std::string out;
  enc.frameTransforms(f.t, X, out);
  const json j = json::parse(out);
  EXPECT_EQ(validate(j, schemaOf(Channel::Tf)), "");
  ASSERT_EQ(j["transforms"].size(), m.frames.size());
  // The URDF's own parent of every link, read from the file here rather than from the model's Frame::parent.
  std::map<std::string, std::string> urdf_parent;
  {
    std::ifstream in(m.source);
    ASSERT_TRUE(in) << m.source;
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::regex joint(R"re(<joint[^>]*>[\s\S]*?</joint>)re"), parent(R"re(<parent\s+link="([^"]+)")re"),
        child(R"re(<child\s+link="([^"]+)")re");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), joint); it != std::sregex_iterator(); ++it) {
      const std::string body = it->str();
      std::smatch p, c;
      ASSERT_TRUE(std::regex_search(body, p, parent) && std::regex_search(body, c, child)) << body;
      urdf_parent[c[1]] = p[1];
    }
  }
  std::map<std::string, SE3> X_parent_child;
  std::map<std::string, std::string> parent_of;
  int from_world = 0;
  for (const json& t : j["transforms"]) {
    EXPECT_EQ(t["timestamp"]["sec"], 3);
    EXPECT_EQ(t["timestamp"]["nsec"], 250000000);
    const Eigen::Quaterniond q(t["rotation"]["w"].get<double>(), t["rotation"]["x"].get<double>(),
                               t["rotation"]["y"].get<double>(), t["rotation"]["z"].get<double>());
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    const std::string child = t["child_frame_id"], parent = t["parent_frame_id"];
    SE3 T;
    T.R = q.toRotationMatrix();
    T.p = Vec3(t["translation"]["x"].get<double>(), t["translation"]["y"].get<double>(),
               t["translation"]["z"].get<double>());
    X_parent_child[child] = T;
    parent_of[child] = parent;
    if (parent == "world") {
      ++from_world;
      EXPECT_FALSE(urdf_parent.count(child)) << child << " is not the URDF root";
    } else {
      EXPECT_EQ(parent, urdf_parent[child]) << child;
    }
  }
  EXPECT_EQ(from_world, 1);
  for (std::size_t i = 0; i < m.frames.size(); ++i) {  // world → link along the chain gives the link's pose
    SE3 X_WL = SE3::Identity();
    int depth = 0;
    for (std::string link = m.frames[i].name; link != "world" && depth < 100; link = parent_of.at(link), ++depth)
      X_WL = X_parent_child.at(link) * X_WL;
    EXPECT_LT((X_WL.R - X[i].R).norm(), 1e-9) << m.frames[i].name;
    EXPECT_LT((X_WL.p - X[i].p).norm(), 2e-6 * depth) << m.frames[i].name;  // six decimals per link
  }
}

TEST(Channels, SceneHasTheVisualsAndOnePlumePerJetColouredByStatus) {
  const model::RobotModel& m = test::defaultRobot();
  const ChannelEncoder enc(m, {1, "hover"});
  session::LinkPoses poses(m);
  TelemetryFrame f = sampleFrame(m);
  const std::span<const SE3> X = poses.compute(f);
  std::string out;
  enc.sceneUpdate(f, X, out);
  const json j = json::parse(out);
  EXPECT_EQ(validate(j, schemaOf(Channel::Scene)), "");
  ASSERT_EQ(j["entities"].size(), 2u);
  const json& robot = j["entities"][0];
  const json& plumes = j["entities"][1];
  EXPECT_EQ(robot["frame_id"], "world");
  std::size_t boxes = 0, cylinders = 0, spheres = 0;
  for (const model::Body& b : m.bodies)
    for (const model::Geometry& g : b.visuals) {
      boxes += g.type == model::Geometry::Type::Box;
      cylinders += g.type == model::Geometry::Type::Cylinder;
      spheres += g.type == model::Geometry::Type::Sphere;
    }
  EXPECT_GT(boxes + cylinders + spheres, 0u);
  EXPECT_EQ(robot["cubes"].size(), boxes);
  EXPECT_EQ(robot["cylinders"].size(), cylinders);
  EXPECT_EQ(robot["spheres"].size(), spheres);
  ASSERT_EQ(plumes["arrows"].size(), m.jets.size());
  // the arrow starts at the jet and points along the exhaust, against the thrust axis
  for (std::size_t k = 0; k < m.jets.size(); ++k) {
    const json& a = plumes["arrows"][k];
    const json& o = a["pose"]["orientation"];
    const Eigen::Quaterniond q(o["w"].get<double>(), o["x"].get<double>(), o["y"].get<double>(), o["z"].get<double>());
    const SE3& X_WJ = X[static_cast<std::size_t>(m.jets[k].frame)];
    const Vec3 exhaust = -(X_WJ.R * m.jets[k].axis_F).normalized();
    EXPECT_LT((q * Vec3::UnitX() - exhaust).norm(), 1e-9);
    EXPECT_NEAR(a["pose"]["position"]["x"].get<double>(), X_WJ.p.x(), 1e-6);
  }
  EXPECT_NE(plumes["arrows"][0]["color"], plumes["arrows"][1]["color"]);  // healthy vs off
  f.status[0] = 2;
  enc.sceneUpdate(f, X, out);
  EXPECT_EQ(json::parse(out)["entities"][1]["arrows"][0]["color"], plumes["arrows"][1]["color"]);
}

TEST(Channels, WrongPoseCountIsAnInputErrorNamingTheChannel) {
  const model::RobotModel& m = test::defaultRobot();
  const ChannelEncoder enc(m, {1, "hover"});
  std::vector<SE3> few(3);
  std::string out;
  try {
    enc.frameTransforms(0.0, few, out);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3 link poses"), std::string::npos) << e.what();
  }
  EXPECT_THROW(enc.sceneUpdate(TelemetryFrame{}, few, out), InputError);
}

TEST(Channels, EventsAreCopiedWhenTheyAreObjects) {
  std::string out;
  EXPECT_TRUE(ChannelEncoder::event(R"( {"kind": "detector_status", "t_s": 1.5, "jet": 1} )", out));
  EXPECT_EQ(json::parse(out)["kind"], "detector_status");
  EXPECT_EQ(validate(json::parse(out), schemaOf(Channel::Events)), "");
  EXPECT_FALSE(ChannelEncoder::event("[1, 2]", out));
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(ChannelEncoder::event("{\"kind\": ", out));
  EXPECT_FALSE(ChannelEncoder::event("{} {}", out));
  EXPECT_FALSE(ChannelEncoder::event("", out));
}

TEST(Channels, EncodersAndPosesAllocateNothingInSteadyState) {
  const model::RobotModel& m = test::defaultRobot();
  const ChannelEncoder enc(m, {1, "hover"});
  session::LinkPoses poses(m);
  TelemetryFrame f = sampleFrame(m);
  std::string telemetry, tf, scene;
  telemetry.reserve(1 << 14);
  tf.reserve(1 << 15);
  scene.reserve(1 << 15);
  enc.telemetry(f, telemetry);
  enc.frameTransforms(f.t, poses.compute(f), tf);
  enc.sceneUpdate(f, poses.compute(f), scene);
  const long before = test::heapAllocations();
  std::size_t sink = 0;
  for (int i = 0; i < 20; ++i) {
    f.t += 0.01;
    f.joint_positions.array() += 0.01;
    const std::span<const SE3> X = poses.compute(f);
    enc.telemetry(f, telemetry);
    enc.frameTransforms(f.t, X, tf);
    enc.sceneUpdate(f, X, scene);
    sink += telemetry.size() + tf.size() + scene.size();
  }
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_GT(sink, 0u);
}

TEST(LinkPoses, MatchAKinematicChainComposedFromTheModel) {
  const model::RobotModel& m = test::defaultRobot();
  session::LinkPoses poses(m);
  const TelemetryFrame f = sampleFrame(m);
  const std::span<const SE3> X = poses.compute(f);
  ASSERT_EQ(X.size(), m.frames.size());
  // bodies: X_WB = X_WP · X_PB0 · Rot(axis, s_joint), the base at the frame's position and rpy
  std::vector<SE3> X_WB(m.bodies.size());
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    const model::Body& body = m.bodies[b];
    if (body.parent < 0) {
      X_WB[b] = SE3{rotationFromRpy(f.rpy), f.base_position};
      continue;
    }
    const double s = f.joint_positions[body.joint];
    const SE3 joint{Eigen::AngleAxisd(s, body.axis.normalized()).toRotationMatrix(), Vec3::Zero()};
    X_WB[b] = X_WB[static_cast<std::size_t>(body.parent)] * body.X_PB0 * joint;
  }
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    const SE3 expected = X_WB[static_cast<std::size_t>(m.frames[i].body)] * m.frames[i].X_BF;
    EXPECT_LT((X[i].p - expected.p).norm(), 1e-9) << m.frames[i].name;
    EXPECT_LT((X[i].R - expected.R).norm(), 1e-9) << m.frames[i].name;
  }
}

TEST(LinkPoses, AFrameWithoutJointPositionsReadsThemAsZero) {
  const model::RobotModel& m = test::defaultRobot();
  session::LinkPoses poses(m);
  TelemetryFrame f;
  f.base_position = Vec3(0, 0, 1);
  const std::span<const SE3> X = poses.compute(f);
  ASSERT_EQ(X.size(), m.frames.size());
  for (const SE3& x : X) EXPECT_TRUE(x.p.allFinite());
}
