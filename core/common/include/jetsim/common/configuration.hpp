// Configuration and velocity of a floating-base robot (controller-spec §1.2).
#pragma once

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"

namespace jetsim {

/// q = (p_WB, R_WB, s): base position and orientation in the world, controlled joint positions.
struct Configuration {
  Vec3 p_WB = Vec3::Zero();
  Mat3 R_WB = Mat3::Identity();
  Eigen::VectorXd s;

  static Configuration zero(int n_joints) {
    Configuration q;
    q.s = Eigen::VectorXd::Zero(n_joints);
    return q;
  }
};

/// ν = (v_B, ω_B, ṡ) in the mixed representation: v_B = ṗ_WB and ω_B in world axes. Size 6 + n.
using Velocity = Eigen::VectorXd;

}  // namespace jetsim
