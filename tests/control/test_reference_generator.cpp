// Reference generator (controller-spec §5.1–§5.2): the minimum-jerk filter against its defining
// properties (90 % of a step at t = T, unit DC gain, velocity/acceleration outputs = derivatives of the
// position output), the pilot's steps, the fault slow-down, flying limits, the post-fault switch, the
// SO(3) smoother and waypoints.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/control/reference_generator.hpp"

using namespace jetsim;
using control::MinimumJerkFilter;
using control::PilotInput;
using control::ReferenceGenerator;

namespace {

constexpr double kTs = 0.01;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::VectorXd scalar(double x) {
  return Eigen::VectorXd::Constant(1, x);
}

struct Fixture {
  static constexpr int kJoints = 5, kJets = 4;
  ReferenceGenerator gen;
  control::FlightReferences out;
  Eigen::VectorXi status = Eigen::VectorXi::Zero(kJets);
  Eigen::VectorXd s0 = Eigen::VectorXd::LinSpaced(kJoints, -0.2, 0.3);
  explicit Fixture(const control::ReferenceGeneratorSettings& settings = {}) : gen(kJoints, kJets, settings) {
    out.s_d = Eigen::VectorXd::Zero(kJoints);
    gen.reset(Vec3(1.0, 2.0, 3.0), Mat3::Identity(), s0);
  }
  void run(int steps, const PilotInput& pilot, double& t) {
    for (int i = 0; i < steps; ++i, t += kTs) gen.step(t, pilot, status, out);
  }
};

}  // namespace

TEST(MinimumJerkFilter, StepReachesNinetyPercentAtTheSettlingTime) {
  // spec §5.2: 90.1 % at t = T for T = 1.5 s, Ts = 0.01 s
  MinimumJerkFilter f(1, 1.5, kTs);
  f.reset(scalar(0.0));
  double at_T = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    f.step(scalar(1.0));
    if (k == 150) at_T = f.position()[0];
  }
  EXPECT_NEAR(at_T, 0.901, 0.005);
  EXPECT_NEAR(f.position()[0], 1.0, 1e-9);  // unit DC gain
  EXPECT_NEAR(f.velocity()[0], 0.0, 1e-9);
  EXPECT_NEAR(f.acceleration()[0], 0.0, 1e-9);
}

TEST(MinimumJerkFilter, VelocityAndAccelerationAreDerivativesOfThePosition) {
  for (double T : {0.25, 1.5}) {
    MinimumJerkFilter f(1, T, kTs);
    f.reset(scalar(0.0));
    double p_prev = 0.0, v_prev = 0.0, a_prev = 0.0, v_max = 0.0, a_max = 0.0, dv = 0.0, da = 0.0;
    for (int k = 1; k <= static_cast<int>(4 * T / kTs); ++k) {
      f.step(scalar(1.0));
      const double p = f.position()[0], v = f.velocity()[0], a = f.acceleration()[0];
      // Tustin: the trapezoidal average of the derivative output over a step equals the increment
      if (k > 1) {
        dv = std::max(dv, std::abs((p - p_prev) / kTs - 0.5 * (v + v_prev)));
        da = std::max(da, std::abs((v - v_prev) / kTs - 0.5 * (a + a_prev)));
      }
      v_max = std::max(v_max, std::abs(v));
      a_max = std::max(a_max, std::abs(a));
      p_prev = p;
      v_prev = v;
      a_prev = a;
    }
    EXPECT_GT(v_max, 0.5 / T) << "T = " << T;
    EXPECT_LT(dv, 1e-9 * v_max + 1e-12) << "T = " << T;
    EXPECT_LT(da, 1e-9 * a_max + 1e-12) << "T = " << T;
  }
}

TEST(MinimumJerkFilter, ShortFilterDifferentiatesASmoothInput) {
  // The jerk filter of §5.2 has T = 0.005 s < Ts: its velocity output must still be the derivative of a
  // slow input (sin t → cos t), and the filter must stay stable.
  MinimumJerkFilter f(1, 0.005, kTs);
  f.reset(scalar(0.0));
  double worst = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const double t = k * kTs;
    f.step(scalar(std::sin(t)));
    if (k > 50) worst = std::max(worst, std::abs(f.velocity()[0] - std::cos(t)));
  }
  EXPECT_LT(worst, 0.02);
}

