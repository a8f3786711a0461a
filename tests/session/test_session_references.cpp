// The session's references (controller-spec §5.1–§5.3): the paper's maneuver timeline in
// nominal-flight.json, runtime maneuvers and waypoints through the command queue, command checking,
// and the switch to post-fault references read from an optimizer file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "test_support.hpp"

using namespace jetsim;
using session::SessionCommand;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

scenario::Scenario load(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return scenario::loadScenario(test::sourcePath("scenarios/" + name), overrides);
}

/// The text of the shipped one-sole landing posture after a left-back jet loss.
std::string leftBackLandingPostureText() {
  std::ifstream in(test::sourcePath("scenarios/references/jet-humanoid/landing/chest_l_jet_turbine.json"));
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The text of a posture file's "com_sole_weights" key and its array, as the file spells them (a failure, and a
/// text no file holds, when the key is missing).
std::string weightsKeyText(const std::string& text) {
  const std::size_t from = text.find("\"com_sole_weights\": [");
  const std::size_t to = from == std::string::npos ? from : text.find(']', from);
  if (to == std::string::npos) {
    ADD_FAILURE() << "no \"com_sole_weights\": [...] in the landing posture file";
    return "\"com_sole_weights\": <missing>";
  }
  return text.substr(from, to + 1 - from);
}

/// Runs to the end and keeps the frame at each requested time (nearest control step).
std::vector<telemetry::TelemetryFrame> framesAt(session::Session& s, const std::vector<double>& times) {
  std::vector<telemetry::TelemetryFrame> out(times.size());
  s.run([&](const telemetry::TelemetryFrame& f) {
    for (std::size_t i = 0; i < times.size(); ++i)
      if (std::abs(f.t - times[i]) < 0.005) out[i] = f;
  });
  return out;
}

SessionCommand maneuver(control::Maneuver m, double duration) {
  return SessionCommand::fly(m, duration);
}

}  // namespace

TEST(SessionReferences, NominalFlightFollowsThePaperTimeline) {
  session::Session s(load("nominal-flight.json"));
  const Vec3 com0 = s.frame().com;
  // 4.99 s: before the climb; 15: after it (499 steps of 7.5 mm); 24.9; 32: after descent (299 steps)
  // and yaw (199 steps of 0.35°); 44.9: after forward (699 steps along −x of the yaw frame). The
  // attitude smoother is first order with k_R = 1 s⁻¹: after the 2 s yaw ramp it lags ≈ 35°·e⁻¹ at 32 s
  // and ≈ 0.2° at 36 s.
  const auto f = framesAt(s, {4.99, 15.0, 24.9, 32.0, 44.9, 36.0});
  const telemetry::Summary sum = s.summary();
  std::printf("[nominal flight] survived %d, false alarms %ld, CoM err max %.3f m, attitude err max %.2f deg, x%.1f\n",
              sum.survived, sum.false_alarms, sum.com_error_max_m, sum.attitude_error_max_deg, sum.realtime_factor);
  ASSERT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  EXPECT_EQ(sum.false_alarms, 0);
  const double climb = 499 * 0.0075, descent = 299 * 0.0075, yaw = 199 * 0.35, forward = 699 * 0.0075;
  EXPECT_NEAR(f[0].com_ref.z(), com0.z(), 1e-6);
  EXPECT_NEAR(f[1].com_ref.z(), com0.z() + climb, 2e-3);  // smoothed: 5 s after the ramp, settled
  EXPECT_NEAR(f[1].com.z(), com0.z() + climb, 0.05);      // and the CoM is there
  EXPECT_NEAR(f[3].com_ref.z(), com0.z() + climb - descent, 5e-3);
  EXPECT_NEAR(f[5].rpy_ref[2] * kRadToDeg, yaw, 0.5);
  EXPECT_NEAR(f[5].rpy[2] * kRadToDeg, yaw, 3.0);
  const double psi = yaw / kRadToDeg;
  const Vec3 moved = f[4].com_ref - f[3].com_ref;
  EXPECT_NEAR(moved.x(), -forward * std::cos(psi), 0.02);
  EXPECT_NEAR(moved.y(), -forward * std::sin(psi), 0.02);
  EXPECT_NEAR((f[4].com - f[4].com_ref).norm(), 0.0, 0.1);
  EXPECT_LT(sum.com_error_max_m, 0.5);
}

