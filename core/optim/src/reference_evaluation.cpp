// The reference generator's NLP at x (controller-spec §6.2, §6.3): kinematic cache, cost, constraints, derivatives.
// Kinematic derivatives are written with the operator D_j = ∂/∂s_j of a quantity fixed to a body:
//   D_j v = [j moves b] z_j × v                        (vector v fixed to body b)
//   D_j x = [j moves b] z_j × (x − p_j)                (point x fixed to body b)
// with z_j, p_j the world axis and a point of joint j. Second derivatives follow by the product rule, using
// D_l z_j = [l moves j] z_l × z_j and D_l p_j = [l moves j] z_l × (p_j − p_l). A world rotation ω of the
// whole robot about the base moves points by ω × (x − p_B) and vectors by ω × v; rpy rates map to ω by E(rpy).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "jetsim/optim/reference_generator.hpp"

namespace jetsim::optim {

namespace {

/// E(rpy): world angular velocity = E · (roll, pitch, yaw) rates, for R = Rz(ψ)Ry(θ)Rx(φ) (spec §6.3.1).
Mat3 rpyRateMap(const Vec3& rpy) {
  const double th = rpy.y(), ps = rpy.z();
  Mat3 E;
  E.col(0) << std::cos(th) * std::cos(ps), std::cos(th) * std::sin(ps), -std::sin(th);
  E.col(1) << -std::sin(ps), std::cos(ps), 0.0;
  E.col(2) << 0.0, 0.0, 1.0;
  return E;
}

}  // namespace

void ReferenceProblem::update(const Eigen::VectorXd& x) {
  if (cached_ && x == x_cached_) return;
  const Configuration q = configuration(x);
  dyn_.setConfiguration(q);
  x_cached_ = x;
  cached_ = true;
  E_ = rpyRateMap(x.segment<3>(kRpy));
  p_B_ = q.p_WB;
  p_G_ = dyn_.com();
  T_ = x.segment(thrustOffset(), K_);
  for (int j = 0; j < n_; ++j) {
    const int b = model_.joints[j].body;
    const SE3& X = dyn_.bodyPose(b);
    z_[j] = X.R * model_.bodies[b].axis;
    p_[j] = X.p;
    mu_[j] = 0.0;
    Mc_[j].setZero();
  }
  for (int b = 0; b < static_cast<int>(model_.bodies.size()); ++b) {
    const model::Inertia& in = model_.bodies[b].inertia;
    const Vec3 c = dyn_.bodyPose(b).act(in.com);
    for (int j : anc_list_[b]) {
      mu_[j] += in.mass;
      Mc_[j] += in.mass * c;
    }
  }
  for (int k = 0; k < K_; ++k) {
    const SE3 X = dyn_.framePose(model_.jets[k].frame);
    p_jet_[k] = X.p;
    a_jet_[k] = X.R * model_.jets[k].axis_F;
  }
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    c_sphere_[i] = dyn_.framePose(spheres_[i].frame).act(spheres_[i].centre_L);
    pointJacobianX(spheres_[i].body, c_sphere_[i], J_sphere_[i]);
  }
  for (std::size_t l = 0; l < lines_.size(); ++l) {
    const SE3 X = dyn_.framePose(lines_[l].frame);
    p_line_[l] = X.act(lines_[l].offset_F);
    u_line_[l] = X.R * lines_[l].direction_F;
    pointJacobianX(lines_[l].body, p_line_[l], J_line_p_[l]);
    vectorJacobianX(lines_[l].body, u_line_[l], J_line_u_[l]);
  }
  if (settings_.landing) {
    for (int i = 0; i < 2; ++i) {
      const SE3 X = dyn_.framePose(sole_frame_[i]);
      n_sole_[i] = X.R.col(2);
      p_sole_[i] = X.p;
      c_sole_[i] = X.act(settings_.landing_sole_centre_S);
      vectorJacobianX(sole_body_[i], n_sole_[i], J_n_sole_[i]);
      pointJacobianX(sole_body_[i], p_sole_[i], J_p_sole_[i]);
      pointJacobianX(sole_body_[i], c_sole_[i], J_c_sole_[i]);
    }
    // D_j p_G = z_j × (Σ_{b below j} m_b c_b − μ_j p_j) / m; a world rotation about the base turns p_G − p_B
    J_G_.setZero();
    J_G_.block<3, 3>(0, kPosition).setIdentity();
    J_G_.block<3, 3>(0, kRpy) = -skew(p_G_ - p_B_) * E_;
    for (int j = 0; j < n_; ++j) J_G_.col(kJoints + j) = z_[j].cross(Mc_[j] - mu_[j] * p_[j]) / m_;
  }
}