TEST(ReferenceGenerator, PilotStepsMoveTheRawReferences) {
  Fixture fx;
  double t = 0.0;
  fx.run(100, {0, 0, 1, 0, 0, 0}, t);  // up
  EXPECT_NEAR(fx.gen.raw().p_ref.z(), 3.0 + 100 * 0.0075, 1e-12);
  fx.run(200, {0, 0, 0, 0, 0, 1}, t);  // yaw +0.35°/step → 70°
  EXPECT_NEAR(fx.gen.raw().rpy_ref[2], 70.0 * kDeg, 1e-12);
  const Vec3 before = fx.gen.raw().p_ref;
  fx.run(10, {-1, 0, 0, 0, 0, 0}, t);  // forward = −x of the yaw frame
  const Vec3 d = fx.gen.raw().p_ref - before;
  EXPECT_NEAR(d.x(), -10 * 0.0075 * std::cos(70.0 * kDeg), 1e-12);
  EXPECT_NEAR(d.y(), -10 * 0.0075 * std::sin(70.0 * kDeg), 1e-12);
  EXPECT_NEAR(d.z(), 0.0, 1e-15);
  const Vec3 b2 = fx.gen.raw().p_ref;
  fx.run(10, {0, 1, 0, 0, 0, 0}, t);  // lateral +y of the yaw frame, 0.0025 m/step
  const Vec3 d2 = fx.gen.raw().p_ref - b2;
  EXPECT_NEAR(d2.x(), -10 * 0.0025 * std::sin(70.0 * kDeg), 1e-12);
  EXPECT_NEAR(d2.y(), 10 * 0.0025 * std::cos(70.0 * kDeg), 1e-12);
}

TEST(ReferenceGenerator, FlyingLimitsClampRollAndPitch) {
  Fixture fx;
  double t = 0.0;
  fx.run(100, {0, 0, 0, 1, 1, 0}, t);  // +15° roll, +35° pitch requested
  EXPECT_NEAR(fx.gen.raw().rpy_ref[0], 5.0 * kDeg, 1e-12);
  EXPECT_NEAR(fx.gen.raw().rpy_ref[1], 0.0, 1e-12);
  fx.run(200, {0, 0, 0, -1, -1, 0}, t);
  EXPECT_NEAR(fx.gen.raw().rpy_ref[0], -5.0 * kDeg, 1e-12);
  EXPECT_NEAR(fx.gen.raw().rpy_ref[1], -30.0 * kDeg, 1e-12);
}

TEST(ReferenceGenerator, FaultSlowsTranslationsForSevenAndAHalfSeconds) {
  Fixture fx;
  double t = 0.0;
  fx.status[2] = 1;
  const PilotInput up{0, 0, 1, 0, 0, 0};
  for (int k = 0; k < 900; ++k, t += kTs) {
    const double z = fx.gen.raw().p_ref.z();
    const double tau = fx.gen.faultTimer();
    fx.gen.step(t, up, fx.status, fx.out);
    const double expected = tau < 7.5 ? 0.0075 * std::exp(-0.75 * tau) : 0.0075;
    ASSERT_NEAR(fx.gen.raw().p_ref.z() - z, expected, 1e-15) << "step " << k;
  }
  EXPECT_NEAR(fx.gen.faultTimer(), 9.0, 1e-9);
}

