// Momentum-based QP flight controller with fault awareness (controller-spec §4.1–§4.9, Appendix C step 8;
// paper §IV-B). Flight only (no contacts): every 10 ms it solves
//
//     min_u ½ uᵀ H u + gᵀ u     s.t.  tanh rate bounds (§4.7),     u = (Ṫ (K jets), ṡ (n joints))
//
// with the cost of §4.6:
//   W_mom ·½‖Ã Ṫ + B̃ ṡ + δ̃‖²                 momentum task: linear rows §4.2, angular rows §4.4 (body frame)
//   150   ·½‖ᵇJ_H ṡ + (ᵇI_c − I_0) ω‖²         angular-momentum consistency (§4.4)
//   5     ·(½‖ṡ‖² + ṡᵀ K_s (s − s_d))           postural
//   10    ·½‖ṡ‖²,  0.01·½‖Ṫ‖²                   joint-velocity and thrust-rate minimisation
//   H ← ½(H + Hᵀ) + 10⁻⁴·𝟙
// The thrust-bound decay and W_mom schedule of §4.8 react to the per-jet status (0 healthy, 1 fault,
// 2 off) handed in by the caller (the detector, core/fault, is not a dependency of this module).
// Failure handling of §4.9: on a QP failure the previous u is kept and counted.
//
// Notation (spec §1.3): m total mass, p_G CoM, J_CMM = [J_Lb | J_Ls] centroidal momentum matrix, A(q) jet
// map (6×K), Λ = [Λ_b | Λ_s] its derivative (6×nv), I_c locked centroidal inertia (world), R_B = R_WB.
// Everything is preallocated in the constructor; step() does not allocate.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"
#include "jetsim/control/contact.hpp"
#include "jetsim/control/input_bounds.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/qp/qp.hpp"
#include "jetsim/signals/actuator_command.hpp"
#include "jetsim/signals/engine_model.hpp"
#include "jetsim/signals/jet_status.hpp"
#include "jetsim/signals/sensor_readings.hpp"

