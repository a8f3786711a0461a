// Scene builder without GL: body poses are the forward kinematics, plume lengths follow the thrust and
// point along the exhaust, colours follow the detector status, the injected truth is outlined; cameras,
// sizes, meshes and the missing-mesh fallback.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/loader.hpp"
#include "jetsim/render/camera.hpp"
#include "jetsim/render/mesh.hpp"
#include "jetsim/render/scene.hpp"
#include "jetsim/render/video.hpp"
#include "render_test_support.hpp"

namespace jetsim::render {
namespace {

using test::defaultRobot;
using test::hoverFrame;

/// Shapes of the robot's own visuals (not plumes or markers).
std::vector<const Shape*> bodyShapes(const Scene& s) {
  std::vector<const Shape*> out;
  for (const Shape& sh : s.shapes)
    if (sh.body >= 0 && sh.jet < 0 && sh.layer == Shape::Layer::Opaque) out.push_back(&sh);
  return out;
}

TEST(SceneBuilder, BodyPosesEqualForwardKinematics) {
  const model::RobotModel& robot = defaultRobot();
  std::mt19937 rng(7);
  SceneBuilder builder(robot);
  dynamics::FloatingBaseDynamics dyn(robot);
  for (int trial = 0; trial < 5; ++trial) {
    const Configuration q = test::randomConfiguration(robot, rng);
    telemetry::TelemetryFrame f = hoverFrame();
    f.base_position = q.p_WB;
    f.rpy = rpyFromRotation(q.R_WB);
    f.joint_positions = q.s;
    const Scene scene = builder.build(f);
    dyn.setConfiguration(q);
    ASSERT_EQ(scene.body_poses.size(), robot.bodies.size());
    for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
      EXPECT_LT((scene.body_poses[b].p - dyn.bodyPose(static_cast<int>(b)).p).norm(), 1e-9) << "body " << b;
      EXPECT_LT((scene.body_poses[b].R - dyn.bodyPose(static_cast<int>(b)).R).norm(), 1e-9) << "body " << b;
    }
    // every URDF visual of the default robot (primitives only) is drawn at X_WB · X_BG
    std::size_t n_visuals = 0;
    for (const auto& b : robot.bodies) n_visuals += b.visuals.size();
    const auto shapes = bodyShapes(scene);
    ASSERT_EQ(shapes.size(), n_visuals);
    std::size_t i = 0;
    for (std::size_t b = 0; b < robot.bodies.size(); ++b)
      for (const model::Geometry& g : robot.bodies[b].visuals) {
        const SE3 X = dyn.bodyPose(static_cast<int>(b)) * g.X_BG;
        EXPECT_EQ(shapes[i]->body, static_cast<int>(b));
        EXPECT_LT((shapes[i]->X_WS.p - X.p).norm(), 1e-9);
        EXPECT_LT((shapes[i]->X_WS.R - X.R).norm(), 1e-9);
        ++i;
      }
    EXPECT_LT((scene.focus - dyn.com()).norm(), 1e-9);
  }
}

TEST(SceneBuilder, PlumeLengthsFollowThrustAndPointAlongTheExhaust) {
  const model::RobotModel& robot = defaultRobot();
  SceneBuilder builder(robot);
  telemetry::TelemetryFrame f = hoverFrame();
  f.thrust_N << 40.0, 80.0, 120.0, 160.0;
  const Scene scene = builder.build(f);
  ASSERT_EQ(scene.plumes.size(), 4u);
  dynamics::FloatingBaseDynamics dyn(robot);
  dyn.update(builder.configurationOf(f), f.thrust_N);
  const double k = builder.options().plume_m_per_N;
  for (int j = 0; j < 4; ++j) {
    const Plume& p = scene.plumes[static_cast<std::size_t>(j)];
    EXPECT_NEAR(p.length_m, k * f.thrust_N[j], 1e-12);
    EXPECT_LT((p.exhaust_W + dyn.thrustAxis(j)).norm(), 1e-9) << "exhaust leaves against the thrust axis";
    EXPECT_LT((p.nozzle_W - dyn.framePose(robot.jets[static_cast<std::size_t>(j)].frame).p).norm(), 1e-9);
    // the cone shapes of this jet: apex along the exhaust at the plume length
    int cones = 0;
    for (const Shape& s : scene.shapes) {
      if (s.jet != j) continue;
      ++cones;
      EXPECT_EQ(s.kind, Shape::Kind::Cone);
      EXPECT_LT((s.X_WS.R.col(2) - p.exhaust_W).norm(), 1e-9);
      EXPECT_LE(s.size.z(), p.length_m + 1e-12);
    }
    EXPECT_EQ(cones, 2);
  }
  // proportional: twice the thrust, twice the length
  EXPECT_NEAR(scene.plumes[1].length_m / scene.plumes[0].length_m, 2.0, 1e-12);
  EXPECT_NEAR(scene.plumes[3].length_m / scene.plumes[1].length_m, 2.0, 1e-12);
  // at zero thrust a short stub remains so that the status stays visible
  f.thrust_N.setZero();
  const Scene off = builder.build(f);
  EXPECT_DOUBLE_EQ(off.plumes[0].length_m, builder.options().plume_min_m);
}

TEST(SceneBuilder, ColoursFollowStatus) {
  SceneBuilder builder(defaultRobot());
  telemetry::TelemetryFrame f = hoverFrame();
  f.status << 0, 1, 2, 0;
  const Scene scene = builder.build(f);
  for (const Plume& p : scene.plumes) {
    EXPECT_EQ(p.status, f.status[p.jet]);
    EXPECT_EQ(p.rgba, statusColor(p.status));
    for (const Shape& s : scene.shapes)
      if (s.jet == p.jet) {
        EXPECT_EQ(s.rgba.head<3>(), statusColor(p.status).head<3>());
        EXPECT_FALSE(s.lit) << "plume colours are flat so that they read the same from every side";
      }
  }
  // the three statuses and the truth outline are told apart
  const Rgba c[4] = {statusColor(0), statusColor(1), statusColor(2), injectedOutlineColor()};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) EXPECT_GT((c[i] - c[j]).head<3>().norm(), 0.3) << i << " vs " << j;
}

