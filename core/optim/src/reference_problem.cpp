// The reference generator's NLP, set up (controller-spec §6.1, §6.4): settings, joint bounds, layout, x₀, structure.
#include <algorithm>
#include <cmath>
#include <string>

#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"
#include "jetsim/optim/reference_generator.hpp"

namespace jetsim::optim {

namespace {

constexpr double kDeg = M_PI / 180.0;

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

}  // namespace jetsim::optim
