// Static thrust → RPM map (controller-spec §2.4), 100-RPM quantization (§3.1), seeded noise, sensor faults.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/signals/rpm_map.hpp"
#include "jetsim/sim/rpm_sensor.hpp"
#include "test_support.hpp"

using namespace jetsim;
using namespace jetsim::sim;
using signals::RpmMapCoefficients;

namespace {

std::vector<model::Jet> fourJets() {
  return test::paperJets();
}

}  // namespace

TEST(RpmMap, ReproducesTheSpecReferenceValues) {
  const RpmMapCoefficients arm = RpmMapCoefficients::arm(), back = RpmMapCoefficients::back();
  EXPECT_NEAR(signals::kAlphaAir, 0.998618307, 1e-9);
  EXPECT_NEAR(signals::rpmFromThrust(1.0, arm), 18533.0, 1.0);
  EXPECT_NEAR(signals::rpmFromThrust(7.0, arm), 40122.0, 1.0);
  EXPECT_NEAR(signals::rpmFromThrust(100.0, arm), 106964.0, 1.0);
  EXPECT_NEAR(signals::rpmFromThrust(120.0, arm), 113472.0, 1.0);
  EXPECT_NEAR(signals::rpmFromThrust(160.0, arm), 124046.0, 1.0);
  EXPECT_NEAR(signals::rpmFromThrust(9.0, back), 35923.0, 1.0);
  EXPECT_NEAR(signals::rpmFromThrust(100.0, back), 91328.0, 1.0);
  EXPECT_NEAR(signals::rpmFromThrust(220.0, back), 117626.0, 1.0);
}

TEST(RpmMap, ZeroForNonPositiveThrustAndSteepNearZero) {
  const RpmMapCoefficients arm = RpmMapCoefficients::arm();
  EXPECT_EQ(signals::rpmFromThrust(0.0, arm), 0.0);
  EXPECT_EQ(signals::rpmFromThrust(-5.0, arm), 0.0);
  EXPECT_EQ(signals::rpmFromThrust(std::nan(""), arm), 0.0);
  EXPECT_GT(signals::rpmFromThrust(1e-3, arm), 1000.0);  // "RPM ≤ 0 only at exactly zero thrust"
  // increasing over the operating range
  double prev = 0.0;
  for (double T = 0.5; T <= 220.0; T += 0.5) {
    const double r = signals::rpmFromThrust(T, RpmMapCoefficients::back());
    EXPECT_GT(r, prev);
    prev = r;
  }
}

TEST(RpmMap, QuantizesToHundredsHalfAwayFromZero) {
  EXPECT_EQ(signals::quantizeRpm(106964.0), 107000.0);
  EXPECT_EQ(signals::quantizeRpm(106950.0), 107000.0);
  EXPECT_EQ(signals::quantizeRpm(106949.0), 106900.0);
  EXPECT_EQ(signals::quantizeRpm(106949.999), 106900.0);
  EXPECT_EQ(signals::quantizeRpm(50.0), 100.0);
  EXPECT_EQ(signals::quantizeRpm(49.0), 0.0);
  EXPECT_EQ(signals::quantizeRpm(-50.0), -100.0);  // half away from zero, also below 0
  EXPECT_EQ(signals::quantizeRpm(0.0), 0.0);
  EXPECT_EQ(signals::quantizeRpm(1234.0, 1000.0), 1000.0);
}

TEST(RpmSensor, ReadsQuantizedMapOfTheTrueThrust) {
  RpmSensor sensor(RpmSensorSettings{}, fourJets());
  ASSERT_EQ(sensor.size(), 4);
  Eigen::VectorXd T(4), rpm;
  T << 100.0, 120.0, 100.0, 0.0;
  sensor.read(T, rpm);
  ASSERT_EQ(rpm.size(), 4);
  EXPECT_EQ(rpm[0], 107000.0);  // 106 964 → 107 000 (arm map)
  EXPECT_EQ(rpm[1], 113500.0);  // 113 472
  EXPECT_EQ(rpm[2], 91300.0);   // 91 328 (back map)
  EXPECT_EQ(rpm[3], 0.0);       // stopped turbine
  EXPECT_NEAR(sensor.trueRpm(0, 100.0), 106964.0, 1.0);
  Eigen::VectorXd rpm_true;
  sensor.trueRpm(T, rpm_true);
  EXPECT_NEAR(rpm_true[2], 91328.0, 1.0);
  EXPECT_EQ(sensor.lastReading(1), 113500.0);
}

