// The contact phase of the flight controller (spec §4.11, contact_phase.cpp): the task columns of the ground
// against finite differences of the momentum rate, the take-off and settling ramps, held legs, the contact
// rows on the planned wrench, and no allocation per step.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "allocation_counter.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/control/flight_controller.hpp"
#include "jetsim/control/input_bounds.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "test_support.hpp"

using namespace jetsim;
using control::ContactCommand;
using control::FlightController;

namespace {

struct Standing {
  const model::RobotModel& m = test::defaultRobot();
  signals::SensorReadings r{m.dofs(), static_cast<int>(m.jets.size())};
  control::FlightReferences ref;
  Eigen::VectorXi status = Eigen::VectorXi::Zero(static_cast<int>(m.jets.size()));
  signals::ActuatorCommand out{m.dofs(), static_cast<int>(m.jets.size())};
  control::FlightDiagnostics diag;
  double weight = 0.0;

  Standing() {
    r.s = test::initialPosture(m);
    r.p_WB = Vec3(0.0, 0.0, 0.6);
    dynamics::FloatingBaseDynamics dyn(m);
    Configuration q = Configuration::zero(m.dofs());
    q.p_WB = r.p_WB;
    q.s = r.s;
    dyn.setConfiguration(q);
    weight = dyn.totalMass() * 9.81;
    for (Vec6& w : r.wrench_feet_W) {
      w.setZero();
      w[2] = 0.5 * weight;
    }
    ref.p_d = dyn.com();
    ref.s_d = r.s;
  }
  /// Joints moved by uniform noise in ±spread (seeded), base turned to rpy.
  void perturb(unsigned seed, double spread, const Vec3& rpy) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-spread, spread);
    for (int j = 0; j < m.dofs(); ++j) r.s[j] += u(rng);
    r.R_WB = rotationFromRpy(rpy);
  }
};

/// World angular momentum rate about the CoM from jets and feet at configuration q: Σ r_k × a_k T_k +
/// Σ_F ((p_F − p_G) × f_F + τ_F).
Vec3 angularRate(const model::RobotModel& m, const Configuration& q, const Eigen::VectorXd& T,
                 const Eigen::Matrix<double, 12, 1>& f) {
  dynamics::FloatingBaseDynamics dyn(m);
  dyn.update(q, T);
  Vec3 rate = dyn.jetMap().bottomRows<3>() * T;
  const char* soles[2] = {"l_sole", "r_sole"};
  for (int i = 0; i < 2; ++i) {
    const Vec3 p = dyn.framePose(*m.frameIndex(soles[i])).p;
    rate += (p - dyn.com()).cross(f.segment<3>(6 * i)) + f.segment<3>(6 * i + 3);
  }
  return rate;
}

Configuration measuredConfiguration(const signals::SensorReadings& r) {
  Configuration q = Configuration::zero(static_cast<int>(r.s.size()));
  q.p_WB = r.p_WB;
  q.R_WB = r.R_WB;
  q.s = r.s;
  return q;
}

/// Central differences (step 1e-6) of value(q) along each joint against column(j): {worst error, largest
/// derivative}.
template <class Value, class Column>
std::pair<double, double> jointColumnsAgainstCentralDifferences(const Configuration& q, Value value, Column column) {
  const double h = 1e-6;
  double worst = 0.0, scale = 0.0;
  for (int j = 0; j < q.s.size(); ++j) {
    Configuration qp = q, qm = q;
    qp.s[j] += h;
    qm.s[j] -= h;
    const auto fd = ((value(qp) - value(qm)) / (2.0 * h)).eval();
    worst = std::max(worst, (column(j) - fd).norm());
    scale = std::max(scale, fd.norm());
  }
  return {worst, scale};
}

}  // namespace

