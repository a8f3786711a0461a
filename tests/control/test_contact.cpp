// Feet contact: the contact-wrench inequality rows against direct computations of the normal force,
// friction polygon, torsional friction and centre of pressure, in the sole frame and for mixed (world)
// wrenches of a tilted sole; the contact state machine.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "jetsim/common/error.hpp"
#include "jetsim/control/contact.hpp"

using namespace jetsim;
using control::ContactPhase;
using control::ContactState;
using control::ContactWrenchConstraints;
using control::ContactWrenchSettings;

namespace {

/// Whether a sole-frame wrench satisfies the contact model, computed directly: the friction polygon by
/// its radius r(α) = μ f_z cos(π/N) / cos(α − a*) along the tangential force's direction α, a* the nearest
/// edge normal (2i − 1)π/N.
bool feasibleDirect(const ContactWrenchSettings& s, const Vec6& w) {
  const double fz = w[2];
  if (fz < s.fz_min_N) return false;
  const double ft = std::hypot(w[0], w[1]);
  if (ft > 0.0) {
    const double alpha = std::atan2(w[1], w[0]);
    const double sector = 2.0 * M_PI / s.sides;
    double best = 1e9;  // angular distance to the nearest edge normal
    for (int i = 1; i <= s.sides; ++i) {
      double d = std::remainder(alpha - (2.0 * i - 1.0) * M_PI / s.sides, 2.0 * M_PI);
      best = std::min(best, std::abs(d));
    }
    EXPECT_LE(best, 0.5 * sector + 1e-12);
    if (ft * std::cos(best) > s.mu * std::cos(M_PI / s.sides) * fz) return false;
  }
  if (std::abs(w[5]) > s.mu_torsional * fz) return false;
  const double cop_x = -w[4] / fz, cop_y = w[3] / fz;
  return cop_x >= s.cop_x_min_m && cop_x <= s.cop_x_max_m && cop_y >= s.cop_y_min_m && cop_y <= s.cop_y_max_m;
}

TEST(ContactWrench, RowsAgreeWithTheDirectContactModel) {
  const ContactWrenchSettings s;
  const ContactWrenchConstraints c(s);
  EXPECT_EQ(c.rows(), 1 + 8 + 2 + 4);
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> fz(-5.0, 200.0), u(-1.0, 1.0);
  int inside = 0, outside = 0;
  for (int k = 0; k < 20000; ++k) {
    Vec6 w;
    const double f = fz(rng);
    // tangential force and torques scaled around the limits so that both outcomes are frequent
    w << 0.12 * f * u(rng), 0.12 * f * u(rng), f, 0.06 * f * u(rng), 0.14 * f * u(rng), 0.02 * f * u(rng);
    const double margin = (c.soleRows() * w - c.bounds()).maxCoeff();
    const bool direct = feasibleDirect(s, w);
    if (std::abs(margin) < 1e-9) continue;  // on a boundary: either answer is right
    EXPECT_EQ(margin <= 0.0, direct) << "w = " << w.transpose();
    (direct ? inside : outside) += 1;
  }
  EXPECT_GT(inside, 2000);
  EXPECT_GT(outside, 2000);
}

TEST(ContactWrench, PolygonIsInscribedInTheFrictionCircle) {
  const ContactWrenchSettings s;
  const ContactWrenchConstraints c(s);
  for (int i = 0; i < 720; ++i) {
    const double a = 2.0 * M_PI * i / 720.0;
    Vec6 w = Vec6::Zero();
    w[2] = 50.0;
    // on the inscribed circle of the polygon: feasible; just outside the friction circle: not
    w.head<2>() << 0.999 * s.mu * std::cos(M_PI / s.sides) * 50.0 * std::cos(a),
        0.999 * s.mu * std::cos(M_PI / s.sides) * 50.0 * std::sin(a);
    EXPECT_LE(c.worstViolation(Mat3::Identity(), w), 0.0) << a;
    w.head<2>() << 1.001 * s.mu * 50.0 * std::cos(a), 1.001 * s.mu * 50.0 * std::sin(a);
    EXPECT_GT(c.worstViolation(Mat3::Identity(), w), 0.0) << a;
  }
  // the polygon's vertices lie on the friction circle, at angles 2πi/N
  Vec6 w = Vec6::Zero();
  w[2] = 50.0;
  w.head<2>() << s.mu * 50.0, 0.0;
  EXPECT_NEAR(c.worstViolation(Mat3::Identity(), w), 0.0, 1e-12);
}

TEST(ContactWrench, MixedRowsOfATiltedSoleMatchTheSoleFrame) {
  const ContactWrenchConstraints c;
  std::mt19937 rng(62);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd C_W;
  for (int k = 0; k < 50; ++k) {
    const Mat3 R_WS = expSO3(Vec3(0.3 * n(rng), 0.3 * n(rng), 2.0 * n(rng)));
    Vec6 w_S;
    w_S << 3 * n(rng), 3 * n(rng), 40 + 10 * n(rng), n(rng), n(rng), 0.2 * n(rng);
    Vec6 w_W;
    w_W << R_WS * w_S.head<3>(), R_WS * w_S.tail<3>();
    c.mixedRows(R_WS, C_W);
    EXPECT_LT((C_W * w_W - c.soleRows() * w_S).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(c.worstViolation(R_WS, w_W), (c.soleRows() * w_S - c.bounds()).maxCoeff(), 1e-12);
  }
}

TEST(ContactWrench, BadSettingsAreRejected) {
  ContactWrenchSettings s;
  s.mu = 0.0;
  EXPECT_THROW(ContactWrenchConstraints{s}, InputError);
  s = {};
  s.sides = 2;
  EXPECT_THROW(ContactWrenchConstraints{s}, InputError);
  s = {};
  s.cop_x_min_m = 0.2;
  EXPECT_THROW(ContactWrenchConstraints{s}, InputError);
}

TEST(ContactState, PhasesAndLandingAfterAFlight) {
  ContactState c;
  EXPECT_EQ(c.update(200.0, 200.0), ContactPhase::BothFeet);  // standing at the start
  EXPECT_TRUE(c.bothFeet());
  EXPECT_FALSE(c.landed());                               // standing is not landing
  EXPECT_EQ(c.update(3.5, 10.0), ContactPhase::OneFoot);  // 3.5 N is not above the threshold
  EXPECT_TRUE(c.oneFootOrMore());
  EXPECT_FALSE(c.landed());
  EXPECT_EQ(c.update(0.0, 0.0), ContactPhase::Flight);
  EXPECT_FALSE(c.landed());
  EXPECT_EQ(c.update(0.0, 20.0), ContactPhase::OneFoot);
  EXPECT_TRUE(c.landed());  // contact back after a flight
  EXPECT_EQ(c.update(50.0, 60.0), ContactPhase::BothFeet);
  EXPECT_TRUE(c.landed());
  EXPECT_EQ(c.update(1.0, 0.0), ContactPhase::Flight);  // bounced off
  EXPECT_FALSE(c.landed());
  ContactState air;
  EXPECT_EQ(air.update(0.0, 0.0), ContactPhase::Flight);  // starts in the air
  air.update(10.0, 10.0);
  EXPECT_TRUE(air.landed());
}

}  // namespace
