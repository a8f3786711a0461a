// BulletRobot's reference M(q) and ν̇ from Bullet's own pass (bullet_robot.hpp "Bullet's velocity convention").
#include <Eigen/Cholesky>

#include "bullet_robot_impl.hpp"

namespace jetsim::sim {

using detail::fromBt;

// ---- reference dynamics -----------------------------------------------------------------------------

Eigen::MatrixXd BulletRobot::massMatrixMixed() {
  Impl& im = *impl_;
  btMultiBody& mb = *im.mb;
  mb.clearForcesAndTorques();
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, im.scratch_r, im.scratch_v, im.scratch_m, false, false,
                                                          false);
  mb.clearForcesAndTorques();
  Eigen::VectorXd force = Eigen::VectorXd::Zero(nv_), out(nv_);
  Eigen::MatrixXd Minv_u(nv_, nv_);
  for (int c = 0; c < nv_; ++c) {
    force.setZero();
    force[c] = 1.0;
    mb.calcAccelerationDeltasMultiDof(force.data(), out.data(), im.scratch_r_delta, im.scratch_v_delta);
    Minv_u.col(c) = out;
  }
  const Eigen::MatrixXd Minv_sym = 0.5 * (Minv_u + Minv_u.transpose());
  const Eigen::MatrixXd M_u = Minv_sym.ldlt().solve(Eigen::MatrixXd::Identity(nv_, nv_));
  // u = T ν with u = (ω, v_C, ṡ_L), ν = (v_B, ω_B, ṡ)
  Configuration q = Configuration::zero(nj_);
  Velocity nu(nv_);
  getState(q, nu);
  const Vec3 r = q.R_WB * c_B_[0];
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(nv_, nv_);
  T.block<3, 3>(0, 3).setIdentity();
  T.block<3, 3>(3, 0).setIdentity();
  T.block<3, 3>(3, 3) = -skew(r);
  for (int k = 0; k < nb_ - 1; ++k) T(6 + k, 6 + joint_of_link_[k]) = 1.0;
  Eigen::MatrixXd M = T.transpose() * M_u * T;
  return 0.5 * (M + M.transpose());
}

void BulletRobot::generalizedAcceleration(Velocity& nu_dot_mixed) {
  if (nu_dot_mixed.size() != nv_) nu_dot_mixed.resize(nv_);
  Impl& im = *impl_;
  btMultiBody& mb = *im.mb;
  mb.clearForcesAndTorques();
  applyInputsToBullet(true);
  // dt = 0: no velocity update. The accelerations are left in scratch_r[ndof …], the layout
  // btMultiBodyDynamicsWorld's own RK4 integrator reads them from.
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, im.scratch_r, im.scratch_v, im.scratch_m, false, false,
                                                          false);
  mb.clearForcesAndTorques();
  const int ndof = mb.getNumDofs();
  const btScalar* acc = &im.scratch_r[ndof];
  for (int i = 0; i < nv_; ++i) u_dot_[i] = acc[i];
  const Vec3 r = fromBt(mb.getBasePos()) - bodyPose(0).p;  // R_WB c_0
  const Vec3 w = fromBt(mb.getBaseOmega());
  const Vec3 w_dot = u_dot_.segment<3>(0);
  const Vec3 v_C_dot = u_dot_.segment<3>(3);
  nu_dot_mixed.segment<3>(0) = v_C_dot - w_dot.cross(r) - w.cross(w.cross(r));
  nu_dot_mixed.segment<3>(3) = w_dot;
  for (int k = 0; k < nb_ - 1; ++k) nu_dot_mixed[6 + joint_of_link_[k]] = u_dot_[6 + k];
}

}  // namespace jetsim::sim
