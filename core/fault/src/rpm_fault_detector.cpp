#include "jetsim/fault/rpm_fault_detector.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "jetsim/common/error.hpp"

namespace jetsim::fault {

void DetectorSettings::validate() const {
  auto fail = [](const char* field, const std::string& what) {
    throwInputError("detector", std::string(field) + " " + what);
  };
  auto positive = [&](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) fail(field, "must be a finite number > 0");
  };
  auto nonNegative = [&](const char* field, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) fail(field, "must be a finite number >= 0");
  };
  positive("rpm_threshold", rpm_threshold);
  positive("engine_rpm_threshold", engine_rpm_threshold);
  nonNegative("confirmation_time_s", confirmation_time_s);
  if (window < 1) fail("window", "must be at least 1 sample");
  positive("Ts", Ts);
  positive("alpha_air", alpha_air);
  if (model != ThrustPrediction::Ideal && model != ThrustPrediction::Engine) fail("model", "must be ideal or engine");
  if (engine_substeps < 1) fail("engine_substeps", "must be at least 1");
  nonNegative("tracker.K_P", tracker.K_P);
  nonNegative("tracker.K_I", tracker.K_I);
  nonNegative("tracker.u_min", tracker.u_min);
  if (!std::isfinite(tracker.u_max) || !(tracker.u_max > tracker.u_min)) fail("tracker.u_max", "must be finite and > u_min");
  positive("sensor_threshold_rpm", sensor_threshold_rpm);
  positive("freeze_threshold_rpm", freeze_threshold_rpm);
  if (!(capacity_min > 0.0 && capacity_min < 1.0)) fail("capacity_min", "must be in (0, 1)");
  if (!(capacity_healthy > capacity_min && capacity_healthy <= 1.0))
    fail("capacity_healthy", "must be in (capacity_min, 1]");
  nonNegative("capacity_fall_rate_per_s", capacity_fall_rate_per_s);
  positive("stuck_thrust_tolerance_N", stuck_thrust_tolerance_N);
  positive("stuck_command_change_N", stuck_command_change_N);
  positive("capacity_filter_time_s", capacity_filter_time_s);
}

RpmFaultDetector::RpmFaultDetector(const std::vector<model::Jet>& jets, const DetectorSettings& settings)
    : settings_(settings) {
  settings_.validate();
  for (const model::Jet& jet : jets) {
    const bool arm = jet.engine == model::EngineClass::Arm;
    T_max_.push_back(jet.max_thrust_N);
    map_.push_back(arm ? signals::RpmMapCoefficients::arm() : signals::RpmMapCoefficients::back());
    engine_.push_back(arm ? signals::EngineCoefficients::keroseneArm() : signals::EngineCoefficients::keroseneBack());
  }
  const int K = static_cast<int>(jets.size());
  jets_.resize(jets.size());
  engine_state_.resize(jets.size());
  last_cmd_.assign(jets.size(), 0.0);
  sensor_failed_.assign(jets.size(), 0);
  frozen_rpm_.assign(jets.size(), 0.0);
  frozen_ref_.assign(jets.size(), 0.0);
  frozen_count_.assign(jets.size(), 0);
  filled_.assign(jets.size(), 0);
  since_onset_.assign(jets.size(), 0);
  stuck_T_meas_.assign(jets.size(), 0.0);
  stuck_T_hat_.assign(jets.size(), 0.0);
  window_ = Eigen::MatrixXd::Zero(settings_.window, K);
  sensor_window_ = Eigen::MatrixXd::Zero(settings_.window, K);
  T_meas_hist_ = Eigen::MatrixXd::Zero(kHistory, K);
  T_hat_hist_ = Eigen::MatrixXd::Zero(kHistory, K);
  reset(Eigen::VectorXd::Zero(K));
}

