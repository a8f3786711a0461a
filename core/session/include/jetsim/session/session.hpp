// A running simulation built from a Scenario (architecture.md "One tick, as data"; controller-spec
// Appendix C). Every control period (default 10 ms):
//     readings = plant.sense();  health = detector.update(t, readings.rpm, previous command);
//     command = controller.step(t, readings, status, references);  plant.apply(command);  plant.step(n)
// The references come from the ReferenceGenerator (spec §5.1–§5.2), driven by the scenario's maneuver
// timeline or, once a runtime Maneuver/Waypoints command arrives, by those commands. Runtime events arrive
// through a thread-safe CommandQueue and are applied between ticks. Each tick fills one preallocated
// TelemetryFrame; after construction nothing in tick() allocates.
//
// Survival (summary): the timeline completed, |roll| and |pitch| stayed under 45°, the CoM error under
// 1 m, and the CoM height above its initial value − 2 m — the proxy for "no body touched the ground"
// (these scenarios have no ground). A run stops at the first tick that violates one of these.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "jetsim/control/flight_controller.hpp"
#include "jetsim/control/reference_generator.hpp"
#include "jetsim/fault/rpm_fault_detector.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/sim/plant.hpp"

namespace jetsim::session {

/// A runtime event for a running session.
struct SessionCommand {
  enum class Kind { InjectFault, Pause, Resume, Stop, Maneuver, Waypoints };
  Kind kind = Kind::Stop;
  signals::FaultEvent fault;  ///< InjectFault: applied now (its t is replaced by the current time)
  /// Maneuver: hold `maneuver`'s buttons for duration_s from now (Hover: release every button and drop
  /// the waypoints). Replaces the scenario's timeline from now on.
  control::Maneuver maneuver = control::Maneuver::Hover;
  double duration_s = 0.0;
  /// Waypoints: t_s counted from now (> 0, increasing), CoM [m] and yaw [rad]; at most
  /// control::ReferenceGenerator::capacity(). Replaces the scenario's timeline from now on.
  std::vector<control::Waypoint> waypoints;

  static SessionCommand injectFault(const signals::FaultEvent& event) {
    SessionCommand c;
    c.kind = Kind::InjectFault;
    c.fault = event;
    return c;
  }
  static SessionCommand pause() { return ofKind(Kind::Pause); }
  static SessionCommand resume() { return ofKind(Kind::Resume); }
  static SessionCommand stop() { return ofKind(Kind::Stop); }
  static SessionCommand fly(control::Maneuver maneuver, double duration_s) {
    SessionCommand c = ofKind(Kind::Maneuver);
    c.maneuver = maneuver;
    c.duration_s = duration_s;
    return c;
  }
  static SessionCommand followWaypoints(std::vector<control::Waypoint> waypoints) {
    SessionCommand c = ofKind(Kind::Waypoints);
    c.waypoints = std::move(waypoints);
    return c;
  }

