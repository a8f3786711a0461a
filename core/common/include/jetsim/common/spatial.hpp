// Spatial math shared by every module: rigid transforms, skew matrices, roll-pitch-yaw.
// Conventions follow controller-spec §1.2: R = Rz(yaw)·Ry(pitch)·Rx(roll), S(x)y = x × y.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace jetsim {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// S(x): the skew-symmetric matrix with S(x) y = x × y.
inline Mat3 skew(const Vec3& x) {
  Mat3 S;
  S << 0.0, -x.z(), x.y(), x.z(), 0.0, -x.x(), -x.y(), x.x(), 0.0;
  return S;
}

/// vee(S(x)) = x; reads the off-diagonal entries of a skew matrix.
inline Vec3 vee(const Mat3& S) {
  return Vec3(S(2, 1), S(0, 2), S(1, 0));
}

/// skv(X) = vee((X − Xᵀ)/2), the skew part of any 3×3 matrix.
inline Vec3 skv(const Mat3& X) {
  return vee(0.5 * (X - X.transpose()));
}

/// Rigid transform X_AB: pose of frame B in frame A (p_AB = origin of B in A, R_AB = axes of B in A).
struct SE3 {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  static SE3 Identity() { return SE3{}; }
  /// X_AC = X_AB * X_BC
  SE3 operator*(const SE3& X_BC) const { return SE3{R * X_BC.R, R * X_BC.p + p}; }
  Vec3 act(const Vec3& p_B) const { return R * p_B + p; }
  SE3 inverse() const { return SE3{R.transpose(), -R.transpose() * p}; }
};

/// Rotation from roll-pitch-yaw (fixed axes X, Y, Z; URDF convention): R = Rz(y)·Ry(p)·Rx(r).
Mat3 rotationFromRpy(const Vec3& rpy);
/// Inverse of rotationFromRpy with the spec's handling of the gimbal-lock cases (§1.2).
Vec3 rpyFromRotation(const Mat3& R);
/// Rotation by angle about a unit axis (Rodrigues).
Mat3 rotationAboutAxis(const Vec3& unit_axis, double angle);
/// exp(S(w)) for a rotation vector w.
Mat3 expSO3(const Vec3& w);
/// log of a rotation: the rotation vector w with expSO3(w) = R, |w| ≤ π.
Vec3 logSO3(const Mat3& R);

}  // namespace jetsim