TEST(SessionReferences, RuntimeManeuverAndWaypointsMoveTheReferenceAndTheCoMFollows) {
  session::Session s(load("hover.json", {"duration_s=12"}));
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(s.tick());
  const Vec3 com0 = s.frame().com_ref;
  s.commands().push(maneuver(control::Maneuver::Up, 1.0));
  for (int i = 0; i < 400; ++i) ASSERT_TRUE(s.tick());  // 1 s up, 3 s to settle
  EXPECT_NEAR(s.frame().com_ref.z() - com0.z(), 0.75, 0.01);
  EXPECT_NEAR((s.frame().com - s.frame().com_ref).norm(), 0.0, 0.05);
  // waypoints: 0.5 m along x and 20° of yaw in 2 s, then 0.3 m down by 3 s
  SessionCommand w;
  w.kind = SessionCommand::Kind::Waypoints;
  const Vec3 p = s.referenceGenerator().raw().p_ref;
  w.waypoints = {{2.0, p + Vec3(0.5, 0.0, 0.0), 20.0 / kRadToDeg}, {3.0, p + Vec3(0.5, 0.0, -0.3), 20.0 / kRadToDeg}};
  s.commands().push(w);
  for (int i = 0; i < 600; ++i) ASSERT_TRUE(s.tick());
  EXPECT_FALSE(s.referenceGenerator().waypointsActive());
  EXPECT_TRUE(s.referenceGenerator().raw().p_ref.isApprox(p + Vec3(0.5, 0.0, -0.3), 1e-9));
  EXPECT_NEAR((s.frame().com - (p + Vec3(0.5, 0.0, -0.3))).norm(), 0.0, 0.05);
  EXPECT_NEAR(s.frame().rpy[2] * kRadToDeg, 20.0, 2.0);
  // hover releases every button: the reference stays
  s.commands().push(maneuver(control::Maneuver::Forward, 5.0));
  s.commands().push(maneuver(control::Maneuver::Hover, 0.0));
  const Vec3 held = s.referenceGenerator().raw().p_ref;
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(s.tick());
  EXPECT_TRUE(s.referenceGenerator().raw().p_ref.isApprox(held, 1e-12));
  EXPECT_EQ(s.rejectedCommands(), 0);
}

TEST(SessionReferences, InvalidCommandsAreNamedAndSkipped) {
  session::Session s(load("hover.json", {"duration_s=2"}));
  EXPECT_NE(s.check(maneuver(control::Maneuver::Up, 0.0)).find("duration_s"), std::string::npos);
  EXPECT_NE(s.check(maneuver(control::Maneuver::Up, std::nan(""))).find("duration_s"), std::string::npos);
  EXPECT_TRUE(s.check(maneuver(control::Maneuver::Hover, 0.0)).empty());
  SessionCommand w;
  w.kind = SessionCommand::Kind::Waypoints;
  EXPECT_NE(s.check(w).find("at least one"), std::string::npos);
  w.waypoints = {{1.0, Vec3::Zero(), 0.0}, {0.5, Vec3::Zero(), 0.0}};
  EXPECT_NE(s.check(w).find("waypoints[1].t_s"), std::string::npos);
  SessionCommand f;
  f.kind = SessionCommand::Kind::InjectFault;
  f.fault.jet = 9;
  f.fault.kind = signals::FaultKind::Shutdown;
  EXPECT_FALSE(s.check(f).empty());
  s.commands().push(w);
  s.commands().push(f);
  ASSERT_TRUE(s.tick());
  EXPECT_EQ(s.rejectedCommands(), 2);
  EXPECT_TRUE(s.summary().faults.empty());
  EXPECT_FALSE(s.referenceGenerator().waypointsActive());
}

