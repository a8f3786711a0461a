#include "jetsim/control/ground_estimator.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace jetsim::control {

namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
}

GroundEstimator::GroundEstimator(const model::RobotModel& model, const int sole_frames[2], const Vec3& cop_centre_S)
    : kinematics_(model),
      q_(Configuration::zero(model.dofs())),
      sole_frame_{sole_frames[0], sole_frames[1]},
      cop_centre_S_(cop_centre_S) {}

void GroundEstimator::reset(const Configuration& q0, bool standing) {
  q_ = q0;
  kinematics_.setConfiguration(q0);
  for (int i = 0; i < 2; ++i) sole_start_[i] = kinematics_.framePose(sole_frame_[i]).p;
  contact_.reset();
  if (standing) contact_.startStanding();
  estimate_ = {};
  estimate_.phase = contact_.phase();
}

const GroundEstimate& GroundEstimator::update(const signals::SensorReadings& r) {
  r.configuration(q_);
  kinematics_.setConfiguration(q_);
  GroundEstimate& e = estimate_;
  e.X_sole[0] = kinematics_.framePose(sole_frame_[0]);
  e.X_sole[1] = kinematics_.framePose(sole_frame_[1]);
  const SE3 &X_L = e.X_sole[0], &X_R = e.X_sole[1];
  e.phase = contact_.update(r.wrench_feet_W[signals::kLeftFoot][2], r.wrench_feet_W[signals::kRightFoot][2]);
  e.input.in_contact = contact_.oneFootOrMore();
  e.input.com = kinematics_.com();
  e.input.clearance_m = std::min(X_L.p.z(), X_R.p.z());
  e.input.rpy = rpyFromRotation(r.R_WB);
  {  // the base attitude with level soles: R_WB turned by the rotation taking the mean sole normal to e_z
    const Vec3 n = (X_L.R.col(2) + X_R.R.col(2)).normalized();
    const Mat3 R_level = Eigen::Quaterniond::FromTwoVectors(n, Vec3::UnitZ()).toRotationMatrix() * r.R_WB;
    const Vec3 rpy_level = rpyFromRotation(R_level);
    e.input.level_roll = rpy_level[0];
    e.input.level_pitch = rpy_level[1];
  }
  for (int i = 0; i < 2; ++i) {
    const SE3& X = e.X_sole[i];
    const Vec3 c = X.p + X.R * cop_centre_S_;
    e.com_sole_offset_m[2 * i] = e.input.com.x() - c.x();
    e.com_sole_offset_m[2 * i + 1] = e.input.com.y() - c.y();
  }
  e.sole_tilt_deg[0] = std::acos(std::clamp(X_L.R(2, 2), -1.0, 1.0)) * kRadToDeg;
  e.sole_tilt_deg[1] = std::acos(std::clamp(X_R.R(2, 2), -1.0, 1.0)) * kRadToDeg;
  return e;
}

}  // namespace jetsim::control