TEST(SceneBuilder, InjectedTruthIsOutlinedFromItsTime) {
  SceneBuilder builder(defaultRobot(), {}, {{1, "shutdown", 15.0}});
  auto outlines = [](const Scene& s) {
    int n = 0;
    for (const Lines& l : s.lines) n += l.rgba == injectedOutlineColor() ? 1 : 0;
    return n;
  };
  telemetry::TelemetryFrame f = hoverFrame(Vec3(0, 0, 1.3), 14.99);
  Scene before = builder.build(f);
  EXPECT_EQ(outlines(before), 0);
  EXPECT_FALSE(before.plumes[1].injected);
  f.t = 15.2;
  f.thrust_N[1] = 70.0;
  f.thrust_true_N[1] = 60.0;
  Scene after = builder.build(f);
  EXPECT_EQ(outlines(after), 1);
  EXPECT_TRUE(after.plumes[1].injected);
  EXPECT_EQ(after.plumes[1].injected_kind, "shutdown");
  EXPECT_FALSE(after.plumes[0].injected);
  EXPECT_DOUBLE_EQ(after.plumes[1].thrust_true_N, 60.0);
}

TEST(SceneBuilder, OverlayShowsTimeThrustsStatusesAndScenario) {
  SceneOptions o;
  o.scenario_name = "paper-right-arm-fault";
  SceneBuilder builder(defaultRobot(), o, {{1, "shutdown", 15.0}});
  telemetry::TelemetryFrame f = hoverFrame(Vec3(0, 0, 1.3), 15.25);
  f.status << 0, 1, 0, 0;
  f.thrust_N << 101.5, 42.0, 120.0, 121.0;
  const Scene s = builder.build(f);
  ASSERT_EQ(s.overlay.size(), 5u);
  EXPECT_THAT(s.overlay[0].text, testing::HasSubstr("paper-right-arm-fault"));
  EXPECT_THAT(s.overlay[0].text, testing::HasSubstr("t = 15.25 s"));
  EXPECT_THAT(s.overlay[1].text, testing::HasSubstr("101.5 N"));
  EXPECT_THAT(s.overlay[1].text, testing::HasSubstr("OK"));
  EXPECT_THAT(s.overlay[2].text, testing::HasSubstr("FAULT"));
  EXPECT_THAT(s.overlay[2].text, testing::HasSubstr("injected shutdown"));
}

