// Acceptance of the reference generator (issue 5, controller-spec §6): for no failure and each single jet
// failure, on the default robot and on the real iRonCub URDF, Ipopt succeeds and the solution balances,
// is collision free, respects every bound, improves the manipulability and leaves the failed jet at 0.
// Every case is solved once per binary (shared cache).
#include <gtest/gtest.h>

#include <map>

#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "optim_test_support.hpp"

using namespace jetsim;

namespace {

struct Solved {
  std::unique_ptr<optim::ReferenceProblem> problem;
  optim::ReferenceSolution solution;
};

const Solved& solved(const optim::ReferenceInputs& in, std::optional<int> failed) {
  static std::map<std::pair<const optim::ReferenceInputs*, int>, Solved> cache;
  const auto key = std::make_pair(&in, failed ? *failed : -1);
  auto it = cache.find(key);
  if (it == cache.end()) {
    Solved s;
    s.problem = test::makeProblem(in, failed);
    s.solution = optim::solveReference(*s.problem);
    it = cache.emplace(key, std::move(s)).first;
  }
  return it->second;
}

void checkAcceptance(const optim::ReferenceInputs& in) {
  for (const auto failed : test::failureCases(in.model)) {
    const std::string name = test::caseName(in.model, failed);
    const Solved& s = solved(in, failed);
    optim::ReferenceProblem& p = *s.problem;
    const optim::ReferenceSolution& sol = s.solution;
    const Eigen::VectorXd& x = sol.x;
    EXPECT_TRUE(sol.success) << name << ": " << sol.status;
    EXPECT_GT(sol.iterations, 0) << name;
    // Balance: ‖L̇‖² ≤ ε, and the constraint is really the binding one (far from it at x₀).
    const double eps = p.settings().epsilon;
    EXPECT_LE(sol.L_dot.squaredNorm(), eps * (1.0 + 1e-9)) << name;
    EXPECT_GT(p.momentumRate(p.x0()).squaredNorm(), 100.0 * eps) << name;
    // Collisions: every self pair and cone line clear.
    EXPECT_GE(sol.self_collision_min_m, -1e-6) << name;
    EXPECT_GE(sol.exhaust_cone_min_m, -1e-6) << name;
    Eigen::VectorXd g;
    p.constraints(x, g);
    EXPECT_GE(g.tail(g.size() - 1).minCoeff(), -1e-9) << name;
    // Bounds.
    for (int i = 0; i < p.nx(); ++i) {
      EXPECT_GE(x[i], p.lower()[i]) << name << " variable " << i;
      EXPECT_LE(x[i], p.upper()[i]) << name << " variable " << i;
    }
    // Manipulability improves; the failed jet is off; the others carry the weight.
    EXPECT_GT(sol.manipulability_final, sol.manipulability_initial) << name;
    const Eigen::VectorXd T = x.tail(in.model.jets.size());
    if (failed) {
      EXPECT_EQ(T[*failed], 0.0) << name;
    }
    EXPECT_GT(T.sum(), in.model.totalMass() * 9.81 * 0.99) << name;
    // The regularisation pins the directions the rest of the problem does not see: base position and yaw.
    // (to Ipopt's tolerance: the pinning curvature is small by design)
    EXPECT_LT((x.head<3>() - p.x0().head<3>()).norm(), 1e-5) << name;
    EXPECT_NEAR(x[optim::ReferenceProblem::kRpy + 2], p.x0()[optim::ReferenceProblem::kRpy + 2], 1e-4) << name;
  }
}

}  // namespace

TEST(ReferenceSolutions, ConstraintCountsFollowTheSpec) {
  // Spec §6.3: 591 self-collision constraints; 13 lower-body spheres × 8 lines per healthy jet.
  const auto& in = test::defaultInputs();
  for (const auto failed : test::failureCases(in.model)) {
    auto p = test::makeProblem(in, failed);
    EXPECT_EQ(p->selfCollisionCount(), 591);
    EXPECT_EQ(p->coneCount(), 13 * 8 * (failed ? 3 : 4));
    EXPECT_EQ(p->ng(), 1 + p->selfCollisionCount() + p->coneCount());
  }
}

