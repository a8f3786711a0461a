// Helpers shared by the render tests: telemetry frames of the default robot hovering, pixel statistics.
#pragma once

#include <cstdint>
#include <string>

#include "jetsim/render/image.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

namespace jetsim::test {

/// The default robot at its initial posture, base at `base`, thrusts `thrust` (N per jet), statuses.
telemetry::TelemetryFrame hoverFrame(const Vec3& base = Vec3(0, 0, 1.3), double t = 10.0);

/// Pixels within `tol` (per channel, 0–255) of the colour rgb (0–1 components).
long countColor(const render::Image& image, const Eigen::Vector4d& rgb, int tol);

/// Number of pixels that differ between two images of the same size (any channel by more than `tol`).
long countDifferent(const render::Image& a, const render::Image& b, int tol = 0);

}  // namespace jetsim::test