TEST(SceneBuilder, OptionalSpheresExhaustLinesAndTrail) {
  const model::RobotModel& robot = defaultRobot();
  SceneOptions o;
  o.collision_spheres = true;
  o.exhaust_lines = true;
  SceneBuilder builder(robot, o);
  telemetry::TelemetryFrame f = hoverFrame();
  f.status << 0, 0, 2, 0;
  const Scene s = builder.build(f);
  std::size_t expected_spheres = 0;
  for (const CollisionSphere& c : paperCollisionSpheres()) expected_spheres += robot.frameIndex(c.link) ? 1 : 0;
  EXPECT_GE(expected_spheres, 20u) << "the default robot keeps the iRonCub link names";
  std::size_t spheres = 0;
  for (const Shape& sh : s.shapes) spheres += sh.layer == Shape::Layer::Translucent && sh.jet < 0 ? 1 : 0;
  EXPECT_EQ(spheres, expected_spheres);
  // 8 exhaust lines per running jet (jet 3 is off)
  std::size_t exhaust_sets = 0;
  for (const Lines& l : s.lines)
    if (!l.strip && l.points.size() == 16 && l.rgba == Rgba(1.0, 1.0, 1.0, 0.8)) ++exhaust_sets;
  EXPECT_EQ(exhaust_sets, 3u);

  // trail: grows with time, restarts when time goes back
  SceneBuilder trail(robot);
  auto trailPoints = [](const Scene& sc) {
    for (const Lines& l : sc.lines)
      if (l.strip) return l.points.size();
    return std::size_t{0};
  };
  Scene sc;
  for (int i = 0; i < 10; ++i) {
    f.t = 1.0 + 0.1 * i;
    f.com = Vec3(0.01 * i, 0, 1);
    trail.build(f, sc);
  }
  EXPECT_EQ(trailPoints(sc), 10u);
  f.t = 0.5;
  trail.build(f, sc);
  EXPECT_EQ(trailPoints(sc), 0u);
}

TEST(SceneBuilder, RealIronCubUrdfFallsBackToPrimitives) {
  const model::RobotModel* robot = test::realRobot();
  if (!robot) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1 is not available";
  SceneBuilder builder(*robot);
  ASSERT_FALSE(builder.warnings().empty());
  EXPECT_THAT(builder.warnings().front(), testing::HasSubstr("package://"));
  EXPECT_THAT(builder.warnings().front(), testing::HasSubstr("bounding primitives"));
  telemetry::TelemetryFrame f;
  f.base_position = Vec3(0, 0, 1.2);
  f.joint_positions = Eigen::VectorXd::Zero(robot->dofs());
  f.thrust_N = Eigen::VectorXd::Constant(4, 100.0);
  f.status = Eigen::VectorXi::Zero(4);
  const Scene s = builder.build(f);
  const auto shapes = bodyShapes(s);
  EXPECT_GT(shapes.size(), 30u);
  for (const Shape* sh : shapes) {
    EXPECT_NE(sh->kind, Shape::Kind::Mesh);
    EXPECT_TRUE(sh->X_WS.p.allFinite() && sh->size.allFinite());
  }
  // every body with mass draws something
  std::vector<int> per_body(robot->bodies.size(), 0);
  for (const Shape* sh : shapes) ++per_body[static_cast<std::size_t>(sh->body)];
  for (std::size_t b = 0; b < robot->bodies.size(); ++b)
    if (robot->bodies[b].inertia.mass > 0.2) {
      EXPECT_GT(per_body[b], 0) << robot->bodies[b].name;
    }
}

