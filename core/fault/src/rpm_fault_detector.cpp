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
  if (!(rpm_threshold > 0.0) || !std::isfinite(rpm_threshold)) fail("rpm_threshold", "must be a finite number > 0");
  if (!(confirmation_time_s >= 0.0) || !std::isfinite(confirmation_time_s))
    fail("confirmation_time_s", "must be a finite number >= 0");
  if (window < 1) fail("window", "must be at least 1 sample");
  if (!(Ts > 0.0) || !std::isfinite(Ts)) fail("Ts", "must be a finite number > 0");
  if (!(alpha_air > 0.0) || !std::isfinite(alpha_air)) fail("alpha_air", "must be a finite number > 0");
}

RpmFaultDetector::RpmFaultDetector(const std::vector<model::Jet>& jets, const DetectorSettings& settings)
    : settings_(settings) {
  settings_.validate();
  for (const model::Jet& jet : jets) {
    T_max_.push_back(jet.max_thrust_N);
    map_.push_back(jet.engine == model::EngineClass::Arm ? signals::RpmMapCoefficients::arm()
                                                         : signals::RpmMapCoefficients::back());
  }
  jets_.resize(jets.size());
  window_ = Eigen::MatrixXd::Zero(settings_.window, static_cast<int>(jets.size()));
  reset(Eigen::VectorXd::Zero(static_cast<int>(jets.size())));
}

void RpmFaultDetector::reset(const Eigen::VectorXd& T_meas0_N) {
  if (T_meas0_N.size() != static_cast<int>(jets_.size()))
    throwInputError("detector reset",
                    "expected " + std::to_string(jets_.size()) + " thrusts, got " + std::to_string(T_meas0_N.size()));
  for (std::size_t k = 0; k < jets_.size(); ++k) {
    jets_[k] = JetDiagnostics{};
    jets_[k].T_hat_N = T_meas0_N[static_cast<int>(k)];
  }
  window_.setZero();
  head_ = 0;
  first_ = true;
}

const std::vector<JetDiagnostics>& RpmFaultDetector::update(double t, const Eigen::VectorXd& rpm_meas,
                                                            const Eigen::VectorXd& T_dot_cmd_prev_Nps) {
  const int n = settings_.window;
  for (std::size_t kk = 0; kk < jets_.size(); ++kk) {
    const int k = static_cast<int>(kk);
    JetDiagnostics& d = jets_[kk];
    if (!first_) d.T_hat_N = std::clamp(d.T_hat_N + settings_.Ts * T_dot_cmd_prev_Nps[k], 0.0, T_max_[kk]);
    d.rpm_meas = rpm_meas[k];
    d.rpm_ref = signals::rpmFromThrust(d.T_hat_N, map_[kk], settings_.alpha_air);
    d.error = std::abs(d.rpm_meas - d.rpm_ref);
    d.window_mean = window_.col(k).sum() / n;  // summed afresh: no drift from a running sum
    const bool was_off = d.status == JetStatus::Off;
    d.status = JetStatus::Healthy;
    if (d.window_mean > settings_.rpm_threshold) {
      if (!d.possible) {
        d.t_start_s = t;
        d.possible = true;
      }
      if (t > d.t_start_s + settings_.confirmation_time_s)
        d.status = d.rpm_meas <= 0.0 ? JetStatus::Off : JetStatus::Fault;
    } else {
      d.possible = false;
    }
    if (was_off && d.rpm_meas <= 0.0) d.status = JetStatus::Off;  // off while it reads 0 RPM (see the header)
    window_(head_, k) = d.error;                                  // push e, dropping the oldest
  }
  head_ = (head_ + 1) % n;
  first_ = false;
  return jets_;
}

void RpmFaultDetector::rearm(int k, double T_meas_N) {
  if (k < 0 || k >= static_cast<int>(jets_.size()))
    throwInputError("detector rearm", "jet index " + std::to_string(k) + " out of range");
  JetDiagnostics& d = jets_[static_cast<std::size_t>(k)];
  d = JetDiagnostics{};
  d.T_hat_N = std::clamp(T_meas_N, 0.0, T_max_[static_cast<std::size_t>(k)]);
  window_.col(k).setZero();
}

bool RpmFaultDetector::anyFault() const {
  for (const JetDiagnostics& d : jets_)
    if (d.status != JetStatus::Healthy) return true;
  return false;
}

}  // namespace jetsim::fault