 private:
  static SessionCommand ofKind(Kind kind) {
    SessionCommand c;
    c.kind = kind;
    return c;
  }
};

/// Multi-producer queue drained by the session between ticks.
class CommandQueue {
 public:
  void push(const SessionCommand& command);
  /// Moves every pending command into `out` (cleared first; reuse it to avoid allocation).
  void drain(std::vector<SessionCommand>& out);
  /// Blocks until a command is pending or `timeout` passes.
  void waitFor(std::chrono::milliseconds timeout);

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<SessionCommand> pending_;
};

/// Telemetry of one control step (sizes fixed at construction).
struct TelemetryFrame {
  double t = 0.0;                                   ///< [s] time of the readings
  Eigen::VectorXd thrust_N;                         ///< measured thrust per jet
  Eigen::VectorXd thrust_rate_cmd_Nps;              ///< Ṫ* commanded at this step
  Eigen::VectorXd rpm_meas, rpm_ref;                ///< detector inputs
  Eigen::VectorXd window_mean_rpm;                  ///< detector ē
  Eigen::VectorXi status;                           ///< 0 healthy, 1 fault, 2 off
  double linear_momentum_error = 0.0;               ///< [kg m/s]
  double angular_momentum_error = 0.0;              ///< [kg m²/s]
  double joint_error = 0.0;                         ///< ‖s − s_d‖ [rad]
  Vec3 com = Vec3::Zero(), com_ref = Vec3::Zero();  ///< [m]
  Vec3 rpy = Vec3::Zero(), rpy_ref = Vec3::Zero();  ///< [rad] base roll/pitch/yaw, smoothed reference
  Vec3 base_position = Vec3::Zero();                ///< [m] base-link origin (world), measured
  Eigen::VectorXd joint_positions;                  ///< [rad] measured s (controlled-joint order)
  Eigen::VectorXd joint_references;                 ///< [rad] smoothed s_d
  Eigen::VectorXd thrust_true_N;                    ///< true thrust per jet (plant truth, for logs only)
  double com_error = 0.0;                           ///< [m]
  double attitude_error_rad = 0.0;                  ///< angle of R_dᵀ R_B [rad]
  double weight_momentum = 0.0;
  int qp_status = 0;  ///< qp::Status as int (0 = solved)
  int qp_iterations = 0;
  double qp_solve_time_us = 0.0;
  double controller_step_us = 0.0;  ///< wall time of controller.step
  // ground (scenarios with world.ground)
  int contact_phase = 0;  ///< 0 flight, 1 one foot, 2 both feet (from the measured feet forces)
  std::array<Vec6, 2> foot_wrench{Vec6::Zero(), Vec6::Zero()};  ///< measured (left, right), world axes, about the soles
  Eigen::Matrix<double, 12, 1> foot_wrench_cmd = Eigen::Matrix<double, 12, 1>::Zero();  ///< f̂_c of the contact QP
  double sole_tilt_deg[2] = {0.0, 0.0};  ///< angle of each sole's normal to the vertical
  double sole_clearance_m = 0.0;         ///< height of the lowest sole origin
  /// (p_G − c_F)_xy, world axes: the CoM's horizontal offset from each sole's CoP-rectangle centre c_F
  /// (left x, y, right x, y)
  double com_sole_offset_m[4] = {0.0, 0.0, 0.0, 0.0};
  bool shared_settle = false;  ///< the controller's shared settle ran (a landing after a failure)
  double settle_sigma = 0.0;   ///< its throttle-down factor σ
  /// max (C w − d) of the contact rows this step over the loaded feet (f_z > 3.5 N) for the measured wrenches,
  /// and over the contact QP's planned ones (0 when no foot is loaded / the contact QP did not run)
  double row_violation_meas = 0.0, row_violation_cmd = 0.0;
  bool landing = false, takeoff = false;
  int landing_posture_jet = -1;  ///< jet whose landing posture is the postural reference (0-based), −1 none
};

struct FaultRecord {
  int jet = 0;
  std::string kind;
  double t_s = 0.0;
};

struct DetectionRecord {
  int jet = 0;
  double onset_s = 0.0;
  std::optional<double> status1_t_s, status2_t_s;
};

/// Result of a run (the runner writes it as summary.json).
struct Summary {
  std::string scenario;
  std::uint64_t seed = 0;
  double sim_duration_s = 0.0;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;
  bool survived = false;
  std::optional<std::string> failure_reason;
  std::vector<FaultRecord> faults;
  std::vector<DetectionRecord> detection;
  long false_alarms = 0;
  double momentum_error_max_after_fault = 0.0, momentum_error_mean_last_10s = 0.0;  ///< ‖(l̃, k̃)‖
  double joint_error_max_after_fault = 0.0, joint_error_mean_last_10s = 0.0;
  double com_error_max_m = 0.0;
  double attitude_error_max_deg = 0.0;
  long qp_solves = 0, qp_failures = 0;
  double qp_median_us = 0.0, qp_p99_us = 0.0;
  double controller_step_median_us = 0.0;
  /// Ground phases (only for scenarios with world.ground).
  struct Ground {
    bool enabled = false;
    bool started_on_ground = false;
    std::optional<double> liftoff_t_s;        ///< first flight step after standing
    double feet_slip_before_liftoff_m = 0.0;  ///< max horizontal sole displacement before lift-off
    std::optional<double> touchdown_t_s;      ///< first contact of a landing (after a flight)
    double touchdown_speed_mps = 0.0;         ///< downward speed of the lowest sole at touchdown
    double touchdown_sole_tilt_deg[2] = {0.0, 0.0};
    /// horizontal distance of the CoM from the mid-point of the soles' CoP-rectangle centres at touchdown
    double touchdown_com_offset_m = 0.0;
    /// horizontal distance of the CoM from each sole's CoP-rectangle centre (left, right) at touchdown: a
    /// one-sole landing posture puts the CoM over one of them
    double touchdown_com_sole_distance_m[2] = {0.0, 0.0};
    double max_row_violation_cmd = 0.0;   ///< max (C f̂_c − d) over contact steps (≤ 0: every row held)
    double max_row_violation_meas = 0.0;  ///< the same rows on the measured wrenches of feet in contact
    /// control steps from the landing's touchdown on, in seconds, by contact phase (flight, one foot, both
    /// feet): a robot standing after its landing spends them on both feet, one hovering on its soles does not
    double after_touchdown_phase_s[3] = {0.0, 0.0, 0.0};
  } ground;
};

class Session {
 public:
  /// Builds the robot, plant, detector and controller and puts the robot in hover at t = 0.
  explicit Session(const scenario::Scenario& scenario);
  ~Session();

