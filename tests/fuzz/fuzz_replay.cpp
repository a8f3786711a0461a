// libFuzzer target: the run-log replay reader (render/replay.hpp readRunLog) for the shipped jet-humanoid
// robot. The input is DIR/log.csv up to its first line starting with '{', and from there DIR/summary.json
// (absent when there is no such line). A bad input must give jetsim::InputError, and an accepted log one
// frame per row with the robot's sizes and the finite values the renderer needs.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>

#include "fuzz_support.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/model/loader.hpp"
#include "jetsim/render/replay.hpp"

namespace {

using jetsim::fuzz::finding;
namespace model = jetsim::model;

const model::RobotModel& robot() {
  static const model::RobotModel m = [] {
    const std::string dir = jetsim::fuzz::projectPath("scenarios/robots/jet-humanoid/");
    return model::loadRobotModel(dir + "model.urdf", model::readControlledJoints(dir + "joints.json"),
                                 model::readJets(dir + "jets.json"));
  }();
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::size_t json_at = [&] {
    if (!bytes.empty() && bytes[0] == '{') return std::size_t{0};
    const std::size_t at = bytes.find("\n{");
    return at == std::string_view::npos ? bytes.size() : at + 1;
  }();
  const model::RobotModel& m = robot();
  jetsim::fuzz::writeScratch("log.csv", bytes.substr(0, json_at));
  const std::string dir = jetsim::fuzz::scratchDir().string();
  const std::filesystem::path summary = jetsim::fuzz::scratchDir() / "summary.json";
  if (json_at < bytes.size())
    jetsim::fuzz::writeScratch("summary.json", bytes.substr(json_at));
  else
    std::filesystem::remove(summary);

  jetsim::render::RunLog log;
  try {
    log = jetsim::render::readRunLog(dir, m);
  } catch (const jetsim::InputError&) {
    return 0;
  } catch (const std::exception& e) {
    finding(std::string("readRunLog threw something other than InputError: ") + e.what());
  }
  try {
    (void)jetsim::render::findRunScenario(dir);
  } catch (const std::exception& e) {
    finding(std::string("findRunScenario threw: ") + e.what());
  }
  if (log.frames.empty()) finding("an accepted log without frames");
  const auto K = static_cast<Eigen::Index>(m.jets.size());
  for (const auto& f : log.frames) {
    if (f.joint_positions.size() != m.dofs() || f.thrust_N.size() != K || f.status.size() != K ||
        f.thrust_true_N.size() != K)
      finding("a frame of the wrong size");
    if (!std::isfinite(f.t) || !f.base_position.allFinite() || !f.rpy.allFinite() || !f.joint_positions.allFinite() ||
        !f.thrust_N.allFinite())
      finding("a frame with values that are not numbers");
  }
  return 0;
}
