#include <gtest/gtest.h>

#include <random>

#include "jetsim/common/spatial.hpp"

using namespace jetsim;

TEST(Spatial, SkewIsCrossProduct) {
  const Vec3 a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_LT((vee(skew(a)) - a).norm(), 1e-15);
}

TEST(Spatial, RpyRoundTripAndConvention) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0), up(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const Vec3 rpy(u(rng), up(rng), u(rng));
    const Mat3 R = rotationFromRpy(rpy);
    // R = Rz(yaw) Ry(pitch) Rx(roll), built independently from elementary rotations
    const Mat3 Rz = rotationAboutAxis(Vec3::UnitZ(), rpy.z());
    const Mat3 Ry = rotationAboutAxis(Vec3::UnitY(), rpy.y());
    const Mat3 Rx = rotationAboutAxis(Vec3::UnitX(), rpy.x());
    EXPECT_LT((R - Rz * Ry * Rx).norm(), 1e-14);
    EXPECT_LT((rotationFromRpy(rpyFromRotation(R)) - R).norm(), 1e-12);
  }
}

TEST(Spatial, RpyGimbalLockFollowsSpec) {
  const Mat3 R = rotationFromRpy(Vec3(0.0, -M_PI / 2, 0.4));
  const Vec3 rpy = rpyFromRotation(R);
  EXPECT_NEAR(rpy.y(), -M_PI / 2, 1e-7);
  EXPECT_LT((rotationFromRpy(rpy) - R).norm(), 1e-7);
}

TEST(Spatial, ExpLogInverse) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 100; ++i) {
    const Vec3 w(u(rng), u(rng), u(rng));
    EXPECT_LT((logSO3(expSO3(w)) - w).norm(), 1e-12);
    // d/dε exp(ε S(w)) at 0 is S(w)
    const double e = 1e-6;
    const Mat3 d = (expSO3(e * w) - expSO3(-e * w)) / (2 * e);
    EXPECT_LT((d - skew(w)).norm(), 1e-8);
  }
}

TEST(Spatial, TransformComposition) {
  SE3 A{rotationFromRpy(Vec3(0.1, 0.2, 0.3)), Vec3(1, 2, 3)};
  SE3 B{rotationFromRpy(Vec3(-0.4, 0.5, 0.6)), Vec3(-1, 0.5, 2)};
  const Vec3 p(0.3, 0.2, 0.1);
  EXPECT_LT(((A * B).act(p) - A.act(B.act(p))).norm(), 1e-14);
  EXPECT_LT(((A * A.inverse()).p).norm(), 1e-14);
}
