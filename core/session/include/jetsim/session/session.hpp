// A running simulation built from a Scenario (architecture.md "One control step"; controller-spec
// Appendix C). Every control period (default 10 ms) Session::tick runs named stages:
//     sense → monitor jets (detector) → pilot → ground estimate → references → flight modes → controller →
//     actuate (plant) → telemetry → survival
// The references come from the ReferenceGenerator (spec §5.1–§5.2), driven by the scenario's maneuver
// timeline or, once a runtime Maneuver/Waypoints command arrives, by those commands; the ground estimate and
// the flight modes (control/ground_estimator.hpp, control/flight_modes.hpp) decide which QP the controller
// runs. Runtime events arrive through a thread-safe CommandQueue and are applied between ticks. Each tick
// fills one preallocated TelemetryFrame; after construction nothing in tick() allocates. The run's metrics and
// survival judgement are telemetry units (telemetry/metrics.hpp).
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
#include "jetsim/control/flight_modes.hpp"
#include "jetsim/control/ground_estimator.hpp"
#include "jetsim/control/reference_generator.hpp"
#include "jetsim/fault/rpm_fault_detector.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/joint_servo_loop.hpp"
#include "jetsim/sim/plant.hpp"
#include "jetsim/telemetry/frame.hpp"
#include "jetsim/telemetry/metrics.hpp"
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
  JointServoLoop& jointServoLoop() { return *servo_loop_; }
  const control::FlightController& controller() const { return *controller_; }
  /// The actuator command the last tick handed to the plant.
  const signals::ActuatorCommand& command() const { return command_; }


 private:
  // construction (session_build.cpp)
  void loadRobot();
  Configuration initialConfiguration(Eigen::VectorXd& T0);
  control::ReferenceGeneratorSettings resolveReferences(const Configuration& q0) const;
  void startGround(const Configuration& q0);
  void startFrame(const Configuration& q0, const Eigen::VectorXd& T0);
  // the stages of tick()
  bool drainCommands();
  void sense();
  void monitorJets(double t);
  void readPilot(double t);
  void estimateGround(double t);
  void updateReferences(double t);
  void superviseModes();
  void runController(double t);
  void actuate();
  void recordTelemetry(double t);
  void judgeSurvival(double t);

  void handle(const SessionCommand& command);
  void recordFault(const signals::FaultEvent& event);
  void fail(const std::string& reason);

  scenario::Scenario scenario_;
  std::unique_ptr<model::RobotModel> model_;        // what the controller, detector and references know
  std::unique_ptr<model::RobotModel> plant_model_;  // the plant's, when plant.* perturbs it (else model_)
  std::unique_ptr<sim::Plant> plant_;
  std::unique_ptr<JointServoLoop> servo_loop_;  // the joint servo between control steps, from readings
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
  bool finished_ = false, paused_ = false, stopped_ = false;
  std::optional<std::string> failure_;

  signals::SensorReadings readings_;
  std::vector<signals::SensorReadings> delayed_;  // sensors.delay_steps + 1 readings, oldest at delay_next_
  std::size_t delay_next_ = 0;
  signals::ActuatorCommand command_;
  control::FlightDiagnostics diag_;
  Eigen::VectorXi status_;
  telemetry::TelemetryFrame frame_;
  std::chrono::steady_clock::time_point control_start_, control_end_;
  // jets the detector watches
  std::vector<char> rearm_;      // per jet: a `clear` was applied, re-arm its detector at the next tick
  std::vector<char> monitored_;  // per jet: the detector watches it (a standing start: once above 10 N)
  std::size_t faults_seen_ = 0;  // scheduled fault events already looked at for `clear`
  // ground and flight modes
  bool ground_on_ = false;
  std::unique_ptr<control::GroundEstimator> ground_estimator_;
  control::GroundInput ground_;
  control::FlightModeSupervisor modes_;

  // metrics (preallocated)
  telemetry::DetectionTracker detection_;
  telemetry::ErrorStatistics errors_;
  telemetry::GroundMetrics ground_metrics_;
  telemetry::SurvivalJudge survival_{0.0};
  long qp_failures_ = 0;
  std::chrono::steady_clock::time_point wall_start_;
  double wall_s_ = 0.0;
  bool wall_started_ = false;
};

}  // namespace jetsim::session