void ReferenceProblem::pointJacobianX(int body, const Vec3& p, Eigen::Matrix<double, 3, Eigen::Dynamic>& J) const {
  J.setZero();
  J.block<3, 3>(0, kPosition).setIdentity();
  J.block<3, 3>(0, kRpy) = -skew(p - p_B_) * E_;
  for (int j : anc_list_[body]) J.col(kJoints + j) = z_[j].cross(p - p_[j]);
}

void ReferenceProblem::vectorJacobianX(int body, const Vec3& v, Eigen::Matrix<double, 3, Eigen::Dynamic>& J) const {
  J.setZero();
  J.block<3, 3>(0, kRpy) = -skew(v) * E_;
  for (int j : anc_list_[body]) J.col(kJoints + j) = z_[j].cross(v);
}

Vec6 ReferenceProblem::momentumColumn(int j) const {
  // ∂(A T)/∂s_j = Σ_k T_k [D_j a_k; (D_j p_k − D_j p_G) × a_k + r_k × D_j a_k]
  const Vec3 Dj_pG = z_[j].cross(Mc_[j] - mu_[j] * p_[j]) / m_;
  Vec6 col = Vec6::Zero();
  for (int k = 0; k < K_; ++k) {
    const bool moves = ancestor(j, model_.frames[model_.jets[k].frame].body);
    const Vec3 Dj_a = moves ? Vec3(z_[j].cross(a_jet_[k])) : Vec3::Zero();
    const Vec3 Dj_p = moves ? Vec3(z_[j].cross(p_jet_[k] - p_[j])) : Vec3::Zero();
    col.head<3>() += T_[k] * Dj_a;
    col.tail<3>() += T_[k] * ((Dj_p - Dj_pG).cross(a_jet_[k]) + (p_jet_[k] - p_G_).cross(Dj_a));
  }
  return col;
}

Vec6 ReferenceProblem::momentumRate(const Eigen::VectorXd& x) {
  update(x);
  Vec6 L_dot = Vec6::Zero();
  for (int k = 0; k < K_; ++k) {
    L_dot.head<3>() += T_[k] * a_jet_[k];
    L_dot.tail<3>() += T_[k] * (p_jet_[k] - p_G_).cross(a_jet_[k]);
  }
  L_dot[2] -= m_ * settings_.gravity;
  return L_dot;
}

Eigen::MatrixXd ReferenceProblem::manipulabilityMatrix(const Eigen::VectorXd& x) {
  update(x);
  Eigen::MatrixXd C(6, c_joints_.size());
  for (std::size_t i = 0; i < c_joints_.size(); ++i) C.col(i) = momentumColumn(c_joints_[i]);
  return C;
}

double ReferenceProblem::manipulability(const Eigen::VectorXd& x) {
  const Eigen::MatrixXd C = manipulabilityMatrix(x);
  return (C * C.transpose()).determinant();
}

double ReferenceProblem::objective(const Eigen::VectorXd& x) {
  const double d = std::max(manipulability(x), 0.0);
  const Eigen::VectorXd dx = x - x0_;
  return settings_.W_Lambda / (std::sqrt(d) + settings_.det_offset) + 0.5 * dx.dot(W_reg_.cwiseProduct(dx));
}