TEST(SessionReferences, PostFaultReferencesFromAFileSwitchAtDetection) {
  // A references file in the optimizer's format with a posture a few degrees from the initial one.
  const std::string dir = test::binaryPath("test-post-fault-references");
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/r_arm.json";
  const scenario::Scenario base = load("paper-right-arm-fault.json", {"duration_s=22", "maneuvers=[]"});
  {
    session::Session probe(base);
    std::ofstream out(file);
    out << "{\"format\": \"jetsim-references/1\", \"failed_jet\": \"r_arm_jet_turbine\", \"joint_names\": [";
    const auto& joints = probe.robot().joints;
    for (std::size_t j = 0; j < joints.size(); ++j) out << (j ? ", " : "") << "\"" << joints[j].name << "\"";
    out << "], \"joint_positions_rad\": [";
    for (std::size_t j = 0; j < joints.size(); ++j)
      out << (j ? ", " : "") << probe.frame().joint_positions[static_cast<Eigen::Index>(j)] + (j == 0 ? 0.1 : 0.0);
    out << "], \"rpy_rad\": [0.02, -0.03, 0.0]}";
  }
  session::Session s(load("paper-right-arm-fault.json",
                          {"duration_s=22", "maneuvers=[]", "references.post_fault=[\"" + file + "\"]"}));
  const Eigen::VectorXd s0 = s.frame().joint_references;
  const auto f = framesAt(s, {15.2, 21.9});  // the attitude smoother has a 1 s time constant
  const telemetry::Summary sum = s.summary();
  ASSERT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  ASSERT_TRUE(sum.detection.at(0).status1_t_s.has_value());
  EXPECT_TRUE(f[0].joint_references.isApprox(s0, 1e-12));    // before detection: the initial posture
  EXPECT_NEAR(f[1].joint_references[0], s0[0] + 0.1, 1e-6);  // after: the file's posture (smoothed, settled)
  EXPECT_NEAR(f[1].rpy_ref[0], 0.02, 2e-3);
  EXPECT_NEAR(f[1].rpy_ref[1], -0.03, 2e-3);
  EXPECT_EQ(s.referenceGenerator().raw().post_fault_jet, 1);

  // a file naming an unknown jet or missing a joint is an error naming the file
  std::ofstream(dir + "/bad_jet.json") << "{\"failed_jet\": \"tail_jet\", \"joint_names\": [], "
                                          "\"joint_positions_rad\": [], \"rpy_rad\": [0, 0, 0]}";
  try {
    session::Session bad(load("paper-right-arm-fault.json", {"references.post_fault=[\"" + dir + "/bad_jet.json\"]"}));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_jet.json: failed_jet"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tail_jet"), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/short.json") << "{\"failed_jet\": \"r_arm_jet_turbine\", \"joint_names\": [\"torso_pitch\"], "
                                        "\"joint_positions_rad\": [0.1], \"rpy_rad\": [0, 0, 0]}";
  EXPECT_THROW(
      session::Session(load("paper-right-arm-fault.json", {"references.post_fault=[\"" + dir + "/short.json\"]"})),
      InputError);
}

// Landing after a failure with the optimizer's landing posture (land-after-failure-right-arm.json names the
// two arm jets' files): from the land button at 16 s the postural reference moves to the file's posture
// over 4 s (torso pitch −20°, outside the §4.7 limit of −14°, which the controller widens for it), the CoM
// reference holds its height for 5 s and then descends, and the robot touches down with its CoM over the
// soles. Counter-case: the same run without the landing postures touches down with the CoM 7 cm or more away.
TEST(SessionReferences, LandingPostureAfterAFailureComesBeforeTheDescent) {
  // the blend at its fixed 4 s (the thrust-headroom wait off; LandingPostureBlendWaitsForThrustHeadroom below)
  const scenario::Scenario sc =
      load("land-after-failure-right-arm.json", {"references.landing_posture_blend_headroom_N=0"});
  ASSERT_EQ(sc.landing_references.size(), 4u);  // both arm jets and both back jets
  const scenario::PostFaultReferenceFile* file = nullptr;
  for (const auto& f : sc.landing_references)
    if (f.failed_jet == "r_arm_jet_turbine") file = &f;
  ASSERT_NE(file, nullptr);
  session::Session s(sc);
  const auto& joints = s.robot().joints;
  int torso_pitch = -1;
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == "torso_pitch") torso_pitch = static_cast<int>(j);
  ASSERT_GE(torso_pitch, 0);
  double pitch_file = 0.0;
  for (std::size_t i = 0; i < file->joint_names.size(); ++i)
    if (file->joint_names[i] == "torso_pitch") pitch_file = file->joint_positions_rad[i];
  ASSERT_LT(pitch_file, -15.0 / kRadToDeg);
  const auto f = framesAt(s, {15.9, 18.0, 20.9, 22.0, 23.5});
  const telemetry::Summary sum = s.summary();
  ASSERT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  ASSERT_TRUE(sum.ground.touchdown_t_s.has_value());
  EXPECT_GT(*sum.ground.touchdown_t_s, 22.0);  // 5 s of posture first
  // the blend: half way at 18 s, the posture at 20.9 s (within the 0.25 s smoother); the torso and the base
  // pitch follow (the attitude smoother lags a ramp by about its 1 s time constant)
  const double from = f[0].joint_references[torso_pitch];
  EXPECT_NEAR(f[1].joint_references[torso_pitch], from + 0.5 * (pitch_file - from), 0.02);
  EXPECT_NEAR(f[2].joint_references[torso_pitch], pitch_file, 1e-3);
  EXPECT_NEAR(f[4].joint_positions[torso_pitch], pitch_file, 3.0 / kRadToDeg);
  EXPECT_NEAR(f[4].rpy_ref[1], file->rpy_rad[1], 0.5 / kRadToDeg);
  EXPECT_NEAR(f[4].rpy[1], file->rpy_rad[1], 3.0 / kRadToDeg);
  // the CoM reference holds its height through the posture, then descends
  EXPECT_NEAR(f[2].com_ref.z(), f[0].com_ref.z(), 0.01);
  EXPECT_EQ(f[0].landing_posture_jet, -1);  // the frame names the landing posture in use
  EXPECT_EQ(f[2].landing_posture_jet, 1);
  EXPECT_LT(f[3].com_ref.z(), f[2].com_ref.z() - 0.1);
  EXPECT_LT(sum.ground.touchdown_com_offset_m, 0.03);
  EXPECT_LT(sum.ground.touchdown_speed_mps, 0.7);

  session::Session without(load("land-after-failure-right-arm.json", {"references.landing_after_fault=[]"}));
  without.run([](const telemetry::TelemetryFrame&) {});
  const telemetry::Summary sum_without = without.summary();
  ASSERT_TRUE(sum_without.ground.touchdown_t_s.has_value());
  EXPECT_LT(*sum_without.ground.touchdown_t_s, 22.0);
  EXPECT_GT(sum_without.ground.touchdown_com_offset_m, 0.05);
}

