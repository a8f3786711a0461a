#include "jetsim/session/link_poses.hpp"

namespace jetsim::session {

LinkPoses::LinkPoses(const model::RobotModel& model)
    : dynamics_(model), q_(Configuration::zero(model.dofs())), poses_(model.frames.size()) {}

std::span<const SE3> LinkPoses::compute(const telemetry::TelemetryFrame& frame) {
  q_.p_WB = frame.base_position;
  q_.R_WB = rotationFromRpy(frame.rpy);
  if (frame.joint_positions.size() == q_.s.size()) {
    q_.s = frame.joint_positions;
  } else {
    q_.s.setZero();
  }
  dynamics_.setConfiguration(q_);
  for (std::size_t i = 0; i < poses_.size(); ++i) poses_[i] = dynamics_.framePose(static_cast<int>(i));
  return poses_;
}

}  // namespace jetsim::session
