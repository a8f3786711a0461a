// What the robot's software sees each control step (architecture.md "One control step"; controller-spec
// §1.2 for the state, §2.1 for the published thrust, §3.1 for the quantized RPM). No ground truth of the
// faults here: that is PlantTruth.
#pragma once

#include <array>

#include <Eigen/Core>

#include "jetsim/common/configuration.hpp"
#include "jetsim/common/spatial.hpp"

namespace jetsim::signals {

/// Indices into SensorReadings::wrench_feet_W.
enum Foot : int { kLeftFoot = 0, kRightFoot = 1 };

struct SensorReadings {
  double t = 0.0;                      ///< [s] simulation time of the sample

  // Floating base, mixed representation (spec §1.2).
  Vec3 p_WB = Vec3::Zero();            ///< [m] base origin in the world
  Mat3 R_WB = Mat3::Identity();        ///< base axes in the world
  Vec3 v_WB = Vec3::Zero();            ///< [m/s] base origin velocity, world axes
  Vec3 omega_WB = Vec3::Zero();        ///< [rad/s] base angular velocity, world axes

  // Controlled joints, in RobotModel::joints order.
  Eigen::VectorXd s;                   ///< [rad] joint positions (n_joints)
  Eigen::VectorXd s_dot;               ///< [rad/s] joint velocities (n_joints)

  /// Contact wrench the ground exerts on each foot, world axes, (force [N]; torque [N m]) about the foot
  /// (sole) frame origin; zero when the foot is not in contact. Index with kLeftFoot / kRightFoot.
  std::array<Vec6, 2> wrench_feet_W{Vec6::Zero(), Vec6::Zero()};

  // Jets, in RobotModel::jets order.
  Eigen::VectorXd thrust_N;            ///< [N] measured thrust as the paper's simulator publishes it (spec §2.1)
  Eigen::VectorXd rpm;                 ///< [RPM] measured turbine speed, quantized to 100 RPM (spec §3.1)

  SensorReadings() = default;
  /// Everything zero (R_WB identity), vectors sized for the robot.
  SensorReadings(int n_joints, int n_jets) { resize(n_joints, n_jets); }
  /// Sizes the vectors and zeroes everything. Copy-assigning between two objects of the same sizes
  /// afterwards does not allocate.
  void resize(int n_joints, int n_jets);

  int nJoints() const { return static_cast<int>(s.size()); }
  int nJets() const { return static_cast<int>(thrust_N.size()); }
  /// The configuration and state the readings give (mixed representation). Allocation-free when q.s and ν are sized.
  void configuration(Configuration& q) const;
  void state(Configuration& q, Velocity& nu) const;
};

}  // namespace jetsim::signals