// Angular rows of the contact task, ṡ columns: R_B · row = (Λ + Λ_c)_s, the derivative of the momentum rate
// A T + A_c f along each joint at fixed T and f. ḟ columns: identity (linear) and [S(r_F), 𝟙] (angular).
TEST(ContactPhase, TaskColumnsMatchFiniteDifferencesOfTheMomentumRate) {
  Standing st;
  st.perturb(7, 0.2, Vec3(0.05, -0.1, 0.3));
  for (int k = 0; k < st.r.nJets(); ++k) st.r.thrust_N[k] = 20.0 + 10.0 * k;
  st.r.wrench_feet_W[0] << 3.0, -2.0, 150.0, 1.0, -2.0, 0.5;
  st.r.wrench_feet_W[1] << -1.0, 4.0, 180.0, -1.5, 2.5, -0.3;
  control::FlightControllerSettings settings;
  settings.contact.contact_wrench_projection =
      false;  // Λ_c at exactly these wrenches (the sole tilt puts them off the rows)
  FlightController c(st.m, settings);
  ContactCommand contact;
  contact.both_feet = true;
  c.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag);
  ASSERT_TRUE(st.diag.contact_qp);

  const Configuration q = measuredConfiguration(st.r);
  Eigen::Matrix<double, 12, 1> f;
  f << st.r.wrench_feet_W[0], st.r.wrench_feet_W[1];
  const Eigen::MatrixXd& B = c.contactTaskMatrix();
  const int K = st.r.nJets(), off_s = K + 12;
  const auto [worst, scale] = jointColumnsAgainstCentralDifferences(
      q, [&](const Configuration& x) { return angularRate(st.m, x, st.r.thrust_N, f); },
      [&](int j) { return Vec3(q.R_WB * B.block<3, 1>(3, off_s + j)); });
  EXPECT_GT(scale, 1.0);  // the ground and the jets do move the rate
  EXPECT_LT(worst, 1e-5 * scale);

  // ḟ columns
  dynamics::FloatingBaseDynamics dyn(st.m);
  dyn.update(q, st.r.thrust_N);
  for (int i = 0; i < 2; ++i) {
    const Vec3 r_F = dyn.framePose(*st.m.frameIndex(i == 0 ? "l_sole" : "r_sole")).p - dyn.com();
    EXPECT_LT((B.block<3, 3>(0, K + 6 * i) - Mat3::Identity()).norm(), 1e-12);
    EXPECT_LT((q.R_WB * B.block<3, 3>(3, K + 6 * i) - skew(r_F)).norm(), 1e-9);
    EXPECT_LT((q.R_WB * B.block<3, 3>(3, K + 6 * i + 3) - Mat3::Identity()).norm(), 1e-9);
  }
}

/// (p_G − c)_xy at q, c = Σ_F w_F (p_F + R_F c_S), c_S the centre of the controller's CoP rectangle, w the
/// (left, right) weights.
Eigen::Vector2d comOverSoles(const model::RobotModel& m, const Configuration& q, const Vec3& c_S,
                             const Eigen::Vector2d& w) {
  dynamics::FloatingBaseDynamics dyn(m);
  dyn.setConfiguration(q);
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 2; ++i) {
    const SE3 X = dyn.framePose(*m.frameIndex(i == 0 ? "l_sole" : "r_sole"));
    c += w[i] * (X.p + X.R * c_S);
  }
  return (dyn.com() - c).head<2>();
}

// The landing's feet-centring task: its joint columns are the derivatives of (p_G − c)_xy along each joint
// (the CoM moves with the legs' mass, the sole centres with the soles' position and rotation), with c the
// soles' mid-point and, for a one-sole landing posture (ContactCommand::com_sole_weights (1, 0)), the point its
// weights moved by feet_centring_one_sole_shift toward the mid-point: 0.9 c_L + 0.1 c_R.
TEST(ContactPhase, FeetCentringColumnsMatchFiniteDifferences) {
  Standing st;
  st.perturb(11, 0.3, Vec3(0.1, -0.05, 0.4));
  for (Vec6& w : st.r.wrench_feet_W) w.setZero();  // in the air
  for (const Eigen::Vector2d& w : {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(1.0, 0.0)}) {
    const bool one_sole = w[0] != w[1];
    control::FlightControllerSettings settings;
    settings.landing.weight_feet_centring = one_sole ? 0.0 : 200.0;  // off by default
    settings.landing.weight_feet_centring_one_sole_posture = one_sole ? 200.0 : 0.0;
    settings.landing.weight_feet_centring_landing_posture = 0.0;  // a one-sole posture must take its own weight
    settings.landing.feet_centring_one_sole_shift = 0.1;
    const Eigen::Vector2d w_c = one_sole ? Eigen::Vector2d(0.9, 0.1) : w;
    FlightController c(st.m, settings);
    ContactCommand contact;
    contact.landing = true;
    contact.feet_level = 1.0;
    contact.landing_posture = one_sole;
    contact.com_sole_weights = w;
    c.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag);
    ASSERT_FALSE(st.diag.contact_qp);

    const Vec3 c_S = c.contactConstraints().settings().copCentre();
    const auto& J = c.feetCentringJacobian();
    ASSERT_EQ(J.cols(), 6 + st.m.dofs());
    const auto [worst, scale] = jointColumnsAgainstCentralDifferences(
        measuredConfiguration(st.r), [&](const Configuration& x) { return comOverSoles(st.m, x, c_S, w_c); },
        [&](int j) { return Eigen::Vector2d(J.col(6 + j)); });
    EXPECT_GT(scale, 0.1) << w.transpose();  // the legs do move the soles under the CoM
    EXPECT_LT(worst, 1e-6 * scale) << w.transpose();
    // a translation of the base moves CoM and soles alike
    EXPECT_LT(J.leftCols<3>().norm(), 1e-9) << w.transpose();
  }
  // weights that are not a point between the soles are refused
  FlightController c(st.m, control::FlightControllerSettings{});
  ContactCommand contact;
  contact.com_sole_weights = Eigen::Vector2d(0.7, 0.7);
  EXPECT_THROW(c.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag), InputError);
}

