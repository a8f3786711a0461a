#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "jetsim/model/loader.hpp"
#include "test_support.hpp"

namespace jetsim::test {

std::string sourcePath(const std::string& relative) {
  return std::string(JETSIM_SOURCE_DIR) + "/" + relative;
}
std::string sharedPath(const std::string& relative) {
  return std::string(JETSIM_SHARED_DIR) + "/" + relative;
}
std::string binaryPath(const std::string& relative) {
  return std::string(JETSIM_BINARY_DIR) + "/" + relative;
}
std::string scratchDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(binaryPath("test-scratch")) / (name + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}
bool sharedExists(const std::string& relative) {
  return std::filesystem::exists(sharedPath(relative));
}

const model::RobotModel& defaultRobot() {
  static const model::RobotModel robot = [] {
    const std::string dir = sourcePath("scenarios/robots/jet-humanoid/");
    return model::loadRobotModel(dir + "model.urdf", model::readControlledJoints(dir + "joints.json"),
                                 model::readJets(dir + "jets.json"));
  }();
  return robot;
}

const model::RobotModel* realRobot() {
  static const std::unique_ptr<model::RobotModel> robot = []() -> std::unique_ptr<model::RobotModel> {
    if (!sharedExists("models/iRonCub-Mk1_1/model.urdf")) return nullptr;
    const std::string dir = sourcePath("scenarios/robots/iRonCub-Mk1_1/");
    return std::make_unique<model::RobotModel>(model::loadRobotModel(sharedPath("models/iRonCub-Mk1_1/model.urdf"),
                                                                     model::readControlledJoints(dir + "joints.json"),
                                                                     model::readJets(dir + "jets.json")));
  }();
  return robot.get();
}

std::vector<model::Jet> paperJets() {
  std::vector<model::Jet> jets(4);
  for (std::size_t k = 0; k < 4; ++k) {
    jets[k].max_thrust_N = k < 2 ? 160.0 : 220.0;
    jets[k].engine = k < 2 ? model::EngineClass::Arm : model::EngineClass::Back;
  }
  return jets;
}

CliRun runJetsim(const std::string& args) {
  const std::string cmd = binaryPath("jetsim") + " " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed: " + cmd};
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  r.status = pclose(p);
  return r;
}

Eigen::VectorXd initialPosture(const model::RobotModel& robot) {
  return model::readPosture(sourcePath("scenarios/robots/jet-humanoid/initial_posture.json"), robot);
}

std::vector<std::string> firstWaveSurvival() {
  return {"survival.attitude_error_deg=1000", "survival.angular_rate_radps=1e9", "survival.com_error_m=1",
          "survival.tilt_deg=45", "survival.com_drop_m=2"};
}

std::vector<std::string> withFirstWaveSurvival(std::vector<std::string> overrides) {
  for (std::string& o : firstWaveSurvival()) overrides.push_back(std::move(o));
  return overrides;
}

}  // namespace jetsim::test
