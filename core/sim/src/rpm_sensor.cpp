#include "jetsim/sim/rpm_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"

namespace jetsim::sim {

signals::RpmMapCoefficients rpmMapFor(model::EngineClass engine) {
  return engine == model::EngineClass::Back ? signals::RpmMapCoefficients::back() : signals::RpmMapCoefficients::arm();
}

void RpmSensorSettings::validate() const {
  if (!std::isfinite(noise_std_rpm) || noise_std_rpm < 0.0)
    throwInputError("rpm sensor settings",
                    "field 'noise_std_rpm' = " + numberText(noise_std_rpm) + ": expected a finite value >= 0");
  requirePositive("rpm sensor settings", "quantum_rpm", quantum_rpm);
  requirePositive("rpm sensor settings", "alpha_air", alpha_air);
}

// ---- Gaussian noise (Marsaglia polar method) ----------------------------------------------------------------

void GaussianNoise::reseed(std::uint64_t seed) {
  engine_.seed(seed);
  spare_ = 0.0;
  has_spare_ = false;
}

double GaussianNoise::uniformMinus1To1() {
  const double u01 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;  // [0, 1), 53 random bits
  return 2.0 * u01 - 1.0;
}

double GaussianNoise::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double x = 0.0, y = 0.0, s = 0.0;
  do {
    x = uniformMinus1To1();
    y = uniformMinus1To1();
    s = x * x + y * y;
  } while (s >= 1.0 || s == 0.0);
  const double m = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = y * m;
  has_spare_ = true;
  return x * m;
}

// ---- sensor ---------------------------------------------------------------------------------------------------

RpmSensor::RpmSensor(const RpmSensorSettings& settings, const std::vector<model::Jet>& jets)
    : settings_(settings), noise_(settings.seed) {
  settings_.validate();
  coefficients_.reserve(jets.size());
  for (const model::Jet& jet : jets) coefficients_.push_back(rpmMapFor(jet.engine));
  faulty_.assign(jets.size(), 0);
  mode_.assign(jets.size(), signals::RpmSensorMode::Freeze);
  frozen_.assign(jets.size(), 0.0);
  last_.assign(jets.size(), 0.0);
}

double RpmSensor::trueRpm(int jet, double T_N) const {
  return signals::rpmFromThrust(T_N, coefficients(jet), settings_.alpha_air);
}

void RpmSensor::trueRpm(const Eigen::Ref<const Eigen::VectorXd>& T_N, Eigen::VectorXd& rpm) const {
  if (rpm.size() != size()) rpm.resize(size());
  for (int k = 0; k < size(); ++k) rpm[k] = k < T_N.size() ? trueRpm(k, T_N[k]) : 0.0;
}

void RpmSensor::read(const Eigen::Ref<const Eigen::VectorXd>& T_N, Eigen::VectorXd& rpm) {
  if (rpm.size() != size()) rpm.resize(size());
  const bool noisy = settings_.noise_std_rpm > 0.0;
  for (int k = 0; k < size(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double n = noisy ? settings_.noise_std_rpm * noise_.next() : 0.0;
    const double T = k < T_N.size() ? T_N[k] : 0.0;
    double live = 0.0;  // a stopped turbine reads exactly 0
    if (T > 0.0) live = std::max(0.0, signals::quantizeRpm(trueRpm(k, T) + n, settings_.quantum_rpm));
    double out = live;
    if (faulty_[i] != 0) out = mode_[i] == signals::RpmSensorMode::Freeze ? frozen_[i] : 0.0;
    last_[i] = out;
    rpm[k] = out;
  }
}

void RpmSensor::setFault(int jet, signals::RpmSensorMode mode) {
  const auto i = static_cast<std::size_t>(jet);
  if (faulty_[i] == 0 || mode_[i] != mode) frozen_[i] = last_[i];
  faulty_[i] = 1;
  mode_[i] = mode;
}

void RpmSensor::clearFault(int jet) {
  const auto i = static_cast<std::size_t>(jet);
  faulty_[i] = 0;
  mode_[i] = signals::RpmSensorMode::Freeze;
}

void RpmSensor::reset() {
  noise_.reseed(settings_.seed);
  std::fill(faulty_.begin(), faulty_.end(), std::uint8_t{0});
  std::fill(mode_.begin(), mode_.end(), signals::RpmSensorMode::Freeze);
  std::fill(frozen_.begin(), frozen_.end(), 0.0);
  std::fill(last_.begin(), last_.end(), 0.0);
}

}  // namespace jetsim::sim