// A landing posture after a failure may lie outside the §4.7 limits (torso pitch −20° against −14°; the model
// allows −20°): with
// ContactCommand::landing_posture every joint's limits widen to contain s_d ± landing_posture_limit_margin_deg,
// within the model's range, in the flight QP and in the contact QP; without it they stay the flight ones.
TEST(ContactPhase, LandingPostureWidensTheJointLimitsAroundIt) {
  Standing st;
  for (Vec6& w : st.r.wrench_feet_W) w.setZero();  // in the air
  const int j = *st.m.jointIndex("torso_pitch");
  const double deg = M_PI / 180.0;
  control::FlightControllerSettings settings;
  settings.landing.landing_posture_limit_margin_deg = 2.0;
  const model::Joint& joint = st.m.joints[static_cast<std::size_t>(j)];
  ASSERT_LT(joint.lower, -19.0 * deg);  // the model's range holds the posture, the §4.7 limit does not
  st.r.s[j] = -13.0 * deg;
  st.ref.s_d[j] = -17.0 * deg;
  const int K = st.r.nJets();
  auto lowerRate = [&](bool posture, bool contact_qp) {
    FlightController c(st.m, settings);
    ContactCommand contact;
    contact.landing = true;
    contact.landing_posture = posture;
    contact.both_feet = contact_qp;
    c.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag);
    EXPECT_EQ(st.diag.contact_qp, contact_qp);
    // variables: (Ṫ, ṡ) in flight, (Ṫ, ḟ_c [12], ṡ) in contact
    return contact_qp ? c.contactProblem().lb[K + 12 + j] : c.problem().lb[K + j];
  };
  const double lo_flight = -14.0 * deg, hi = 49.0 * deg;  // §4.7, torso pitch
  const double lo_posture = -19.0 * deg;
  const double rate = settings.bounds.joint_velocity_max_radps, eps = settings.bounds.epsilon_s;
  for (bool contact_qp : {false, true}) {
    EXPECT_NEAR(lowerRate(false, contact_qp), control::tanhRateBounds(st.r.s[j], lo_flight, hi, rate, eps).lower,
                1e-12);
    EXPECT_NEAR(lowerRate(true, contact_qp), control::tanhRateBounds(st.r.s[j], lo_posture, hi, rate, eps).lower,
                1e-12);
  }
  EXPECT_LT(lowerRate(true, false), 3.0 * lowerRate(false, false));  // the torso may now pitch back freely
  // clipped to the model's range
  st.ref.s_d[j] = joint.lower + 1.0 * deg;
  EXPECT_NEAR(lowerRate(true, false), control::tanhRateBounds(st.r.s[j], joint.lower, hi, rate, eps).lower, 1e-12);
  // never narrowed: the elbow's §4.7 lower limit (12°) lies below the model's (15°) and stays
  const int e = *st.m.jointIndex("l_elbow");
  const model::Joint& elbow = st.m.joints[static_cast<std::size_t>(e)];
  ASSERT_GT(elbow.lower, 12.5 * deg);
  st.r.s[e] = 20.0 * deg;
  st.ref.s_d[e] = 30.0 * deg;
  FlightController c(st.m, settings);
  ContactCommand contact;
  contact.landing = true;
  contact.landing_posture = true;
  c.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag);
  EXPECT_NEAR(c.problem().lb[K + e], control::tanhRateBounds(st.r.s[e], 12.0 * deg, 84.0 * deg, rate, eps).lower,
              1e-12);
}

