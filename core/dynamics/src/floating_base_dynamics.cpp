#include "jetsim/dynamics/floating_base_dynamics.hpp"

namespace jetsim::dynamics {

namespace {

// Spatial vectors here are (angular; linear), world axes, about the world origin.
inline Vec6 crossMotion(const Vec6& V, const Vec6& M) {
  Vec6 out;
  out.head<3>() = V.head<3>().cross(M.head<3>());
  out.tail<3>() = V.head<3>().cross(M.tail<3>()) + V.tail<3>().cross(M.head<3>());
  return out;
}

inline Vec6 crossForce(const Vec6& V, const Vec6& F) {
  Vec6 out;
  out.head<3>() = V.head<3>().cross(F.head<3>()) + V.tail<3>().cross(F.tail<3>());
  out.tail<3>() = V.head<3>().cross(F.tail<3>());
  return out;
}

/// Spatial inertia about O of a body with mass m, CoM c and rotational inertia I_c (world axes).
inline Mat6 spatialInertiaAboutOrigin(double m, const Vec3& c, const Mat3& I_c) {
  const Mat3 Sc = skew(c);
  Mat6 I;
  I.topLeftCorner<3, 3>() = I_c - m * Sc * Sc;
  I.topRightCorner<3, 3>() = m * Sc;
  I.bottomLeftCorner<3, 3>() = -m * Sc;
  I.bottomRightCorner<3, 3>() = m * Mat3::Identity();
  return I;
}

/// Mixed base generalized force from a spatial force about O: (f; n about p_B).
inline Vec6 baseForce(const Vec6& F, const Vec3& p_B) {
  Vec6 out;
  out.head<3>() = F.tail<3>();
  out.tail<3>() = F.head<3>() - p_B.cross(F.tail<3>());
  return out;
}

/// Spatial twist (ω; v_O) of the base from its mixed velocity (v_B, ω_B).
inline Vec6 baseTwist(const Vec3& v_B, const Vec3& w_B, const Vec3& p_B) {
  Vec6 V;
  V.head<3>() = w_B;
  V.tail<3>() = v_B - w_B.cross(p_B);
  return V;
}

}  // namespace

FloatingBaseDynamics::FloatingBaseDynamics(const model::RobotModel& model, double gravity)
    : model_(model), g_(gravity) {
  nb_ = static_cast<int>(model.bodies.size());
  nj_ = model.dofs();
  nv_ = model.nv();
  m_ = model.totalMass();
  parent_.resize(nb_);
  joint_of_body_.resize(nb_);
  support_.resize(nb_);
  for (int b = 0; b < nb_; ++b) {
    parent_[b] = model.bodies[b].parent;
    joint_of_body_[b] = model.bodies[b].joint;
    for (int a = b; a > 0; a = parent_[a]) support_[b].push_back(a);
  }
  X_WB_.resize(nb_);
  z_W_.assign(nb_, Vec3::Zero());
  S_.assign(nb_, Vec6::Zero());
  I_O_.assign(nb_, Mat6::Zero());
  Ic_O_.assign(nb_, Mat6::Zero());
  m_sub_.assign(nb_, 0.0);
  mc_sub_.assign(nb_, Vec3::Zero());
  V_.assign(nb_, Vec6::Zero());
  Abias_.assign(nb_, Vec6::Zero());
  F_.assign(nb_, Vec6::Zero());
  J_G_ = Jacobian3::Zero(3, nv_);
  J_CMM_ = Jacobian::Zero(6, nv_);
  M_ = Eigen::MatrixXd::Zero(nv_, nv_);
  h_ = Eigen::VectorXd::Zero(nv_);
  const int nk = static_cast<int>(model.jets.size());
  a_.assign(nk, Vec3::Zero());
  r_.assign(nk, Vec3::Zero());
  J_jet_.assign(nk, Jacobian::Zero(6, nv_));
  A_ = JetMatrix::Zero(6, nk);
  Lambda_ = Jacobian::Zero(6, nv_);
}

void FloatingBaseDynamics::setConfiguration(const Configuration& q) {
  p_WB0_ = q.p_WB;
  X_WB_[0] = SE3{q.R_WB, q.p_WB};
  for (int b = 1; b < nb_; ++b) {
    const model::Body& body = model_.bodies[b];
    const SE3& X_WP = X_WB_[parent_[b]];
    const SE3 X_WJ = X_WP * body.X_PB0;  // joint frame at zero angle
    X_WB_[b] = X_WJ * SE3{rotationAboutAxis(body.axis, q.s[body.joint]), Vec3::Zero()};
    z_W_[b] = X_WJ.R * body.axis;
    S_[b].head<3>() = z_W_[b];
    S_[b].tail<3>() = X_WB_[b].p.cross(z_W_[b]);
  }
  for (int b = 0; b < nb_; ++b) {
    const model::Inertia& in = model_.bodies[b].inertia;
    const Mat3& R = X_WB_[b].R;
    const Vec3 c = X_WB_[b].act(in.com);
    I_O_[b] = spatialInertiaAboutOrigin(in.mass, c, R * in.I_com * R.transpose());
    Ic_O_[b] = I_O_[b];
    m_sub_[b] = in.mass;
    mc_sub_[b] = in.mass * c;
  }
  for (int b = nb_ - 1; b > 0; --b) {
    Ic_O_[parent_[b]] += Ic_O_[b];
    m_sub_[parent_[b]] += m_sub_[b];
    mc_sub_[parent_[b]] += mc_sub_[b];
  }
  p_WG_ = mc_sub_[0] / m_;
}

SE3 FloatingBaseDynamics::framePose(int frame) const {
  const model::Frame& f = model_.frames[frame];
  return X_WB_[f.body] * f.X_BF;
}

void FloatingBaseDynamics::pointJacobian(int body, const Vec3& p_W, Jacobian& J) const {
  J.setZero();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -skew(p_W - p_WB0_);
  J.block<3, 3>(3, 3).setIdentity();
  for (int a : support_[body]) {
    const int col = 6 + joint_of_body_[a];
    J.block<3, 1>(0, col) = z_W_[a].cross(p_W - X_WB_[a].p);
    J.block<3, 1>(3, col) = z_W_[a];
  }
}

void FloatingBaseDynamics::frameJacobian(int frame, Jacobian& J) const {
  const model::Frame& f = model_.frames[frame];
  pointJacobian(f.body, X_WB_[f.body].act(f.X_BF.p), J);
}

void FloatingBaseDynamics::computeCentroidal() {
  // CoM Jacobian from subtree centres of mass.
  J_G_.setZero();
  J_G_.block<3, 3>(0, 0).setIdentity();
  J_G_.block<3, 3>(0, 3) = -skew(p_WG_ - p_WB0_);
  // Centroidal momentum matrix from composite spatial inertias: column = Ic S, moved to the CoM.
  auto toCentroidal = [&](const Vec6& h_O, int col) {
    J_CMM_.block<3, 1>(0, col) = h_O.tail<3>();
    J_CMM_.block<3, 1>(3, col) = h_O.head<3>() - p_WG_.cross(h_O.tail<3>());
  };
  Mat6 S_B = Mat6::Zero();  // base motion subspace, rows (ω; v_O), columns (v_B, ω_B)
  S_B.block<3, 3>(3, 0).setIdentity();
  S_B.block<3, 3>(0, 3).setIdentity();
  S_B.block<3, 3>(3, 3) = skew(p_WB0_);
  const Mat6 H_B = Ic_O_[0] * S_B;
  for (int c = 0; c < 6; ++c) toCentroidal(H_B.col(c), c);
  for (int b = 1; b < nb_; ++b) {
    const int col = 6 + joint_of_body_[b];
    const Vec3 c_sub = mc_sub_[b] / m_sub_[b];
    J_G_.col(col) = (m_sub_[b] / m_) * z_W_[b].cross(c_sub - X_WB_[b].p);
    toCentroidal(Ic_O_[b] * S_[b], col);
  }
  const Mat3 Sg = skew(p_WG_);
  I_G_ = Ic_O_[0].topLeftCorner<3, 3>() + m_ * Sg * Sg;
}

void FloatingBaseDynamics::newtonEulerPass(const Velocity& nu, bool with_gravity) {
  V_[0] = baseTwist(nu.segment<3>(0), nu.segment<3>(3), p_WB0_);
  Abias_[0].setZero();
  Abias_[0].tail<3>() = nu.segment<3>(0).cross(nu.segment<3>(3));
  if (with_gravity) Abias_[0].tail<3>() += Vec3(0.0, 0.0, g_);
  for (int b = 1; b < nb_; ++b) {
    const Vec6 vJ = S_[b] * nu[6 + joint_of_body_[b]];
    V_[b] = V_[parent_[b]] + vJ;
    Abias_[b] = Abias_[parent_[b]] + crossMotion(V_[b], vJ);
  }
  for (int b = 0; b < nb_; ++b) F_[b] = I_O_[b] * Abias_[b] + crossForce(V_[b], I_O_[b] * V_[b]);
  for (int b = nb_ - 1; b > 0; --b) F_[parent_[b]] += F_[b];
}

Vec6 FloatingBaseDynamics::centroidalMomentumBias(const Velocity& nu) {
  newtonEulerPass(nu, false);
  // d/dt of the total spatial momentum about O is the sum of body forces; move it to the CoM.
  Vec6 out;
  out.head<3>() = F_[0].tail<3>();
  out.tail<3>() = F_[0].head<3>() - p_WG_.cross(F_[0].tail<3>());
  return out;
}

Vec6 FloatingBaseDynamics::frameBiasAcceleration(int frame, const Velocity& nu) {
  newtonEulerPass(nu, false);
  const model::Frame& f = model_.frames[frame];
  const Vec3 p = X_WB_[f.body].act(f.X_BF.p);
  const Vec6& V = V_[f.body];
  const Vec6& A = Abias_[f.body];
  // Classical acceleration of the point from the spatial one: a_p = a_O + α × p + ω × v_p.
  const Vec3 v_p = V.tail<3>() + V.head<3>().cross(p);
  Vec6 out;
  out.head<3>() = A.tail<3>() + A.head<3>().cross(p) + V.head<3>().cross(v_p);
  out.tail<3>() = A.head<3>();
  return out;
}

const Eigen::MatrixXd& FloatingBaseDynamics::computeMassMatrix() {
  Mat6 S_B = Mat6::Zero();
  S_B.block<3, 3>(3, 0).setIdentity();
  S_B.block<3, 3>(0, 3).setIdentity();
  S_B.block<3, 3>(3, 3) = skew(p_WB0_);
  M_.topLeftCorner<6, 6>() = S_B.transpose() * Ic_O_[0] * S_B;
  for (int b = 1; b < nb_; ++b) {
    const int i = 6 + joint_of_body_[b];
    const Vec6 F = Ic_O_[b] * S_[b];
    for (int a : support_[b]) {
      const int j = 6 + joint_of_body_[a];
      M_(i, j) = M_(j, i) = S_[a].dot(F);
    }
    const Vec6 fb = baseForce(F, p_WB0_);
    M_.block<6, 1>(0, i) = fb;
    M_.block<1, 6>(i, 0) = fb.transpose();
  }
  return M_;
}

const Eigen::VectorXd& FloatingBaseDynamics::computeBiasForces(const Velocity& nu) {
  newtonEulerPass(nu, true);
  h_.head<6>() = baseForce(F_[0], p_WB0_);
  for (int b = 1; b < nb_; ++b) h_[6 + joint_of_body_[b]] = S_[b].dot(F_[b]);
  return h_;
}

void FloatingBaseDynamics::computeJets(const Eigen::VectorXd& T) {
  Lambda_.setZero();
  for (std::size_t k = 0; k < model_.jets.size(); ++k) {
    const model::Jet& jet = model_.jets[k];
    const SE3 X_WJ = framePose(jet.frame);
    a_[k] = X_WJ.R * jet.axis_F;
    r_[k] = X_WJ.p - p_WG_;
    A_.block<3, 1>(0, k) = a_[k];
    A_.block<3, 1>(3, k) = r_[k].cross(a_[k]);
    Jacobian& J = J_jet_[k];
    frameJacobian(jet.frame, J);
    const Mat3 Sa = skew(a_[k]);
    const Mat3 SrSa = skew(r_[k]) * Sa;
    const double Tk = T[k];
    Lambda_.topRows<3>().noalias() -= Tk * Sa * J.bottomRows<3>();
    Lambda_.bottomRows<3>().noalias() -= Tk * Sa * J.topRows<3>();
    Lambda_.bottomRows<3>().noalias() += Tk * Sa * J_G_;
    Lambda_.bottomRows<3>().noalias() -= Tk * SrSa * J.bottomRows<3>();
  }
}

void FloatingBaseDynamics::update(const Configuration& q, const Eigen::VectorXd& T) {
  setConfiguration(q);
  computeCentroidal();
  computeJets(T);
}

}  // namespace jetsim::dynamics