void RpmFaultDetector::reset(const Eigen::VectorXd& T_meas0_N) {
  if (T_meas0_N.size() != static_cast<int>(jets_.size()))
    throwInputError("detector reset",
                    "expected " + std::to_string(jets_.size()) + " thrusts, got " + std::to_string(T_meas0_N.size()));
  for (std::size_t k = 0; k < jets_.size(); ++k) {
    jets_[k] = JetDiagnostics{};
    jets_[k].T_hat_N = T_meas0_N[static_cast<int>(k)];
    engine_state_[k] = signals::EngineState{jets_[k].T_hat_N, 0.0, 0.0};
    last_cmd_[k] = 0.0;
    sensor_failed_[k] = 0;
    frozen_count_[k] = 0;
    filled_[k] = 0;
    since_onset_[k] = 0;
  }
  window_.setZero();
  sensor_window_.setZero();
  head_ = 0;
  hist_head_ = 0;
  first_ = true;
}

// The spec's confirmation: true once `above` has held for more than the confirmation time since it began.
bool RpmFaultDetector::held(bool above, double t, bool& running, double& t_start) const {
  if (!above) {
    running = false;
    return false;
  }
  if (!running) {
    t_start = t;
    running = true;
  }
  return t > t_start + settings_.confirmation_time_s;
}

// T̂ one control step on: the paper's clamped integrator, or the engine model under its tracker at the plant's step.
void RpmFaultDetector::predict(std::size_t k, double T_dot_cmd) {
  JetDiagnostics& d = jets_[k];
  if (settings_.model == ThrustPrediction::Ideal) {
    d.T_hat_N = std::clamp(d.T_hat_N + settings_.Ts * T_dot_cmd, 0.0, T_max_[k]);
    return;
  }
  signals::EngineState& x = engine_state_[k];
  const double dt = settings_.Ts / settings_.engine_substeps;
  for (int i = 0; i < settings_.engine_substeps; ++i) {
    const double u = signals::trackingThrottle(engine_[k], settings_.tracker, x, T_dot_cmd, dt);
    signals::advanceEngine(engine_[k], x, u, dt, T_max_[k]);
  }
  d.T_hat_N = x.T;
}

const std::vector<JetDiagnostics>& RpmFaultDetector::update(double t, const Eigen::VectorXd& rpm_meas,
                                                            const Eigen::VectorXd& T_dot_cmd_prev_Nps) {
  return step(t, rpm_meas, nullptr, T_dot_cmd_prev_Nps);
}

const std::vector<JetDiagnostics>& RpmFaultDetector::update(double t, const Eigen::VectorXd& rpm_meas,
                                                            const Eigen::VectorXd& thrust_meas,
                                                            const Eigen::VectorXd& T_dot_cmd_prev_Nps) {
  return step(t, rpm_meas, &thrust_meas, T_dot_cmd_prev_Nps);
}

const std::vector<JetDiagnostics>& RpmFaultDetector::step(double t, const Eigen::VectorXd& rpm_meas,
                                                          const Eigen::VectorXd* thrust_meas,
                                                          const Eigen::VectorXd& T_dot_cmd_prev_Nps) {
  const int n = settings_.window;
  const bool engine = settings_.model == ThrustPrediction::Engine;
  const double threshold = engine ? settings_.engine_rpm_threshold : settings_.rpm_threshold;
  for (std::size_t kk = 0; kk < jets_.size(); ++kk) {
    const int k = static_cast<int>(kk);
    JetDiagnostics& d = jets_[kk];
    if (!first_) predict(kk, T_dot_cmd_prev_Nps[k]);
    last_cmd_[kk] = T_dot_cmd_prev_Nps[k];
    const bool isolate_jet = settings_.isolation && thrust_meas != nullptr && std::isfinite((*thrust_meas)[k]);
    if (isolate_jet) d.thrust_meas = (*thrust_meas)[k];
    const double rpm_thrust = isolate_jet ? signals::rpmFromThrust(d.thrust_meas, map_[kk], settings_.alpha_air) : 0.0;
    // a jet whose RPM sensor failed is watched on its measured thrust, through the same map
    const double rpm_used = isolate_jet && sensor_failed_[kk] ? signals::quantizeRpm(rpm_thrust) : rpm_meas[k];
    const double expected = d.status == JetStatus::Stuck ? d.thrust_meas : d.capacity * d.T_hat_N;
    d.rpm_meas = rpm_meas[k];
    d.rpm_ref = signals::rpmFromThrust(expected, map_[kk], settings_.alpha_air);
    d.error = std::abs(rpm_used - d.rpm_ref);
    // summed afresh: no drift from a running sum; with the engine model the signed residual is averaged, so that
    // sensor noise averages out instead of adding its mean absolute value (docs/architecture.md)
    d.window_mean = std::abs(window_.col(k).sum()) / n;
    const JetStatus was = d.status;
    const bool confirmed = held(d.window_mean > threshold, t, d.possible, d.t_start_s);
    // the paper's status, recomputed from scratch, but a jet off stays off while it reads 0 RPM (see the header)
    JetStatus paper = confirmed ? (rpm_used <= 0.0 ? JetStatus::Off : JetStatus::Fault) : JetStatus::Healthy;
    if (was == JetStatus::Off && rpm_used <= 0.0) paper = JetStatus::Off;
    window_(head_, k) = engine ? rpm_used - d.rpm_ref : d.error;  // push e, dropping the oldest
    since_onset_[kk] = d.possible ? since_onset_[kk] + 1 : 0;
    if (!isolate_jet) {
      d.status = paper;
      continue;
    }
    T_meas_hist_(hist_head_, k) = d.thrust_meas;
    T_hat_hist_(hist_head_, k) = d.T_hat_N;
    filled_[kk] = std::min(filled_[kk] + 1, kHistory);
    isolate(kk, t, paper, confirmed, rpm_thrust);
  }
  head_ = (head_ + 1) % n;
  hist_head_ = (hist_head_ + 1) % kHistory;
  first_ = false;
  return jets_;
}

