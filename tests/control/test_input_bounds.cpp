// The tanh-parametrized bounds satisfy every requirement of the paper's §V-A, and the §4.8 schedules
// follow the spec's numbers.
#include <gtest/gtest.h>

#include <cmath>

#include "jetsim/control/input_bounds.hpp"

using namespace jetsim::control;

namespace {

constexpr double kTmin = 0.0, kTmax = 160.0, kRate = 100.0, kEps = 2.0;

TEST(InputBounds, InsideTheLimitsBothDirectionsAreAllowed) {
  for (double T = 0.5; T < 160.0; T += 0.5) {
    const RateBounds b = tanhRateBounds(T, kTmin, kTmax, kRate, kEps);
    EXPECT_LT(b.lower, 0.0) << T;
    EXPECT_GT(b.upper, 0.0) << T;
    EXPECT_GE(b.lower, -kRate);
    EXPECT_LE(b.upper, kRate);
  }
  // far from the limits the bounds are the plain rate limits
  const RateBounds mid = tanhRateBounds(80.0, kTmin, kTmax, kRate, kEps);
  EXPECT_NEAR(mid.lower, -kRate, 1e-9);
  EXPECT_NEAR(mid.upper, kRate, 1e-9);
}

TEST(InputBounds, AtALimitTheRateTowardsItIsZero) {
  const RateBounds lo = tanhRateBounds(kTmin, kTmin, kTmax, kRate, kEps);
  EXPECT_EQ(lo.lower, 0.0);  // 0 ≤ u ≤ u_max
  EXPECT_NEAR(lo.upper, kRate, 1e-9);
  const RateBounds hi = tanhRateBounds(kTmax, kTmin, kTmax, kRate, kEps);
  EXPECT_EQ(hi.upper, 0.0);  // −u_max ≤ u ≤ 0
  EXPECT_NEAR(hi.lower, -kRate, 1e-9);
}

TEST(InputBounds, BeyondALimitTheRateIsForcedBack) {
  for (double over : {1e-3, 0.1, 1.0, 10.0}) {
    const RateBounds above = tanhRateBounds(kTmax + over, kTmin, kTmax, kRate, kEps);
    EXPECT_LT(above.upper, 0.0) << over;  // strictly negative: x must decrease
    EXPECT_LE(above.lower, above.upper);  // still a feasible interval
    const RateBounds below = tanhRateBounds(kTmin - over, kTmin, kTmax, kRate, kEps);
    EXPECT_GT(below.lower, 0.0) << over;  // strictly positive: x must increase
    EXPECT_LE(below.lower, below.upper);
  }
}

TEST(InputBounds, JointLimitsWithTheSpecSharpness) {
  // elbow [12°, 84°], 45°/s, ε = 5 rad⁻¹
  const double deg = M_PI / 180.0, s_min = 12 * deg, s_max = 84 * deg, rate = 45 * deg;
  const RateBounds inside = tanhRateBounds(40 * deg, s_min, s_max, rate, 5.0);
  EXPECT_NEAR(inside.lower, -rate * std::tanh(5.0 * 28 * deg), 1e-15);
  EXPECT_NEAR(inside.upper, rate * std::tanh(5.0 * 44 * deg), 1e-15);
  // bounds vary continuously and monotonically with x
  double prev_lo = 1.0, prev_hi = 1.0;
  for (double s = 0.0; s < 1.6; s += 0.01) {
    const RateBounds b = tanhRateBounds(s, s_min, s_max, rate, 5.0);
    if (s > 0.0) {
      EXPECT_LT(b.lower, prev_lo);
      EXPECT_LT(b.upper, prev_hi);
      EXPECT_LT(std::abs(b.lower - prev_lo), rate * 5.0 * 0.0101);
    }
    prev_lo = b.lower;
    prev_hi = b.upper;
  }
}

TEST(WeightSchedule, RampsDownHoldsAndRestores) {
  const WeightSchedule w;
  EXPECT_EQ(w.weight(false, 3.0), 10.0);
  EXPECT_DOUBLE_EQ(w.weight(true, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(w.weight(true, 0.25), 5.5);
  EXPECT_DOUBLE_EQ(w.weight(true, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(w.weight(true, 4.99), 1.0);
  EXPECT_DOUBLE_EQ(w.weight(true, 5.25), 5.5);
  EXPECT_DOUBLE_EQ(w.weight(true, 5.5), 10.0);
  EXPECT_DOUBLE_EQ(w.weight(true, 30.0), 10.0);
}

TEST(WeightSchedule, FaultyThrustBoundDecays) {
  EXPECT_DOUBLE_EQ(decayedThrustBound(160.0, 0.0), 160.0);
  EXPECT_NEAR(decayedThrustBound(160.0, 0.01), 160.0 * std::exp(-0.1), 1e-12);  // first detected step
  EXPECT_NEAR(decayedThrustBound(220.0, 0.1), 220.0 / M_E, 1e-12);              // time constant 0.1 s
  // spec §4.8: with T = 0 the admissible upper rate 100·tanh(2·T_max^eff) is ≈97 N/s at 0.5 s, ≈1.5 at 1 s
  EXPECT_NEAR(tanhRateBounds(0.0, 0.0, decayedThrustBound(160.0, 0.5), 100.0, 2.0).upper, 97.0, 1.0);
  EXPECT_NEAR(tanhRateBounds(0.0, 0.0, decayedThrustBound(160.0, 1.0), 100.0, 2.0).upper, 1.45, 0.1);
}

}  // namespace