TEST(ReferenceGenerator, PostFaultReferencesSwitchPostureAndRollPitchOfTheFaultyJet) {
  control::ReferenceGeneratorSettings settings;
  control::PostFaultReference r;
  r.jet = 1;
  r.s = Eigen::VectorXd::Constant(Fixture::kJoints, 0.4);
  r.roll_rad = 8.0 * kDeg;  // outside the ±5° flying limit: the optimizer's values override the clamp
  r.pitch_rad = -4.0 * kDeg;
  settings.post_fault.push_back(r);
  Fixture fx(settings);
  double t = 0.0;
  fx.run(10, {}, t);
  EXPECT_EQ(fx.gen.raw().post_fault_jet, -1);
  EXPECT_TRUE(fx.gen.raw().s_d.isApprox(fx.s0));
  fx.status[3] = 1;  // another jet, no references for it: unchanged
  fx.run(10, {}, t);
  EXPECT_EQ(fx.gen.raw().post_fault_jet, -1);
  EXPECT_TRUE(fx.gen.raw().s_d.isApprox(fx.s0));
  fx.status[1] = 2;
  fx.run(1, {}, t);
  EXPECT_EQ(fx.gen.raw().post_fault_jet, 1);
  EXPECT_TRUE(fx.gen.raw().s_d.isApprox(r.s));
  EXPECT_NEAR(fx.gen.raw().rpy_ref[0], r.roll_rad, 1e-15);
  EXPECT_NEAR(fx.gen.raw().rpy_ref[1], r.pitch_rad, 1e-15);
  // smoothed posture: 0.25 s minimum jerk → within 1e-6 after 2 s; attitude follows through the smoother
  fx.run(200, {}, t);
  EXPECT_LT((fx.out.s_d - r.s).cwiseAbs().maxCoeff(), 1e-6);
  fx.run(800, {}, t);
  const Vec3 rpy_d = rpyFromRotation(fx.out.R_d);
  EXPECT_NEAR(rpy_d[0], r.roll_rad, 1e-3 * kDeg);
  EXPECT_NEAR(rpy_d[1], r.pitch_rad, 1e-3 * kDeg);
}

TEST(ReferenceGenerator, RotationSmootherConvergesAtRateKRAndStaysOnSO3) {
  Fixture fx;
  double t = 0.0;
  fx.run(20, {0, 0, 0, 0, 0, 1}, t);  // 7° of yaw requested in 0.2 s
  const double target = 20 * 0.35 * kDeg;
  double err_1s = 0.0;
  for (int k = 0; k < 500; ++k, t += kTs) {
    fx.gen.step(t, {}, fx.status, fx.out);
    const Mat3& R = fx.out.R_d;
    // forward Euler leaves SO(3) at O(Ts²) per step; the (𝟙 − R Rᵀ) R term pulls it back
    ASSERT_LT((R * R.transpose() - Mat3::Identity()).norm(), 1e-4);
    if (k == 99) err_1s = target - rpyFromRotation(R)[2];
  }
  // first-order smoother with k_R = 1 from an error of ~7° (minus what it caught up during the ramp)
  EXPECT_GT(err_1s, 0.0);
  EXPECT_LT(err_1s, target * std::exp(-1.0) * 1.1);
  EXPECT_NEAR(rpyFromRotation(fx.out.R_d)[2], target, target * std::exp(-5.0) * 1.2);
  // ω_d is the (smoothed) body angular velocity of R_d: about +z, positive while yaw catches up
  EXPECT_GT(fx.out.omega_d.z(), 0.0);
  EXPECT_NEAR(fx.out.omega_d.z(), target - rpyFromRotation(fx.out.R_d)[2], 2e-3);
}