namespace jetsim::control {

inline constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// Controller joint limit [deg] for one joint, by name (spec §4.7 table, "scaled (used)" column).
struct JointLimitDeg {
  std::string joint;
  double lower_deg = 0.0;
  double upper_deg = 0.0;
};

/// The §4.7 table of scaled controller joint limits [deg] (torso ×0.7, arms ×0.8, legs ×0.2).
std::vector<JointLimitDeg> specJointLimitsDeg();

/// The flight QP's tasks and weights: linear momentum (§4.2), attitude (§4.4), postural and the weights (§4.6).
struct TaskSettings {
  // ---- linear momentum task (§4.2) -----------------------------------------------------------------
  Vec3 K_P = Vec3::Constant(15.0);                   ///< [1/s] gain on m(p_G − p_d) (per axis)
  Vec3 K_D = Vec3::Constant(2.0 * std::sqrt(15.0));  ///< 2√K_P
  double K_O = 10.0;                                 ///< auxiliary-state gain; K̃ = K_P + 1/K_O + K_D
  // ---- attitude task (§4.4) ------------------------------------------------------------------------
  Vec3 c0 = Vec3::Constant(50.0);   ///< attitude-error gain
  Vec3 c1 = Vec3::Constant(125.0);  ///< angular-momentum-error gain
  // ---- postural (§4.6) -----------------------------------------------------------------------------
  /// K_s [1/s] per joint (size n_joints); empty = the spec's diag(2,2,2, 1.3333×8, 2×12) for 23 joints,
  /// or 2 everywhere for another joint count.
  Eigen::VectorXd K_s;
  // ---- QP weights (§4.6) ---------------------------------------------------------------------------
  double weight_momentum = 10.0;      ///< W_mom (nominal; scheduled by `schedule` after a fault)
  double weight_consistency = 150.0;  ///< angular-momentum consistency
  double weight_postural = 5.0;
  double weight_joint_velocity = 10.0;
  double weight_thrust_rate = 0.01;  ///< every jet (arms and chest alike)
  /// ½‖ṡ − ṡ*_prev‖² in flight (0 = the spec): damps a step-to-step alternation of the joint-velocity command
  /// (docs/architecture.md, "After a fault: the softer CoM loop").
  double weight_joint_velocity_change = 0.0;
  double hessian_regularization = 1e-4;
  void validate() const;
};

/// The rate bounds (§4.7).
struct BoundSettings {
  double thrust_rate_max_Nps = 100.0;                  ///< Ṫ_max [N/s]
  double joint_velocity_max_radps = 45.0 * kDegToRad;  ///< ṡ_max [rad/s]
  double epsilon_T = 2.0;                              ///< [1/N]
  double epsilon_s = 5.0;                              ///< [1/rad]
  /// Controller joint limits [deg] by joint name; joints not listed get the model's limits scaled by
  /// the §4.7 factor of their group (torso_* 0.7, *shoulder*/*elbow* 0.8, otherwise 0.2).
  std::vector<JointLimitDeg> joint_limits_deg = specJointLimitsDeg();
  /// T_max [N] per jet; empty = the model's jets' max_thrust_N.
  Eigen::VectorXd thrust_max_N;
  /// Ṫ* also inside the engine's steady rate envelope at the estimated thrust (signals::rateEnvelope of the
  /// identified model under `engine_tracker`); false = the spec's tanh bounds alone (docs/architecture.md
  /// "Engine-aware detection and control").
  bool engine_rate_envelope = false;
  signals::ThrustRateTracker engine_tracker{};
  void validate() const;
};

/// Fault awareness (§4.8).
struct FaultScheduleSettings {
  /// W_mom → W_mom/α over ramp_s, held to hold_s, back over ramp_s (α 10, 0.5 s, 5 s). Its `nominal` is
  /// ignored: weight_momentum is the nominal weight.
  WeightSchedule schedule{};
  double thrust_bound_decay_rate = 10.0;  ///< [1/s] faulty jet: T_max,k^eff = T_max,k·exp(−rate·τ_f)
  /// Once a fault is declared, K_P → K_P·scale, and it stays (1 = the spec): a softer
  /// CoM loop leaves the three remaining jets the moment to hold the attitude (docs/architecture.md, "After a
  /// fault: the softer CoM loop").
  double K_P_after_fault_scale = 1.0;
  void validate() const;
};

/// The contact phase while both feet stand (§4.11, docs/ground.md).
struct ContactPhaseSettings {
  double weight_feet_velocity = 150.0;  ///< ‖J_F ν(ṡ)‖² of both soles while standing
  /// While standing, the joints between the base and the soles are held (ṡ bounds 0): the spec's feet
  /// velocity task then only sees the base. Moving the legs against the measured base motion rocked the robot
  /// off its soles during the take-off ramp (docs/decisions/006-contact-qp-departures.md).
  bool hold_legs_in_contact = true;
  double weight_contact_rate = 0.001;      ///< ½‖ḟ_c‖²
  double contact_rate_max = 100.0;         ///< [N/s, N m/s] |ḟ_c,i| bound of every component
  double takeoff_epsilon_step = 0.05;      ///< ε_to increment per step while taking off
  double takeoff_force_threshold_N = 2.5;  ///< take-off drives f̂_z down while both exceed this
  double contact_rate_deadzone = 1e-5;     ///< |ḟ_c,i*| below this is not integrated
  /// f̂_c each step: true = the measured feet wrenches (this project's default: the joint servo tracks
  /// the planned wrench only weakly, so an integrated f̂_c drifts away from the real ground force;
  /// docs/decisions/006-contact-qp-departures.md); false = the spec's integral of ḟ_c*, reset from the measured
  /// vertical forces when contact begins.
  bool contact_wrench_from_measurement = true;
  /// With f̂_c measured: the measured wrench of a loaded foot (f_z > contact_load_N) is first projected onto
  /// the sole's rows (the nearest wrench they allow, torques weighted by (1/0.1 m)²), so that every planned
  /// wrench f̂_c + Ts ḟ_c of a loaded foot satisfies them (impacts, scuffs and a servo that squeezes the ground
  /// break them on the measured wrench; docs/decisions/007-contact-wrench-projection.md). false: the measurement
  /// as it is, rows it breaks may only not get worse.
  bool contact_wrench_projection = true;
  double contact_load_N = 3.5;  ///< [N] a foot with more measured f_z is loaded (spec §5.3's contact threshold)
  /// Friction-cone, torsional and CoP rows imposed on f̂_c + Ts ḟ_c (the scenario hands the same rows to the
  /// plant's balancing servo, which picks the standing wrenches inside them).
  ContactWrenchSettings rows{};
  /// w·½‖A_ω (Ṫ + k T)‖² while standing: the jets' moment about the CoM decays at rate k. With f̂_c
  /// measured, the ground answers any jet moment at once, so without this term the split of the moment
  /// between jets and ground is unobservable to the momentum task and drifts until a sole tips
  /// (docs/decisions/006-contact-qp-departures.md).
  double weight_contact_jet_moment = 100.0;
  double contact_jet_moment_gain = 5.0;  ///< [1/s] k
  std::string left_sole_frame = "l_sole", right_sole_frame = "r_sole";
  void validate() const;
};

/// Settling after a landing: the weight moves from the jets onto the feet (docs/ground.md "The settle").
struct SettleSettings {
  double settle_epsilon_step = 0.05;  ///< ε_land increment per step while the weight moves to the feet
  double settle_rate_max = 40.0;      ///< [N/s] the vertical ground-force rate a settling step asks for, per foot
  double settle_idle_thrust_N = 2.0;  ///< settling ends when every jet is at or below this thrust [N]
  /// [1/s] > 0: settling fixes Ṫ_k = −rate·T_k (every jet decays alike, so the jets' moment pattern of the
  /// hover is kept while the ground takes the weight); 0: the ground-force ramp above instead.
  double settle_thrust_decay_rate = 1.0;
  /// [N/s] ≥ 0: the decay never asks less than this, Ṫ_k = −max(rate·T_k, floor) (down to 0 N): the
  /// exponential's tail, where the feet already carry most of the weight, ends in finite time (0: none;
  /// docs/decisions/008-settle-throttle-down.md).
  double settle_thrust_decay_floor_Nps = 25.0;
  /// Settling: the momentum task's angular rows are weighted by (jets' share of the weight)^power — the
  /// jets' authority over the attitude vanishes as they throttle down, and the QP then only moved the arms
  /// against the measured ground wrench, which rocked the robot from foot to foot (0: no fade;
  /// docs/decisions/008-settle-throttle-down.md).
  double settle_momentum_fade_power = 0.5;
  /// Settling: the linear rows get this fraction of the angular rows' weight. Standing, the feet carry any
  /// force; with the jets fixed, the linear rows asked the arms to tilt the jets against every measured
  /// ground-force transient (docs/decisions/008-settle-throttle-down.md).
  double settle_linear_weight_scale = 0.0;
  /// Settling with a jet lost (a jet status ≠ 0 when the contact began): the three jets' hover posture leaves the CoM
  /// off the soles' centre, so a uniform throttle-down tips the robot over a sole edge
  /// (docs/decisions/013-shared-settle.md). Instead the jets carry the share of the weight the soles cannot balance:
  ///  - jets' moment about c (the mid-point of the soles' CoP-rectangle centres; world x, y) → the jets' share of
  ///    the weight's moment about c, so that the soles' load acts under the CoM:
  ///    w_c·½‖P_xy (B Ṫ + Λ_B ν + k (B T − σ_J M_g))‖², B = A_ω + S(p_G − c) A_l, Λ_B = Λ_ω + S(p_G − c) Λ_l (the
  ///    jets move with the arms), M_g = (p_G − c) × m g e_z, σ_J = clamp(e_zᵀ A_l T / m g, 0, 1) (1 without
  ///    settle_moment_follows_jet_share: the soles' load then acts at c whatever its size); the yaw row keeps the
  ///    jets' moment about the CoM decaying as in the healthy settle (weight_contact_jet_moment);
  ///  - the jets' vertical force decays at σ·r_s: w_d·½(e_zᵀ A_l (Ṫ + σ r_s T))², σ = 1 while the worst loaded
  ///    sole's measured CoP (low-passed, 0.2 s) stays within ratio_lo of the rectangle's half-extent from its
  ///    centre, 0 beyond ratio_hi (the throttle-down stops), linear in between.
  /// false: the healthy settle (fixed Ṫ = −r T) after a failure too.
  bool settle_share_after_fault = true;
  double weight_settle_cop = 300.0;  ///< w_c
  double settle_cop_gain = 5.0;      ///< [1/s] k
  double weight_settle_decay = 1.0;  ///< w_d
  // ratio_lo, ratio_hi [-] (hi > lo); with the moment following the jets' share the CoP may go further out, the
  // throttle-down stopping only at the edge (docs/decisions/024-landing-hands-the-weight-to-the-soles.md, 025)
  double settle_cop_ratio_lo = 0.8;
  double settle_cop_ratio_hi = 1.0;
  bool settle_moment_follows_jet_share = true;  ///< σ_J above (false: the jets' moment → M_g, decision 013)
  double settle_shared_decay_rate = 2.0;        ///< [1/s] r_s
  bool settle_shared_holds_posture = true;      ///< every joint held (ṡ = 0): only the thrusts share the load
  /// Settling after a landing, the command asks the joint servo to let its velocity-error integral leak
  /// (ActuatorCommand::joint_integral_leak, time constant in control::JointServoSettings): with both feet down the
  /// legs close a kinematic chain, and the integral of errors the stance cannot undo rocked landed robots heel
  /// to toe until they fell (docs/decisions/011-servo-integral-leak.md). false: the integral is kept.
  bool settle_joint_integral_leak = true;
  void validate() const;
};

/// Feet levelling and centring before a touchdown, the legs' landing limits (docs/ground.md "Landing").
struct LandingSettings {
  double weight_feet_level = 200.0;  ///< ‖P_xy(J_F,ω ν(ṡ)) − k φ‖² per sole, scaled by ContactCommand::feet_level
  double feet_level_gain = 4.0;  ///< [1/s] k: sole tilt φ = z_F × e_z decays at this rate
  /// Feet under the CoM before a touchdown (scaled by ContactCommand::feet_level like the levelling):
  /// ‖P_xy (J_G − J_c) ν(ṡ) + k (p_G − c)‖², c the mid-point of the two soles' CoP-rectangle centres. A base
  /// tilted by a failure swings the legs off the vertical below the CoM; standing, the CoM must be over the soles.
  /// Off by default (0): it did not make healthy landings stand more often, and after a failure its leg motion
  /// upset the three-jet balance during the descent (docs/decisions/010-feet-centring.md).
  double weight_feet_centring = 0.0;
  double feet_centring_gain = 2.0;  ///< [1/s] k
  /// The feet-centring weight while the postural reference is a landing posture (ContactCommand::
  /// landing_posture). The posture puts the CoM over level soles; the levelling task alone leaves the legs
  /// free to level the soles anywhere under it (docs/decisions/015-landing-posture-arm-jet.md).
  double weight_feet_centring_landing_posture = 1000.0;
  /// The same for a landing posture that puts the CoM near one sole (ContactCommand::com_sole_weights off the
  /// mid-point; refgen --landing-com-over-sole, after a back-jet loss), toward a point nearer the middle than the
  /// posture's: the weights (w, 1 − w) become (w − δ, 1 − w + δ) for the sole with w > ½, δ below. Both soles then
  /// take a share of the weight once the jets throttle down (docs/decisions/025-back-jet-landing-on-both-soles.md).
  double weight_feet_centring_one_sole_posture = 1000.0;
  double feet_centring_one_sole_shift = 0.08;  ///< δ ∈ [0, ½]
  /// While landing, the joints between the base and the soles get this fraction of the model's limits
  /// instead of the §4.7 ones (legs ×0.2 keep the feet from levelling under a base tilted by a failure).
  double landing_leg_limit_scale = 0.9;
  /// [deg] With ContactCommand::landing_posture, the joint limits contain the postural reference ± this.
  double landing_posture_limit_margin_deg = 5.0;
  void validate() const;
};

/// What the controller believes of its state beyond the readings (docs/architecture.md "The thrust estimate").
struct EstimationSettings {
  /// κ of the thrust estimate T̂ ← P(T̂ + Ts Ṫ*) + κ (T_meas − P(T̂ + Ts Ṫ*)), P the clamp to [0, T_max]:
  /// 1 uses the measured thrust as the spec does; smaller filters the thrust sensor's noise through the
  /// commanded rate the turbines integrate.
  double thrust_observer_gain = 1.0;
  /// [N] an innovation |T_meas − prediction| above this takes the reading as it is (a fault, a turbine
  /// that does not follow its command).
  double thrust_observer_gate_N = 2.0;
  /// [1/s] bandwidth K_o of the wrench estimate d̂, the constant wrench the model misses (a mass or CoM error, a
  /// weak jet): ḋ̂ = K_o (L̇_meas − L̇_model − d̂), added to the momentum rates of §4.2 and §4.4 in flight. 0 = off
  /// (the spec; docs/architecture.md, "The wrench estimate").
  double wrench_observer_gain = 0.0;
  void validate() const;
};

struct FlightControllerSettings {
  TaskSettings tasks;
  EstimationSettings estimation;
  BoundSettings bounds;
  FaultScheduleSettings fault;
  ContactPhaseSettings contact;
  SettleSettings settle;
  LandingSettings landing;
  double Ts = 0.01;       ///< [s] control period (τ_f increment)
  double gravity = 9.81;  ///< [m/s²]
  qp::Settings qp{};

