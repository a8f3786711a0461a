// The robot's link poses from one telemetry frame, for the /tf and /scene channels (telemetry/channels.hpp,
// docs/server.md "Foxglove WebSocket"): forward kinematics of dynamics::FloatingBaseDynamics at the frame's
// measured base position, attitude (rpy) and joint positions. Here because telemetry may not include dynamics
// (docs/architecture.md "Modules"); allocation free after construction.
#pragma once

#include <span>
#include <vector>

#include "jetsim/common/configuration.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/telemetry/frame.hpp"

namespace jetsim::session {

class LinkPoses {
 public:
  /// Keeps a reference to `model`, which must outlive this.
  explicit LinkPoses(const model::RobotModel& model);

  /// X_W,link for every model.frames entry (the URDF links), in that order. Joint positions of another size
  /// than the model's joints (a frame before the first tick) read as zero.
  std::span<const SE3> compute(const telemetry::TelemetryFrame& frame);

 private:
  dynamics::FloatingBaseDynamics dynamics_;
  Configuration q_;
  std::vector<SE3> poses_;
};

}  // namespace jetsim::session