TEST(ReferenceGenerator, CoMReferenceIsSmoothedWithItsDerivatives) {
  Fixture fx;
  double t = 0.0;
  fx.gen.step(t, {}, fx.status, fx.out);
  t += kTs;
  Vec3 p_prev = fx.out.p_d, v_prev = fx.out.p_d_dot, a_prev = fx.out.p_d_ddot;
  double worst_v = 0.0, worst_j = 0.0, j_max = 0.0;
  for (int k = 0; k < 500; ++k, t += kTs) {
    fx.gen.step(t, k < 100 ? PilotInput{0, 0, 1, 0, 0, 0} : PilotInput{}, fx.status, fx.out);  // 0.75 m in 1 s
    worst_v =
        std::max(worst_v, std::abs((fx.out.p_d.z() - p_prev.z()) / kTs - 0.5 * (fx.out.p_d_dot.z() + v_prev.z())));
    // the jerk is the derivative of p̈_d through a filter much faster than the signal
    worst_j = std::max(worst_j, std::abs((fx.out.p_d_ddot.z() - a_prev.z()) / kTs - fx.out.p_d_dddot.z()));
    j_max = std::max(j_max, std::abs(fx.out.p_d_dddot.z()));
    p_prev = fx.out.p_d;
    v_prev = fx.out.p_d_dot;
    a_prev = fx.out.p_d_ddot;
  }
  EXPECT_LT(worst_v, 1e-9);
  EXPECT_GT(j_max, 0.1);
  EXPECT_LT(worst_j, 0.6 * j_max);
  EXPECT_NEAR(fx.out.p_d.z(), 3.75, 1e-3);  // 1.5 s settling: well settled 4 s after the ramp
}

TEST(ReferenceGenerator, WaypointsAreInterpolatedThenHeld) {
  Fixture fx;
  double t = 0.0;
  fx.run(10, {}, t);
  const Vec3 start = fx.gen.raw().p_ref;
  std::vector<control::Waypoint> w{{t + 1.0, Vec3(2.0, 2.0, 4.0), 0.5}, {t + 2.0, Vec3(2.0, 3.0, 4.0), 0.5}};
  fx.gen.setWaypoints(t, w);
  EXPECT_TRUE(fx.gen.waypointsActive());
  const double t0 = t;
  fx.run(50, {0, 0, 1, 0, 0, 1}, t);  // buttons are ignored for translation and yaw
  const double lambda = (t - kTs - t0) / 1.0;
  EXPECT_TRUE(fx.gen.raw().p_ref.isApprox(start + lambda * (Vec3(2.0, 2.0, 4.0) - start), 1e-12));
  EXPECT_NEAR(fx.gen.raw().rpy_ref[2], lambda * 0.5, 1e-12);
  fx.run(200, {}, t);
  EXPECT_FALSE(fx.gen.waypointsActive());
  EXPECT_TRUE(fx.gen.raw().p_ref.isApprox(Vec3(2.0, 3.0, 4.0)));
  EXPECT_NEAR(fx.gen.raw().rpy_ref[2], 0.5, 1e-15);
  // out of order or too many → InputError, nothing changed
  std::vector<control::Waypoint> bad{{t + 2.0, Vec3::Zero(), 0.0}, {t + 1.0, Vec3::Zero(), 0.0}};
  EXPECT_THROW(fx.gen.setWaypoints(t, bad), InputError);
  EXPECT_FALSE(fx.gen.waypointsActive());
  std::vector<control::Waypoint> many(ReferenceGenerator::capacity() + 1);
  for (std::size_t i = 0; i < many.size(); ++i) many[i].t_s = t + 1.0 + static_cast<double>(i);
  EXPECT_THROW(fx.gen.setWaypoints(t, many), InputError);
}

TEST(ReferenceGenerator, ManeuverNamesRoundTrip) {
  for (auto m :
       {control::Maneuver::Hover, control::Maneuver::Up, control::Maneuver::Down, control::Maneuver::Forward,
        control::Maneuver::Backward, control::Maneuver::Left, control::Maneuver::Right, control::Maneuver::YawLeft,
        control::Maneuver::YawRight, control::Maneuver::TakeOff, control::Maneuver::Land}) {
    control::Maneuver parsed = control::Maneuver::Hover;
    ASSERT_TRUE(control::parseManeuver(control::maneuverName(m), parsed));
    EXPECT_EQ(parsed, m);
  }
  control::Maneuver dummy;
  EXPECT_FALSE(control::parseManeuver("sideways", dummy));
  EXPECT_EQ(control::pilotInput(control::Maneuver::Forward).forward, -1);
  EXPECT_EQ(control::pilotInput(control::Maneuver::YawLeft).yaw, 1);
  EXPECT_FALSE(control::pilotInput(control::Maneuver::Hover).any());
  EXPECT_TRUE(control::pilotInput(control::Maneuver::Land).land);
  EXPECT_TRUE(control::pilotInput(control::Maneuver::TakeOff).takeoff);
}