  /// Throws InputError naming the field on a non-finite, non-positive (gains, Ts, g, limits) or negative
  /// (weights) value, inconsistent joint limits or a non-positive-definite regularisation.
  void validate() const;
};

/// References of one step (spec §5.2 outputs): CoM trajectory, attitude, joint posture.
struct FlightReferences {
  Vec3 p_d = Vec3::Zero();        ///< [m] CoM position (world)
  Vec3 p_d_dot = Vec3::Zero();    ///< [m/s]
  Vec3 p_d_ddot = Vec3::Zero();   ///< [m/s²]
  Vec3 p_d_dddot = Vec3::Zero();  ///< [m/s³]
  Mat3 R_d = Mat3::Identity();    ///< desired base orientation R_WB,d
  Vec3 omega_d = Vec3::Zero();    ///< [rad/s] desired body angular velocity (body axes)
  Eigen::VectorXd s_d;            ///< [rad] desired joint positions (n_joints)
};

/// What the controller is told about the ground this step (FlightModeSupervisor decides it, docs/ground.md "Flight
/// modes").
struct ContactCommand {
  bool both_feet = false;   ///< feetContactIsActive: the contact QP (39 variables for the 23-DoF robot) runs
  bool takeoff = false;     ///< the take-off button: drive the ground forces down, the jets up (§4.11)
  bool settle = false;      ///< after a touchdown: drive the ground forces up until the jets are at idle
  double feet_level = 0.0;  ///< [0, 1] weight scale of the feet-levelling task (flight only)
  bool landing = false;     ///< a landing is under way: the legs get their landing limits
  /// The postural reference is a landing posture after a failure (ReferenceGenerator, `landing_after_fault`):
  /// every joint's limits widen to contain s_d ± landing_posture_limit_margin_deg (the widening stops at the
  /// model's range; a limit is never narrowed).
  bool landing_posture = false;
  /// The point the feet-centring task keeps the CoM over, c = w_L c_L + w_R c_R of the soles' CoP-rectangle
  /// centres: the landing posture's weights (ReferenceGenerator), the mid-point otherwise.
  Eigen::Vector2d com_sole_weights = Eigen::Vector2d(0.5, 0.5);
};

struct FlightDiagnostics {
  double t = 0.0;
  double linear_momentum_error = 0.0;   ///< ‖l − m ṗ_d‖ [kg m/s] (paper Fig. momentum error)
  double angular_momentum_error = 0.0;  ///< ‖k_G − R_d I_0 ω_d‖ [kg m²/s] (world, spec §4.4 visualization)
  double com_error = 0.0;               ///< ‖p_G − p_d‖ [m]
  double attitude_error = 0.0;          ///< ‖skv(R_dᵀ R_B)‖ [-]
  double task_residual = 0.0;           ///< ‖Ã Ṫ + B̃ ṡ + δ̃‖ at the applied u
  qp::Status qp_status = qp::Status::Solved;
  int qp_iterations = 0;
  double qp_solve_time_us = 0.0;
  double weight_momentum = 0.0;  ///< W_mom used this step
  double tau_f = 0.0;            ///< fault timer after this step [s]
  bool contact_qp = false;       ///< the contact QP ran this step
  /// f̂_c after this step: the integrated commanded feet wrenches (left 6, right 6; mixed, about the soles)
  Eigen::Matrix<double, 12, 1> contact_wrench = Eigen::Matrix<double, 12, 1>::Zero();
  double contact_row_violation = 0.0;    ///< max (C f̂_c − d) over the contact rows (≤ 0: all hold)
  bool shared_settle = false;            ///< this step settled with the shared settle (a jet lost)
  double settle_sigma = 0.0;             ///< its throttle-down factor σ ∈ [0, 1] (0 when not sharing)
  double sole_tilt_rad[2] = {0.0, 0.0};  ///< angle between each sole's normal and the world vertical
  long qp_failures = 0;                  ///< total failed solves since construction
};

/// Where each block of a QP's decision vector sits, read once from the problem's named slices: the flight QP's
/// u = (Ṫ, ṡ) and the contact QP's u = (Ṫ, ḟ_c, ṡ) (no "f_c_dot" slice: f_c_dot = −1).
struct DecisionLayout {
  int T_dot = 0, f_c_dot = -1, s_dot = 0;
  int jets = 0, joints = 0;
  static DecisionLayout of(const qp::Problem& problem);
};

class FlightController {
 public:
  using Settings = FlightControllerSettings;
  using References = FlightReferences;
  using Diagnostics = FlightDiagnostics;