  /// One control step (drains the queue first). Returns false when the run is over (timeline done,
  /// stopped, or a survival limit broken); while paused it does nothing and returns true.
  bool tick();
  /// Runs until over; `on_frame` (may be empty) is called after every control step. While paused it
  /// waits for commands.
  void run(const std::function<void(const TelemetryFrame&)>& on_frame = {});

  CommandQueue& commands() { return queue_; }
  /// Why `command` would be rejected (empty when it is valid): unknown jet, bad fraction, non-positive
  /// or non-finite duration, waypoints not increasing in time or too many. Invalid commands that reach
  /// the queue anyway are skipped at the next tick and counted (rejectedCommands()).
  std::string check(const SessionCommand& command) const;
  long rejectedCommands() const { return rejected_commands_; }
  /// The reference generator (raw references, post-fault switch, waypoints).
  const control::ReferenceGenerator& referenceGenerator() const { return *reference_generator_; }
  /// The pilot's buttons applied at the last tick.
  const control::PilotInput& pilot() const { return pilot_; }
  const TelemetryFrame& frame() const { return frame_; }
  double time() const;
  bool finished() const { return finished_; }
  bool paused() const { return paused_; }
  long steps() const { return steps_; }
  long totalSteps() const { return total_steps_; }
  Summary summary() const;

  const scenario::Scenario& scenario() const { return scenario_; }
  const model::RobotModel& robot() const { return *model_; }
  sim::Plant& plant() { return *plant_; }
  const control::FlightController& controller() const { return *controller_; }
  /// The actuator command the last tick handed to the plant.
  const signals::ActuatorCommand& command() const { return command_; }

 private:
  void handle(const SessionCommand& command);
  void recordFault(const signals::FaultEvent& event);
  void fail(const std::string& reason);

  scenario::Scenario scenario_;
  std::unique_ptr<model::RobotModel> model_;
  std::unique_ptr<sim::Plant> plant_;
  std::unique_ptr<fault::RpmFaultDetector> detector_;
  std::unique_ptr<control::FlightController> controller_;
  std::unique_ptr<control::ReferenceGenerator> reference_generator_;
  control::FlightReferences references_;
  control::PilotInput pilot_;
  bool manual_ = false;  // a runtime Maneuver/Waypoints command replaced the scenario's timeline
  control::Maneuver manual_maneuver_ = control::Maneuver::Hover;
  double manual_end_s_ = 0.0;
  std::vector<control::Waypoint> waypoint_buffer_;
  long rejected_commands_ = 0;
  CommandQueue queue_;
  std::vector<SessionCommand> drained_;

  int K_ = 0, n_physics_ = 10;
  long steps_ = 0, total_steps_ = 0;
  double z0_ = 0.0;
  bool finished_ = false, paused_ = false, stopped_ = false;
  std::optional<std::string> failure_;

  signals::SensorReadings readings_;
  signals::ActuatorCommand command_;
  control::FlightDiagnostics diag_;
  // ground
  bool ground_on_ = false;
  std::unique_ptr<dynamics::FloatingBaseDynamics> kinematics_;  // measured configuration → CoM, soles
  Configuration q_meas_;
  int sole_frame_[2] = {-1, -1};
  Vec3 sole_start_[2] = {Vec3::Zero(), Vec3::Zero()};
  control::ContactState contact_state_;
  control::ContactCommand contact_cmd_;
  control::GroundInput ground_;
  double clearance_prev_ = 0.0;
  std::array<double, 5> descent_mps_{};  // downward sole speed of the last 5 control steps
  std::size_t descent_next_ = 0;
  bool was_flying_ = false;
  bool settling_ = false;  // a landing's settle has begun (cleared when the landing ends)
  Summary::Ground ground_summary_;
  Eigen::VectorXi status_;
  TelemetryFrame frame_;

  // accumulated metrics (preallocated)
  std::vector<FaultRecord> faults_;
  std::vector<DetectionRecord> detection_;
  Eigen::VectorXd first_onset_;  // per jet, +inf until its first fault
  std::vector<char> rearm_;      // per jet: a `clear` was applied, re-arm its detector at the next tick
  std::vector<char> monitored_;  // per jet: the detector watches it (a standing start: once above 10 N)
  std::size_t faults_seen_ = 0;  // scheduled fault events already looked at for `clear`
  std::vector<double> qp_us_, step_us_;
  long false_alarms_ = 0, qp_failures_ = 0;
  double first_fault_t_ = -1.0;
  double mom_max_after_ = 0.0, joint_max_after_ = 0.0;
  double mom_sum_last_ = 0.0, joint_sum_last_ = 0.0;
  long n_last_ = 0;
  double com_err_max_ = 0.0, att_err_max_ = 0.0;
  std::chrono::steady_clock::time_point wall_start_;
  double wall_s_ = 0.0;
  bool wall_started_ = false;
};

}  // namespace jetsim::session
