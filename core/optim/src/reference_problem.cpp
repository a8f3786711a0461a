// The reference generator's NLP (controller-spec §6): layout, bounds, cost, constraints and their analytic
// derivatives. Kinematic derivatives are written with the operator D_j = ∂/∂s_j of a quantity fixed to a body:
//   D_j v = [j moves b] z_j × v                        (vector v fixed to body b)
//   D_j x = [j moves b] z_j × (x − p_j)                (point x fixed to body b)
// with z_j, p_j the world axis and a point of joint j. Second derivatives follow by the product rule, using
// D_l z_j = [l moves j] z_l × z_j and D_l p_j = [l moves j] z_l × (p_j − p_l). A world rotation ω of the
// whole robot about the base moves points by ω × (x − p_B) and vectors by ω × v; rpy rates map to ω by E(rpy).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"
#include "jetsim/optim/reference_generator.hpp"

namespace jetsim::optim {

namespace {

constexpr double kDeg = M_PI / 180.0;

/// E(rpy): world angular velocity = E · (roll, pitch, yaw) rates, for R = Rz(ψ)Ry(θ)Rx(φ) (spec §6.3.1).
Mat3 rpyRateMap(const Vec3& rpy) {
  const double th = rpy.y(), ps = rpy.z();
  Mat3 E;
  E.col(0) << std::cos(th) * std::cos(ps), std::cos(th) * std::sin(ps), -std::sin(th);
  E.col(1) << -std::sin(ps), std::cos(ps), 0.0;
  E.col(2) << 0.0, 0.0, 1.0;
  return E;
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

/// "l_hip_pitch" → "hip_pitch"; torso names unchanged.
std::string withoutSide(const std::string& name) {
  return (startsWith(name, "l_") || startsWith(name, "r_")) ? name.substr(2) : name;
}

/// 'l' or 'r' when the jet's frame hangs below a shoulder or elbow joint of that side, else 0.
char armSideOfJet(const model::RobotModel& model, int jet) {
  for (int b = model.frames[model.jets[jet].frame].body; b > 0; b = model.bodies[b].parent) {
    const int j = model.bodies[b].joint;
    if (j < 0) continue;
    const std::string& name = model.joints[j].name;
    const std::string rest = withoutSide(name);
    if (rest != name && (startsWith(rest, "shoulder") || startsWith(rest, "elbow"))) return name[0];
  }
  return 0;
}

}  // namespace

void ReferenceSettings::validate(const std::string& where) const {
  auto positive = [&](const char* name, double v) {
    if (!std::isfinite(v) || v <= 0.0) throwInputError(where, std::string(name) + " must be finite and > 0");
  };
  positive("epsilon", epsilon);
  positive("W_Lambda", W_Lambda);
  positive("gravity", gravity);
  positive("base_position_range_m", base_position_range_m);
  positive("tilt_range_rad", tilt_range_rad);
  positive("yaw_range_rad", yaw_range_rad);
  positive("tolerance", tolerance);
  positive("constraint_tolerance", constraint_tolerance);
  if (!std::isfinite(det_offset) || det_offset < 0.0) throwInputError(where, "det_offset must be finite and ≥ 0");
  if (!std::isfinite(regularization) || regularization < 0.0)
    throwInputError(where, "regularization must be finite and ≥ 0");
  if (max_iterations < 0) throwInputError(where, "max_iterations must be ≥ 0");
  if (!std::isfinite(thrust_margin) || thrust_margin < 0.0 || thrust_margin >= 1.0)
    throwInputError(where, "thrust_margin must be in [0, 1)");
  if (landing) {
    positive("landing_sole_tilt_rad", landing_sole_tilt_rad);
    positive("landing_com_box_m", landing_com_box_m);
    if (!(landing_leg_range > 0.0 && landing_leg_range <= 1.0))
      throwInputError(where, "landing_leg_range must be in (0, 1]");
    if (!landing_sole_centre_S.allFinite()) throwInputError(where, "landing_sole_centre_S must be finite");
    requireConvexWeights(where, "landing_com_sole_weights", landing_com_sole_weights);
  }
}

// Spec §6.4, generalised: the authors' code has two cases (right-arm jet, left-back jet). Base table [deg]
// scaled at both ends by group: torso ×0.3; shoulder pitch/roll/yaw ×0.2 on the arm whose jet failed and
// ×0.5 otherwise; elbows keep their lower end and halve the upper; legs ×0.3 when an arm jet failed, ×0.2
// otherwise (back jet or none). For the two paper cases this reproduces the spec's table exactly; mirror
// cases get the mirrored bounds and the no-failure case those of a back-jet failure.
std::pair<Eigen::VectorXd, Eigen::VectorXd> referenceJointBounds(const model::RobotModel& model,
                                                                 std::optional<int> failed_jet,
                                                                 bool whole_upper_body_range) {
  struct Row {
    const char* name;
    double lo, hi;
  };
  static const Row kBase[] = {{"torso_pitch", -20, 70},    {"torso_roll", -30, 30},   {"torso_yaw", -50, 50},
                              {"shoulder_pitch", -90, 10}, {"shoulder_roll", 0, 160}, {"shoulder_yaw", -35, 80},
                              {"elbow", 17, 105},          {"hip_pitch", -35, 80},    {"hip_roll", -15, 90},
                              {"hip_yaw", -70, 70},        {"knee", -100, 0},         {"ankle_pitch", -30, 30},
                              {"ankle_roll", -20, 20}};
  const char failed_arm = failed_jet ? armSideOfJet(model, *failed_jet) : 0;
  const double leg_scale = failed_arm != 0 ? 0.3 : 0.2;
  Eigen::VectorXd lo(model.dofs()), hi(model.dofs());
  for (int j = 0; j < model.dofs(); ++j) {
    const std::string& name = model.joints[j].name;
    const std::string key = withoutSide(name);
    lo[j] = model.joints[j].lower;
    hi[j] = model.joints[j].upper;
    for (const Row& r : kBase) {
      if (key != r.name) continue;
      double s_lo = 1.0, s_hi = 1.0;
      const bool upper_body = startsWith(key, "torso") || key == "elbow" || startsWith(key, "shoulder");
      if (upper_body && whole_upper_body_range) {
        // the table's range itself, within the model's
        lo[j] = std::max(lo[j], r.lo * kDeg);
        hi[j] = std::min(hi[j], r.hi * kDeg);
        continue;
      }
      if (startsWith(key, "torso")) {
        s_lo = s_hi = 0.3;
      } else if (key == "elbow") {
        s_hi = 0.5;
      } else if (startsWith(key, "shoulder")) {
        s_lo = s_hi = (failed_arm != 0 && name[0] == failed_arm) ? 0.2 : 0.5;
      } else {
        s_lo = s_hi = leg_scale;
      }
      lo[j] = s_lo * r.lo * kDeg;
      hi[j] = s_hi * r.hi * kDeg;
    }
  }
  return {lo, hi};
}

ReferenceProblem::ReferenceProblem(const model::RobotModel& model, const ReferenceConfig& config,
                                   std::optional<int> failed_jet, const Eigen::VectorXd& s0, const Eigen::VectorXd& T0,
                                   const ReferenceSettings& settings)
    : model_(model), config_(config), failed_jet_(failed_jet), settings_(settings), dyn_(model, settings.gravity) {
  const std::string where = config.where.empty() ? std::string("reference generator") : config.where;
  settings_.validate("reference generator settings");
  n_ = model.dofs();
  K_ = static_cast<int>(model.jets.size());
  nx_ = kJoints + n_ + K_;
  m_ = model.totalMass();
  if (s0.size() != n_) throwInputError(where, "initial joint vector has the wrong size");
  if (T0.size() != K_) throwInputError(where, "initial thrust vector has the wrong size");
  if (failed_jet && (*failed_jet < 0 || *failed_jet >= K_)) throwInputError(where, "failed jet index out of range");
  if (K_ == 0) throwInputError(where, "the robot has no jets");

  // Which joints move which body.
  const int nb = static_cast<int>(model.bodies.size());
  anc_.setZero(n_, nb);
  anc_list_.assign(nb, {});
  for (int b = 0; b < nb; ++b)
    for (int a = b; a > 0; a = model.bodies[a].parent)
      if (model.bodies[a].joint >= 0) {
        anc_(model.bodies[a].joint, b) = 1;
        anc_list_[b].push_back(model.bodies[a].joint);
      }
  // C's columns: the joints that move at least one jet (torso and arms on the iRonCub model).
  for (int j = 0; j < n_; ++j)
    for (const model::Jet& jet : model.jets)
      if (ancestor(j, model.frames[jet.frame].body)) {
        c_joints_.push_back(j);
        break;
      }
  if (c_joints_.empty()) throwInputError(where, "no joint moves a jet: the manipulability matrix is empty");

  // Spheres, self-collision pairs, exhaust lines and cone constraints.
  std::vector<int> set_frame;
  for (std::size_t i = 0; i < config.sphere_sets.size(); ++i) {
    const SphereSet& set = config.sphere_sets[i];
    const auto f = model.frameIndex(set.link);
    if (!f)
      throwInputError(where,
                      "spheres[" + std::to_string(i) + "].link: '" + set.link + "' is not a frame of " + model.source);
    set_frame.push_back(*f);
    for (std::size_t c = 0; c < set.centres_L.size(); ++c)
      spheres_.push_back({static_cast<int>(i), *f, model.frames[*f].body, set.centres_L[c], set.radii[c]});
  }
  auto excluded = [&](const std::string& a, const std::string& b) {
    for (const auto& [x, y] : config.excluded_pairs)
      if ((x == a && y == b) || (x == b && y == a)) return true;
    return false;
  };
  const int ns = static_cast<int>(spheres_.size());
  for (int a = 0; a < ns; ++a)
    for (int b = a + 1; b < ns; ++b) {
      const int sa = spheres_[a].set, sb = spheres_[b].set;
      if (sa == sb || excluded(config.sphere_sets[sa].link, config.sphere_sets[sb].link)) continue;
      pairs_.push_back({a, b});
    }
  // Lines (spec §6.3.3): start r (sin φ, −cos φ, 0) on the nozzle circle (the spec's θ = π − φ), direction the
  // jet z axis tilted by α about (cos φ, sin φ, 0)-like axes so that every line flares outward downstream.
  const double alpha = config.cone_half_angle_rad, r = config.cone_nozzle_radius_m;
  for (int k = 0; k < K_; ++k) {
    if (failed_jet && *failed_jet == k) continue;
    const int f = model.jets[k].frame;
    for (int l = 0; l < config.cone_lines; ++l) {
      const double phi = 2.0 * M_PI * l / config.cone_lines;
      const double beta = alpha * std::sin(phi), gamma = alpha * std::cos(phi);
      Line line;
      line.jet = k;
      line.frame = f;
      line.body = model.frames[f].body;
      line.offset_F = Vec3(r * std::sin(phi), -r * std::cos(phi), 0.0);
      line.direction_F = Vec3(std::sin(beta) * std::cos(gamma), -std::sin(gamma), std::cos(beta) * std::cos(gamma));
      lines_.push_back(line);
    }
  }
  for (int l = 0; l < static_cast<int>(lines_.size()); ++l)
    for (int i = 0; i < ns; ++i) {
      const std::string& link = config.sphere_sets[spheres_[i].set].link;
      if (std::find(config.cone_links.begin(), config.cone_links.end(), link) != config.cone_links.end())
        cones_.push_back({l, i});
    }

  // Cache storage.
  z_.assign(n_, Vec3::Zero());
  p_.assign(n_, Vec3::Zero());
  mu_.assign(n_, 0.0);
  Mc_.assign(n_, Vec3::Zero());
  p_jet_.assign(K_, Vec3::Zero());
  a_jet_.assign(K_, Vec3::Zero());
  c_sphere_.assign(ns, Vec3::Zero());
  J_sphere_.assign(ns, Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, nx_));
  p_line_.assign(lines_.size(), Vec3::Zero());
  u_line_.assign(lines_.size(), Vec3::Zero());
  J_line_p_.assign(lines_.size(), Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, nx_));
  J_line_u_.assign(lines_.size(), Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, nx_));
  T_ = Eigen::VectorXd::Zero(K_);

  // Bounds (spec §6.4): base position ± 0.1 m, roll/pitch ± 50°, yaw ± 18° around x₀; joint table; thrusts.
  // Thrusts deviate from the spec: healthy jets T ≤ (1 − thrust_margin) T_max instead of T_max. The cost grows
  // like T¹², so without the margin the optimum sits at T_max, where the controller's tanh rate bound (spec §4.7)
  // leaves the jet no room to push (docs/decisions/004-refgen-thrust-margin.md).
  auto [s_lo, s_hi] = referenceJointBounds(model, failed_jet, settings_.landing);
  if (settings_.landing) {  // the soles: frames, and the legs' landing range (the joints that move a sole)
    for (int i = 0; i < 2; ++i) {
      const auto f = model.frameIndex(settings_.landing_soles[i]);
      if (!f)
        throwInputError(where, "landing sole '" + settings_.landing_soles[i] + "' is not a frame of " + model.source);
      sole_frame_[i] = *f;
      sole_body_[i] = model.frames[*f].body;
      J_n_sole_[i].setZero(3, nx_);
      J_p_sole_[i].setZero(3, nx_);
      J_c_sole_[i].setZero(3, nx_);
    }
    J_G_.setZero(3, nx_);
    for (int j = 0; j < n_; ++j) {
      if (!ancestor(j, sole_body_[0]) && !ancestor(j, sole_body_[1])) continue;
      const double lo = model.joints[j].lower, hi = model.joints[j].upper;
      if (!(std::isfinite(lo) && std::isfinite(hi) && hi - lo < 1e3)) continue;
      const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
      s_lo[j] = std::min(s_lo[j], mid - settings_.landing_leg_range * half);
      s_hi[j] = std::max(s_hi[j], mid + settings_.landing_leg_range * half);
    }
  }
  x_l_.resize(nx_);
  x_u_.resize(nx_);
  x_l_.segment(kJoints, n_) = s_lo;
  x_u_.segment(kJoints, n_) = s_hi;
  for (int k = 0; k < K_; ++k) {
    x_l_[thrustOffset() + k] = 0.0;
    x_u_[thrustOffset() + k] =
        (failed_jet && *failed_jet == k) ? 0.0 : (1.0 - settings_.thrust_margin) * model.jets[k].max_thrust_N;
  }
  // Initial guess: joints and thrusts clamped into their bounds; the base is the pose of the base link in
  // the world frame (spec §6.1: l_sole at x₀), so the world is fixed by x₀'s posture.
  x0_.resize(nx_);
  x0_.segment(kJoints, n_) = s0.cwiseMax(s_lo).cwiseMin(s_hi);
  for (int k = 0; k < K_; ++k)
    x0_[thrustOffset() + k] = std::clamp(T0[k], x_l_[thrustOffset() + k], x_u_[thrustOffset() + k]);
  Configuration q_base = Configuration::zero(n_);
  q_base.s = x0_.segment(kJoints, n_);
  SE3 X_WB;  // base in the world frame
  if (!config.world_frame.empty()) {
    const auto f = model.frameIndex(config.world_frame);
    if (!f) throwInputError(where, "world_frame: '" + config.world_frame + "' is not a frame of " + model.source);
    dyn_.setConfiguration(q_base);
    X_WB = dyn_.framePose(*f).inverse();
  }
  x0_.segment<3>(kPosition) = X_WB.p;
  x0_.segment<3>(kRpy) = rpyFromRotation(X_WB.R);
  for (int i = 0; i < 3; ++i) {
    x_l_[kPosition + i] = x0_[kPosition + i] - settings_.base_position_range_m;
    x_u_[kPosition + i] = x0_[kPosition + i] + settings_.base_position_range_m;
    const double range = i < 2 ? settings_.tilt_range_rad : settings_.yaw_range_rad;
    x_l_[kRpy + i] = x0_[kRpy + i] - range;
    x_u_[kRpy + i] = x0_[kRpy + i] + range;
  }

  // Regularisation weights relative to the manipulability term at x₀ (see the header).
  const double d0 = manipulability(x0_);
  f_Lambda0_ = settings_.W_Lambda / (std::sqrt(std::max(d0, 0.0)) + settings_.det_offset);
  W_reg_ = Eigen::VectorXd::Zero(nx_);
  for (int i = 0; i < nx_; ++i) {
    const double range = x_u_[i] - x_l_[i];
    if (range > 0.0) W_reg_[i] = settings_.regularization * f_Lambda0_ / (range * range);
  }

  // Constraint bounds and the Jacobian's structure.
  constexpr double kInf = 2e19;  // Ipopt's default "infinity" is 1e19
  g_l_ = Eigen::VectorXd::Zero(ng());
  g_u_ = Eigen::VectorXd::Constant(ng(), kInf);
  g_l_[0] = -kInf;
  g_u_[0] = settings_.epsilon;
  for (int c = kRpy; c < nx_; ++c) structure_.emplace_back(0, c);
  auto addRow = [&](int row, int body_a, int body_b) {
    for (int c = kRpy; c < kJoints; ++c) structure_.emplace_back(row, c);
    for (int j = 0; j < n_; ++j)
      if (ancestor(j, body_a) || ancestor(j, body_b)) structure_.emplace_back(row, kJoints + j);
  };
  int row = 1;
  for (const Pair& pr : pairs_) addRow(row++, spheres_[pr.a].body, spheres_[pr.b].body);
  for (const Cone& cn : cones_) addRow(row++, lines_[cn.line].body, spheres_[cn.sphere].body);
  if (settings_.landing) {
    const double tilt = std::sin(settings_.landing_sole_tilt_rad), box = settings_.landing_com_box_m;
    for (int i = 0; i < 2; ++i)
      for (int c = 0; c < 2; ++c) {
        g_l_[row] = -tilt;
        g_u_[row] = tilt;
        addRow(row++, sole_body_[i], sole_body_[i]);
      }
    g_l_[row] = -1e-3;  // soles at one height within a millimetre
    g_u_[row] = 1e-3;
    addRow(row++, sole_body_[0], sole_body_[1]);
    for (int c = 0; c < 2; ++c) {  // the CoM moves with every joint
      g_l_[row] = -box;
      g_u_[row] = box;
      for (int k = kRpy; k < kJoints + n_; ++k) structure_.emplace_back(row, k);
      ++row;
    }
  }
}

Configuration ReferenceProblem::configuration(const Eigen::VectorXd& x) const {
  Configuration q;
  q.p_WB = x.segment<3>(kPosition);
  q.R_WB = rotationFromRpy(x.segment<3>(kRpy));
  q.s = x.segment(kJoints, n_);
  return q;
}

std::vector<double> ReferenceProblem::constraintRadiusSquared() const {
  std::vector<double> r2{1.0};
  for (const Pair& pr : pairs_) r2.push_back(std::pow(spheres_[pr.a].radius + spheres_[pr.b].radius, 2));
  for (const Cone& cn : cones_) r2.push_back(std::pow(spheres_[cn.sphere].radius, 2));
  if (settings_.landing) {  // normals dimensionless; heights and offsets in centimetres
    for (int r = 0; r < 4; ++r) r2.push_back(1.0);
    for (int r = 0; r < 3; ++r) r2.push_back(1e-2);
  }
  return r2;
}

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