// The session hands the generator the healthy jets' smallest thrust headroom, and the landing posture's blend waits
// while it is small: after an arm-jet loss the jets at the posture's thrust-margin bounds reach T_max during the
// blend, so the blend and the touchdown come later than with the wait off, and the robot still lands in the
// posture, the CoM over the soles. With the spec's controller (κ = 1, no wrench estimate, K_P kept after the fault,
// no joint-velocity change task) the healthy arm jet of land-after-failure-left-arm comes near T_max for part of the
// blend only: the wait is a fraction of it. In land-after-failure-right-arm it stays there through the blend since
// the joint servo works from readings (docs/decisions/023-joint-control-from-readings.md), and the blend takes its
// slowest time, 4 s more; with the scenarios' defaults both do.
TEST(SessionReferences, LandingPostureBlendWaitsForThrustHeadroom) {
  auto touchdown = [](const char* file, const std::vector<std::string>& overrides) {
    session::Session s(load(file, overrides));
    s.run([](const telemetry::TelemetryFrame&) {});
    const telemetry::Summary sum = s.summary();
    EXPECT_TRUE(sum.survived) << file << ": " << sum.failure_reason.value_or("");
    EXPECT_LT(sum.ground.touchdown_com_offset_m, 0.03) << file;
    EXPECT_LT(sum.ground.touchdown_speed_mps, 0.7) << file;
    return sum.ground.touchdown_t_s.value_or(-1.0);
  };
  const std::vector<std::string> spec{"controller.thrust_observer_gain=1", "controller.wrench_observer_gain=0",
                                      "controller.K_P_after_fault_scale=1",
                                      "controller.weight_joint_velocity_change=0"};
  std::vector<std::string> without_wait = spec;
  without_wait.push_back("references.landing_posture_blend_headroom_N=0");
  for (const char* file : {"land-after-failure-left-arm.json", "land-after-failure-right-arm.json"}) {
    SCOPED_TRACE(file);
    const double fixed = touchdown(file, without_wait);
    const double waiting = touchdown(file, spec);
    ASSERT_GT(fixed, 0.0);
    EXPECT_GT(waiting, fixed + 0.5);        // the wait is there
    EXPECT_LT(waiting, fixed + 4.0 + 0.1);  // and at most the slowest blend (8 s for 4 s)
    if (std::string(file) == "land-after-failure-left-arm.json") {
      EXPECT_LT(waiting, fixed + 2.0);  // a fraction
    }
  }
}