// docs/architecture.md "Fault isolation": the sensor test first (a failed sensor also trips the residual test),
// then, when the residual test confirms, what kind of turbine fault it is.
void RpmFaultDetector::isolate(std::size_t kk, double t, JetStatus paper, bool confirmed, double rpm_thrust) {
  const int k = static_cast<int>(kk);
  JetDiagnostics& d = jets_[kk];
  const JetStatus was = d.status;
  const int n_mean = std::min(5, std::max(filled_[kk], 1));  // samples in the short means below
  const double T_meas_mean = historyMean(T_meas_hist_, k, n_mean);
  d.consistency_error = std::abs(d.rpm_meas - rpm_thrust);
  const double sensor_mean = sensor_window_.col(k).sum() / settings_.window;
  sensor_window_(head_, k) = d.consistency_error;
  if (was == JetStatus::Stuck) return;  // latched until re-armed
  if (was == JetStatus::Fault || was == JetStatus::Off) {  // the paper's path, to the end
    d.status = paper;
    return;
  }
  if (!sensor_failed_[kk]) {
    bool sensor = held(sensor_mean > settings_.sensor_threshold_rpm, t, d.sensor_possible, d.sensor_t_start_s);
    // freeze: the reading has not changed for a window while the thrust moved it by more than the threshold
    const double rpm_thrust_mean = signals::rpmFromThrust(T_meas_mean, map_[kk], settings_.alpha_air);
    if (d.rpm_meas != frozen_rpm_[kk] || filled_[kk] < 5) {
      frozen_rpm_[kk] = d.rpm_meas;
      frozen_ref_[kk] = rpm_thrust_mean;
      frozen_count_[kk] = 0;
    } else {
      ++frozen_count_[kk];
      sensor = sensor || (frozen_count_[kk] >= settings_.window &&
                          std::abs(rpm_thrust_mean - frozen_ref_[kk]) > settings_.freeze_threshold_rpm);
    }
    if (sensor) {
      sensor_failed_[kk] = 1;
      window_.col(k).setZero();  // the residuals of the failed reading say nothing about the turbine
      d.possible = false;
      d.status = JetStatus::SensorFault;
      return;
    }
  }
  // stuck: the expected thrust (capacity · T̂) moved away from where it was when the measured thrust last moved,
  // and the thrust did not (both filtered alike, so that a working jet's thrust and its expectation move together;
  // the anchor is kept in T̂ so that a new capacity estimate does not move it)
  const double T_hat_mean = historyMean(T_hat_hist_, k, n_mean);
  if (filled_[kk] < 5 || std::abs(T_meas_mean - stuck_T_meas_[kk]) > settings_.stuck_thrust_tolerance_N) {
    stuck_T_meas_[kk] = T_meas_mean;
    stuck_T_hat_[kk] = T_hat_mean;
  } else if (d.capacity * std::abs(T_hat_mean - stuck_T_hat_[kk]) > settings_.stuck_command_change_N) {
    d.status = JetStatus::Stuck;
    d.capacity = 1.0;
    return;
  }
  if (confirmed) {
    const JetStatus kind = classifyTurbineFault(kk);
    if (kind == JetStatus::Healthy) {  // the thrust agrees: nothing to declare
      d.status = was;
      return;
    }
    if (kind == JetStatus::Degraded) {  // (a classification has at least 5 samples: these are means of 5)
      d.capacity = T_hat_mean > 1.0 ? std::clamp(T_meas_mean / T_hat_mean, 0.0, 1.0) : 0.0;
      window_.col(k).setZero();  // from here the residual is against capacity · T̂
      d.possible = false;
    }
    d.status = kind == JetStatus::Fault ? paper : kind;
    return;
  }
  if (was == JetStatus::Degraded && d.T_hat_N > 1.0) {  // the capacity follows the readings
    const double c_now = std::clamp(d.thrust_meas / d.T_hat_N, 0.0, 1.0);
    d.capacity += settings_.Ts / settings_.capacity_filter_time_s * (c_now - d.capacity);
  }
  d.status = was == JetStatus::Healthy && sensor_failed_[kk] ? JetStatus::SensorFault : was;
}