void ReferenceProblem::objectiveGradient(const Eigen::VectorXd& x, Eigen::VectorXd& grad) {
  grad = W_reg_.cwiseProduct(x - x0_);
  const Eigen::MatrixXd C = manipulabilityMatrix(x);  // also updates the cache
  const Eigen::MatrixXd P = C * C.transpose();
  const double d = P.determinant();
  if (!(d > 0.0)) return;  // singular C: the term is flat to first order
  // ∂f_Λ/∂x = −W_Λ sqrt(d) / (sqrt(d) + δ)² · ⟨G, ∂C/∂x⟩ with G = (C Cᵀ)⁻¹ C   (∂ log d = 2 ⟨G, ∂C⟩).
  // The term is invariant to base translation and world rotation, so only joints and thrusts contribute.
  const Eigen::MatrixXd G = P.ldlt().solve(C);
  const double sd = std::sqrt(d);
  const double kappa = -settings_.W_Lambda * sd / ((sd + settings_.det_offset) * (sd + settings_.det_offset));
  const int nc = static_cast<int>(c_joints_.size());

  // Per C column i and jet k: first derivatives D_i a_k, D_i p_k, and D_i p_G.
  std::vector<Vec3> Di_a(nc * K_), Di_p(nc * K_), Di_pG(nc);
  for (int ii = 0; ii < nc; ++ii) {
    const int i = c_joints_[ii];
    Di_pG[ii] = z_[i].cross(Mc_[i] - mu_[i] * p_[i]) / m_;
    for (int k = 0; k < K_; ++k) {
      const bool moves = ancestor(i, model_.frames[model_.jets[k].frame].body);
      Di_a[ii * K_ + k] = moves ? Vec3(z_[i].cross(a_jet_[k])) : Vec3::Zero();
      Di_p[ii * K_ + k] = moves ? Vec3(z_[i].cross(p_jet_[k] - p_[i])) : Vec3::Zero();
    }
  }
  // Thrusts: C is linear in T.
  for (int k = 0; k < K_; ++k) {
    double acc = 0.0;
    for (int ii = 0; ii < nc; ++ii) {
      const Vec3& Da = Di_a[ii * K_ + k];
      const Vec3 ang = (Di_p[ii * K_ + k] - Di_pG[ii]).cross(a_jet_[k]) + (p_jet_[k] - p_G_).cross(Da);
      acc += G.col(ii).head<3>().dot(Da) + G.col(ii).tail<3>().dot(ang);
    }
    grad[thrustOffset() + k] += kappa * acc;
  }
  // Joints: D_l of every column of C.
  for (int l = 0; l < n_; ++l) {
    const Vec3 Dl_pG = z_[l].cross(Mc_[l] - mu_[l] * p_[l]) / m_;
    std::vector<Vec3> Dl_a(K_), Dl_p(K_);
    for (int k = 0; k < K_; ++k) {
      const bool moves = ancestor(l, model_.frames[model_.jets[k].frame].body);
      Dl_a[k] = moves ? Vec3(z_[l].cross(a_jet_[k])) : Vec3::Zero();
      Dl_p[k] = moves ? Vec3(z_[l].cross(p_jet_[k] - p_[l])) : Vec3::Zero();
    }
    double acc = 0.0;
    for (int ii = 0; ii < nc; ++ii) {
      const int i = c_joints_[ii];
      const int body_i = model_.joints[i].body;
      const bool l_moves_i = ancestor(l, body_i);
      const Vec3 Dl_zi = l_moves_i ? Vec3(z_[l].cross(z_[i])) : Vec3::Zero();
      const Vec3 Dl_pi = l_moves_i ? Vec3(z_[l].cross(p_[i] - p_[l])) : Vec3::Zero();
      // Σ_{b below i} m_b D_l c_b: the bodies below both i and l.
      Vec3 S_il = Vec3::Zero();
      if (l_moves_i)
        S_il = z_[l].cross(Mc_[i] - mu_[i] * p_[l]);
      else if (ancestor(i, model_.joints[l].body))
        S_il = z_[l].cross(Mc_[l] - mu_[l] * p_[l]);
      const Vec3 DlDi_pG = (Dl_zi.cross(Mc_[i] - mu_[i] * p_[i]) + z_[i].cross(S_il - mu_[i] * Dl_pi)) / m_;
      Vec3 lin = Vec3::Zero(), ang = Vec3::Zero();
      for (int k = 0; k < K_; ++k) {
        const bool i_moves_k = ancestor(i, model_.frames[model_.jets[k].frame].body);
        Vec3 DlDi_a = Vec3::Zero(), DlDi_p = Vec3::Zero();
        if (i_moves_k) {
          DlDi_a = Dl_zi.cross(a_jet_[k]) + z_[i].cross(Dl_a[k]);
          DlDi_p = Dl_zi.cross(p_jet_[k] - p_[i]) + z_[i].cross(Dl_p[k] - Dl_pi);
        }
        const Vec3& Di_ak = Di_a[ii * K_ + k];
        const Vec3& Di_pk = Di_p[ii * K_ + k];
        lin += T_[k] * DlDi_a;
        ang += T_[k] * ((DlDi_p - DlDi_pG).cross(a_jet_[k]) + (Di_pk - Di_pG[ii]).cross(Dl_a[k]) +
                        (Dl_p[k] - Dl_pG).cross(Di_ak) + (p_jet_[k] - p_G_).cross(DlDi_a));
      }
      acc += G.col(ii).head<3>().dot(lin) + G.col(ii).tail<3>().dot(ang);
    }
    grad[kJoints + l] += kappa * acc;
  }
}