TEST(ReferenceSolutions, InitialGuessMatchesTheSpecVerificationValues) {
  // Spec §6.4 / §6.7 [DERIVED]: base in the l_sole frame, det(C Cᵀ) and L̇ at x₀.
  const auto& in = test::defaultInputs();
  auto p1 = test::makeProblem(in, 1);  // right-arm jet
  const Eigen::VectorXd& x0 = p1->x0();
  EXPECT_NEAR(x0[0], 0.0177, 1e-3);
  EXPECT_NEAR(x0[1], -0.0702, 1e-3);
  EXPECT_NEAR(x0[2], 0.6184, 1e-3);
  EXPECT_NEAR(x0[3], 0.0, 1e-3);
  EXPECT_NEAR(x0[4], -5.0 * M_PI / 180.0, 1e-3);
  EXPECT_NEAR(std::abs(x0[5]), M_PI, 1e-6);
  EXPECT_NEAR(p1->manipulability(x0) / 3.99e20, 1.0, 0.01);
  Vec6 L1;
  L1 << 31.88, -25.72, -120.63, 20.95, 18.01, 3.82;
  // The spec's L̇ is in its l_sole world with yaw π; compare magnitudes of force and moment.
  EXPECT_NEAR(p1->momentumRate(x0).head<3>().norm(), L1.head<3>().norm(), 0.05);
  EXPECT_NEAR(p1->momentumRate(x0).tail<3>().norm(), L1.tail<3>().norm(), 0.05);
  auto p2 = test::makeProblem(in, 2);  // left-back jet
  EXPECT_NEAR(p2->manipulability(p2->x0()) / 8.05e20, 1.0, 0.01);
  auto p0 = test::makeProblem(in, std::nullopt);
  EXPECT_NEAR(p0->manipulability(p0->x0()) / 4.74e21, 1.0, 0.01);
  // x₀ is collision free (spec §6.7: 0 violated constraints).
  for (auto* p : {p0.get(), p1.get(), p2.get()}) {
    Eigen::VectorXd g;
    p->constraints(p->x0(), g);
    EXPECT_GT(g.tail(g.size() - 1).minCoeff(), 0.0);
  }
}

TEST(ReferenceSolutions, JointBoundsFollowTheSpecTable) {
  const auto& m = test::defaultInputs().model;
  constexpr double d = M_PI / 180.0;
  const auto [lo1, hi1] = optim::referenceJointBounds(m, 1);  // right-arm jet
  const auto [lo2, hi2] = optim::referenceJointBounds(m, 2);  // left-back jet
  auto j = [&](const char* name) { return *m.jointIndex(name); };
  EXPECT_NEAR(lo1[j("torso_pitch")], -6 * d, 1e-12);
  EXPECT_NEAR(hi1[j("torso_pitch")], 21 * d, 1e-12);
  EXPECT_NEAR(lo1[j("r_shoulder_pitch")], -18 * d, 1e-12);
  EXPECT_NEAR(hi1[j("r_shoulder_yaw")], 16 * d, 1e-12);
  EXPECT_NEAR(hi1[j("l_shoulder_roll")], 80 * d, 1e-12);
  EXPECT_NEAR(lo1[j("l_elbow")], 17 * d, 1e-12);
  EXPECT_NEAR(hi1[j("r_elbow")], 52.5 * d, 1e-12);
  EXPECT_NEAR(lo1[j("l_knee")], -30 * d, 1e-12);
  EXPECT_NEAR(hi1[j("r_hip_roll")], 27 * d, 1e-12);
  EXPECT_NEAR(hi2[j("r_shoulder_roll")], 80 * d, 1e-12);
  EXPECT_NEAR(lo2[j("l_hip_pitch")], -7 * d, 1e-12);
  EXPECT_NEAR(hi2[j("l_ankle_roll")], 4 * d, 1e-12);
  // Mirror case: the left-arm jet restricts the left arm.
  const auto [lo0, hi0] = optim::referenceJointBounds(m, 0);
  EXPECT_NEAR(lo0[j("l_shoulder_pitch")], -18 * d, 1e-12);
  EXPECT_NEAR(lo0[j("r_shoulder_pitch")], -45 * d, 1e-12);
}