  /// The model must outlive the controller. Throws InputError on invalid settings or sizes.
  FlightController(const model::RobotModel& model, const FlightControllerSettings& settings = {});

  /// Starts over: τ_f = 0, u = 0, cold QP. I_0 (body-frame locked inertia) is frozen at the FIRST call
  /// only (spec §4.4: "at the very first controller call"); later resets keep it. step() calls it if
  /// it has never been called.
  void reset(const signals::SensorReadings& readings);

  /// One control step. jet_status: per jet signals::JetStatus (0 healthy, 1 fault, 2 off: the paper's; 3 sensor
  /// fault: flown as healthy; 4 degraded: flown at setJetCapacity's fraction; 5 stuck: not commanded). Writes
  /// u = (Ṫ*, ṡ*) into `out`
  /// (resized if needed: size it beforehand for allocation-free use).
  void step(double t, const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
            const FlightReferences& references, signals::ActuatorCommand& out, FlightDiagnostics& diag);
  /// The same with the ground: contact.both_feet selects the contact QP (u = (Ṫ, ḟ_c, ṡ), §4.11) and
  /// integrates f̂_c (reset from the measured feet forces when contact begins).
  void step(double t, const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
            const FlightReferences& references, const ContactCommand& contact, signals::ActuatorCommand& out,
            FlightDiagnostics& diag);
  /// The share of its healthy thrust each jet delivers (the detector's estimate; 1 = healthy), used for the jets
  /// of status 4: effective T_max = fraction · T_max, and the command is the planned thrust rate / fraction.
  /// Values are clamped to [0.05, 1]. Throws InputError on a size mismatch.
  void setJetCapacity(const Eigen::VectorXd& fraction);
  /// False when the model has no sole frames (the contact QP is then unavailable).
  bool hasFeet() const { return sole_frame_[0] >= 0 && sole_frame_[1] >= 0; }
  const qp::Problem& contactProblem() const { return problem_c_; }
  const Eigen::VectorXd& contactSolution() const { return u_c_; }
  /// Contact-QP task rows [Ã B̃] (6×(K+12+n)) and δ̃ of the last contact step.
  const Eigen::MatrixXd& contactTaskMatrix() const { return task_Bc_; }
  /// d(p_G − c)_xy/dν of the last landing step's feet-centring task (2 × (6 + n), world axes).
  const Eigen::Matrix<double, 2, Eigen::Dynamic>& feetCentringJacobian() const { return centring_J_; }
  const Eigen::Matrix<double, 12, 1>& contactWrench() const { return f_c_; }
  const ContactWrenchConstraints& contactConstraints() const { return contact_rows_; }

