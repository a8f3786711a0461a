// Shared helpers for the test suites: where files are, the two robots, random states.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "jetsim/common/configuration.hpp"
#include "jetsim/model/robot_model.hpp"

namespace jetsim::test {

std::string sourcePath(const std::string& relative);  // inside the project tree
std::string sharedPath(const std::string& relative);  // inside ../shared (may not exist)
std::string binaryPath(const std::string& relative);  // inside the build tree
bool sharedExists(const std::string& relative);
/// A fresh, empty directory build/test-scratch/<name>-<pid> (what was there before is removed).
std::string scratchDir(const std::string& name);

/// The project's default robot (scenarios/robots/jet-humanoid), with jets and controlled joints.
const model::RobotModel& defaultRobot();
/// The real iRonCub-Mk1_1 URDF from ../shared with the project's jets/joints files; nullptr if absent.
const model::RobotModel* realRobot();
/// The paper's four jets without a robot: 160, 160, 220, 220 N, arm, arm, back, back engines.
std::vector<model::Jet> paperJets();
/// Initial posture of controller-spec §1.4 (torso pitch 10°, arms (−10, 25, 40, 15)°).
Eigen::VectorXd initialPosture(const model::RobotModel& robot);

/// `--set`-style overrides that judge survival by the first wave's criteria (tilt 45°, CoM error 1 m, CoM drop
/// 2 m; no attitude-error or angular-rate limit): the acceptance tests written for them keep them until the
/// controller meets the stricter defaults (docs/decisions/018-survival-criteria.md).
std::vector<std::string> firstWaveSurvival();
/// `overrides` followed by firstWaveSurvival().
std::vector<std::string> withFirstWaveSurvival(std::vector<std::string> overrides);

/// Output and exit status (as pclose returns it) of one run of the built `jetsim` program.
struct CliRun {
  int status = 0;
  std::string out;  // stdout and stderr together
};
/// Runs `build/jetsim ARGS` and collects its output.
CliRun runJetsim(const std::string& args);

/// A random configuration: base anywhere within 1 m, random orientation, joints uniform in ±1 rad.
Configuration randomConfiguration(const model::RobotModel& robot, std::mt19937& rng);
/// A random velocity ν (mixed), entries in ±1.
Velocity randomVelocity(const model::RobotModel& robot, std::mt19937& rng);
/// q ⊕ ε ν: p += ε v_B, R ← exp(ε S(ω_B)) R (ω_B in world axes), s += ε ṡ.
Configuration integrate(const Configuration& q, const Velocity& nu, double eps);

}  // namespace jetsim::test
