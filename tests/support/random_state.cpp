#include "test_support.hpp"

namespace jetsim::test {

Configuration randomConfiguration(const model::RobotModel& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Configuration q = Configuration::zero(robot.dofs());
  q.p_WB = Vec3(u(rng), u(rng), u(rng));
  const Eigen::Quaterniond quat(u(rng), u(rng), u(rng), u(rng));
  q.R_WB = quat.normalized().toRotationMatrix();
  for (int i = 0; i < robot.dofs(); ++i) q.s[i] = u(rng);
  return q;
}

Velocity randomVelocity(const model::RobotModel& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Velocity nu(robot.nv());
  for (int i = 0; i < robot.nv(); ++i) nu[i] = u(rng);
  return nu;
}

Configuration integrate(const Configuration& q, const Velocity& nu, double eps) {
  Configuration out = q;
  out.p_WB += eps * nu.segment<3>(0);
  out.R_WB = expSO3(eps * nu.segment<3>(3)) * q.R_WB;
  out.s += eps * nu.tail(q.s.size());
  return out;
}

}  // namespace jetsim::test
