// Loading a RobotModel from a URDF (urdfdom) plus a controlled-joints description and a jets description.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "jetsim/model/robot_model.hpp"

namespace jetsim::model {

/// Which joints the controller drives, in which order, and where the others are held.
/// File form (JSON): {"base_link": "root_link", "joints": ["torso_pitch", ...],
///                     "fixed_joint_positions": {"neck_pitch": 0.0}}  (positions in rad)
/// A plain JSON array of joint names is accepted too.
struct ControlledJoints {
  std::string where;                              // file it came from, for error messages
  std::string base_link;                          // empty: the URDF root
  std::vector<std::string> joints;                // empty: every revolute/continuous joint, URDF order
  std::map<std::string, double> fixed_positions;  // uncontrolled revolute joints [rad]; default 0
};

/// File form (JSON): {"jets": [{"name": "...", "frame": "...", "axis": [0,0,-1], "max_thrust_n": 160,
///                    "max_thrust_rate_nps": 100, "engine": "arm"|"back"}, ...]}
struct JetSpec {
  std::string name;
  std::string frame;
  Vec3 axis = -Vec3::UnitZ();
  double max_thrust_N = 0.0;
  double max_thrust_rate_Nps = 0.0;
  EngineClass engine = EngineClass::Arm;
  std::string where;  // "file: jets[k]", used in error messages
};

ControlledJoints readControlledJoints(const std::string& path);
std::vector<JetSpec> readJets(const std::string& path);

/// Parses the URDF text (`source` names it in error messages) and builds the lumped model.
RobotModel buildRobotModel(const std::string& urdf_xml, const std::string& source, const ControlledJoints& controlled,
                           const std::vector<JetSpec>& jets);
/// Reads the file and calls buildRobotModel.
RobotModel loadRobotModel(const std::string& urdf_path, const ControlledJoints& controlled = {},
                          const std::vector<JetSpec>& jets = {});

/// Joint positions from a posture file: {"joint_positions_deg": {...}} or {"joint_positions_rad": {...}};
/// joints not named stay at 0. Unknown joint names are an error.
Eigen::VectorXd readPosture(const std::string& path, const RobotModel& model);

}  // namespace jetsim::model
