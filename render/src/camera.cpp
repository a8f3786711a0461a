#include "jetsim/render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"

namespace jetsim::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Preset placements relative to the heading: azimuth offset, elevation, distance.
struct Preset {
  double azimuth_offset_deg, elevation_deg, distance_m;
};
Preset presetOf(CameraSpec::Mode mode) {
  switch (mode) {
    case CameraSpec::Mode::Front:
      return {0.0, 8.0, 3.0};
    case CameraSpec::Mode::Side:
      return {90.0, 8.0, 3.0};
    case CameraSpec::Mode::Top:
      return {180.0, 80.0, 3.5};
    case CameraSpec::Mode::Chase:
      return {180.0, 18.0, 3.0};
    case CameraSpec::Mode::Orbit:
      break;
  }
  return {0.0, 20.0, 3.0};
}

double parseNumber(const std::string& s, const std::string& text) {
  double v = 0.0;
  if (!parseFiniteNumber(s, v))
    throwInputError("camera '" + text + "'", "'" + s + "' is not a number (expected orbit:AZ,EL[,DIST] in deg, m)");
  return v;
}

}  // namespace

std::string CameraSpec::name() const {
  switch (mode) {
    case Mode::Front:
      return "front";
    case Mode::Side:
      return "side";
    case Mode::Top:
      return "top";
    case Mode::Chase:
      return "chase";
    case Mode::Orbit:
      break;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "orbit:%g,%g,%g", azimuth_deg, elevation_deg, distance_m);
  return buf;
}

CameraSpec parseCamera(const std::string& text) {
  CameraSpec spec;
  if (text == "front" || text == "side" || text == "top" || text == "chase") {
    spec.mode = text == "front"  ? CameraSpec::Mode::Front
                : text == "side" ? CameraSpec::Mode::Side
                : text == "top"  ? CameraSpec::Mode::Top
                                 : CameraSpec::Mode::Chase;
    spec.distance_m = presetOf(spec.mode).distance_m;
    return spec;
  }
  if (text.rfind("orbit:", 0) == 0) {
    std::vector<std::string> parts;
    std::stringstream ss(text.substr(6));
    for (std::string item; std::getline(ss, item, ',');) parts.push_back(item);
    if (parts.size() < 2 || parts.size() > 3)
      throwInputError("camera '" + text + "'", "expected orbit:AZ,EL[,DIST] (degrees, metres)");
    spec.mode = CameraSpec::Mode::Orbit;
    spec.azimuth_deg = parseNumber(parts[0], text);
    spec.elevation_deg = parseNumber(parts[1], text);
    if (parts.size() == 3) spec.distance_m = parseNumber(parts[2], text);
    if (spec.elevation_deg < -89.0 || spec.elevation_deg > 89.0)
      throwInputError("camera '" + text + "'", "elevation must be within [-89, 89] degrees");
    if (!(spec.distance_m >= 0.2 && spec.distance_m <= 100.0))
      throwInputError("camera '" + text + "'", "distance must be within [0.2, 100] m");
    return spec;
  }
  throwInputError("camera '" + text + "'", "unknown camera; expected front, side, top, chase or orbit:AZ,EL[,DIST]");
}

Camera Camera::lookAt(const Vec3& eye, const Vec3& target, double fov_y_deg) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.fov_y_deg = fov_y_deg;
  // Looking straight up or down: any horizontal up vector will do.
  if ((target - eye).normalized().cross(Vec3::UnitZ()).norm() < 1e-6) c.up = Vec3::UnitY();
  return c;
}

Mat4 Camera::view() const {
  const Vec3 f = (target - eye).normalized();
  const Vec3 s = f.cross(up).normalized();
  const Vec3 u = s.cross(f);
  Mat4 V = Mat4::Identity();
  V.block<1, 3>(0, 0) = s.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -f.transpose();
  V(0, 3) = -s.dot(eye);
  V(1, 3) = -u.dot(eye);
  V(2, 3) = f.dot(eye);
  return V;
}

Mat4 Camera::projection(double aspect) const {
  const double t = 1.0 / std::tan(0.5 * fov_y_deg * kDeg);
  Mat4 P = Mat4::Zero();
  P(0, 0) = t / aspect;
  P(1, 1) = t;
  P(2, 2) = (far_m + near_m) / (near_m - far_m);
  P(2, 3) = 2.0 * far_m * near_m / (near_m - far_m);
  P(3, 2) = -1.0;
  return P;
}

std::optional<Vec2> Camera::project(const Vec3& p_W, int width, int height) const {
  const Eigen::Vector4d clip =
      projection(static_cast<double>(width) / static_cast<double>(height)) * view() * p_W.homogeneous();
  if (clip.w() <= 1e-9) return std::nullopt;
  const double x_ndc = clip.x() / clip.w(), y_ndc = clip.y() / clip.w();
  return Vec2(0.5 * (x_ndc + 1.0) * width, 0.5 * (1.0 - y_ndc) * height);
}

Camera makeCamera(const CameraSpec& spec, const Vec3& focus, double heading_rad) {
  double az = 0.0, el = 0.0;
  if (spec.mode == CameraSpec::Mode::Orbit) {
    az = spec.azimuth_deg * kDeg;
    el = std::clamp(spec.elevation_deg, -89.0, 89.0) * kDeg;
  } else {
    const Preset p = presetOf(spec.mode);
    az = heading_rad + p.azimuth_offset_deg * kDeg;
    el = p.elevation_deg * kDeg;
  }
  const Vec3 dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  return Camera::lookAt(focus + spec.distance_m * dir, focus, spec.fov_y_deg);
}

}  // namespace jetsim::render