TEST(RpmSensor, SensorFaultsFreezeOrZeroTheReadingAndClearRestores) {
  RpmSensor sensor(RpmSensorSettings{}, fourJets());
  Eigen::VectorXd T = Eigen::VectorXd::Constant(4, 100.0), rpm;
  sensor.read(T, rpm);
  sensor.setFault(0, signals::RpmSensorMode::Freeze);
  sensor.setFault(2, signals::RpmSensorMode::Zero);
  EXPECT_TRUE(sensor.faulty(0));
  EXPECT_EQ(sensor.faultMode(2), signals::RpmSensorMode::Zero);
  T.setConstant(150.0);
  sensor.read(T, rpm);
  EXPECT_EQ(rpm[0], 107000.0);  // frozen at the last published value
  EXPECT_EQ(rpm[1], signals::quantizeRpm(signals::rpmFromThrust(150.0, RpmMapCoefficients::arm())));
  EXPECT_EQ(rpm[2], 0.0);
  sensor.clearFault(0);
  sensor.clearFault(2);
  sensor.read(T, rpm);
  EXPECT_EQ(rpm[0], rpm[1]);
  EXPECT_EQ(rpm[2], signals::quantizeRpm(signals::rpmFromThrust(150.0, RpmMapCoefficients::back())));
}

TEST(RpmSensor, SameSeedGivesBitIdenticalNoiseDifferentSeedsDiffer) {
  RpmSensorSettings s;
  s.noise_std_rpm = 300.0;
  s.seed = 12345;
  RpmSensor a(s, fourJets()), b(s, fourJets());
  s.seed = 12346;
  RpmSensor c(s, fourJets());
  Eigen::VectorXd T(4);
  T << 60.0, 90.0, 120.0, 150.0;
  Eigen::VectorXd ra, rb, rc;
  int differ = 0, noisy = 0;
  for (int i = 0; i < 500; ++i) {
    a.read(T, ra);
    b.read(T, rb);
    c.read(T, rc);
    ASSERT_EQ(std::memcmp(ra.data(), rb.data(), sizeof(double) * 4), 0) << "read " << i;
    differ += (ra != rc) ? 1 : 0;
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(std::fmod(ra[k], 100.0), 0.0);  // still quantized
      noisy += ra[k] != signals::quantizeRpm(a.trueRpm(k, T[k])) ? 1 : 0;
    }
  }
  EXPECT_GT(differ, 400);
  EXPECT_GT(noisy, 1000);  // σ = 3 quanta: most samples move
  // reset re-seeds: the sequence starts over
  Eigen::VectorXd first_a, again;
  RpmSensorSettings s0 = s;
  s0.seed = 12345;
  RpmSensor d(s0, fourJets());
  d.read(T, first_a);
  a.reset();
  a.read(T, again);
  EXPECT_EQ(std::memcmp(first_a.data(), again.data(), sizeof(double) * 4), 0);
}

TEST(RpmSensor, GaussianNoiseHasUnitVarianceAndIsSeedDeterministic) {
  GaussianNoise g(7), h(7), other(8);
  const int n = 200000;
  double sum = 0.0, sum_sq = 0.0, sum_4 = 0.0;
  bool all_same = true, any_diff_other = false;
  for (int i = 0; i < n; ++i) {
    const double x = g.next(), y = h.next(), z = other.next();
    all_same = all_same && std::memcmp(&x, &y, sizeof x) == 0;
    any_diff_other = any_diff_other || x != z;
    sum += x;
    sum_sq += x * x;
    sum_4 += x * x * x * x;
  }
  EXPECT_TRUE(all_same);
  EXPECT_TRUE(any_diff_other);
  const double mean = sum / n, var = sum_sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(var, 1.0, 0.015);
  EXPECT_NEAR(sum_4 / n, 3.0, 0.08);  // Gaussian kurtosis
}

TEST(RpmSensor, NoiseNeverMakesAStoppedOrRunningTurbineNegative) {
  RpmSensorSettings s;
  s.noise_std_rpm = 5000.0;
  RpmSensor sensor(s, fourJets());
  Eigen::VectorXd T(4), rpm;
  T << 0.0, 1e-6, 0.0, 0.01;
  for (int i = 0; i < 200; ++i) {
    sensor.read(T, rpm);
    EXPECT_EQ(rpm[0], 0.0);
    EXPECT_EQ(rpm[2], 0.0);
    EXPECT_GE(rpm[1], 0.0);
    EXPECT_GE(rpm[3], 0.0);
  }
}

TEST(RpmSensor, SettingsValidateNameTheField) {
  RpmSensorSettings s;
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(s.noise_std_rpm, 0.0);
  EXPECT_EQ(s.quantum_rpm, 100.0);
  s.noise_std_rpm = -1.0;
  try {
    RpmSensor sensor(s, fourJets());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("noise_std_rpm"), std::string::npos);
  }
  s = {};
  s.quantum_rpm = 0.0;
  EXPECT_THROW(s.validate(), InputError);
}
