#include "jetsim/dynamics/static_balance.hpp"

#include <Eigen/QR>

#include "jetsim/dynamics/floating_base_dynamics.hpp"

namespace jetsim::dynamics {

Eigen::VectorXd staticBalanceThrusts(const model::RobotModel& model, const Configuration& q, double gravity) {
  FloatingBaseDynamics dyn(model, gravity);
  dyn.update(q, Eigen::VectorXd::Zero(static_cast<int>(model.jets.size())));
  Vec6 weight = Vec6::Zero();
  weight[2] = dyn.totalMass() * gravity;
  return Eigen::MatrixXd(dyn.jetMap()).colPivHouseholderQr().solve(weight);
}

}  // namespace jetsim::dynamics