void ReferenceProblem::constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  g.resize(ng());
  g[0] = momentumRate(x).squaredNorm();  // updates the cache
  int row = 1;
  for (const Pair& pr : pairs_) {
    const double rho = spheres_[pr.a].radius + spheres_[pr.b].radius;
    g[row++] = (c_sphere_[pr.a] - c_sphere_[pr.b]).squaredNorm() - rho * rho;
  }
  for (const Cone& cn : cones_) {
    const Vec3 d = p_line_[cn.line] - c_sphere_[cn.sphere];
    const double t = d.dot(u_line_[cn.line]);
    const double rho = spheres_[cn.sphere].radius;
    g[row++] = d.squaredNorm() - t * t - rho * rho;  // dᵀ (𝟙 − u uᵀ) d − ρ²
  }
  if (settings_.landing) {
    for (int i = 0; i < 2; ++i) {
      g[row++] = n_sole_[i].x();
      g[row++] = n_sole_[i].y();
    }
    g[row++] = p_sole_[0].z() - p_sole_[1].z();
    const Eigen::Vector2d& w = settings_.landing_com_sole_weights;
    const Vec3 e = p_G_ - (w[0] * c_sole_[0] + w[1] * c_sole_[1]);
    g[row++] = e.x();
    g[row++] = e.y();
  }
}

void ReferenceProblem::momentumRateJacobian(const Eigen::VectorXd& x, Eigen::Matrix<double, 6, Eigen::Dynamic>& dL) {
  update(x);
  // ∂L̇/∂p_B = 0, ∂L̇/∂ω = −[S(Σ T a); S(Σ T r × a)] (a world rotation turns both sums), ∂L̇/∂s = Λ_s, ∂L̇/∂T = A.
  Vec3 F = Vec3::Zero(), M = Vec3::Zero();
  dL.setZero(6, nx_);
  for (int k = 0; k < K_; ++k) {
    const Vec3 rxa = (p_jet_[k] - p_G_).cross(a_jet_[k]);
    F += T_[k] * a_jet_[k];
    M += T_[k] * rxa;
    dL.col(thrustOffset() + k) << a_jet_[k], rxa;
  }
  dL.block<3, 3>(0, kRpy) = -skew(F) * E_;
  dL.block<3, 3>(3, kRpy) = -skew(M) * E_;
  for (int j = 0; j < n_; ++j) dL.col(kJoints + j) = momentumColumn(j);
}

