// Flight references (controller-spec §5.1–§5.3, Appendix C steps 5–7): the pilot's buttons move a raw
// CoM / attitude reference by fixed steps every control period; a fault slows translations and may switch
// the posture and roll/pitch to post-fault references; the raw references are then smoothed (§5.2):
//
//   rpy_ref ← rpy_ref + Δrpy ⊙ (r, p, y)                              Δrpy = (0.15, 0.35, 0.35)°/step
//   p_ref   ← p_ref + Rz(yaw_ref) (Δp_eff ⊙ (f, l, u))                Δp = (0.0075, 0.0025, 0.0075) m/step
//   Δp_eff  = Δp e^(−0.75 τ_r) while 0 < τ_r < 7.5 s after the first non-zero status (then Δp again)
//   roll_ref ∈ [−5°, 5°], pitch_ref ∈ [−30°, 0°]   (flying limits; post-fault roll/pitch override them)
//   s_d = s(0), or the post-fault posture of the first faulty jet that has one
//
//   CoM:      (p_d, ṗ_d, p̈_d) = minimum-jerk(p_ref, 1.5 s), p⃛_d = velocity of minimum-jerk(p̈_d, 0.005 s)
//   joints:   s_d,smooth = minimum-jerk(s_d, 0.25 s)
//   attitude: R_s the SO(3) smoother (k_R = 1) of R_ref = Rz Ry Rx(rpy_ref), ω_d = minimum-jerk(ω_s, 0.05 s)
//
// Waypoints are this project's addition for programmatic flight: p_ref and yaw_ref are interpolated
// linearly in time between (t_i, p_i, yaw_i), starting from the raw references when they are set; while
// waypoints are active the pilot's translation and yaw buttons are ignored.
//
// Allocation-free after construction (waypoint storage is reserved; setWaypoints copies into it).
#pragma once

#include <limits>

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"
#include "jetsim/control/flight_controller.hpp"

