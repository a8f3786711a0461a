#include "jetsim/common/spatial.hpp"

#include <cmath>

namespace jetsim {

Mat3 rotationFromRpy(const Vec3& rpy) {
  const Eigen::AngleAxisd Rx(rpy.x(), Vec3::UnitX());
  const Eigen::AngleAxisd Ry(rpy.y(), Vec3::UnitY());
  const Eigen::AngleAxisd Rz(rpy.z(), Vec3::UnitZ());
  return (Rz * Ry * Rx).toRotationMatrix();
}

Vec3 rpyFromRotation(const Mat3& R) {
  // 1-based (row, col) of the spec = 0-based (row-1, col-1) here.
  if (R(2, 0) >= 1.0) return Vec3(0.0, -M_PI / 2, std::atan2(-R(1, 2), R(1, 1)));
  if (R(2, 0) <= -1.0) return Vec3(0.0, M_PI / 2, -std::atan2(-R(1, 2), R(1, 1)));
  return Vec3(std::atan2(R(2, 1), R(2, 2)), std::asin(-R(2, 0)), std::atan2(R(1, 0), R(0, 0)));
}

Mat3 rotationAboutAxis(const Vec3& unit_axis, double angle) {
  return Eigen::AngleAxisd(angle, unit_axis).toRotationMatrix();
}

Mat3 expSO3(const Vec3& w) {
  const double theta = w.norm();
  if (theta < 1e-300) return Mat3::Identity();
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

Vec3 logSO3(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace jetsim
