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
#include "jetsim/telemetry/frame.hpp"
#include "jetsim/telemetry/summary.hpp"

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
  void run(const std::function<void(const telemetry::TelemetryFrame&)>& on_frame = {});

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
  const telemetry::TelemetryFrame& frame() const { return frame_; }
  double time() const;
  bool finished() const { return finished_; }
  bool paused() const { return paused_; }
  long steps() const { return steps_; }
  long totalSteps() const { return total_steps_; }
  telemetry::Summary summary() const;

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
  telemetry::Summary::Ground ground_summary_;
  Eigen::VectorXi status_;
  telemetry::TelemetryFrame frame_;

  // accumulated metrics (preallocated)
  std::vector<telemetry::FaultRecord> faults_;
  std::vector<telemetry::DetectionRecord> detection_;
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