namespace jetsim::control {

/// The pilot's buttons, each −1, 0 or +1 (spec §5.1: mf, ml, mu, rr, rp, ry).
struct PilotInput {
  int forward = 0;  ///< mf: +1 moves the CoM reference along +x of the yaw frame
  int lateral = 0;  ///< ml: +1 along +y of the yaw frame
  int up = 0;       ///< mu: +1 up
  int roll = 0, pitch = 0, yaw = 0;
  bool takeoff = false;  ///< the take-off button (spec §5.3 "R1"): ground forces down, jets up
  bool land = false;     ///< starts a landing (latched until take-off or a translation/yaw button)
  bool any() const { return forward || lateral || up || roll || pitch || yaw || takeoff || land; }
};

/// What the generator knows about the ground this step.
struct GroundInput {
  bool in_contact = false;   ///< one foot or more on the ground (spec §5.1 clamps)
  Vec3 com = Vec3::Zero();   ///< [m] measured CoM (the standing reference p_land after a touchdown)
  double clearance_m = 1e9;  ///< [m] height of the lowest sole above the ground
  Vec3 rpy = Vec3::Zero();   ///< [rad] measured base roll, pitch, yaw (held on the ground after a failure)
  /// [rad] roll and pitch of the base orientation with which the soles would lie flat: the measured base
  /// orientation turned by the rotation that takes the mean sole normal to the vertical. NaN: unknown.
  double level_roll = std::numeric_limits<double>::quiet_NaN(), level_pitch = std::numeric_limits<double>::quiet_NaN();
  /// [N] the smallest thrust headroom T_max,k − T_k over the healthy jets (measured thrusts); +∞: no limit (a
  /// caller that does not measure it), NaN: a reading is missing (the blend then runs at its slowest). A landing
  /// posture's blend slows while it is small (ReferenceGeneratorSettings::landing_posture_blend_headroom_N).
  double thrust_headroom_N = std::numeric_limits<double>::infinity();
};

/// Named maneuvers of the service and the scenarios' timeline. The paper's "forward" is mf = −1 (the
/// robot's front faces −x of its base frame, spec §5.3); "left" is ml = −1; "yaw_left" is ry = +1
/// (counter-clockwise seen from above; the paper's +70° yaw).
/// "takeoff" holds the take-off button; "land" starts a landing: the CoM reference descends at
/// v = clamp(landing_gain · clearance, landing_speed_min, landing_speed_max), and on the ground it is held
/// at the touchdown CoM (the session then levels the feet and moves the weight onto them).
enum class Maneuver { Hover, Up, Down, Forward, Backward, Left, Right, YawLeft, YawRight, TakeOff, Land };

/// The buttons a maneuver holds.
PilotInput pilotInput(Maneuver maneuver);
/// "up", "down", "forward", "backward", "left", "right", "yaw_left", "yaw_right", "hover", "takeoff", "land".
std::string_view maneuverName(Maneuver maneuver);
/// Parses a maneuver name; returns false when unknown.
bool parseManeuver(std::string_view name, Maneuver& out);
/// Every maneuver name, for messages ("up, down, ...").
std::string maneuverNames();

/// One scheduled maneuver: its buttons are held while start_s < t < end_s (strict, as the spec's script).
struct ManeuverInterval {
  double start_s = 0.0, end_s = 0.0;
  Maneuver maneuver = Maneuver::Hover;
};

/// A waypoint: reach CoM `com_m` and yaw `yaw_rad` at time t_s (absolute simulation time inside the
/// generator; the session converts from "seconds from now").
struct Waypoint {
  double t_s = 0.0;
  Vec3 com_m = Vec3::Zero();
  double yaw_rad = 0.0;
};

/// Post-fault hovering references for one failed jet (the offline optimizer's output, spec §6.6).
struct PostFaultReference {
  int jet = -1;            ///< 0-based jet index
  Eigen::VectorXd s;       ///< [rad] joint positions (controlled-joint order)
  double roll_rad = 0.0;   ///< base roll reference
  double pitch_rad = 0.0;  ///< base pitch reference
  std::string source;      ///< file it came from (for messages and the summary)
  /// a landing posture: the CoM is over w_L c_L + w_R c_R of the left and right soles' centres
  Eigen::Vector2d com_sole_weights = Eigen::Vector2d(0.5, 0.5);
};

struct ReferenceGeneratorSettings {
  double Ts = 0.01;                                   ///< [s] control period
  Vec3 step_m = Vec3(0.0075, 0.0025, 0.0075);         ///< Δp per step (x, y, z of the yaw frame)
  Vec3 step_rpy_deg = Vec3(0.15, 0.35, 0.35);         ///< Δrpy per step [deg]
  double fault_slowdown_rate = 0.75;                  ///< [1/s] Δp ← Δp e^(−rate τ_r)
  double fault_slowdown_s = 7.5;                      ///< [s] how long translations are slowed
  double roll_limit_deg = 5.0;                        ///< |roll_ref| ≤ this
  double pitch_min_deg = -30.0, pitch_max_deg = 0.0;  ///< pitch_ref range
  double com_settling_s = 1.5;                        ///< minimum-jerk T of the CoM reference
  double jerk_settling_s = 0.005;                     ///< minimum-jerk T producing p⃛_d
  double joint_settling_s = 0.25;                     ///< minimum-jerk T of s_d
  double omega_settling_s = 0.05;                     ///< minimum-jerk T of ω_d
  double rotation_gain = 1.0;                         ///< k_R of the SO(3) smoother
  std::vector<PostFaultReference> post_fault;         ///< empty: the paper's "without references"
  /// Landing postures after a failure (this project; `jetsim refgen --landing`: level soles under the CoM that
  /// three jets can hold). While landing with a faulty jet that has one, the raw postural and roll/pitch
  /// references move from their values at the landing's start to it, linearly in the blend's progress β, over
  /// landing_posture_blend_s (up to landing_posture_blend_max_s while the healthy jets lack thrust headroom), and
  /// the descent waits landing_posture_settle_s more (docs/ground.md, "Landing after a failure").
  std::vector<PostFaultReference> landing_after_fault;
  double landing_posture_blend_s = 4.0;  ///< [s]
  /// The blend advances at rate g / landing_posture_blend_s, g = clamp(h / this, g_min, 1) with h the healthy jets'
  /// smallest thrust headroom (GroundInput::thrust_headroom_N) and g_min = blend_s / blend_max_s: with saturated
  /// jets the robot cannot follow the blend, so it waits (0: g = 1, a blend of blend_s always;
  /// docs/decisions/017-blend-waits-for-headroom.md).
  double landing_posture_blend_headroom_N = 10.0;  ///< [N]
  double landing_posture_blend_max_s = 8.0;        ///< [s] the slowest blend (≥ landing_posture_blend_s)
  double landing_posture_settle_s = 1.0;           ///< [s]
  // ground (spec §5.1): on one foot or more roll_ref = pitch_ref = 0 and p_ref stays in p_land + box
  Vec3 ground_box_min_m = Vec3(-0.02, -0.02, -0.01), ground_box_max_m = Vec3(0.02, 0.02, 0.25);
  // landing (this project): descent speed of the raw CoM reference from the sole clearance
  double landing_gain = 0.6;  ///< [1/s] v = gain · clearance, clamped to the range below
  /// [m/s] 0.05: the last decimetre is flown slowly, so a sole meets the ground softly and does not bounce off
  /// (docs/decisions/009-descent-speed.md)
  double landing_speed_min = 0.05;
  double landing_speed_max = 0.4;  ///< [m/s]
  /// The feet-levelling task (flight_controller.hpp) fades in while landing from this sole clearance
  /// down to the second one, where it has its full weight [m].
  double feet_level_start_m = 1.0, feet_level_full_m = 0.4;
  /// The same window while a jet status is ≠ 0. A failure leaves the base tilted, and levelling the soles from
  /// 1.0 m swung the legs so fast that the three-jet balance broke (docs/decisions/014-levelling-after-failure.md).
  double feet_level_start_after_fault_m = 1.7, feet_level_full_after_fault_m = 1.0;
  /// On the ground after a landing, the roll/pitch reference is the attitude with level soles
  /// (GroundInput::level_roll/pitch) instead of 0, taken without the rotational smoother.
  bool stand_on_level_soles = true;
  void validate() const;  ///< positive periods and steps, ordered limits; throws InputError naming the field
};

/// Third-order minimum-jerk filter of spec §5.2 (Tustin at Ts), vector-valued: position, velocity and
/// acceleration outputs of F(s) = −a/(s³ − c s² − b s − a).
class MinimumJerkFilter {
 public:
  MinimumJerkFilter() = default;
  MinimumJerkFilter(int size, double settling_time_s, double Ts);
  void reset(const Eigen::VectorXd& y0);  ///< steady state at y0
  void step(const Eigen::VectorXd& x);    ///< one sample
  const Eigen::VectorXd& position() const { return y_[0]; }
  const Eigen::VectorXd& velocity() const { return yv_[0]; }
  const Eigen::VectorXd& acceleration() const { return ya_[0]; }
  int size() const { return size_; }