  // ---- inspection (tests, dashboard) --------------------------------------------------------------
  const FlightControllerSettings& settings() const { return settings_; }
  const qp::Problem& problem() const { return problem_; }
  const Eigen::VectorXd& solution() const { return u_; }  ///< u applied at the last step
  /// Task rows [Ã B̃] (6×n) and δ̃ (6) of the last step: task is [Ã B̃] u + δ̃ = 0.
  const Eigen::MatrixXd& taskMatrix() const { return task_B_; }
  const Vec6& taskOffset() const { return task_b_; }
  /// ᵇL̈* of the last step (body axes).
  const Vec3& desiredBodyAngularMomentumAcceleration() const { return bL_ddot_star_; }
  const Mat3& frozenInertia() const { return I0_; }                         ///< I_0
  const Eigen::VectorXd& jointLowerLimits() const { return s_min_; }        ///< [rad]
  const Eigen::VectorXd& jointUpperLimits() const { return s_max_; }        ///< [rad]
  const Eigen::VectorXd& effectiveThrustMax() const { return T_max_eff_; }  ///< T_max,k^eff of the last step
  const Eigen::VectorXd& thrustEstimate() const { return T_; }              ///< T̂ the last step used [N]
  const dynamics::FloatingBaseDynamics& dynamics() const { return dyn_; }
  double faultTimer() const { return tau_f_; }
  /// d̂, the wrench the model misses (world-aligned, about the CoM; zero while the estimate is off).
  const Vec6& wrenchEstimate() const { return wrench_hat_; }
  long failureCount() const { return failures_; }

