#include "jetsim/control/reference_generator.hpp"

#include <algorithm>
#include <cmath>

#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"
#include "jetsim/signals/jet_status.hpp"

namespace jetsim::control {

namespace {

struct ManeuverEntry {
  Maneuver maneuver;
  std::string_view name;
  PilotInput input;
};

// forward = −x of the yaw frame, left = −y, yaw_left = +z (spec §5.3: the paper's forward is mf = −1).
constexpr ManeuverEntry kManeuvers[] = {
    {Maneuver::Hover, "hover", {}},
    {Maneuver::Up, "up", {0, 0, 1, 0, 0, 0}},
    {Maneuver::Down, "down", {0, 0, -1, 0, 0, 0}},
    {Maneuver::Forward, "forward", {-1, 0, 0, 0, 0, 0}},
    {Maneuver::Backward, "backward", {1, 0, 0, 0, 0, 0}},
    {Maneuver::Left, "left", {0, -1, 0, 0, 0, 0}},
    {Maneuver::Right, "right", {0, 1, 0, 0, 0, 0}},
    {Maneuver::YawLeft, "yaw_left", {0, 0, 0, 0, 0, 1}},
    {Maneuver::YawRight, "yaw_right", {0, 0, 0, 0, 0, -1}},
    {Maneuver::TakeOff, "takeoff", {0, 0, 0, 0, 0, 0, true, false}},
    {Maneuver::Land, "land", {0, 0, 0, 0, 0, 0, false, true}},
};

Mat3 rotationZ(double yaw) {
  Mat3 R;
  R << std::cos(yaw), -std::sin(yaw), 0.0, std::sin(yaw), std::cos(yaw), 0.0, 0.0, 0.0, 1.0;
  return R;
}

}  // namespace

PilotInput pilotInput(Maneuver maneuver) {
  for (const ManeuverEntry& e : kManeuvers)
    if (e.maneuver == maneuver) return e.input;
  return {};
}

std::string_view maneuverName(Maneuver maneuver) {
  for (const ManeuverEntry& e : kManeuvers)
    if (e.maneuver == maneuver) return e.name;
  return "hover";
}

bool parseManeuver(std::string_view name, Maneuver& out) {
  for (const ManeuverEntry& e : kManeuvers)
    if (e.name == name) {
      out = e.maneuver;
      return true;
    }
  return false;
}

std::string maneuverNames() {
  std::string names;
  for (const ManeuverEntry& e : kManeuvers) {
    if (!names.empty()) names += ", ";
    names += e.name;
  }
  return names;
}

// ---- settings -------------------------------------------------------------------------------------------

void ReferenceGeneratorSettings::validate() const {
  const std::string where = "reference generator settings";
  requirePositive(where, "Ts", Ts);
  for (int i = 0; i < 3; ++i) {
    requireNonNegative(where, "step_m", step_m[i]);
    requireNonNegative(where, "step_rpy_deg", step_rpy_deg[i]);
  }
  for (int i = 0; i < 3; ++i)
    if (!(ground_box_min_m[i] <= 0.0 && ground_box_max_m[i] >= 0.0))
      throwInputError(where + ".ground_box", "expected min <= 0 <= max on every axis");
  requireNonNegative(where, "landing_gain", landing_gain);
  if (!(feet_level_start_m > feet_level_full_m && feet_level_full_m >= 0.0))
    throwInputError(where + ".feet_level_start_m", "expected feet_level_start_m > feet_level_full_m >= 0");
  if (!(feet_level_start_after_fault_m > feet_level_full_after_fault_m && feet_level_full_after_fault_m >= 0.0))
    throwInputError(where + ".feet_level_start_after_fault_m",
                    "expected feet_level_start_after_fault_m > feet_level_full_after_fault_m >= 0");
  requirePositive(where, "landing_speed_min", landing_speed_min);
  if (!(landing_speed_max >= landing_speed_min))
    throwInputError(where + ".landing_speed_max", "expected landing_speed_max >= landing_speed_min");
  requireNonNegative(where, "landing_posture_blend_s", landing_posture_blend_s);
  requireNonNegative(where, "landing_posture_settle_s", landing_posture_settle_s);
  requireNonNegative(where, "landing_posture_blend_headroom_N", landing_posture_blend_headroom_N);
  if (!(std::isfinite(landing_posture_blend_max_s) && landing_posture_blend_max_s >= landing_posture_blend_s))
    throwInputError(where + ".landing_posture_blend_max_s",
                    "expected finite landing_posture_blend_max_s >= landing_posture_blend_s, got " +
                        numberText(landing_posture_blend_max_s) + " and " + numberText(landing_posture_blend_s));
  requireNonNegative(where, "fault_slowdown_rate", fault_slowdown_rate);
  requireNonNegative(where, "fault_slowdown_s", fault_slowdown_s);
  requireNonNegative(where, "roll_limit_deg", roll_limit_deg);
  if (!(std::isfinite(pitch_min_deg) && std::isfinite(pitch_max_deg) && pitch_min_deg <= pitch_max_deg))
    throwInputError(where, "pitch limits: expected finite pitch_min_deg <= pitch_max_deg, got " +
                               numberText(pitch_min_deg) + " and " + numberText(pitch_max_deg));
  requirePositive(where, "com_settling_s", com_settling_s);
  requirePositive(where, "jerk_settling_s", jerk_settling_s);
  requirePositive(where, "joint_settling_s", joint_settling_s);
  requirePositive(where, "omega_settling_s", omega_settling_s);
  requireNonNegative(where, "rotation_gain", rotation_gain);
}

// ---- minimum-jerk filter --------------------------------------------------------------------------------

MinimumJerkFilter::MinimumJerkFilter(int size, double T, double Ts) : size_(size) {
  // F(s) = −a / (s³ − c s² − b s − a), a triple pole near −5.3223/T (spec §5.2), Tustin at Ts.
  const double a = -150.765868956161 / (T * T * T);
  const double b = -84.9812819469538 / (T * T);
  const double c = -15.9669610709384 / T;
  const double m = 4.0 * c * Ts, n = 2.0 * b * Ts * Ts, p = a * Ts * Ts * Ts;
  den_[0] = m + n + p - 8.0;
  den_[1] = -m + n + 3.0 * p + 24.0;
  den_[2] = -m - n + 3.0 * p - 24.0;
  den_[3] = m - n + p + 8.0;
  const double v = 2.0 * a * Ts * Ts, w = 4.0 * a * Ts;
  const double np[4] = {p, 3.0 * p, 3.0 * p, p}, nv[4] = {v, v, -v, -v}, na[4] = {w, -w, -w, w};
  for (int i = 0; i < 4; ++i) {
    num_p_[i] = np[i];
    num_v_[i] = nv[i];
    num_a_[i] = na[i];
    x_[i] = y_[i] = yv_[i] = ya_[i] = Eigen::VectorXd::Zero(size);
  }
}

void MinimumJerkFilter::reset(const Eigen::VectorXd& y0) {
  for (int i = 0; i < 4; ++i) {
    x_[i] = y0;
    y_[i] = y0;
    yv_[i].setZero();
    ya_[i].setZero();
  }
}

void MinimumJerkFilter::step(const Eigen::VectorXd& x) {
  for (int i = 3; i > 0; --i) {
    x_[i].swap(x_[i - 1]);
    y_[i].swap(y_[i - 1]);
    yv_[i].swap(yv_[i - 1]);
    ya_[i].swap(ya_[i - 1]);
  }
  x_[0] = x;
  const double inv = 1.0 / den_[0];
  y_[0] = inv * (num_p_[0] * x_[0] + num_p_[1] * x_[1] + num_p_[2] * x_[2] + num_p_[3] * x_[3] - den_[1] * y_[1] -
                 den_[2] * y_[2] - den_[3] * y_[3]);
  yv_[0] = inv * (num_v_[0] * x_[0] + num_v_[1] * x_[1] + num_v_[2] * x_[2] + num_v_[3] * x_[3] - den_[1] * yv_[1] -
                  den_[2] * yv_[2] - den_[3] * yv_[3]);
  ya_[0] = inv * (num_a_[0] * x_[0] + num_a_[1] * x_[1] + num_a_[2] * x_[2] + num_a_[3] * x_[3] - den_[1] * ya_[1] -
                  den_[2] * ya_[2] - den_[3] * ya_[3]);
}

// ---- reference generator --------------------------------------------------------------------------------

namespace {

/// The entry of `list` for the first lost jet (lowest index, status 1 or 2) that has one (the first such entry);
/// nullptr when none.
const PostFaultReference* firstFaultyJetEntry(const std::vector<PostFaultReference>& list,
                                              const Eigen::VectorXi& jet_status) {
  for (int k = 0; k < jet_status.size(); ++k) {
    if (!signals::jetLost(jet_status[k])) continue;
    for (const PostFaultReference& r : list)
      if (r.jet == k) return &r;
  }
  return nullptr;
}

}  // namespace

ReferenceGenerator::ReferenceGenerator(int n_joints, int n_jets, const ReferenceGeneratorSettings& settings)
    : settings_(settings), nj_(n_joints), K_(n_jets) {
  settings_.validate();
  for (const std::vector<PostFaultReference>* list : {&settings_.post_fault, &settings_.landing_after_fault})
    for (const PostFaultReference& r : *list) {
      const std::string where =
          r.source.empty() ? std::string(list == &settings_.post_fault ? "post-fault references" : "landing posture")
                           : r.source;
      if (r.jet < 0 || r.jet >= K_)
        throwInputError(where, "jet index " + std::to_string(r.jet) + " out of range (the robot has " +
                                   std::to_string(K_) + " jets)");
      if (r.s.size() != nj_)
        throwInputError(where,
                        "posture has " + std::to_string(r.s.size()) + " joints, the robot " + std::to_string(nj_));
      if (!r.s.allFinite() || !std::isfinite(r.roll_rad) || !std::isfinite(r.pitch_rad))
        throwInputError(where, "non-finite joint position or attitude");
      requireConvexWeights(where, "com_sole_weights", r.com_sole_weights);
    }
  const double Ts = settings_.Ts;
  com_filter_ = MinimumJerkFilter(3, settings_.com_settling_s, Ts);
  jerk_filter_ = MinimumJerkFilter(3, settings_.jerk_settling_s, Ts);
  joint_filter_ = MinimumJerkFilter(nj_, settings_.joint_settling_s, Ts);
  omega_filter_ = MinimumJerkFilter(3, settings_.omega_settling_s, Ts);
  raw_.s_d = Eigen::VectorXd::Zero(nj_);
  landing_s_from_ = Eigen::VectorXd::Zero(nj_);
  landing_s_last_ = Eigen::VectorXd::Zero(nj_);
  s0_ = Eigen::VectorXd::Zero(nj_);
  tmp3_ = Eigen::VectorXd::Zero(3);
  tmpj_ = Eigen::VectorXd::Zero(nj_);
  waypoints_.resize(static_cast<std::size_t>(capacity()) + 1);
}

void ReferenceGenerator::reset(const Vec3& com, const Mat3& R_WB, const Eigen::VectorXd& s0) {
  if (s0.size() != nj_) throwInputError("reference generator", "initial posture has the wrong size");
  s0_ = s0;
  raw_.p_ref = com;
  raw_.rpy_ref = rpyFromRotation(R_WB);
  raw_.s_d = s0;
  raw_.post_fault_jet = raw_.landing_posture_jet = -1;
  raw_.landing_com_sole_weights = Eigen::Vector2d(0.5, 0.5);
  landing_blend_active_ = false;
  tau_r_ = 0.0;
  waypoint_count_ = 0;
  tmp3_ = com;
  com_filter_.reset(tmp3_);
  tmp3_.setZero();
  jerk_filter_.reset(tmp3_);
  omega_filter_.reset(tmp3_);
  joint_filter_.reset(s0);
  R_s_ = rotationFromRpy(raw_.rpy_ref);
  p_land_ = com;
  in_contact_ = landing_ = false;
  initialized_ = true;
}

void ReferenceGenerator::setWaypoints(double now, const std::vector<Waypoint>& waypoints) {
  if (static_cast<int>(waypoints.size()) > capacity())
    throwInputError("waypoints",
                    "at most " + std::to_string(capacity()) + " waypoints, got " + std::to_string(waypoints.size()));
  double t_prev = now;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const Waypoint& w = waypoints[i];
    const std::string where = "waypoints[" + std::to_string(i) + "]";
    if (!(std::isfinite(w.t_s) && w.t_s > t_prev))
      throwInputError(where, "t_s must be later than the previous waypoint (and than now), got " + numberText(w.t_s));
    if (!w.com_m.allFinite() || !std::isfinite(w.yaw_rad)) throwInputError(where, "non-finite com_m or yaw");
    t_prev = w.t_s;
  }
  if (waypoints.empty()) {
    clearWaypoints();
    return;
  }
  waypoints_[0] = Waypoint{now, raw_.p_ref, raw_.rpy_ref[2]};
  for (std::size_t i = 0; i < waypoints.size(); ++i) waypoints_[i + 1] = waypoints[i];
  waypoint_count_ = static_cast<int>(waypoints.size()) + 1;
}

