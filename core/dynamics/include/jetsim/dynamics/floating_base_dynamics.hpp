// Rigid-body quantities of a floating-base robot in the mixed velocity representation
// (controller-spec §1.2–§1.3): forward kinematics, frame and CoM Jacobians, centroidal momentum matrix and
// its bias, locked centroidal inertia, mass matrix (composite rigid bodies), bias forces (recursive
// Newton–Euler with gravity), and the jet map A(q) with its derivative Λ(q,T).
//
// Internally every spatial quantity is expressed in world axes about the world origin O, ordered
// (angular; linear). The public matrices use the mixed ordering ν = (v_B, ω_B, ṡ) and L = (l; k_G).
// All storage is allocated in the constructor; no method allocates afterwards.
#pragma once

#include <vector>

#include "jetsim/common/configuration.hpp"
#include "jetsim/model/robot_model.hpp"

namespace jetsim::dynamics {

using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;  // rows: linear (3), angular (3)
using Jacobian3 = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using JetMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic>;  // 6 × number of jets

class FloatingBaseDynamics {
 public:
  /// gravity: magnitude g [m/s²]; gravity acts along −z of the world.
  explicit FloatingBaseDynamics(const model::RobotModel& model, double gravity = 9.81);

  const model::RobotModel& model() const { return model_; }
  int nv() const { return nv_; }
  double totalMass() const { return m_; }
  double gravity() const { return g_; }

  // ---- Stage 1: configuration -------------------------------------------------------------------
  /// Forward kinematics, world inertias, composite inertias and the CoM. Everything else needs it first.
  void setConfiguration(const Configuration& q);

  const SE3& bodyPose(int body) const { return X_WB_[body]; }
  SE3 framePose(int frame) const;
  const Vec3& com() const { return p_WG_; }  // p_G

  /// 6×nv Jacobian of a frame: rows 1–3 world velocity of its origin, rows 4–6 world angular velocity.
  void frameJacobian(int frame, Jacobian& J) const;
  /// Same for an arbitrary point fixed to a body, given in world coordinates.
  void pointJacobian(int body, const Vec3& p_W, Jacobian& J) const;

  // ---- Stage 2: centroidal quantities (after setConfiguration) ------------------------------------
  /// J_G (3×nv), J_CMM (6×nv: linear momentum, angular momentum about the CoM, world axes), I_c (3×3).
  void computeCentroidal();
  const Jacobian3& comJacobian() const { return J_G_; }
  const Jacobian& centroidalMomentumMatrix() const { return J_CMM_; }
  const Mat3& lockedCentroidalInertia() const { return I_G_; }

  /// J̇_CMM ν (6), by a Newton–Euler pass without gravity. Needs only setConfiguration.
  Vec6 centroidalMomentumBias(const Velocity& nu);
  /// J̇ ν of a frame (6: linear acceleration of its origin, angular acceleration) at zero ν̇.
  Vec6 frameBiasAcceleration(int frame, const Velocity& nu);

  // ---- Stage 3: joint-space dynamics (after setConfiguration) -------------------------------------
  /// M(q), nv×nv, mixed representation, by composite rigid bodies.
  const Eigen::MatrixXd& computeMassMatrix();
  /// h(q,ν) = C(q,ν)ν + g(q), so that M ν̇ + h = generalized forces.
  const Eigen::VectorXd& computeBiasForces(const Velocity& nu);

  // ---- Stage 4: jets (after setConfiguration and computeCentroidal) -------------------------------
  /// a_k, r_k, A(q) (6×K) and the jet-frame Jacobians J_k. T enters only Λ.
  void computeJets(const Eigen::VectorXd& T);
  const JetMatrix& jetMap() const { return A_; }                // A(q)
  const Jacobian& jetMapDerivative() const { return Lambda_; }  // Λ(q,T), 6×nv: [Λ_b | Λ_s]
  const Vec3& thrustAxis(int k) const { return a_[k]; }         // a_k (world)
  const Vec3& jetArm(int k) const { return r_[k]; }             // r_k = p_Jk − p_G
  const Jacobian& jetJacobian(int k) const { return J_jet_[k]; }

  /// Everything the flight controller needs in one call: setConfiguration, computeCentroidal,
  /// computeJets.
  void update(const Configuration& q, const Eigen::VectorXd& T);

 private:
  using SpatialInertia = Mat6;
  // Newton–Euler pass at ν̇ = 0; fills body forces F_ (world, about O) with or without gravity.
  void newtonEulerPass(const Velocity& nu, bool with_gravity);

  const model::RobotModel& model_;
  int nb_ = 0, nj_ = 0, nv_ = 0;
  double m_ = 0.0, g_ = 9.81;
  std::vector<int> parent_, joint_of_body_;
  std::vector<std::vector<int>> support_;  // bodies on the path base → b that carry a joint, b included

  // configuration-dependent
  Vec3 p_WB0_ = Vec3::Zero();
  std::vector<SE3> X_WB_;
  std::vector<Vec3> z_W_;                   // joint axes (world)
  std::vector<Vec6> S_;                     // joint motion subspace (ω; v_O), world about O
  std::vector<SpatialInertia> I_O_, Ic_O_;  // body and composite spatial inertias about O
  std::vector<double> m_sub_;
  std::vector<Vec3> mc_sub_;  // subtree first moments Σ m c
  Vec3 p_WG_ = Vec3::Zero();

  // centroidal
  Jacobian3 J_G_;
  Jacobian J_CMM_;
  Mat3 I_G_ = Mat3::Zero();

  // velocity-dependent
  std::vector<Vec6> V_, Abias_, F_;

  Eigen::MatrixXd M_;
  Eigen::VectorXd h_;

  // jets
  std::vector<Vec3> a_, r_;
  std::vector<Jacobian> J_jet_;
  JetMatrix A_;
  Jacobian Lambda_;
};

}  // namespace jetsim::dynamics
