// The Wilson score interval (campaign/rates.hpp): its bounds are the two proportions p0 at which the score test
// is at z, (p̂ − p0)² = z² p0 (1 − p0) / n, and tabulated values of the 95 % interval.
#include <gtest/gtest.h>

#include <cmath>

#include "jetsim/campaign/rates.hpp"

using jetsim::campaign::wilson;

TEST(Rates, WilsonBoundsInvertTheScoreTest) {
  const double z = 1.959963984540054;
  for (long n : {1L, 2L, 10L, 40L, 137L})
    for (long k = 0; k <= n; k += std::max(1L, n / 7)) {
      const auto r = wilson(k, n);
      const double p = static_cast<double>(k) / static_cast<double>(n);
      EXPECT_DOUBLE_EQ(r.p, p);
      EXPECT_LE(r.lo, p);
      EXPECT_GE(r.hi, p);
      for (double p0 : {r.lo, r.hi}) {
        if (p0 <= 0.0 || p0 >= 1.0) continue;  // k = 0 or k = n: the bound at the edge
        EXPECT_NEAR((p - p0) * (p - p0), z * z * p0 * (1.0 - p0) / static_cast<double>(n), 1e-12) << k << "/" << n;
      }
    }
}

TEST(Rates, TabulatedNinetyFivePercentIntervals) {
  EXPECT_NEAR(wilson(0, 10).hi, 0.2775, 5e-5);
  EXPECT_DOUBLE_EQ(wilson(0, 10).lo, 0.0);
  EXPECT_NEAR(wilson(10, 10).lo, 0.7225, 5e-5);
  EXPECT_NEAR(wilson(8, 10).lo, 0.4902, 5e-5);
  EXPECT_NEAR(wilson(8, 10).hi, 0.9433, 5e-5);
  EXPECT_NEAR(wilson(40, 40).lo, 0.9124, 5e-5);
  EXPECT_NEAR(wilson(37, 40).lo, 0.8014, 5e-5);
  const auto none = wilson(0, 0);
  EXPECT_EQ(none.n, 0);
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_DOUBLE_EQ(none.hi, 1.0);
}
