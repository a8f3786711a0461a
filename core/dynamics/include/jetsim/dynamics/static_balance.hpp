// Static balance of a hovering robot (controller-spec §1.4, model-notes §11): the jet thrusts that best
// balance gravity with zero moment about the CoM at a fixed configuration.
#pragma once

#include "jetsim/common/configuration.hpp"
#include "jetsim/model/robot_model.hpp"

namespace jetsim::dynamics {

/// Least-squares static balance at q: argmin_T ‖A(q) T − m g e3‖ (6 equations, one unknown per jet).
/// Builds its own FloatingBaseDynamics; for set-up, not for the control loop.
Eigen::VectorXd staticBalanceThrusts(const model::RobotModel& model, const Configuration& q, double gravity = 9.81);

}  // namespace jetsim::dynamics