// Taking off: the vertical rate bounds go negative after ~11 steps (1 − 2 tanh(0.05 k) < 0), the planned
// ground forces fall and the jets' rates rise; the legs are held; the planned wrenches keep every row.
TEST(ContactPhase, TakeOffDrivesTheGroundForcesDownAndTheJetsUp) {
  Standing st;
  FlightController c(st.m);
  ContactCommand contact;
  contact.both_feet = true;
  contact.takeoff = true;
  for (int k = 0; k < 20; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
  const qp::Problem& p = c.contactProblem();
  const int K = st.r.nJets();
  EXPECT_LT(p.ub[K + 2], -40.0);  // (1 − 2 tanh(0.95))·100 = −48
  EXPECT_LT(p.ub[K + 8], -40.0);
  const Eigen::VectorXd& u = c.contactSolution();
  EXPECT_LE(u[K + 2], p.ub[K + 2] + 1e-9);
  EXPECT_LT(c.contactWrench()[2], st.r.wrench_feet_W[0][2]);  // the planned next force is lower
  EXPECT_GT(u.head(K).sum(), 50.0);                           // the jets spool up [N/s]
  for (int j = 0; j < st.m.dofs(); ++j) {
    const std::string& name = st.m.joints[static_cast<std::size_t>(j)].name;
    const bool leg = name.find("hip") != std::string::npos || name.find("knee") != std::string::npos ||
                     name.find("ankle") != std::string::npos;
    if (leg) {
      EXPECT_EQ(st.out.joint_velocity[j], 0.0) << name;
    }
  }
  EXPECT_LE(st.diag.contact_row_violation, 1e-9);

  // without the button the vertical bounds are the symmetric ±100
  FlightController c2(st.m);
  contact.takeoff = false;
  c2.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag);
  EXPECT_DOUBLE_EQ(c2.contactProblem().ub[K + 2], 100.0);
  EXPECT_DOUBLE_EQ(c2.contactProblem().lb[K + 2], -100.0);
}