// The feet-levelling weight of a landing fades in over a clearance window; after a failure the window is
// higher (the base flies tilted, the legs need the longer descent to level the soles).
TEST(ReferenceGenerator, FeetLevellingFadesInHigherAfterAFault) {
  const control::ReferenceGeneratorSettings defaults;
  auto level = [&](bool fault, double clearance) {
    Fixture fx;
    if (fault) fx.status[1] = 1;
    control::GroundInput ground;
    ground.clearance_m = clearance;
    PilotInput land;
    land.land = true;
    fx.gen.step(0.0, land, fx.status, ground, fx.out);
    return fx.gen.feetLevel();
  };
  const double mid = 0.5 * (defaults.feet_level_start_m + defaults.feet_level_full_m);
  const double mid_fault = 0.5 * (defaults.feet_level_start_after_fault_m + defaults.feet_level_full_after_fault_m);
  ASSERT_GT(mid_fault, defaults.feet_level_start_m);  // the windows do not overlap at the defaults
  EXPECT_NEAR(level(false, mid), 0.5, 1e-12);
  EXPECT_NEAR(level(true, mid_fault), 0.5, 1e-12);
  EXPECT_EQ(level(false, mid_fault), 0.0);
  EXPECT_EQ(level(true, mid), 1.0);
  EXPECT_EQ(level(true, defaults.feet_level_start_after_fault_m + 0.1), 0.0);
  control::ReferenceGeneratorSettings bad;
  bad.feet_level_full_after_fault_m = bad.feet_level_start_after_fault_m;
  EXPECT_THROW(ReferenceGenerator(5, 4, bad), InputError);
}