 private:
  /// What the QP tasks of one step read beyond the controller's state.
  struct TaskInputs {
    const FlightReferences& ref;
    double W_mom;
    const ContactCommand& contact;
    const Eigen::MatrixXd& B;  // momentum task rows [Ã B̃] over this QP's decision vector
    const Vec6& b;             // δ̃
    bool shared_settle;        // contact QP: the shared settle runs this step
  };
  /// A QP task adds its terms to a problem it does not own, at the offsets of the layout (tasks.cpp).
  using Task = void (FlightController::*)(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);
  struct NamedTask {
    const char* name;
    Task add;
  };
  static const NamedTask kFlightTasks[];   // the flight QP, in the order its terms are added
  static const NamedTask kContactTasks[];  // the contact QP

  // the stages of step()
  void checkInputs(const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
                   const FlightReferences& references, const ContactCommand& contact) const;
  void readState(const signals::SensorReadings& readings);
  void estimateThrust(const Eigen::VectorXd& measured);  // T_ ← T̂ (docs/architecture.md "The thrust estimate")
  /// c: the share of its command's thrust jet k delivers this step (its capacity when degraded, else 1).
  double deliveredShare(int k) const {
    return status_[k] == static_cast<int>(signals::JetStatus::Degraded) ? capacity_[k] : 1.0;
  }
  bool stuck(int k) const { return status_[k] == static_cast<int>(signals::JetStatus::Stuck); }
  void estimateWrench(const ContactCommand& contact);  // d̂ (docs/architecture.md "The wrench estimate")
  void updateJointRanges(const FlightReferences& references, const ContactCommand& contact);
  void updateContact(const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
                     const ContactCommand& contact);
  void buildLinearMomentumTask(const FlightReferences& ref);
  void buildAttitudeTask(const FlightReferences& ref);
  double updateFaultSchedule(const Eigen::VectorXi& jet_status);
  void solveFlight(const FlightReferences& ref, double W_mom, const ContactCommand& contact);
  void solveContactPhase(const FlightReferences& ref, double W_mom, const ContactCommand& contact);
  void writeCommand(const ContactCommand& contact, signals::ActuatorCommand& out) const;
  void solveKeepingLast(qp::ActiveSetSolver& solver, const qp::Problem& problem, bool& warm, Eigen::VectorXd& u);
  void writeDiagnostics(double t, const FlightReferences& ref, double W_mom, FlightDiagnostics& diag) const;
  void initJointLimits();
  void addTasks(const NamedTask* tasks, qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);