// Settling after a touchdown (default): every jet decays alike, Ṫ_k = −r T_k (r = settle_thrust_decay_rate), while the
// momentum task moves the planned ground forces up. The alternative (settle_thrust_decay_rate = 0): the vertical lower
// bounds of the ground-force rates turn positive while a jet is above idle, and are the symmetric −100 again
// once every jet is at idle.
TEST(ContactPhase, SettlingMovesTheWeightToTheFeetUntilTheJetsIdle) {
  Standing st;
  for (int k = 0; k < st.r.nJets(); ++k) st.r.thrust_N[k] = 60.0;  // jets and feet carry the weight together
  for (Vec6& w : st.r.wrench_feet_W) w[2] = 0.5 * (st.weight - 240.0);
  const int K = st.r.nJets();
  ContactCommand contact;
  contact.both_feet = true;
  contact.settle = true;
  {
    FlightController c(st.m);
    for (int k = 0; k < 5; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
    for (int k = 0; k < K; ++k)
      EXPECT_NEAR(st.out.thrust_rate_Nps[k], -c.settings().settle.settle_thrust_decay_rate * 60.0, 1e-9);
    EXPECT_GT(c.contactSolution()[K + 2] + c.contactSolution()[K + 8], 0.0);  // the feet take the weight
  }
  control::FlightControllerSettings ramp;
  ramp.settle.settle_thrust_decay_rate = 0.0;
  FlightController c(st.m, ramp);
  for (int k = 0; k < 30; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
  EXPECT_GT(c.contactProblem().lb[K + 2], 0.0);
  EXPECT_LE(c.contactProblem().lb[K + 2], c.settings().settle.settle_rate_max + 1e-12);
  EXPECT_GE(c.contactSolution()[K + 2], c.contactProblem().lb[K + 2] - 1e-9);
  EXPECT_LT(c.contactSolution().head(K).sum(), 0.0);  // the jets throttle down
  st.r.thrust_N.setConstant(1.0);                     // at idle
  c.step(0.3, st.r, st.status, st.ref, contact, st.out, st.diag);
  EXPECT_DOUBLE_EQ(c.contactProblem().lb[K + 2], -100.0);
}

// The settle's decay floor: Ṫ_k = −max(r T_k, floor), never below 0 N within a control step. Near idle the floor
// takes over from the exponential (which alone would need ln(T/2 N)/r seconds more), and a jet just above 0 N
// asks only for what is left.
TEST(ContactPhase, SettleDecayFloorEndsTheExponentialTail) {
  Standing st;
  const int K = st.r.nJets();
  for (Vec6& w : st.r.wrench_feet_W) w[2] = 0.5 * (st.weight - 4.0 * 10.0);
  ContactCommand contact;
  contact.both_feet = true;
  contact.settle = true;
  auto rates = [&](double T, double floor) {
    control::FlightControllerSettings s;
    s.settle.settle_thrust_decay_floor_Nps = floor;
    FlightController c(st.m, s);
    st.r.thrust_N.setConstant(T);
    for (int k = 0; k < 3; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
    return Eigen::VectorXd(st.out.thrust_rate_Nps);
  };
  const double r = control::FlightControllerSettings{}.settle.settle_thrust_decay_rate;
  const Eigen::VectorXd plain = rates(10.0, 0.0), floored = rates(10.0, 25.0), last = rates(0.1, 25.0);
  for (int k = 0; k < K; ++k) {
    EXPECT_NEAR(plain[k], -r * 10.0, 1e-9);  // without the floor: the exponential
    EXPECT_LT(floored[k], -r * 10.0 - 1.0);  // with it: faster,
    EXPECT_GE(floored[k], -25.0 - 1e-9);     // but not beyond the floor
    EXPECT_LT(last[k], 0.0);                 // the last 0.1 N goes,
    EXPECT_GE(last[k], -0.1 / 0.01 - 1e-9);  // without a step below 0 N
  }
}

// House rule: a contact step does not allocate after the first.
TEST(ContactPhase, ContactStepsDoNotAllocate) {
  Standing st;
  FlightController c(st.m);
  ContactCommand contact;
  contact.both_feet = true;
  contact.takeoff = true;
  for (int k = 0; k < 3; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
  const long before = test::heapAllocations();
  for (int k = 3; k < 40; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
  EXPECT_EQ(test::heapAllocations() - before, 0);
}

// Nor do landing steps in the air with the feet levelling and centring.
TEST(ContactPhase, LandingStepsDoNotAllocate) {
  Standing st;
  for (Vec6& w : st.r.wrench_feet_W) w.setZero();
  control::FlightControllerSettings settings;
  settings.landing.weight_feet_centring = 200.0;
  FlightController c(st.m, settings);
  ContactCommand contact;
  contact.landing = true;
  contact.feet_level = 0.5;
  for (int k = 0; k < 3; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
  const long before = test::heapAllocations();
  for (int k = 3; k < 40; ++k) c.step(0.01 * k, st.r, st.status, st.ref, contact, st.out, st.diag);
  EXPECT_EQ(test::heapAllocations() - before, 0);
  EXPECT_GT(c.feetCentringJacobian().norm(), 0.1);  // the task ran
}

// Landing in the air: with the base rolled 8°, the feet-levelling task turns both soles toward level
// through the legs, which get their landing limits (an ankle at its §4.7 limit may still move on).
TEST(ContactPhase, LandingLevelsTheSolesWithWiderLegLimits) {
  Standing st;
  st.r.R_WB = rotationFromRpy(Vec3(8.0 * M_PI / 180.0, 0.0, 0.0));
  for (int k = 0; k < st.r.nJets(); ++k) st.r.thrust_N[k] = 0.25 * st.weight;
  for (Vec6& w : st.r.wrench_feet_W) w.setZero();
  int ankle = -1;
  for (int j = 0; j < st.m.dofs(); ++j)
    if (st.m.joints[static_cast<std::size_t>(j)].name == "l_ankle_roll") ankle = j;
  ASSERT_GE(ankle, 0);
  FlightController plain(st.m);
  st.r.s[ankle] = plain.jointUpperLimits()[ankle];  // at the flight limit
  ContactCommand contact;
  plain.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag);
  const double ub_flight = plain.problem().ub[st.r.nJets() + ankle];

  FlightController c(st.m);
  contact.feet_level = 1.0;
  contact.landing = true;
  c.step(0.0, st.r, st.status, st.ref, contact, st.out, st.diag);
  EXPECT_LT(ub_flight, 0.05);  // pinned at the §4.7 limit
  EXPECT_GT(c.problem().ub[st.r.nJets() + ankle], 0.5);

  // the commanded joint rates turn each sole normal toward the vertical
  dynamics::FloatingBaseDynamics dyn(st.m);
  Configuration q = Configuration::zero(st.m.dofs());
  q.p_WB = st.r.p_WB;
  q.R_WB = st.r.R_WB;
  q.s = st.r.s;
  dyn.setConfiguration(q);
  for (const char* sole : {"l_sole", "r_sole"}) {
    const int f = *st.m.frameIndex(sole);
    dynamics::Jacobian J(6, st.m.nv());
    dyn.frameJacobian(f, J);
    const Vec3 omega = J.block(3, 6, 3, st.m.dofs()) * st.out.joint_velocity;
    const Vec3 phi = dyn.framePose(f).R.col(2).cross(Vec3::UnitZ());
    EXPECT_GT(omega.dot(phi), 0.1 * phi.norm()) << sole;  // [rad/s] toward level
  }
}
