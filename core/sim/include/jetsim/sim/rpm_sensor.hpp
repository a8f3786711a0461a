// The plant's turbine-speed sensor (controller-spec §2.4 map, §3.1 measured signal):
//   RPM_meas,k = max(0, Q100(1000·ω_k(T_k) + n_k))  for T_k > 0,   0 for T_k ≤ 0,
// with ω_k the static map of the jet's engine class (signals/rpm_map.hpp), Q100 the 100-RPM quantization
// (round half away from zero) and n_k optional zero-mean Gaussian noise (std from the settings; 0 by default,
// as in the paper). A faulty sensor (FaultKind::RpmSensor) freezes its last published reading or reads 0.
// read() allocates nothing.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/signals/rpm_map.hpp"

namespace jetsim::sim {

/// Coefficients of the static map for an engine class (arm / back rows of spec §2.4).
signals::RpmMapCoefficients rpmMapFor(model::EngineClass engine);

struct RpmSensorSettings {
  double noise_std_rpm = 0.0;  ///< [RPM] std of the additive Gaussian noise, ≥ 0 (0: none, as in the paper)
  std::uint64_t seed = 1;      ///< seed of the noise generator (std::mt19937_64)
  double quantum_rpm = signals::kRpmQuantum;  ///< [RPM] quantization step, > 0 (spec §3.1: 100)
  double alpha_air = signals::kAlphaAir;      ///< air-density correction of the map, > 0 (spec §2.4)

  /// Throws jetsim::InputError naming the field.
  void validate() const;
};

/// Standard normal deviates from a seeded std::mt19937_64 by the Marsaglia polar method, written out here so
/// that the sequence depends only on the seed (not on the standard library's distribution implementation).
/// Uniforms are built from the top 53 bits of each 64-bit draw.
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) { reseed(seed); }
  void reseed(std::uint64_t seed);
  double next();  ///< one N(0, 1) deviate

 private:
  double uniformMinus1To1();
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

class RpmSensor {
 public:
  /// One channel per jet (map from its engine class). Throws jetsim::InputError on invalid settings.
  RpmSensor(const RpmSensorSettings& settings, const std::vector<model::Jet>& jets);

  int size() const { return static_cast<int>(coefficients_.size()); }
  const RpmSensorSettings& settings() const { return settings_; }
  const signals::RpmMapCoefficients& coefficients(int jet) const {
    return coefficients_[static_cast<std::size_t>(jet)];
  }

  /// True turbine speed [RPM] of jet k at thrust T (the map, no noise, no quantization).
  double trueRpm(int jet, double T_N) const;
  void trueRpm(const Eigen::Ref<const Eigen::VectorXd>& T_N, Eigen::VectorXd& rpm) const;

  /// One sample of every channel from the true thrusts: noise (one deviate per jet, in jet order, drawn on
  /// every call whatever the thrust or fault so the noise sequence depends only on the seed and the number of
  /// reads), quantization, clamping at 0, then the sensor faults. rpm is resized only when its size differs.
  void read(const Eigen::Ref<const Eigen::VectorXd>& T_N, Eigen::VectorXd& rpm);

  /// Sensor fault of jet k: Freeze holds the last published reading, Zero reads 0 — until clearFault.
  void setFault(int jet, signals::RpmSensorMode mode);
  void clearFault(int jet);
  bool faulty(int jet) const { return faulty_[static_cast<std::size_t>(jet)] != 0; }
  signals::RpmSensorMode faultMode(int jet) const { return mode_[static_cast<std::size_t>(jet)]; }
  /// Last published reading of jet k (0 before the first read).
  double lastReading(int jet) const { return last_[static_cast<std::size_t>(jet)]; }

  /// Re-seeds the noise, clears the faults, forgets the last readings.
  void reset();

 private:
  RpmSensorSettings settings_;
  std::vector<signals::RpmMapCoefficients> coefficients_;
  GaussianNoise noise_;
  std::vector<std::uint8_t> faulty_;
  std::vector<signals::RpmSensorMode> mode_;
  std::vector<double> frozen_;
  std::vector<double> last_;
};

}  // namespace jetsim::sim