void ReferenceProblem::constraintJacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) {
  J.setZero(ng(), nx_);
  const Vec6 L_dot = momentumRate(x);  // updates the cache
  Eigen::Matrix<double, 6, Eigen::Dynamic> dL;
  momentumRateJacobian(x, dL);
  J.row(0) = 2.0 * L_dot.transpose() * dL;  // ∂‖L̇‖² = 2 L̇ᵀ ∂L̇
  int row = 1;
  for (const Pair& pr : pairs_) {
    const Vec3 d = c_sphere_[pr.a] - c_sphere_[pr.b];
    J.row(row++) = 2.0 * d.transpose() * (J_sphere_[pr.a] - J_sphere_[pr.b]);
  }
  for (const Cone& cn : cones_) {
    const Vec3 d = p_line_[cn.line] - c_sphere_[cn.sphere];
    const Vec3& u = u_line_[cn.line];
    const double t = d.dot(u);
    J.row(row++) = 2.0 * (d - t * u).transpose() * (J_line_p_[cn.line] - J_sphere_[cn.sphere]) -
                   2.0 * t * d.transpose() * J_line_u_[cn.line];
  }
  if (settings_.landing) {
    for (int i = 0; i < 2; ++i) {
      J.row(row++) = J_n_sole_[i].row(0);
      J.row(row++) = J_n_sole_[i].row(1);
    }
    J.row(row++) = J_p_sole_[0].row(2) - J_p_sole_[1].row(2);
    const Eigen::Vector2d& w = settings_.landing_com_sole_weights;
    J.row(row++) = J_G_.row(0) - (w[0] * J_c_sole_[0].row(0) + w[1] * J_c_sole_[1].row(0));
    J.row(row++) = J_G_.row(1) - (w[0] * J_c_sole_[0].row(1) + w[1] * J_c_sole_[1].row(1));
  }
  // Base translation never enters a constraint; clear round-off there so the dense form matches the structure.
  J.leftCols<3>().setZero();
}

void ReferenceProblem::constraintJacobianValues(const Eigen::VectorXd& x, double* values) {
  Eigen::MatrixXd J;
  constraintJacobian(x, J);
  for (std::size_t e = 0; e < structure_.size(); ++e) values[e] = J(structure_[e].first, structure_[e].second);
}

std::pair<double, double> ReferenceProblem::minimumClearances(const Eigen::VectorXd& x) {
  update(x);
  double self = std::numeric_limits<double>::infinity(), cone = std::numeric_limits<double>::infinity();
  for (const Pair& pr : pairs_)
    self = std::min(self, (c_sphere_[pr.a] - c_sphere_[pr.b]).norm() - spheres_[pr.a].radius - spheres_[pr.b].radius);
  for (const Cone& cn : cones_) {
    const Vec3 d = p_line_[cn.line] - c_sphere_[cn.sphere];
    const Vec3 perp = d - d.dot(u_line_[cn.line]) * u_line_[cn.line];
    cone = std::min(cone, perp.norm() - spheres_[cn.sphere].radius);
  }
  return {self, cone};
}

ReferenceProblem::LandingGeometry ReferenceProblem::landingGeometry(const Eigen::VectorXd& x) {
  LandingGeometry out;
  if (!settings_.landing) return out;
  update(x);
  for (int i = 0; i < 2; ++i) out.sole_tilt_rad[i] = std::acos(std::clamp(n_sole_[i].z(), -1.0, 1.0));
  out.height_difference_m = p_sole_[0].z() - p_sole_[1].z();
  const Eigen::Vector2d& w = settings_.landing_com_sole_weights;
  out.com_offset_m = (p_G_ - (w[0] * c_sole_[0] + w[1] * c_sole_[1])).head<2>();
  return out;
}

std::vector<SphereWorld> ReferenceProblem::spheres(const Eigen::VectorXd& x) {
  update(x);
  std::vector<SphereWorld> out;
  for (std::size_t i = 0; i < spheres_.size(); ++i)
    out.push_back({config_.sphere_sets[spheres_[i].set].link, c_sphere_[i], spheres_[i].radius});
  return out;
}

std::vector<ConeLineWorld> ReferenceProblem::coneLines(const Eigen::VectorXd& x) {
  update(x);
  std::vector<ConeLineWorld> out;
  for (std::size_t l = 0; l < lines_.size(); ++l)
    out.push_back({model_.jets[lines_[l].jet].name, p_line_[l], u_line_[l]});
  return out;
}

}  // namespace jetsim::optim