void ReferenceGenerator::clearWaypoints() {
  waypoint_count_ = 0;
}

void ReferenceGenerator::step(double t, const PilotInput& pilot, const Eigen::VectorXi& jet_status,
                              FlightReferences& out) {
  step(t, pilot, jet_status, GroundInput{}, out);
}

void ReferenceGenerator::step(double t, const PilotInput& pilot, const Eigen::VectorXi& jet_status,
                              const GroundInput& ground, FlightReferences& out) {
  if (!initialized_) throwInputError("reference generator", "step() before reset()");
  const ReferenceGeneratorSettings& S = settings_;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  bool any_fault = false;
  for (int k = 0; k < jet_status.size(); ++k) any_fault = any_fault || signals::jetLost(jet_status[k]);

  // ---- raw references (§5.1) ----
  Vec3& rpy = raw_.rpy_ref;
  const bool waypoints = waypoint_count_ > 0;
  rpy[0] += S.step_rpy_deg[0] * kDeg * pilot.roll;
  rpy[1] += S.step_rpy_deg[1] * kDeg * pilot.pitch;
  if (!waypoints) rpy[2] += S.step_rpy_deg[2] * kDeg * pilot.yaw;
  Vec3 dp = S.step_m;
  if (any_fault) {
    if (tau_r_ < S.fault_slowdown_s) dp *= std::exp(-S.fault_slowdown_rate * tau_r_);
    tau_r_ += S.Ts;
  }
  if (waypoints) {
    // linear interpolation in time between the stored points; the last one is held and then released
    const Waypoint& last = waypoints_[static_cast<std::size_t>(waypoint_count_ - 1)];
    if (t >= last.t_s) {
      raw_.p_ref = last.com_m;
      rpy[2] = last.yaw_rad;
      waypoint_count_ = 0;
    } else {
      int i = 1;
      while (waypoints_[static_cast<std::size_t>(i)].t_s <= t) ++i;
      const Waypoint& a = waypoints_[static_cast<std::size_t>(i - 1)];
      const Waypoint& b = waypoints_[static_cast<std::size_t>(i)];
      const double lambda = std::clamp((t - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0);
      raw_.p_ref = a.com_m + lambda * (b.com_m - a.com_m);
      rpy[2] = a.yaw_rad + lambda * (b.yaw_rad - a.yaw_rad);
    }
  } else {
    const Vec3 buttons(pilot.forward, pilot.lateral, pilot.up);
    raw_.p_ref += rotationZ(rpy[2]) * dp.cwiseProduct(buttons);
  }
  if (pilot.land) landing_ = true;
  if (pilot.takeoff || pilot.forward || pilot.lateral || pilot.up || pilot.yaw || waypoints) landing_ = false;
  // after a failure with a landing posture: first the posture, then the descent
  const PostFaultReference* landing_posture =
      landing_ && any_fault ? firstFaultyJetEntry(S.landing_after_fault, jet_status) : nullptr;
  if (!landing_posture && landing_blend_active_) {  // landing cancelled (or the jet recovered): the attitude
    rpy[0] = landing_roll_before_;                  // references it had before the landing posture
    rpy[1] = landing_pitch_before_;
    landing_blend_active_ = false;
  }
  // a blend (re)starts with the first step of a landing posture, or when another jet's posture takes over
  const bool blend_starts = landing_posture && (!landing_blend_active_ || landing_posture->jet != landing_blend_jet_);
  const bool posture_first =
      landing_posture && !ground.in_contact &&
      (blend_starts || landing_beta_ < 1.0 || t - landing_blend_done_t_ < S.landing_posture_settle_s);
  if (landing_ && !ground.in_contact && !posture_first) {
    const double v =
        std::clamp(S.landing_gain * std::max(ground.clearance_m, 0.0), S.landing_speed_min, S.landing_speed_max);
    raw_.p_ref.z() -= v * S.Ts;
  }
  feet_level_ = 0.0;
  if (landing_ && !ground.in_contact) {
    const double start = any_fault ? S.feet_level_start_after_fault_m : S.feet_level_start_m;
    const double full = any_fault ? S.feet_level_full_after_fault_m : S.feet_level_full_m;
    feet_level_ = std::clamp((start - ground.clearance_m) / (start - full), 0.0, 1.0);
  }
  rpy[0] = std::clamp(rpy[0], -S.roll_limit_deg * kDeg, S.roll_limit_deg * kDeg);
  rpy[1] = std::clamp(rpy[1], S.pitch_min_deg * kDeg, S.pitch_max_deg * kDeg);
  raw_.s_d = s0_;
  raw_.post_fault_jet = -1;
  // the first lost jet (lowest index) that has references; spec §5.1 switches on status > 0 (1, 2: the paper's)
  if (const PostFaultReference* r = any_fault ? firstFaultyJetEntry(S.post_fault, jet_status) : nullptr) {
    raw_.s_d = r->s;
    rpy[0] = r->roll_rad;
    rpy[1] = r->pitch_rad;
    raw_.post_fault_jet = r->jet;
  }
  raw_.landing_posture_jet = -1;
  if (landing_posture) {
    if (blend_starts) {
      if (!landing_blend_active_) {  // from this step's references, kept for when the posture no longer applies
        landing_roll_before_ = landing_roll_from_ = rpy[0];
        landing_pitch_before_ = landing_pitch_from_ = rpy[1];
        landing_s_from_ = raw_.s_d;
      } else {  // another jet's posture: from where the blend is
        landing_roll_from_ = landing_roll_last_;
        landing_pitch_from_ = landing_pitch_last_;
        landing_s_from_ = landing_s_last_;
      }
      landing_blend_jet_ = landing_posture->jet;
      landing_blend_active_ = true;
    }
    // β: 0 at the blend's first step, then up at g / blend_s, g < 1 while the healthy jets lack thrust headroom
    const double before = blend_starts ? 0.0 : landing_beta_;
    if (blend_starts) {
      landing_beta_ = S.landing_posture_blend_s > 0.0 ? 0.0 : 1.0;
    } else if (landing_beta_ < 1.0) {
      double g = 1.0;
      if (S.landing_posture_blend_headroom_N > 0.0 && S.landing_posture_blend_max_s > 0.0)
        g = std::clamp(std::isnan(ground.thrust_headroom_N)
                           ? 0.0  // a missing reading: the slowest blend
                           : ground.thrust_headroom_N / S.landing_posture_blend_headroom_N,
                       S.landing_posture_blend_s / S.landing_posture_blend_max_s, 1.0);
      landing_beta_ = std::min(1.0, landing_beta_ + g * S.Ts / S.landing_posture_blend_s);
    }
    if (landing_beta_ >= 1.0 && before < 1.0) landing_blend_done_t_ = t;
    const double beta = landing_beta_;
    raw_.s_d = landing_s_from_ + beta * (landing_posture->s - landing_s_from_);
    rpy[0] = landing_roll_from_ + beta * (landing_posture->roll_rad - landing_roll_from_);
    rpy[1] = landing_pitch_from_ + beta * (landing_posture->pitch_rad - landing_pitch_from_);
    landing_s_last_ = raw_.s_d;
    landing_roll_last_ = rpy[0];
    landing_pitch_last_ = rpy[1];
    raw_.landing_posture_jet = landing_posture->jet;
    raw_.landing_com_sole_weights = landing_posture->com_sole_weights;
  } else {
    raw_.landing_com_sole_weights = Eigen::Vector2d(0.5, 0.5);
  }

  bool level_hold = false;
  if (ground.in_contact) {
    if (!in_contact_) {  // touchdown (or the first step standing): stand where the CoM is
      p_land_ = ground.com;
      raw_.p_ref = ground.com;
      rpy_land_ = ground.rpy;
    }
    // spec §5.1: level on the ground; after a failure the base stands as it touched down (it flew
    // tilted, the legs levelled the soles)
    rpy[0] = any_fault ? rpy_land_[0] : 0.0;
    rpy[1] = any_fault ? rpy_land_[1] : 0.0;
    level_hold =
        landing_ && S.stand_on_level_soles && std::isfinite(ground.level_roll) && std::isfinite(ground.level_pitch);
    if (level_hold) {
      rpy[0] = ground.level_roll;
      rpy[1] = ground.level_pitch;
    }
    raw_.p_ref = raw_.p_ref.cwiseMax(p_land_ + S.ground_box_min_m).cwiseMin(p_land_ + S.ground_box_max_m);
  }
  in_contact_ = ground.in_contact;

  // ---- smoothing (§5.2) ----
  tmp3_ = raw_.p_ref;
  com_filter_.step(tmp3_);
  out.p_d = com_filter_.position();
  out.p_d_dot = com_filter_.velocity();
  out.p_d_ddot = com_filter_.acceleration();
  jerk_filter_.step(com_filter_.acceleration());
  out.p_d_dddot = jerk_filter_.velocity();

  joint_filter_.step(raw_.s_d);
  out.s_d = joint_filter_.position();

  const Mat3 R_ref = rotationFromRpy(rpy);
  if (level_hold) R_s_ = R_ref;  // standing after a landing: the level-sole attitude itself (it is measured)
  const Vec3 omega_s = -S.rotation_gain * skv(R_ref.transpose() * R_s_);
  out.R_d = R_s_;
  tmp3_ = omega_s;
  omega_filter_.step(tmp3_);
  out.omega_d = omega_filter_.position();
  // forward Euler of Ṙ_s = R_s S(ω_s) + (𝟙 − R_s R_sᵀ) R_s (the second term pulls R_s back onto SO(3))
  const Mat3 R_dot = R_s_ * skew(omega_s) + (Mat3::Identity() - R_s_ * R_s_.transpose()) * R_s_;
  R_s_ += S.Ts * R_dot;
}

}  // namespace jetsim::control