TEST(Camera, ParsesPresetsAndOrbitsAndRejectsTheRest) {
  EXPECT_EQ(parseCamera("chase").mode, CameraSpec::Mode::Chase);
  EXPECT_EQ(parseCamera("front").mode, CameraSpec::Mode::Front);
  EXPECT_EQ(parseCamera("side").mode, CameraSpec::Mode::Side);
  EXPECT_EQ(parseCamera("top").mode, CameraSpec::Mode::Top);
  const CameraSpec o = parseCamera("orbit:30,15,4");
  EXPECT_EQ(o.mode, CameraSpec::Mode::Orbit);
  EXPECT_DOUBLE_EQ(o.azimuth_deg, 30.0);
  EXPECT_DOUBLE_EQ(o.elevation_deg, 15.0);
  EXPECT_DOUBLE_EQ(o.distance_m, 4.0);
  EXPECT_EQ(parseCamera(o.name()).name(), o.name());
  for (const char* bad : {"", "sideways", "orbit:", "orbit:1", "orbit:a,b", "orbit:0,95", "orbit:0,10,0", "CHASE"})
    EXPECT_THROW(parseCamera(bad), InputError) << bad;
  try {
    parseCamera("sideways");
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("unknown camera"));
  }
}

TEST(Camera, FollowsTheTargetAndProjectsIt) {
  const Vec3 focus(1.0, -2.0, 4.0);
  for (const char* name : {"front", "side", "top", "chase", "orbit:120,30,2.5"}) {
    const Camera c = makeCamera(parseCamera(name), focus, 0.3);
    const auto px = c.project(focus, 640, 480);
    ASSERT_TRUE(px.has_value()) << name;
    EXPECT_NEAR(px->x(), 320.0, 1e-6) << name;
    EXPECT_NEAR(px->y(), 240.0, 1e-6) << name;
  }
  // front: in front of the robot (along its heading); chase: behind it
  const double heading = 0.7;
  const Vec3 fwd(std::cos(heading), std::sin(heading), 0.0);
  EXPECT_GT((makeCamera(parseCamera("front"), focus, heading).eye - focus).dot(fwd), 1.0);
  EXPECT_LT((makeCamera(parseCamera("chase"), focus, heading).eye - focus).dot(fwd), -1.0);
  // a point above the target is drawn above the image centre (y grows downwards)
  const Camera c = makeCamera(parseCamera("side"), focus, 0.0);
  EXPECT_LT(c.project(focus + Vec3(0, 0, 0.3), 640, 480)->y(), 240.0);
  EXPECT_FALSE(c.project(c.eye + (c.eye - c.target), 640, 480).has_value()) << "behind the camera";
}

TEST(Sizes, ParseAndRejectBadSizes) {
  EXPECT_EQ(parseSize("640x480"), std::make_pair(640, 480));
  EXPECT_EQ(parseSize("1280x720"), std::make_pair(1280, 720));
  for (const char* bad : {"12x", "x480", "640", "640x480x3", "-640x480", "8x8", "100000x10", "640X480", ""})
    EXPECT_THROW(parseSize(bad), InputError) << bad;
}

class MeshFiles : public testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratchDir("meshes"); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = dir_ + "/" + name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string dir_;
};