TEST(ReferenceSolutions, ThrustMarginBoundsTheHealthyJets) {
  // Deviation from spec §6.4: healthy jets T ≤ (1 − margin) T_max (default 0.1); margin 0 is the spec's bound.
  const auto& in = test::defaultInputs();
  optim::ReferenceSettings spec;
  spec.thrust_margin = 0.0;
  for (const auto failed : test::failureCases(in.model)) {
    auto p = test::makeProblem(in, failed);
    auto q = test::makeProblem(in, failed, spec);
    for (int k = 0; k < static_cast<int>(in.model.jets.size()); ++k) {
      const double T_max = in.model.jets[k].max_thrust_N;
      const bool off = failed && *failed == k;
      EXPECT_DOUBLE_EQ(p->upper()[p->thrustOffset() + k], off ? 0.0 : 0.9 * T_max);
      EXPECT_DOUBLE_EQ(q->upper()[q->thrustOffset() + k], off ? 0.0 : T_max);
    }
  }
  optim::ReferenceSettings bad;
  bad.thrust_margin = 1.0;
  EXPECT_THROW(bad.validate("test"), InputError);
}

TEST(ReferenceSolutions, DefaultRobotEveryFailureCase) {
  checkAcceptance(test::defaultInputs());
}

TEST(ReferenceSolutions, RealUrdfEveryFailureCase) {
  const optim::ReferenceInputs* in = test::realInputs();
  if (!in) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1/model.urdf is absent";
  checkAcceptance(*in);
}

TEST(ReferenceSolutions, DerivativesAtTheSolution) {
  // Ipopt's derivative checker on the lifted NLP at a solved point (where ‖L̇‖ is small, so its forward
  // differences are accurate enough for a 1e-5 relative tolerance).
  const auto& in = test::defaultInputs();
  const Solved& s = solved(in, 2);
  EXPECT_EQ(optim::ipoptDerivativeCheckErrors(*s.problem, s.solution.x, 1e-5), 0);
}

// Landing posture (`refgen --landing`) of the healthy robot and after the loss of either arm jet: Ipopt
// succeeds, the soles end level and at one height, the CoM inside its box over the soles' centre, the robot
// still balances and is collision free, the failed jet is off. The torso and arms get the §6.4 table's whole
// range (torso pitch from −20°, not −6°). (With a back jet lost Ipopt does not find a landing posture with the
// 10 % thrust margin over the soles' mid-point: docs/decisions/016-one-sole-landing-posture.md.)
TEST(ReferenceSolutions, LandingPosturesOfTheHealthyRobotAndAfterAnArmJetLoss) {
  const auto& in = test::defaultInputs();
  optim::ReferenceSettings settings;
  settings.landing = true;
  for (const std::optional<int> failed : {std::optional<int>(), std::optional<int>(0), std::optional<int>(1)}) {
    const std::string name = test::caseName(in.model, failed);
    auto p = test::makeProblem(in, failed, settings);
    const int torso_pitch = optim::ReferenceProblem::kJoints + *in.model.jointIndex("torso_pitch");
    EXPECT_NEAR(p->lower()[torso_pitch], -20.0 * M_PI / 180.0, 1e-12) << name;
    EXPECT_NEAR(optim::referenceJointBounds(in.model, failed).first[torso_pitch - optim::ReferenceProblem::kJoints],
                -6.0 * M_PI / 180.0, 1e-12)
        << name;  // the hover references keep the spec's ×0.3
    const optim::ReferenceSolution sol = optim::solveReference(*p);
    ASSERT_TRUE(sol.success) << name << ": " << sol.status;
    const optim::ReferenceProblem::LandingGeometry geo = p->landingGeometry(sol.x);
    const double tilt_max = std::asin(std::sqrt(2.0) * std::sin(settings.landing_sole_tilt_rad)) + 1e-6;
    EXPECT_LE(geo.sole_tilt_rad[0], tilt_max) << name;
    EXPECT_LE(geo.sole_tilt_rad[1], tilt_max) << name;
    EXPECT_LE(std::abs(geo.height_difference_m), 1e-3 + 1e-7) << name;
    EXPECT_LE(geo.com_offset_m.cwiseAbs().maxCoeff(), settings.landing_com_box_m + 1e-7) << name;
    EXPECT_LE(sol.L_dot.squaredNorm(), settings.epsilon * (1.0 + 1e-6)) << name;
    EXPECT_GE(sol.self_collision_min_m, -1e-7) << name;
    EXPECT_GE(sol.exhaust_cone_min_m, -1e-7) << name;
    for (int i = 0; i < p->nx(); ++i) {
      EXPECT_GE(sol.x[i], p->lower()[i]) << name << " variable " << i;
      EXPECT_LE(sol.x[i], p->upper()[i]) << name << " variable " << i;
    }
    if (failed) {
      EXPECT_EQ(sol.x[p->thrustOffset() + *failed], 0.0) << name;
    }
  }
}

