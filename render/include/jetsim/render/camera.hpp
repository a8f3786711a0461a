// Cameras for the renderer: presets that follow the robot (front, side, top, chase) and a free orbit
// (azimuth, elevation, distance) about the followed point. The matrices are the ones the renderer loads,
// so project() gives the pixel where a world point is drawn.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"

namespace jetsim::render {

using Vec2 = Eigen::Vector2d;
using Mat4 = Eigen::Matrix4d;

/// Which camera to use. Presets are placed relative to the robot's heading (the yaw of its forward axis);
/// an orbit is given in world axes (azimuth from +x towards +y, elevation above the horizontal plane).
struct CameraSpec {
  enum class Mode { Front, Side, Top, Chase, Orbit };
  Mode mode = Mode::Chase;
  double azimuth_deg = 0.0;     ///< Orbit only
  double elevation_deg = 20.0;  ///< Orbit only, clamped to ±89°
  double distance_m = 3.0;      ///< every mode
  double fov_y_deg = 45.0;      ///< vertical field of view

  std::string name() const;  ///< the text parseCamera accepts for this spec
};

/// "front" | "side" | "top" | "chase" | "orbit:AZ,EL[,DIST]" (degrees, metres). Throws InputError otherwise.
CameraSpec parseCamera(const std::string& text);

/// A pinhole camera. Pixel coordinates: x to the right, y down, pixel (i, j) covers [i, i+1) × [j, j+1).
struct Camera {
  Vec3 eye = Vec3(3, 0, 1);
  Vec3 target = Vec3::Zero();
  Vec3 up = Vec3::UnitZ();
  double fov_y_deg = 45.0;
  double near_m = 0.05;
  double far_m = 250.0;

  static Camera lookAt(const Vec3& eye, const Vec3& target, double fov_y_deg = 45.0);
  Mat4 view() const;                     ///< world → eye (OpenGL convention, looking along −z)
  Mat4 projection(double aspect) const;  ///< eye → clip (perspective)
  /// Pixel of a world point in a width×height image; nullopt when it is behind the camera.
  std::optional<Vec2> project(const Vec3& p_W, int width, int height) const;
};

/// The camera of `spec` following `focus` (the robot's CoM) for a robot whose forward axis points at yaw
/// `heading_rad` in the world's horizontal plane.
Camera makeCamera(const CameraSpec& spec, const Vec3& focus, double heading_rad);

}  // namespace jetsim::render
