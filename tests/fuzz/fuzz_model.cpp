// libFuzzer target: the robot loaders (core/model loader.hpp). The input is taken as URDF text
// (buildRobotModel) and, written to a scratch file, as a controlled-joints file, a jets file and a posture
// file; whatever of it loads is built against the shipped jet-humanoid robot. A bad input must give
// jetsim::InputError, and a model that builds must be consistent.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>

#include "fuzz_support.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/model/loader.hpp"

namespace {

using jetsim::fuzz::finding;
namespace model = jetsim::model;

struct Shipped {
  std::string urdf_path = jetsim::fuzz::projectPath("scenarios/robots/jet-humanoid/model.urdf");
  std::string urdf;
  model::ControlledJoints joints =
      model::readControlledJoints(jetsim::fuzz::projectPath("scenarios/robots/jet-humanoid/joints.json"));
  std::vector<model::JetSpec> jets =
      model::readJets(jetsim::fuzz::projectPath("scenarios/robots/jet-humanoid/jets.json"));
  model::RobotModel robot = model::loadRobotModel(urdf_path, joints, jets);
  Shipped() {
    std::ifstream in(urdf_path);
    urdf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
};

const Shipped& shipped() {
  static const Shipped s;
  return s;
}

void checkModel(const model::RobotModel& m) {
  if (m.bodies.empty() || !(m.totalMass() > 0.0) || !std::isfinite(m.totalMass())) finding("model without mass");
  for (const auto& j : m.joints)
    if (j.body < 1 || j.body >= static_cast<int>(m.bodies.size())) finding("joint '" + j.name + "' has no body");
  for (std::size_t b = 1; b < m.bodies.size(); ++b)
    if (m.bodies[b].parent < 0 || m.bodies[b].parent >= static_cast<int>(b)) finding("body parent out of order");
  for (const auto& f : m.frames)
    if (f.body < 0 || f.body >= static_cast<int>(m.bodies.size())) finding("frame '" + f.name + "' has no body");
  for (const auto& jet : m.jets)
    if (jet.frame < 0 || jet.frame >= static_cast<int>(m.frames.size())) finding("jet '" + jet.name + "' has no frame");
}

/// Runs one loader step: InputError is the expected rejection, anything else a finding.
template <class F>
bool loads(const char* what, F&& f) {
  try {
    f();
    return true;
  } catch (const jetsim::InputError&) {
    return false;
  } catch (const std::exception& e) {
    finding(std::string(what) + " threw something other than InputError: " + e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Shipped& s = shipped();
  const std::string text(reinterpret_cast<const char*>(data), size);

  loads("buildRobotModel", [&] { checkModel(model::buildRobotModel(text, "fuzz.urdf", {}, {})); });

  const std::string path = jetsim::fuzz::writeScratch("input.json", text);
  model::ControlledJoints joints;
  if (loads("readControlledJoints", [&] { joints = model::readControlledJoints(path); }))
    loads("buildRobotModel with the controlled joints",
          [&] { checkModel(model::buildRobotModel(s.urdf, s.urdf_path, joints, s.jets)); });
  std::vector<model::JetSpec> jets;
  if (loads("readJets", [&] { jets = model::readJets(path); }))
    loads("buildRobotModel with the jets",
          [&] { checkModel(model::buildRobotModel(s.urdf, s.urdf_path, s.joints, jets)); });
  loads("readPosture", [&] {
    const Eigen::VectorXd q = model::readPosture(path, s.robot);
    if (q.size() != s.robot.dofs()) finding("posture of the wrong size");
  });
  return 0;
}