// After a back-jet loss three jets cannot hold the CoM over the soles' mid-point; the shipped landing posture puts
// it 0.3 of the way from the left sole to the right one, at 0.7 c_L + 0.3 c_R (refgen --landing-com-over-sole
// l_sole --landing-com-sole-weight 0.7), and the feet-centring task aims 0.08 nearer the middle, at
// 0.62 c_L + 0.38 c_R (controller.feet_centring_one_sole_shift). Seed 1 of land-after-failure-left-back: the frame
// names that posture and at the touchdown the CoM is within 1.5 cm of the centring's point, the right sole a wide
// step away; with the shift 0 it is within 1.5 cm of the posture's own point, and the same file with its soles
// listed the other way round (and the weights with them) means the same point. Counter-case: without the postures
// the CoM touches down more than 10 cm from both soles' centres (docs/decisions/025-back-jet-landing-on-both-soles.md).
TEST(SessionReferences, OneSoleLandingPostureAfterABackJetLoss) {
  const scenario::Scenario sc = load("land-after-failure-left-back.json", {"duration_s=32"});
  const scenario::PostFaultReferenceFile* file = nullptr;
  for (const auto& f : sc.landing_references)
    if (f.failed_jet == "chest_l_jet_turbine") file = &f;
  ASSERT_NE(file, nullptr);
  EXPECT_NEAR(file->landing_com_sole_weights[0], 0.7, 1e-12);
  EXPECT_NEAR(file->landing_com_sole_weights[1], 0.3, 1e-12);
  EXPECT_NEAR(sc.controller.landing.feet_centring_one_sole_shift, 0.08, 1e-12);
  auto touchdown = [](session::Session& s) {  // the first frame on the ground after the land button (16 s)
    telemetry::TelemetryFrame first;
    bool seen = false;
    s.run([&](const telemetry::TelemetryFrame& f) {
      if (f.t > 16.0 && !seen && f.contact_phase != 0) {
        first = f;
        seen = true;
      }
    });
    EXPECT_TRUE(seen);
    return first;
  };
  auto distance = [](const telemetry::TelemetryFrame& f, int sole) {
    return std::hypot(f.com_sole_offset_m[2 * sole], f.com_sole_offset_m[2 * sole + 1]);
  };
  // from the point w c_L + (1 − w) c_R: p_G − c = w (p_G − c_L) + (1 − w) (p_G − c_R)
  auto from_point = [](const telemetry::TelemetryFrame& f, double w) {
    const double* d = f.com_sole_offset_m;
    return std::hypot(w * d[0] + (1.0 - w) * d[2], w * d[1] + (1.0 - w) * d[3]);
  };
  session::Session s(sc);
  const telemetry::TelemetryFrame f = touchdown(s);
  EXPECT_EQ(f.landing_posture_jet, 2);
  EXPECT_LT(from_point(f, 0.62), 0.015);
  EXPECT_GT(from_point(f, 0.7), 0.015);  // the shift moved it
  EXPECT_GT(distance(f, 1), 0.15);
  const telemetry::Summary sum = s.summary();
  ASSERT_TRUE(sum.survived) << sum.failure_reason.value_or("");
  EXPECT_LT(sum.ground.touchdown_speed_mps, 0.7);
  EXPECT_LT(std::max(sum.ground.touchdown_sole_tilt_deg[0], sum.ground.touchdown_sole_tilt_deg[1]), 1.0);
  // the summary keeps the same distances (at its touchdown step)
  EXPECT_NEAR(sum.ground.touchdown_com_sole_distance_m[0], distance(f, 0), 0.01);
  EXPECT_NEAR(sum.ground.touchdown_com_sole_distance_m[1], distance(f, 1), 0.01);
  EXPECT_GT(sum.ground.touchdown_com_offset_m, 0.03);  // from the soles' mid-point

  session::Session without(
      load("land-after-failure-left-back.json", {"duration_s=24", "references.landing_after_fault=[]"}));
  const telemetry::TelemetryFrame g = touchdown(without);
  EXPECT_EQ(g.landing_posture_jet, -1);
  EXPECT_GT(std::min(distance(g, 0), distance(g, 1)), 0.1);

  const std::string unshifted = "controller.feet_centring_one_sole_shift=0";
  session::Session on(load("land-after-failure-left-back.json", {"duration_s=32", unshifted}));
  const telemetry::TelemetryFrame h = touchdown(on);
  EXPECT_LT(from_point(h, 0.7), 0.015);
  std::string text = leftBackLandingPostureText();
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"\"soles\": [\n      \"l_sole\",\n      \"r_sole\"\n    ]",
                                            "\"soles\": [\"r_sole\", \"l_sole\"]"},
        {weightsKeyText(text), "\"com_sole_weights\": [0.3, 0.7]"}}) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  const std::string dir = test::binaryPath("test-one-sole-posture");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/reversed.json") << text;
  session::Session reversed(load("land-after-failure-left-back.json",
                                 {"duration_s=32", "references.landing_after_fault=[\"" + dir + "/reversed.json\"]"}));
  const telemetry::TelemetryFrame k = touchdown(reversed);
  EXPECT_EQ(k.landing_posture_jet, 2);
  EXPECT_LT(from_point(k, 0.62), 0.015);
  EXPECT_GT(distance(k, 1), 0.15);
}