  // tasks shared by both QPs (tasks.cpp)
  void momentumTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);     // §4.5: W‖B u + b‖²
  void consistencyTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);  // §4.5: ᵇJ_H ṡ
  void posturalTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);     // §4.5: ṡ → −K_s s̃
  void thrustRateTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);   // ‖Ṫ‖²
  void jointVelocityChangeTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);  // ‖ṡ − ṡ*_prev‖²
  void symmetriseTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);  // §4.6: ½(H+Hᵀ) + ε𝟙
  /// §4.7: tanh-modulated rate bounds of Ṫ and ṡ (while standing, `hold` joints get ṡ = 0).
  void addRateBounds(qp::Problem& P, const DecisionLayout& L, bool hold_legs, bool hold_all) const;
  // flight-only task
  void feetLevellingTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);  // landing: soles flat
  // contact-phase tasks and rows (contact_phase.cpp)
  void contactRateTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);   // ‖ḟ_c‖²
  void settleTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);        // jets' moment
  void feetVelocityTask(qp::Problem& P, const DecisionLayout& L, const TaskInputs& in);  // J_F ν → 0
  void addContactRateBounds(qp::Problem& P, const DecisionLayout& L, const ContactCommand& contact, bool shared);
  void addContactRows(qp::Problem& P, const DecisionLayout& L);
  void buildContactMomentumRows(const ContactCommand& contact);
  void updateFeet(bool jacobians);
  void solveContact();
  /// Settling with a jet lost: the jets keep the share of the weight the soles cannot balance
  /// (SettleSettings::settle_share_after_fault); sets settle_sigma_.
  void addSharedSettle(qp::Problem& P, const DecisionLayout& L);
  /// The CoM over the soles, ‖P_xy (J_G − J_c) ν(ṡ) + k (p_G − c)‖² with c the ContactCommand's weighted
  /// point of the soles' centres.
  void addCentring(qp::Problem& P, const DecisionLayout& L, double w, double k);
  /// A landing posture with the CoM near one sole (a back-jet loss: ContactCommand::com_sole_weights off ½, ½).
  bool oneSolePosture() const { return std::abs(com_sole_weights_[0] - com_sole_weights_[1]) > 1e-9; }
  /// w·½‖A_r (Ṫ + k T)‖² over rows [first_row, first_row + rows) of the jet map (weight_contact_jet_moment,
  /// contact_jet_moment_gain): the jets' moment about the CoM decays while standing.
  void addJetMomentDecay(qp::Problem& P, const DecisionLayout& L, int first_row, int rows);

  const model::RobotModel& model_;
  FlightControllerSettings settings_;
  int K_ = 0;   // jets
  int nj_ = 0;  // joints
  int n_ = 0;   // K + nj
  double m_ = 0.0;
  dynamics::FloatingBaseDynamics dyn_;
  qp::Problem problem_;
  qp::ActiveSetSolver solver_;
  DecisionLayout layout_, layout_c_;  // of problem_ and problem_c_

  // parameters
  Eigen::VectorXd K_s_, s_min_, s_max_, T_max_, T_max_eff_;
  Vec6 jet_wrench_ = Vec6::Zero();  // A T̂: the jets' wrench about the CoM this step (world-aligned)
  Vec6 wrench_hat_ = Vec6::Zero();  // d̂, the wrench the model misses (world-aligned, about the CoM)
  Vec6 wrench_z_ = Vec6::Zero();    // the wrench estimate's momentum state: d̂ = K_o (J_CMM ν − z)
  bool have_wrench_state_ = false;
  Eigen::VectorXd s_dot_cmd_;  // the last ṡ* sent (the joint-velocity change task)
  Eigen::VectorXd T_dot_cmd_;  // the last Ṫ* sent: the thrust estimate's prediction (T_ is the estimate)
  bool have_T_estimate_ = false;
  // state of this step
  Configuration q_;
  Velocity nu_;
  Eigen::VectorXd T_;         // the thrust estimate T̂ (estimateThrust), kept from step to step
  Eigen::VectorXd capacity_;  // per jet: the delivered share of its healthy thrust (setJetCapacity)
  Eigen::VectorXi status_;    // per jet: the status of the current step
  std::vector<signals::EngineCoefficients> engine_;  // per jet: the identified model (engine_rate_envelope)
  Vec3 omega_body_ = Vec3::Zero();
  // task and workspace
  Eigen::MatrixXd task_B_;  // 6×n
  Vec6 task_b_ = Vec6::Zero();
  Eigen::MatrixXd bJ_H_;  // 3×nj
  Vec3 bL_ddot_star_ = Vec3::Zero();
  // persistent
  Mat3 I0_ = Mat3::Identity(), I0_inv_ = Mat3::Identity();
  bool have_I0_ = false;
  bool initialized_ = false;
  bool warm_ = false;
  double tau_f_ = 0.0;
  long failures_ = 0;
  qp::Status last_status_ = qp::Status::Solved;
  int last_iterations_ = 0;
  double last_time_us_ = 0.0;
  Eigen::VectorXd u_;
  // contact phase
  int sole_frame_[2] = {-1, -1};
  int nc_ = 0;  // K + 12 + nj
  ContactWrenchConstraints contact_rows_;
  qp::Problem problem_c_;
  qp::ActiveSetSolver solver_c_;
  bool warm_c_ = false, was_in_contact_ = false;
  bool contact_ = false;  // this step's extra terms are on
  Eigen::VectorXd u_c_;
  Eigen::MatrixXd task_Bc_;  // 6×nc
  Eigen::MatrixXd task_Bw_;  // 6×nc, rows weighted (settling)
  Vec6 task_bw_ = Vec6::Zero();
  Eigen::Matrix<double, 12, 1> f_c_ = Eigen::Matrix<double, 12, 1>::Zero();     // f̂_c
  Eigen::Matrix<double, 12, 1> f_meas_ = Eigen::Matrix<double, 12, 1>::Zero();  // the measured feet wrenches
  bool foot_loaded_[2] = {false, false};  // measured f_z > contact_load_N this step
  qp::Problem projection_;                // nearest wrench inside a sole's rows
  qp::ActiveSetSolver projection_solver_;
  void projectOntoRows();      // f̂_c of each loaded foot → the nearest wrench its rows allow
  dynamics::Jacobian J_F_[2];  // sole Jacobians (6×nv)
  SE3 X_F_[2];                 // sole poses
  Eigen::Matrix<double, 6, 12> A_c_ = Eigen::Matrix<double, 6, 12>::Zero();
  Vec6 wrench_c_ = Vec6::Zero();                         // A_c f̂_c
  dynamics::Jacobian Lambda_c_;                          // Λ_c (6×nv)
  dynamics::Jacobian3 arm_rate_;                         // J_F,lin − J_G (3×nv)
  Eigen::Matrix<double, 2, Eigen::Dynamic> centring_J_;  // d(p_G − c)_xy/dν of the feet-centring task
  Eigen::RowVectorXd level_dz_;                          // d(z_L − z_R)/dṡ of the feet-levelling task
  Eigen::MatrixXd C_W_[2];                               // mixed-wrench rows of each sole
  double eps_to_ = 0.0, eps_land_ = 0.0;
  Eigen::VectorXd s_min_land_, s_max_land_;  // joint limits while landing
  Eigen::VectorXd s_lo_, s_hi_;              // this step's joint limits (flight, landing or landing posture)
  bool landing_ = false, landing_posture_ = false;
  Eigen::Vector2d com_sole_weights_ = Eigen::Vector2d(0.5, 0.5);  // ContactCommand::com_sole_weights
  Eigen::VectorXi holds_sole_;  // per joint: 1 if it moves a sole relative to the base (held while standing)
  double row_violation_ = 0.0;
  bool shared_settle_ = false;                             // the shared settle ran this step
  bool fault_at_contact_ = false;                          // a jet status ≠ 0 when this contact began
  Eigen::Matrix<double, 3, Eigen::Dynamic> jet_moment_c_;  // B: jets' moment about c per unit thrust
  dynamics::Jacobian3 jet_moment_c_rate_;
  Vec3 jet_moment_ = Vec3::Zero();  // A_r T of addJetMomentDecay                  // d(B T)/dν at fixed T
  double settle_sigma_ = 1.0;       // σ of the shared settle this step
  double settle_ratio_ = 0.0;       // low-passed worst CoP ratio of the shared settle
};

}  // namespace jetsim::control