// On the samples since the residual test's onset: a loss when the delivered share T_meas/T̂ is still falling
// (least-squares slope) or small, no turbine fault when it is about 1 (the RPM reading disagrees with a thrust
// that agrees with the model: noise, or the sensor, which the sensor test judges), else a degraded jet.
JetStatus RpmFaultDetector::classifyTurbineFault(std::size_t kk) const {
  const int k = static_cast<int>(kk);
  const int m = std::min({since_onset_[kk], filled_[kk], kHistory});
  if (m < 5) return JetStatus::Fault;
  const int newest = hist_head_;  // this step's sample (the head advances after every jet is done)
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int n = 0;
  for (int i = 0; i < m; ++i) {
    const int at = (newest - i + kHistory) % kHistory;
    const double T_hat = T_hat_hist_(at, k);
    if (!(T_hat > 1.0)) continue;
    const double x = -i * settings_.Ts, y = T_meas_hist_(at, k) / T_hat;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  if (n < 5) return JetStatus::Fault;
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double c_now = sy / n - slope * sx / n;  // the fit at the newest sample
  if (slope <= -settings_.capacity_fall_rate_per_s || c_now < settings_.capacity_min) return JetStatus::Fault;
  return c_now >= settings_.capacity_healthy ? JetStatus::Healthy : JetStatus::Degraded;
}

// Mean of the newest `count` history samples of jet k, this step's included.
double RpmFaultDetector::historyMean(const Eigen::MatrixXd& h, int k, int count) const {
  double sum = 0.0;
  for (int i = 0; i < count; ++i) sum += h((hist_head_ - i + kHistory) % kHistory, k);
  return sum / count;
}

void RpmFaultDetector::rearm(int k, double T_meas_N) {
  if (k < 0 || k >= static_cast<int>(jets_.size()))
    throwInputError("detector rearm", "jet index " + std::to_string(k) + " out of range");
  const auto kk = static_cast<std::size_t>(k);
  JetDiagnostics& d = jets_[kk];
  d = JetDiagnostics{};
  d.T_hat_N = std::clamp(T_meas_N, 0.0, T_max_[kk]);
  const signals::RateEnvelope e = signals::rateEnvelope(engine_[kk], settings_.tracker, d.T_hat_N);
  engine_state_[kk] = signals::EngineState{d.T_hat_N, std::clamp(last_cmd_[kk], e.lower, e.upper), 0.0};
  sensor_failed_[kk] = 0;
  frozen_count_[kk] = 0;
  filled_[kk] = 0;
  since_onset_[kk] = 0;
  window_.col(k).setZero();
  sensor_window_.col(k).setZero();
}

bool RpmFaultDetector::anyFault() const {
  for (const JetDiagnostics& d : jets_)
    if (d.status != JetStatus::Healthy) return true;
  return false;
}

}  // namespace jetsim::fault