// After a back-jet loss the landing posture puts the CoM near the sole on the lost jet's side, 0.3 of the way to
// the other sole (`--landing-com-over-sole` with `--landing-com-sole-weight 0.7`, roll and pitch within 20° of
// the initial guess, `--thrust-margin 0.04`): it solves, with the soles level and at one height, the CoM within its box
// of that point (checked here from the model's frames, not the problem's own rows) and between the soles of a wide
// stance, balanced, collision free and the failed jet off.
TEST(ReferenceSolutions, OneSoleLandingPosturesAfterABackJetLoss) {
  const auto& in = test::defaultInputs();
  for (const int failed : {2, 3}) {
    optim::ReferenceSettings settings;
    settings.landing = true;
    settings.tilt_range_rad = 20.0 * M_PI / 180.0;
    settings.thrust_margin = 0.04;
    const int sole = failed == 2 ? 0 : 1;  // chest_l → l_sole, chest_r → r_sole
    const double w = 0.7;                  // as the CLI sets them: (w, 1 − w) (Ipopt's path depends on the last bit)
    settings.landing_com_sole_weights = sole == 0 ? Eigen::Vector2d(w, 1.0 - w) : Eigen::Vector2d(1.0 - w, w);
    const std::string name = test::caseName(in.model, failed);
    auto p = test::makeProblem(in, failed, settings);
    const optim::ReferenceSolution sol = optim::solveReference(*p);
    ASSERT_TRUE(sol.success) << name << ": " << sol.status;
    dynamics::FloatingBaseDynamics dyn(in.model);
    dyn.setConfiguration(p->configuration(sol.x));
    const SE3 X_L = dyn.framePose(*in.model.frameIndex(settings.landing_soles[0]));
    const SE3 X_R = dyn.framePose(*in.model.frameIndex(settings.landing_soles[1]));
    const Vec3 c_near = (sole == 0 ? X_L : X_R).act(settings.landing_sole_centre_S);
    const Vec3 c_far = (sole == 0 ? X_R : X_L).act(settings.landing_sole_centre_S);
    const Vec3 c = w * c_near + (1.0 - w) * c_far;  // from the model's frames, not from the problem's rows
    const Vec3 e = dyn.com() - c;
    EXPECT_LE(std::max(std::abs(e.x()), std::abs(e.y())), settings.landing_com_box_m + 1e-7) << name;
    // a wide stance (the other sole off to the side) with the CoM between the soles, nearer the lost jet's side
    const Eigen::Vector2d axis = (c_far - c_near).head<2>();
    EXPECT_GT(axis.norm(), 0.2) << name;
    const double t = (dyn.com() - c_near).head<2>().dot(axis) / axis.squaredNorm();
    EXPECT_GT(t, 0.15) << name;
    EXPECT_LT(t, 0.45) << name;
    EXPECT_LE(std::abs(X_L.p.z() - X_R.p.z()), 1e-3 + 1e-7) << name;
    EXPECT_GE(X_L.R(2, 2), std::cos(1.0 * M_PI / 180.0)) << name;
    EXPECT_GE(X_R.R(2, 2), std::cos(1.0 * M_PI / 180.0)) << name;
    EXPECT_LE(sol.L_dot.squaredNorm(), settings.epsilon * (1.0 + 1e-6)) << name;
    EXPECT_GE(sol.self_collision_min_m, -1e-7) << name;
    EXPECT_GE(sol.exhaust_cone_min_m, -1e-7) << name;
    EXPECT_EQ(sol.x[p->thrustOffset() + failed], 0.0) << name;
  }
}