// Landing after a failure with a landing posture for the faulty jet: the raw posture and roll/pitch move
// linearly from their values at the landing's start to the landing posture over landing_posture_blend_s, the
// CoM reference holds its height until landing_posture_settle_s later and then descends; without a fault, for
// another jet, or once the landing is cancelled, nothing of it applies.
TEST(ReferenceGenerator, LandingPostureAfterAFaultComesBeforeTheDescent) {
  control::ReferenceGeneratorSettings settings;
  settings.landing_posture_blend_s = 2.0;
  settings.landing_posture_settle_s = 0.5;
  control::PostFaultReference r;
  r.jet = 2;
  r.s = Eigen::VectorXd::Constant(Fixture::kJoints, 0.5);
  r.roll_rad = 3.0 * kDeg;
  r.pitch_rad = -20.0 * kDeg;
  settings.landing_after_fault.push_back(r);
  control::GroundInput air;
  air.clearance_m = 1.5;
  PilotInput land;
  land.land = true;
  auto step = [&](Fixture& fx, double& t, const PilotInput& pilot) {
    fx.gen.step(t, pilot, fx.status, air, fx.out);
    t += kTs;
  };
  {  // healthy: the landing descends at once and keeps the initial posture
    Fixture fx(settings);
    double t = 0.0;
    step(fx, t, land);
    for (int i = 0; i < 50; ++i) step(fx, t, {});
    EXPECT_EQ(fx.gen.raw().landing_posture_jet, -1);
    EXPECT_TRUE(fx.gen.raw().s_d.isApprox(fx.s0));
    EXPECT_LT(fx.gen.raw().p_ref.z(), 3.0 - 0.1);
  }
  {  // another jet faulty: the same
    Fixture fx(settings);
    fx.status[0] = 1;
    double t = 0.0;
    step(fx, t, land);
    EXPECT_EQ(fx.gen.raw().landing_posture_jet, -1);
    EXPECT_LT(fx.gen.raw().p_ref.z(), 3.0);
  }
  Fixture fx(settings);
  fx.status[2] = 1;
  double t = 0.0;
  for (int i = 0; i < 20; ++i) step(fx, t, {});  // flying with the fault: no landing, no landing posture
  EXPECT_EQ(fx.gen.raw().landing_posture_jet, -1);
  EXPECT_TRUE(fx.gen.raw().s_d.isApprox(fx.s0));
  const double z0 = fx.gen.raw().p_ref.z();
  const double t0 = t;
  step(fx, t, land);
  EXPECT_EQ(fx.gen.raw().landing_posture_jet, 2);
  for (int i = 0; i < 99; ++i) step(fx, t, {});  // 1 s of the 2 s blend: half way
  const double beta = (t - kTs - t0) / settings.landing_posture_blend_s;
  ASSERT_NEAR(beta, 0.495, 1e-9);
  EXPECT_LT((fx.gen.raw().s_d - (fx.s0 + beta * (r.s - fx.s0))).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(fx.gen.raw().rpy_ref[1], beta * r.pitch_rad, 1e-12);
  EXPECT_NEAR(fx.gen.raw().rpy_ref[0], beta * r.roll_rad, 1e-12);
  EXPECT_DOUBLE_EQ(fx.gen.raw().p_ref.z(), z0);  // no descent yet
  while (t < t0 + settings.landing_posture_blend_s + settings.landing_posture_settle_s - 2 * kTs) step(fx, t, {});
  EXPECT_TRUE(fx.gen.raw().s_d.isApprox(r.s));
  EXPECT_NEAR(fx.gen.raw().rpy_ref[1], r.pitch_rad, 1e-12);
  EXPECT_DOUBLE_EQ(fx.gen.raw().p_ref.z(), z0);  // the posture settles
  for (int i = 0; i < 10; ++i) step(fx, t, {});
  EXPECT_LT(fx.gen.raw().p_ref.z(), z0 - 0.01);  // then the descent (0.4 m/s at 1.5 m clearance)
  EXPECT_TRUE(fx.gen.raw().s_d.isApprox(r.s));
  PilotInput up;  // a translation cancels the landing: back to the posture and attitude without it
  up.up = 1;
  step(fx, t, up);
  EXPECT_EQ(fx.gen.raw().landing_posture_jet, -1);
  EXPECT_TRUE(fx.gen.raw().s_d.isApprox(fx.s0));
  EXPECT_EQ(fx.gen.raw().rpy_ref[0], 0.0);
  EXPECT_EQ(fx.gen.raw().rpy_ref[1], 0.0);

  // a second jet with its own landing posture fails mid-blend: the blend turns to it from where it is (no jump)
  control::ReferenceGeneratorSettings two = settings;
  control::PostFaultReference r0 = r;
  r0.jet = 0;
  r0.s = Eigen::VectorXd::Constant(Fixture::kJoints, -0.5);
  r0.pitch_rad = -10.0 * kDeg;
  two.landing_after_fault.push_back(r0);
  Fixture fx2(two);
  fx2.status[2] = 1;
  t = 0.0;
  step(fx2, t, land);
  for (int i = 0; i < 99; ++i) step(fx2, t, {});
  const Eigen::VectorXd s_mid = fx2.gen.raw().s_d;
  const double pitch_mid = fx2.gen.raw().rpy_ref[1];
  fx2.status[0] = 1;  // jet 0 has the lower index: its posture is chosen
  const double t_switch = t;
  step(fx2, t, {});
  EXPECT_EQ(fx2.gen.raw().landing_posture_jet, 0);
  EXPECT_LT((fx2.gen.raw().s_d - s_mid).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(fx2.gen.raw().rpy_ref[1], pitch_mid, 1e-12);
  while (t < t_switch + settings.landing_posture_blend_s) step(fx2, t, {});
  EXPECT_TRUE(fx2.gen.raw().s_d.isApprox(r0.s));
  EXPECT_NEAR(fx2.gen.raw().rpy_ref[1], r0.pitch_rad, 1e-12);
  EXPECT_GT(fx2.gen.raw().p_ref.z(), 3.0 - 1e-12);  // the new blend and its settling come first again
  control::ReferenceGeneratorSettings bad = settings;
  bad.landing_after_fault[0].s = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(ReferenceGenerator(Fixture::kJoints, Fixture::kJets, bad), InputError);
  bad = settings;
  bad.landing_posture_blend_s = -1.0;
  EXPECT_THROW(ReferenceGenerator(Fixture::kJoints, Fixture::kJets, bad), InputError);
}

// The landing posture's blend advances at g / landing_posture_blend_s with g = clamp(h / headroom_N, blend_s /
// blend_max_s, 1), h the healthy jets' smallest thrust headroom: with saturated jets it takes blend_max_s, with
// headroom blend_s, in between in proportion; the descent waits for the blend's end and the settling after it.
TEST(ReferenceGenerator, LandingPostureBlendWaitsForThrustHeadroom) {
  control::ReferenceGeneratorSettings settings;
  settings.landing_posture_blend_s = 2.0;
  settings.landing_posture_blend_max_s = 4.0;
  settings.landing_posture_blend_headroom_N = 10.0;
  settings.landing_posture_settle_s = 0.5;
  control::PostFaultReference r;
  r.jet = 2;
  r.s = Eigen::VectorXd::Constant(Fixture::kJoints, 0.5);
  r.pitch_rad = -20.0 * kDeg;
  settings.landing_after_fault.push_back(r);
  PilotInput land;
  land.land = true;
  // β after 1 s of blending with headroom h (N), and the time from the land button to the first descent step
  // h_after: the headroom from 1 s on (NaN: h throughout)
  auto run = [&](double h, double h_after = std::numeric_limits<double>::quiet_NaN()) {
    Fixture fx(settings);
    fx.status[2] = 1;
    control::GroundInput air;
    air.clearance_m = 1.5;
    air.thrust_headroom_N = h;
    double t = 0.0;
    fx.gen.step(t, land, fx.status, air, fx.out);
    const double z0 = fx.gen.raw().p_ref.z();
    double beta_1s = -1.0;
    for (int i = 1; i < 1000; ++i) {
      t += kTs;
      if (i == 101 && !std::isnan(h_after)) air.thrust_headroom_N = h_after;
      fx.gen.step(t, {}, fx.status, air, fx.out);
      if (i == 100) beta_1s = (fx.gen.raw().s_d[0] - fx.s0[0]) / (r.s[0] - fx.s0[0]);  // s_d = s0 + β (s − s0)
      if (fx.gen.raw().p_ref.z() < z0) return std::make_pair(beta_1s, t);
    }
    return std::make_pair(beta_1s, -1.0);
  };
  const auto [beta_free, descent_free] = run(std::numeric_limits<double>::infinity());
  const auto [beta_half, descent_half] = run(7.5);  // g = 0.75
  const auto [beta_sat, descent_sat] = run(0.0);    // g = g_min = 0.5
  const auto [beta_neg, descent_neg] = run(-3.0);   // a jet above its bound: g_min too
  const auto [beta_nan, descent_nan] = run(std::numeric_limits<double>::quiet_NaN());  // a missing reading: g_min
  const auto [beta_freed, descent_freed] = run(0.0, 20.0);  // saturated for 1 s, then free: 0.25 + 0.75 at full rate
  EXPECT_NEAR(beta_free, 0.5, 1e-9);
  EXPECT_NEAR(beta_half, 0.375, 1e-9);
  EXPECT_NEAR(beta_sat, 0.25, 1e-9);
  EXPECT_NEAR(beta_neg, 0.25, 1e-9);
  EXPECT_NEAR(beta_nan, 0.25, 1e-9);
  EXPECT_NEAR(beta_freed, 0.25, 1e-9);
  EXPECT_NEAR(descent_free, 2.0 + 0.5, 2.5 * kTs);
  EXPECT_NEAR(descent_half, 2.0 / 0.75 + 0.5, 2.5 * kTs);
  EXPECT_NEAR(descent_sat, 4.0 + 0.5, 2.5 * kTs);
  EXPECT_NEAR(descent_neg, 4.0 + 0.5, 2.5 * kTs);
  EXPECT_NEAR(descent_nan, 4.0 + 0.5, 2.5 * kTs);
  EXPECT_NEAR(descent_freed, 1.0 + 0.75 * 2.0 + 0.5, 2.5 * kTs);
  settings.landing_posture_blend_headroom_N = 0.0;  // off: the blend takes blend_s whatever the headroom
  EXPECT_NEAR(run(0.0).first, 0.5, 1e-9);
  EXPECT_NEAR(run(0.0).second, 2.0 + 0.5, 2.5 * kTs);
  settings.landing_posture_blend_headroom_N = 10.0;
  {  // cancelled half way and landed again: the new blend starts from 0, from the references of that step
    Fixture fx(settings);
    fx.status[2] = 1;
    control::GroundInput air;
    air.clearance_m = 1.5;
    double t = 0.0;
    fx.gen.step(t, land, fx.status, air, fx.out);
    for (int i = 0; i < 100; ++i) fx.gen.step(t += kTs, {}, fx.status, air, fx.out);
    PilotInput up;
    up.up = 1;
    fx.gen.step(t += kTs, up, fx.status, air, fx.out);
    EXPECT_EQ(fx.gen.raw().landing_posture_jet, -1);
    const Eigen::VectorXd from = fx.gen.raw().s_d;
    fx.gen.step(t += kTs, land, fx.status, air, fx.out);
    EXPECT_EQ(fx.gen.raw().landing_posture_jet, 2);
    EXPECT_LT((fx.gen.raw().s_d - from).cwiseAbs().maxCoeff(), 1e-12);  // β = 0
    for (int i = 0; i < 100; ++i) fx.gen.step(t += kTs, {}, fx.status, air, fx.out);
    EXPECT_LT((fx.gen.raw().s_d - (from + 0.5 * (r.s - from))).cwiseAbs().maxCoeff(), 1e-9);  // β = 0.5 after 1 s
  }
  control::ReferenceGeneratorSettings bad = settings;
  bad.landing_posture_blend_max_s = 1.5;
  try {
    ReferenceGenerator(Fixture::kJoints, Fixture::kJets, bad);
    ADD_FAILURE() << "blend_max_s < blend_s accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("landing_posture_blend_max_s"), std::string::npos) << e.what();
  }
  bad = settings;
  bad.landing_posture_blend_max_s = std::numeric_limits<double>::infinity();  // g_min = 0 could stop the blend
  EXPECT_THROW(ReferenceGenerator(Fixture::kJoints, Fixture::kJets, bad), InputError);
  bad = settings;
  bad.landing_posture_blend_headroom_N = -1.0;
  EXPECT_THROW(ReferenceGenerator(Fixture::kJoints, Fixture::kJets, bad), InputError);
}

TEST(ReferenceGenerator, BadSettingsAndReferencesAreRejected) {
  control::ReferenceGeneratorSettings s;
  s.com_settling_s = 0.0;
  EXPECT_THROW(ReferenceGenerator(5, 4, s), InputError);
  control::ReferenceGeneratorSettings r;
  r.post_fault.push_back({7, Eigen::VectorXd::Zero(5), 0.0, 0.0, "file.json"});
  EXPECT_THROW(ReferenceGenerator(5, 4, r), InputError);
  r.post_fault[0].jet = 1;
  r.post_fault[0].s = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(ReferenceGenerator(5, 4, r), InputError);
}

TEST(ReferenceGenerator, StepDoesNotAllocate) {
  control::ReferenceGeneratorSettings settings;
  settings.landing_after_fault.push_back({1, Eigen::VectorXd::Constant(Fixture::kJoints, 0.3), 0.1, -0.2, "x"});
  Fixture fx(settings);
  double t = 0.0;
  fx.run(5, {0, 0, 1, 0, 0, 1}, t);
  fx.status[1] = 1;
  const long before = test::heapAllocations();
  fx.run(300, {-1, 1, 1, 1, -1, 1}, t);
  PilotInput land;
  land.land = true;
  fx.run(600, land, t);  // landing with the landing posture: blend, settle, descent
  EXPECT_EQ(fx.gen.raw().landing_posture_jet, 1);
  EXPECT_EQ(test::heapAllocations() - before, 0);
}