TEST_F(MeshFiles, ReadsAsciiAndBinaryStlAndObj) {
  const std::string ascii = write("tet.stl",
                                  "solid t\n"
                                  "facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n"
                                  " endloop\nendfacet\n"
                                  "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 2\n"
                                  " endloop\nendfacet\nendsolid t\n");
  const TriangleMesh a = loadMesh(ascii);
  EXPECT_EQ(a.triangles(), 2u);
  EXPECT_EQ(a.max, Vec3(1, 1, 2));

  std::string bin(80, 's');  // a binary file whose header starts with "solid" too
  const std::uint32_t n = 1;
  bin.append(reinterpret_cast<const char*>(&n), 4);
  const float tri[12] = {0, 0, 1, 0, 0, 0, 3, 0, 0, 0, 4, 0};
  bin.append(reinterpret_cast<const char*>(tri), sizeof tri);
  bin.append(2, '\0');
  bin.replace(0, 5, "solid");
  const TriangleMesh b = loadStl(write("b.stl", bin));
  EXPECT_EQ(b.triangles(), 1u);
  EXPECT_EQ(b.max, Vec3(3, 4, 0));
  EXPECT_NEAR(b.normals[2], 1.0f, 1e-6) << "flat normal from the winding";

  const TriangleMesh o = loadMesh(write("quad.OBJ",
                                        "# a unit quad and a triangle with normals, negative indices\n"
                                        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
                                        "f 1 2 3 4\nf -4//-1 -3//-1 -2//-1\n"));
  EXPECT_EQ(o.triangles(), 3u);
  EXPECT_EQ(o.max, Vec3(1, 1, 0));

  EXPECT_THROW(loadMesh(write("bad.obj", "v 0 0 0\nf 1 2 3\n")), InputError);
  EXPECT_THROW(loadMesh(write("x.dae", "<collada/>")), InputError);
  EXPECT_THROW(loadMesh(dir_ + "/missing.stl"), InputError);
}

TEST_F(MeshFiles, UrdfMeshesLoadWhenPresentAndFallBackWhenMissing) {
  write("part.stl",
        "solid p\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 0.1 0 0\n  vertex 0 0.1 0\n endloop\n"
        "endfacet\nendsolid p\n");
  const std::string urdf = write("robot.urdf", R"(<?xml version="1.0"?>
<robot name="two">
  <link name="base">
    <inertial><mass value="2"/><origin xyz="0 0 0.1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="part.stl" scale="2 2 2"/></geometry></visual>
  </link>
  <link name="arm">
    <inertial><mass value="1"/><origin xyz="0 0 0.2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://nowhere/meshes/arm.obj"/></geometry></visual>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>)");
  const model::RobotModel robot = model::loadRobotModel(urdf);
  SceneBuilder builder(robot);
  ASSERT_EQ(builder.warnings().size(), 1u);
  EXPECT_THAT(builder.warnings()[0], testing::HasSubstr("package://nowhere/meshes/arm.obj"));
  telemetry::TelemetryFrame f;
  f.joint_positions = Eigen::VectorXd::Zero(robot.dofs());
  const Scene s = builder.build(f);
  int meshes = 0, arm_shapes = 0;
  for (const Shape& sh : s.shapes) {
    if (sh.kind == Shape::Kind::Mesh) {
      ++meshes;
      EXPECT_EQ(sh.size, Vec3(2, 2, 2));
      ASSERT_TRUE(sh.mesh);
      EXPECT_EQ(sh.mesh->triangles(), 1u);
    }
    if (sh.body == 1) ++arm_shapes;
  }
  EXPECT_EQ(meshes, 1);
  EXPECT_GT(arm_shapes, 0) << "the missing arm mesh is replaced by its bounding primitive";
  EXPECT_TRUE(resolveMeshUri("part.stl", urdf).has_value());
  EXPECT_FALSE(resolveMeshUri("package://nowhere/x.stl", urdf).has_value());
}

}  // namespace
}  // namespace jetsim::render
