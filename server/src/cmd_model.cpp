// `jetsim model`: load, lump and summarize a robot model.
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/loader.hpp"
#include "jetsim/model/urdf_writer.hpp"
#include "jetsim/sim/mujoco_robot.hpp"

namespace jetsim::cli {

namespace {

nlohmann::json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json mat(const Mat3& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return rows;
}

const char* engineName(model::EngineClass e) {
  return e == model::EngineClass::Arm ? "arm" : "back";
}

}  // namespace

int cmdModel(const std::vector<std::string>& args) {
  std::string urdf, jets_path, controlled_path, posture_path, export_path, mjcf_path;
  bool as_json = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throwInputError("jetsim model", std::string(flag) + " needs a value");
      return args[++i];
    };
    if (a == "--jets")
      jets_path = value("--jets");
    else if (a == "--controlled")
      controlled_path = value("--controlled");
    else if (a == "--posture")
      posture_path = value("--posture");
    else if (a == "--export-urdf")
      export_path = value("--export-urdf");
    else if (a == "--export-mjcf")
      mjcf_path = value("--export-mjcf");
    else if (a == "--json")
      as_json = true;
    else if (!a.empty() && a[0] == '-')
      throwInputError("jetsim model", "unknown option '" + a + "'");
    else if (urdf.empty())
      urdf = a;
    else
      throwInputError("jetsim model", "more than one URDF given ('" + urdf + "', '" + a + "')");
  }
  if (urdf.empty()) throwInputError("jetsim model", "missing URDF path");

  const model::ControlledJoints controlled =
      controlled_path.empty() ? model::ControlledJoints{} : model::readControlledJoints(controlled_path);
  const std::vector<model::JetSpec> jets =
      jets_path.empty() ? std::vector<model::JetSpec>{} : model::readJets(jets_path);
  const model::RobotModel robot = model::loadRobotModel(urdf, controlled, jets);

  Configuration q = Configuration::zero(robot.dofs());
  if (!posture_path.empty()) q.s = model::readPosture(posture_path, robot);
  dynamics::FloatingBaseDynamics dyn(robot);
  dyn.setConfiguration(q);
  dyn.computeCentroidal();

  if (!export_path.empty()) {
    std::ofstream out(export_path);
    if (!out) throwInputError(export_path, "cannot write the exported URDF");
    model::writeLumpedUrdf(robot, out);
  }
  if (!mjcf_path.empty()) {  // what world.engine = mujoco loads (docs/architecture.md "Physics engines")
    std::ofstream out(mjcf_path);
    if (!out) throwInputError(mjcf_path, "cannot write the exported MJCF");
    out << sim::mujocoXml(robot, sim::WorldSettings{});
  }

  if (as_json) {
    nlohmann::json j;
    j["name"] = robot.name;
    j["source"] = robot.source;
    j["base_link"] = robot.bodies[0].name;
    j["total_mass_kg"] = robot.totalMass();
    j["dofs"] = robot.dofs();
    j["links"] = robot.frames.size();
    nlohmann::json joints = nlohmann::json::array();
    for (const model::Joint& jt : robot.joints) joints.push_back(jt.name);
    j["joints"] = joints;
    nlohmann::json bodies = nlohmann::json::array();
    for (const model::Body& b : robot.bodies)
      bodies.push_back(
          {{"name", b.name},
           {"parent", b.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(robot.bodies[b.parent].name)},
           {"joint", b.joint < 0 ? nlohmann::json(nullptr) : nlohmann::json(robot.joints[b.joint].name)},
           {"mass_kg", b.inertia.mass},
           {"com_m", vec(b.inertia.com)},
           {"lumped_links", b.links}});
    j["bodies"] = bodies;
    nlohmann::json jj = nlohmann::json::array();
    for (std::size_t k = 0; k < robot.jets.size(); ++k) {
      const model::Jet& jet = robot.jets[k];
      const model::Frame& f = robot.frames[jet.frame];
      const SE3 X_WJ = dyn.framePose(jet.frame);
      jj.push_back({{"name", jet.name},
                    {"frame", f.name},
                    {"parent", robot.bodies[f.body].name},
                    {"max_thrust_n", jet.max_thrust_N},
                    {"max_thrust_rate_nps", jet.max_thrust_rate_Nps},
                    {"engine", engineName(jet.engine)},
                    {"axis_in_parent", vec(f.X_BF.R * jet.axis_F)},
                    {"origin_in_base_m", vec(X_WJ.p)},
                    {"axis_in_base", vec(X_WJ.R * jet.axis_F)}});
    }
    j["jets"] = jj;
    j["com_m"] = vec(dyn.com());
    j["centroidal_inertia"] = mat(dyn.lockedCentroidalInertia());
    std::cout << std::setw(2) << j << "\n";
    return 0;
  }

  std::printf("robot %s (%s)\n", robot.name.c_str(), robot.source.c_str());
  std::printf("  links %zu, bodies after lumping %zu, base link %s\n", robot.frames.size(), robot.bodies.size(),
              robot.bodies[0].name.c_str());
  std::printf("  total mass %.5f kg\n\n", robot.totalMass());
  std::printf("bodies (mass [kg], lumped links)\n");
  for (const model::Body& b : robot.bodies) {
    std::printf("  %-20s %9.5f ", b.name.c_str(), b.inertia.mass);
    for (std::size_t i = 0; i < b.links.size(); ++i) std::printf("%s%s", i ? ", " : "", b.links[i].c_str());
    std::printf("\n");
  }
  std::printf("\ncontrolled joints (%d, in order) [deg]\n", robot.dofs());
  for (int i = 0; i < robot.dofs(); ++i) {
    const model::Joint& jt = robot.joints[i];
    std::printf("  %2d %-18s body %-14s limits %8.2f .. %8.2f  damping %.3f\n", i + 1, jt.name.c_str(),
                robot.bodies[jt.body].name.c_str(), jt.lower * 180 / M_PI, jt.upper * 180 / M_PI, jt.damping);
  }
  std::printf("\njets (%zu)\n", robot.jets.size());
  for (const model::Jet& jet : robot.jets) {
    const model::Frame& f = robot.frames[jet.frame];
    const Vec3 a = f.X_BF.R * jet.axis_F;
    std::printf("  %-20s frame %-20s on body %-12s axis in body (%7.4f %7.4f %7.4f)  Tmax %.0f N  %s\n",
                jet.name.c_str(), f.name.c_str(), robot.bodies[f.body].name.c_str(), a.x(), a.y(), a.z(),
                jet.max_thrust_N, engineName(jet.engine));
  }
  const Vec3 c = dyn.com();
  const Mat3& I = dyn.lockedCentroidalInertia();
  std::printf("\nat the %s posture, base at identity:\n", posture_path.empty() ? "zero" : posture_path.c_str());
  std::printf("  CoM            (%.5f, %.5f, %.5f) m\n", c.x(), c.y(), c.z());
  std::printf("  centroidal inertia [kg m^2]\n");
  for (int r = 0; r < 3; ++r) std::printf("    %10.5f %10.5f %10.5f\n", I(r, 0), I(r, 1), I(r, 2));
  return 0;
}

namespace {
const CommandRegistration kRegistration{
    {"model",
     "  model URDF [--jets JETS.json] [--controlled JOINTS.json] [--posture POSTURE.json] [--json]\n"
     "        [--export-urdf OUT.urdf] [--export-mjcf OUT.xml]\n"
     "      load a robot, lump it, print its summary (or JSON), optionally write the lumped URDF and the MJCF\n"
     "      the MuJoCo engine loads (its base at the world origin: set the free joint's qpos to place it)\n",
     cmdModel, 10}};
}  // namespace

}  // namespace jetsim::cli
