#include "render_test_support.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace jetsim::test {

telemetry::TelemetryFrame hoverFrame(const Vec3& base, double t) {
  const model::RobotModel& robot = defaultRobot();
  const int K = static_cast<int>(robot.jets.size());
  telemetry::TelemetryFrame f;
  f.t = t;
  f.base_position = base;
  f.rpy = Vec3::Zero();
  f.joint_positions = initialPosture(robot);
  f.joint_references = f.joint_positions;
  f.thrust_N = Eigen::VectorXd::Constant(K, 110.0);
  f.thrust_true_N = f.thrust_N;
  f.status = Eigen::VectorXi::Zero(K);
  f.com = base + Vec3(0.0, 0.0, -0.05);
  f.com_ref = f.com;
  return f;
}

long countColor(const render::Image& image, const Eigen::Vector4d& rgb, int tol) {
  long n = 0;
  int target[3];
  for (int c = 0; c < 3; ++c) target[c] = static_cast<int>(std::lround(255.0 * rgb[c]));
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    bool close = true;
    for (int c = 0; c < 3 && close; ++c) close = std::abs(static_cast<int>(image.rgba[i + c]) - target[c]) <= tol;
    n += close ? 1 : 0;
  }
  return n;
}

long countDifferent(const render::Image& a, const render::Image& b, int tol) {
  long n = 0;
  for (std::size_t i = 0; i + 3 < a.rgba.size() && i + 3 < b.rgba.size(); i += 4) {
    bool diff = false;
    for (int c = 0; c < 3 && !diff; ++c) diff = std::abs(static_cast<int>(a.rgba[i + c]) - b.rgba[i + c]) > tol;
    n += diff ? 1 : 0;
  }
  return n;
}

}  // namespace jetsim::test