 private:
  int size_ = 0;
  double den_[4] = {1, 0, 0, 0}, num_p_[4] = {}, num_v_[4] = {}, num_a_[4] = {};
  Eigen::VectorXd x_[4], y_[4], yv_[4], ya_[4];  // index 0 = newest
};

/// Raw (unsmoothed) references of the last step, for logs and the dashboard.
struct RawReferences {
  Vec3 p_ref = Vec3::Zero();
  Vec3 rpy_ref = Vec3::Zero();
  Eigen::VectorXd s_d;
  int post_fault_jet = -1;       ///< jet whose post-fault references are in use, −1 none
  int landing_posture_jet = -1;  ///< jet whose landing posture is in use, −1 none
  Eigen::Vector2d landing_com_sole_weights = Eigen::Vector2d(0.5, 0.5);  ///< that posture's (left, right) weights
};

class ReferenceGenerator {
 public:
  using Settings = ReferenceGeneratorSettings;
  /// Throws InputError on invalid settings or post-fault references of the wrong size / jet index.
  ReferenceGenerator(int n_joints, int n_jets, const ReferenceGeneratorSettings& settings = {});

  /// Initial CoM, base orientation and posture s(0) (the nominal postural reference); clears waypoints,
  /// the fault timer and every filter.
  void reset(const Vec3& com, const Mat3& R_WB, const Eigen::VectorXd& s0);
  /// Replaces the waypoints (sorted by time; at most capacity() of them: extra ones are an InputError).
  /// Interpolation starts at time `now` from the current raw references.
  void setWaypoints(double now, const std::vector<Waypoint>& waypoints);
  void clearWaypoints();
  bool waypointsActive() const { return waypoint_count_ > 0; }
  static constexpr int capacity() { return 64; }

  /// One control step at time t (Appendix C steps 6–7): raw references from the buttons and the per-jet
  /// status, then smoothing. Writes every field of `out` (s_d resized beforehand by the caller).
  void step(double t, const PilotInput& pilot, const Eigen::VectorXi& jet_status, FlightReferences& out);
  /// The same with the ground state (contact clamps, landing descent).
  void step(double t, const PilotInput& pilot, const Eigen::VectorXi& jet_status, const GroundInput& ground,
            FlightReferences& out);
  /// A landing is under way (or finished: the robot stands), until take-off or a translation/yaw button.
  bool landing() const { return landing_; }
  /// Weight scale [0, 1] of the feet-levelling task this step (0 unless landing in the air).
  double feetLevel() const { return feet_level_; }

  const RawReferences& raw() const { return raw_; }
  const ReferenceGeneratorSettings& settings() const { return settings_; }
  double faultTimer() const { return tau_r_; }

 private:
  ReferenceGeneratorSettings settings_;
  int nj_ = 0, K_ = 0;
  RawReferences raw_;
  Eigen::VectorXd s0_;
  double tau_r_ = 0.0;
  bool initialized_ = false;
  MinimumJerkFilter com_filter_, jerk_filter_, joint_filter_, omega_filter_;
  Mat3 R_s_ = Mat3::Identity();
  Eigen::VectorXd tmp3_, tmpj_;
  std::vector<Waypoint> waypoints_;  // reserved capacity(); [0] is the start point
  int waypoint_count_ = 0;
  Vec3 p_land_ = Vec3::Zero();
  bool in_contact_ = false, landing_ = false;
  Vec3 rpy_land_ = Vec3::Zero();
  double feet_level_ = 0.0;
  // landing posture after a failure: the blend (its jet, progress, start values and last values) and the
  // roll/pitch references before it (restored when the landing posture no longer applies)
  bool landing_blend_active_ = false;
  int landing_blend_jet_ = -1;
  double landing_beta_ = 0.0;          // blend progress β ∈ [0, 1]
  double landing_blend_done_t_ = 0.0;  // when β reached 1
  Eigen::VectorXd landing_s_from_, landing_s_last_;
  double landing_roll_from_ = 0.0, landing_pitch_from_ = 0.0, landing_roll_last_ = 0.0, landing_pitch_last_ = 0.0;
  double landing_roll_before_ = 0.0, landing_pitch_before_ = 0.0;
};

}  // namespace jetsim::control
