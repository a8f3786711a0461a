#include "jetsim/telemetry/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "jetsim/signals/jet_status.hpp"

namespace jetsim::telemetry {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kLastWindow_s = 10.0;  // the "last 10 s" means

std::string number(double x) {  // 45 → "45", 0.5 → "0.5"
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

// ---- DetectionTracker ----------------------------------------------------------------------------------

DetectionTracker::DetectionTracker(int jets, std::size_t capacity)
    : first_onset_(Eigen::VectorXd::Constant(jets, std::numeric_limits<double>::infinity())) {
  faults_.reserve(capacity);
  detection_.reserve(capacity);
}

void DetectionTracker::recordFault(int jet, std::string_view kind, double t, bool detectable) {
  faults_.push_back({jet, std::string(kind), t});
  if (!detectable) return;
  detection_.push_back({{}, jet, t});
  first_onset_[jet] = std::min(first_onset_[jet], t);
  if (first_fault_t_ < 0.0 || t < first_fault_t_) first_fault_t_ = t;
}

void DetectionTracker::observe(double t, const Eigen::VectorXi& status, const Eigen::VectorXd& capacity) {
  for (int k = 0; k < status.size(); ++k)
    if (status[k] != 0 && t < first_onset_[k] - 1e-12) ++false_alarms_;
  for (DetectionRecord& r : detection_)
    if (t >= r.onset_s - 1e-12) r.observe(t, status[r.jet], r.jet < capacity.size() ? capacity[r.jet] : 1.0);
}

void DetectionTracker::fill(Summary& s) const {
  s.faults = faults_;
  s.detection = detection_;
  s.false_alarms = false_alarms_;
}

// ---- ErrorStatistics -----------------------------------------------------------------------------------

ErrorStatistics::ErrorStatistics(double duration_s, long steps, double control_hz) : duration_s_(duration_s) {
  const bool open_ended = std::isinf(duration_s);
  const long timing = open_ended ? kTimingSamples : steps + 1;
  qp_us_.reserve(static_cast<std::size_t>(timing));
  step_us_.reserve(static_cast<std::size_t>(timing));
  if (open_ended) last_ring_.assign(static_cast<std::size_t>(std::ceil(kLastWindow_s * control_hz)) + 1, {0.0, 0.0});
}

void ErrorStatistics::record(const TelemetryFrame& f, double t, double first_fault_t) {
  if (qp_us_.size() < qp_us_.capacity()) {
    qp_us_.push_back(f.qp_solve_time_us);
    step_us_.push_back(f.controller_step_us);
  } else if (!qp_us_.empty()) {  // open-ended: the ring of the last kTimingSamples steps
    qp_us_[timing_next_] = f.qp_solve_time_us;
    step_us_[timing_next_] = f.controller_step_us;
    timing_next_ = (timing_next_ + 1) % qp_us_.size();
  }
  const double mom = std::hypot(f.linear_momentum_error, f.angular_momentum_error);
  if (first_fault_t < 0.0 || t >= first_fault_t) {
    mom_max_after_ = std::max(mom_max_after_, mom);
    joint_max_after_ = std::max(joint_max_after_, f.joint_error);
  }
  if (!last_ring_.empty()) {
    last_ring_[last_next_] = {mom, f.joint_error};
    last_next_ = (last_next_ + 1) % last_ring_.size();
    last_count_ = std::min(last_count_ + 1, last_ring_.size());
  } else if (t >= duration_s_ - kLastWindow_s - 1e-9) {
    mom_sum_last_ += mom;
    joint_sum_last_ += f.joint_error;
    ++n_last_;
  }
  com_err_max_ = std::max(com_err_max_, f.com_error);
  att_err_max_ = std::max(att_err_max_, f.attitude_error_rad);
}

void ErrorStatistics::fill(Summary& s) const {
  s.momentum_error_max_after_fault = mom_max_after_;
  s.joint_error_max_after_fault = joint_max_after_;
  double mom_sum = mom_sum_last_, joint_sum = joint_sum_last_;
  long n = n_last_;
  for (std::size_t i = 0; i < last_count_; ++i) {  // open-ended: the ring holds the last 10 s
    mom_sum += last_ring_[i].first;
    joint_sum += last_ring_[i].second;
    ++n;
  }
  s.momentum_error_mean_last_10s = n > 0 ? mom_sum / static_cast<double>(n) : 0.0;
  s.joint_error_mean_last_10s = n > 0 ? joint_sum / static_cast<double>(n) : 0.0;
  s.com_error_max_m = com_err_max_;
  s.attitude_error_max_deg = att_err_max_ * kRadToDeg;
  s.qp_median_us = percentile(qp_us_, 0.5);
  s.qp_p99_us = percentile(qp_us_, 0.99);
  s.controller_step_median_us = percentile(step_us_, 0.5);
}

// ---- GroundMetrics -------------------------------------------------------------------------------------

void GroundMetrics::start(bool started_on_ground, const Vec3 sole_start[2], double clearance0, double control_hz,
                          double weight_N, const Eigen::VectorXd& thrust_max_N) {
  g_ = {};
  g_.enabled = true;
  g_.started_on_ground = started_on_ground;
  for (int i = 0; i < 2; ++i) sole_start_[i] = sole_start[i];
  clearance_prev_ = clearance0;
  control_hz_ = control_hz;
  weight_N_ = weight_N;
  thrust_max_N_ = thrust_max_N;
  ring_.assign(static_cast<std::size_t>(std::lround(landed::kWindow_s * control_hz)) + 1, Sample{});
  ring_next_ = ring_size_ = 0;
  landed_judged_ = false;
}

GroundMetrics::WindowStats GroundMetrics::window(double from, double to) const {
  WindowStats w;
  double t_sum = 0.0;
  Vec3 com_sum = Vec3::Zero();
  auto each = [&](auto&& f) {
    for (std::size_t i = 0; i < ring_size_; ++i) {
      const Sample& s = ring_[(ring_next_ + ring_.size() - ring_size_ + i) % ring_.size()];
      if (s.t >= from - 1e-9 && s.t < to - 1e-9) f(s);
    }
  };
  each([&](const Sample& s) {
    ++w.n;
    for (int i = 0; i < 2; ++i) w.sole_load[i] += s.sole_load[i];
    if (s.jet_fraction)
      w.jet_fraction_max = w.jet_fraction_max ? std::max(*w.jet_fraction_max, *s.jet_fraction) : *s.jet_fraction;
    w.both_feet = w.both_feet && s.phase == 2;
    t_sum += s.t;
    com_sum += s.com;
  });
  if (w.n == 0) return w;
  for (int i = 0; i < 2; ++i) w.sole_load[i] /= w.n;
  // the CoM velocity as the least-squares slope of each coordinate against time (docs/ground.md)
  const double t_mean = t_sum / w.n;
  const Vec3 com_mean = com_sum / w.n;
  double tt = 0.0;
  Vec3 tp = Vec3::Zero();
  each([&](const Sample& s) {
    tt += (s.t - t_mean) * (s.t - t_mean);
    tp += (s.t - t_mean) * (s.com - com_mean);
  });
  w.com_speed_mps = tt > 0.0 ? (tp / tt).norm() : 0.0;
  return w;
}

Summary::Ground GroundMetrics::summary() const {
  Summary::Ground g = g_;
  if (ring_size_ == 0) return g;
  const double t_last = ring_[(ring_next_ + ring_.size() - 1) % ring_.size()].t;
  const WindowStats w = window(t_last - landed::kWindow_s + 1e-6, t_last + 1e-6);
  g.final_sole_load_fraction = w.sole_load[0] + w.sole_load[1];
  g.sole_load_split[0] = w.sole_load[0];
  g.sole_load_split[1] = w.sole_load[1];
  g.final_jet_thrust_fraction_max = w.jet_fraction_max;
  g.final_com_speed_mps = w.com_speed_mps;
  return g;
}

void GroundMetrics::record(double t, int phase, bool landing, const Vec3& p_L, const Vec3& p_R, double clearance_m,
                           const TelemetryFrame& f, bool loaded) {
  const bool flying = phase == 0;
  if (g_.started_on_ground && !g_.liftoff_t_s) {
    if (flying) {
      g_.liftoff_t_s = t;
    } else {
      for (int i = 0; i < 2; ++i) {
        const Vec3 p = i == 0 ? p_L : p_R;
        g_.feet_slip_before_liftoff_m = std::max(g_.feet_slip_before_liftoff_m, (p - sole_start_[i]).head<2>().norm());
      }
    }
  }
  // downward sole speed of the last steps (the touchdown step itself is already slowed by the contact)
  descent_mps_[descent_next_] = (clearance_prev_ - clearance_m) * control_hz_;
  descent_next_ = (descent_next_ + 1) % 5;
  if (was_flying_ && !flying && landing && !g_.touchdown_t_s) {  // the landing's touchdown
    g_.touchdown_t_s = t;
    g_.touchdown_speed_mps = *std::max_element(std::begin(descent_mps_), std::end(descent_mps_));
    g_.touchdown_sole_tilt_deg[0] = f.sole_tilt_deg[0];
    g_.touchdown_sole_tilt_deg[1] = f.sole_tilt_deg[1];
    const double* d = f.com_sole_offset_m;  // (p_G − c_L)_xy, (p_G − c_R)_xy
    g_.touchdown_com_offset_m = std::hypot(0.5 * (d[0] + d[2]), 0.5 * (d[1] + d[3]));
    g_.touchdown_com_sole_distance_m[0] = std::hypot(d[0], d[1]);
    g_.touchdown_com_sole_distance_m[1] = std::hypot(d[2], d[3]);
  }
  if (g_.touchdown_t_s) g_.after_touchdown_phase_s[phase] += 1.0 / control_hz_;
  if (loaded) g_.max_row_violation_meas = std::max(g_.max_row_violation_meas, f.row_violation_meas);
  was_flying_ = flying;
  clearance_prev_ = clearance_m;

  if (ring_.empty()) return;  // not started
  Sample& s = ring_[ring_next_];
  s.t = t;
  s.phase = phase;
  for (int i = 0; i < 2; ++i)
    s.sole_load[i] = weight_N_ > 0.0 ? f.foot_wrench[static_cast<std::size_t>(i)][2] / weight_N_ : 0.0;
  s.jet_fraction.reset();
  const Eigen::Index jets =
      std::min({f.thrust_N.size(), static_cast<Eigen::Index>(f.status.size()), thrust_max_N_.size()});
  for (Eigen::Index k = 0; k < jets; ++k)
    if (!signals::jetImpaired(f.status[k]) && thrust_max_N_[k] > 0.0)
      s.jet_fraction =
          std::max(s.jet_fraction.value_or(-std::numeric_limits<double>::infinity()), f.thrust_N[k] / thrust_max_N_[k]);
  s.com = f.com;
  ring_next_ = (ring_next_ + 1) % ring_.size();
  ring_size_ = std::min(ring_size_ + 1, ring_.size());
  if (g_.touchdown_t_s && !landed_judged_) {
    const double from = *g_.touchdown_t_s + landed::kWindowStart_s, to = from + landed::kWindow_s;
    g_.landed_window_s[0] = from;
    g_.landed_window_s[1] = to;
    if (t >= to - 1e-9) {  // the first step past the window judges it
      landed_judged_ = true;
      const WindowStats w = window(from, to);
      g_.landed = w.n > 0 && w.both_feet && w.sole_load[0] + w.sole_load[1] >= landed::kSoleLoadMin &&
                  w.sole_load[0] >= landed::kEachSoleLoadMin && w.sole_load[1] >= landed::kEachSoleLoadMin &&
                  w.jet_fraction_max.value_or(0.0) <= landed::kJetThrustFractionMax &&
                  w.com_speed_mps <= landed::kComSpeedMax_mps;
    }
  }
}

void GroundMetrics::recordCommand(double row_violation) {
  g_.max_row_violation_cmd = std::max(g_.max_row_violation_cmd, row_violation);
}

// ---- SurvivalJudge -------------------------------------------------------------------------------------

std::string SurvivalJudge::fail(const char* criterion, double t, const std::string& what) {
  survival_.failed_criterion = criterion;
  survival_.failed_at_s = t;
  return std::string(criterion) + ": " + what + " at t = " + std::to_string(t) + " s";
}

std::optional<std::string> SurvivalJudge::judge(const TelemetryFrame& f, double t) {
  const SurvivalLimits& L = survival_.limits;
  Summary::Survival& w = survival_;
  if (!std::isfinite(f.com_error) || !f.rpy.allFinite()) return fail("finite_state", t, "the state became non-finite");
  const double attitude_deg = f.attitude_error_rad * kRadToDeg;
  const double tilt_deg = std::max(std::abs(f.rpy[0]), std::abs(f.rpy[1])) * kRadToDeg;
  const double drop_m = z0_ - f.com.z();
  w.attitude_error_deg = std::max(w.attitude_error_deg, attitude_deg);
  w.angular_rate_radps = std::max(w.angular_rate_radps, f.angular_rate_radps);
  w.com_error_m = std::max(w.com_error_m, f.com_error);
  w.tilt_deg = std::max(w.tilt_deg, tilt_deg);
  w.com_drop_m = std::max(w.com_drop_m, drop_m);
  if (tilt_deg >= L.tilt_deg)  // strings are built only on a breach
    return fail("tilt_deg", t,
                "|roll| or |pitch| reached " + number(L.tilt_deg) + " deg (roll " + number(f.rpy[0] * kRadToDeg) +
                    ", pitch " + number(f.rpy[1] * kRadToDeg) + ")");
  if (attitude_deg >= L.attitude_error_deg)
    return fail("attitude_error_deg", t,
                "the attitude error (yaw included) reached " + number(L.attitude_error_deg) + " deg (" +
                    number(attitude_deg) + ")");
  if (f.angular_rate_radps >= L.angular_rate_radps)
    return fail("angular_rate_radps", t,
                "|omega| reached " + number(L.angular_rate_radps) + " rad/s (" + number(f.angular_rate_radps) + ")");
  if (f.com_error >= L.com_error_m)
    return fail("com_error_m", t,
                "the CoM error reached " + number(L.com_error_m) + " m (" + number(f.com_error) + ")");
  if (drop_m > L.com_drop_m)
    return fail("com_drop_m", t, "the CoM fell more than " + number(L.com_drop_m) + " m below its initial height");
  return std::nullopt;
}

std::string SurvivalJudge::bodyTouched(const std::string& body, double t) {
  survival_.body_contact = body;
  return fail("body_contact", t, "body '" + body + "' touched the ground");
}

}  // namespace jetsim::telemetry
