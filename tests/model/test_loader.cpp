// Loading and lumping: structure, masses, frames, jets and the controlled-joint order.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "jetsim/model/loader.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

const char* kTinyUrdf = R"(<robot name="tiny">
  <link name="base"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.2 0 0" rpy="0 0 1.5707963267948966"/><mass value="1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/></inertial></link>
  <link name="tool"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/>
    <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial></link>
  <link name="nozzle"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0.1 0.2" rpy="0 0 0"/><axis xyz="0 0 2"/><limit lower="-1" upper="1" effort="10" velocity="2"/>
    <dynamics damping="0.5" friction="0.1"/></joint>
  <joint name="wrist" type="revolute"><parent link="arm"/><child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
  <joint name="nozzle_mount" type="fixed"><parent link="tool"/><child link="nozzle"/>
    <origin xyz="0 0 -0.05" rpy="3.141592653589793 0 0"/></joint>
</robot>)";

TEST(Loader, LumpsUncontrolledJointsWithParallelAxisTheorem) {
  model::ControlledJoints c;
  c.joints = {"shoulder"};
  c.fixed_positions["wrist"] = 0.0;
  const model::RobotModel m = model::buildRobotModel(kTinyUrdf, "tiny.urdf", c, {});
  ASSERT_EQ(m.bodies.size(), 2u);
  EXPECT_EQ(m.dofs(), 1);
  EXPECT_NEAR(m.totalMass(), 3.5, 1e-15);
  const model::Body& arm = m.bodies[1];
  EXPECT_EQ(arm.name, "arm");
  EXPECT_LT((arm.axis - Vec3::UnitZ()).norm(), 1e-15);  // normalized
  // arm (1 kg at x=0.2) + tool (0.5 kg at x=0.4): CoM at x = (0.2 + 0.2)/1.5
  EXPECT_NEAR(arm.inertia.com.x(), 0.4 / 1.5, 1e-15);
  // Izz about the lumped CoM: own inertias (the arm's is rotated 90° about z: izz unchanged)
  const double d1 = 0.2 - 0.4 / 1.5, d2 = 0.4 - 0.4 / 1.5;
  EXPECT_NEAR(arm.inertia.I_com(2, 2), 0.003 + 0.0005 + 1.0 * d1 * d1 + 0.5 * d2 * d2, 1e-15);
  // rotated inertial frame: ixx of the arm link appears on the y axis of the body
  EXPECT_NEAR(arm.inertia.I_com(0, 0), 0.002 + 0.0005, 1e-15);
  EXPECT_NEAR(arm.inertia.I_com(1, 1), 0.001 + 0.0005 + 1.0 * d1 * d1 + 0.5 * d2 * d2, 1e-15);
  const int nozzle = m.requireFrame("nozzle");
  EXPECT_EQ(m.frames[nozzle].body, 1);
  EXPECT_LT((m.frames[nozzle].X_BF.p - Vec3(0.4, 0, -0.05)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(m.joints[0].damping, 0.5);
  EXPECT_DOUBLE_EQ(m.joints[0].upper, 1.0);
}

TEST(Loader, UncontrolledJointHeldAtGivenPosition) {
  model::ControlledJoints c;
  c.joints = {"shoulder"};
  c.fixed_positions["wrist"] = M_PI / 2;  // tool rotates about y; its CoM is on the axis → only frames move
  const model::RobotModel m = model::buildRobotModel(kTinyUrdf, "tiny.urdf", c, {});
  const model::Frame& f = m.frames[m.requireFrame("nozzle")];
  // nozzle at (0,0,-0.05) in tool, tool rotated +90° about y: z → x  ⇒ (-0.05, 0, 0) + (0.4, 0, 0)
  EXPECT_LT((f.X_BF.p - Vec3(0.35, 0, 0)).norm(), 1e-12);
}

TEST(Loader, DefaultControlsEveryMovingJoint) {
  const model::RobotModel m = model::buildRobotModel(kTinyUrdf, "tiny.urdf", {}, {});
  EXPECT_EQ(m.dofs(), 2);
  EXPECT_EQ(m.bodies.size(), 3u);
  EXPECT_EQ(m.bodies[0].name, "base");
}

TEST(Loader, BaseLinkBelowUrdfRootThroughFixedJoint) {
  // The real robot's URDF root is base_link (massless), fixed to root_link. Re-rooting at root_link works.
  if (!test::realRobot()) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1 not present";
  const model::RobotModel& m = *test::realRobot();
  EXPECT_EQ(m.bodies[0].name, "root_link");
  EXPECT_EQ(m.frames[m.requireFrame("base_link")].body, 0);
  EXPECT_EQ(m.frames.size(), 97u);
}

TEST(Loader, DefaultRobotHasTheControllerLayout) {
  const model::RobotModel& m = test::defaultRobot();
  const std::vector<std::string> order = {
      "torso_pitch", "torso_roll",       "torso_yaw",       "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw",
      "l_elbow",     "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw",   "r_elbow",         "l_hip_pitch",
      "l_hip_roll",  "l_hip_yaw",        "l_knee",          "l_ankle_pitch",    "l_ankle_roll",    "r_hip_pitch",
      "r_hip_roll",  "r_hip_yaw",        "r_knee",          "r_ankle_pitch",    "r_ankle_roll"};
  ASSERT_EQ(m.dofs(), 23);
  for (int i = 0; i < 23; ++i) EXPECT_EQ(m.joints[i].name, order[i]);
  EXPECT_EQ(m.bodies.size(), 24u);
  EXPECT_NEAR(m.totalMass(), 44.72626, 1e-9);
  // model-notes §10.1: chest body 16.99403 kg, elbow bodies 2.55897 kg
  EXPECT_NEAR(m.bodies[*m.bodyIndex("chest")].inertia.mass, 16.99403, 1e-5);
  EXPECT_NEAR(m.bodies[*m.bodyIndex("l_elbow_1")].inertia.mass, 2.55897, 1e-5);
  const std::vector<std::string> jets = {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine",
                                         "chest_r_jet_turbine"};
  ASSERT_EQ(m.jets.size(), 4u);
  const double tmax[4] = {160, 160, 220, 220};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(m.frames[m.jets[k].frame].name, jets[k]);
    EXPECT_EQ(m.jets[k].max_thrust_N, tmax[k]);
    EXPECT_EQ(m.jets[k].engine, k < 2 ? model::EngineClass::Arm : model::EngineClass::Back);
    EXPECT_LT((m.jets[k].axis_F + Vec3::UnitZ()).norm(), 1e-15);
  }
  // simple geometry everywhere, collision boxes on the feet
  for (const model::Body& b : m.bodies) {
    EXPECT_FALSE(b.visuals.empty()) << b.name;
    for (const model::Geometry& g : b.visuals) EXPECT_NE(g.type, model::Geometry::Type::Mesh) << b.name;
  }
  EXPECT_FALSE(m.bodies[*m.bodyIndex("l_ankle_2")].collisions.empty());
  EXPECT_FALSE(m.bodies[*m.bodyIndex("r_ankle_2")].collisions.empty());
  for (const model::Body& b : m.bodies) {
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(b.inertia.I_com);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << b.name;
  }
}

}  // namespace