// A landing-posture file is read and resolved like a post-fault one: errors name the scenario key or the file.
TEST(SessionReferences, BadLandingPostureFilesAreNamed) {
  try {
    load("land-after-failure-right-arm.json", {"references.landing_after_fault=\"file.json\""});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("references.landing_after_fault"), std::string::npos) << e.what();
  }
  const std::string dir = test::binaryPath("test-landing-posture");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/bad_jet.json") << "{\"failed_jet\": \"tail_jet\", \"joint_names\": [], "
                                          "\"joint_positions_rad\": [], \"rpy_rad\": [0, 0, 0], \"landing\": {}}";
  try {
    session::Session bad(
        load("land-after-failure-right-arm.json", {"references.landing_after_fault=[\"" + dir + "/bad_jet.json\"]"}));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("references.landing_after_fault: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad_jet.json: failed_jet"), std::string::npos) << e.what();
  }
  auto error = [&](const std::vector<std::string>& overrides) {
    try {
      load("land-after-failure-right-arm.json", overrides);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = error({"references.landing_after_fault=[\"" + dir + "/missing.json\"]"});
  EXPECT_NE(missing.find("references.landing_after_fault[0]"), std::string::npos) << missing;
  EXPECT_NE(missing.find("missing.json"), std::string::npos) << missing;
  const std::string blend = error({"references.landing_posture_blend_s=-1"});
  EXPECT_NE(blend.find("references.landing_posture_blend_s"), std::string::npos) << blend;
  const std::string blend_max = error({"references.landing_posture_blend_max_s=3"});
  EXPECT_NE(blend_max.find("landing_posture_blend_max_s"), std::string::npos) << blend_max;
  const std::string headroom = error({"references.landing_posture_blend_headroom_N=-2"});
  EXPECT_NE(headroom.find("references.landing_posture_blend_headroom_N"), std::string::npos) << headroom;
  // a hover reference is not a landing posture, and the other way round
  const std::string hover = test::sourcePath("scenarios/references/jet-humanoid/r_arm_jet_turbine.json");
  const std::string landing = test::sourcePath("scenarios/references/jet-humanoid/landing/r_arm_jet_turbine.json");
  const std::string swapped = error({"references.landing_after_fault=[\"" + hover + "\"]"});
  EXPECT_NE(swapped.find("is not a landing posture"), std::string::npos) << swapped;
  const std::string swapped_back = error({"references.post_fault=[\"" + landing + "\"]"});
  EXPECT_NE(swapped_back.find("list it under references.landing_after_fault"), std::string::npos) << swapped_back;
  // a one-sole posture's weights and soles (refgen --landing-com-over-sole): bad ones are named
  const std::string one_sole = leftBackLandingPostureText();
  auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string text = one_sole;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    std::ofstream(dir + "/" + name) << text;
    return "references.landing_after_fault=[\"" + dir + "/" + name + "\"]";
  };
  const std::string weights_key = weightsKeyText(one_sole);
  const std::string weights = error({variant("weights.json", weights_key, "\"com_sole_weights\": [1.0, 0.5]")});
  EXPECT_NE(weights.find("weights.json: landing.com_sole_weights: the two weights must sum to 1"), std::string::npos)
      << weights;
  const std::string negative = error({variant("negative.json", weights_key, "\"com_sole_weights\": [1.5, -0.5]")});
  EXPECT_NE(negative.find("landing.com_sole_weights[1]"), std::string::npos) << negative;
  const std::string three = error({variant("three.json", weights_key, "\"com_sole_weights\": [1, 0, 0]")});
  EXPECT_NE(three.find("three.json: landing.com_sole_weights: expected two numbers"), std::string::npos) << three;
  const std::string word = error({variant("word.json", weights_key, "\"com_sole_weights\": \"left\"")});
  EXPECT_NE(word.find("word.json: landing.com_sole_weights: expected two numbers"), std::string::npos) << word;
  const std::string soles_key = "\"soles\": [\n      \"l_sole\",\n      \"r_sole\"\n    ]";
  const std::string no_soles = error({variant("no_soles.json", ",\n    " + soles_key, "")});
  EXPECT_NE(no_soles.find("no_soles.json: landing.soles: missing"), std::string::npos) << no_soles;
  const std::string soles_override = variant("soles.json", soles_key, "\"soles\": [\"l_foot\", \"r_sole\"]");
  try {
    session::Session bad(load("land-after-failure-left-back.json", {soles_override}));
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("soles.json: landing.soles"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("are not the controller's soles"), std::string::npos) << e.what();
  }
}
