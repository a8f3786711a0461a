// The simulation thread of `jetsim serve` (docs/server.md "Simulation thread and pacing"). It owns the
// session::Session and the run's files; everything else talks to it through a command list (push from any
// thread, never blocks on the simulation) and reads what it publishes (TelemetryHub, status snapshots).
//
//   loop: take pending commands → apply them (fault → session queue or the at_s schedule; pause/resume/step/
//         speed; reset/load → finish the run's files, build a new Session and run directory)
//         → release scheduled faults that are due → tick() (unless paused/finished) → log.csv row, frame and
//         events (detector status change, QP failure, crash, run finished) → sleep until
//         wall_anchor + (t − t_anchor) / speed, waking at once for a new command.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "jetsim/render/live_renderer.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/mcap_recorder.hpp"
#include "jetsim/session/session.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/telemetry/csv_log.hpp"
#include "jetsim/telemetry/summary.hpp"
#include "protocol.hpp"
#include "telemetry.hpp"

namespace jetsim::service {

struct HostSettings {
  double speed = 1.0;                 ///< sim seconds per wall second; +inf = as fast as possible
  std::string runs_dir = "out/runs";  ///< each run gets runs_dir/<stamp>-<pid>-<n>-<scenario>/
  bool start_paused = false;
  double summary_period_s = 1.0;  ///< [s wall] how often summary.json is rewritten while a run goes on
  /// log.csv is rotated to log.1.csv at about this size (CsvLog::rotateAt; 0: unbounded), so that an
  /// open-ended run keeps at most about twice as much (docs/server.md "Open-ended runs")
  std::size_t log_cap_bytes = std::size_t{256} << 20;
  /// each run also records run.mcap (docs/mcap.md "Recordings"), rotated to run.1.mcap at mcap_cap_bytes (0: no
  /// cap), so that an open-ended run keeps at most twice that
  bool mcap = true;
  std::uint64_t mcap_cap_bytes = std::uint64_t{512} << 20;
  /// Live rendering (docs/server.md "Rendering"). Off by default in the library (in-process tests skip the
  /// GL cost); `jetsim serve` turns it on unless --no-render.
  bool render = false;
  render::LiveSettings live = defaultLiveSettings();
  static render::LiveSettings defaultLiveSettings() {
    render::LiveSettings s;
    s.fps = 20.0;  // the stream's rate cap: headroom above the 15 fps the dashboard needs
    return s;
  }
};

/// The live renderer of one loaded session with its own copy of the robot model (the renderer keeps a
/// reference to the model). Whoever holds the shared_ptr keeps both alive, so a stream or an on-demand
/// frame outlives a scenario load safely. The renderer is declared last: destroyed (thread joined) first.
struct LiveView {
  std::uint64_t generation = 0;  ///< 1, 2, … per renderer built (a new one on every scenario load)
  std::unique_ptr<const model::RobotModel> model;
  std::unique_ptr<render::LiveRenderer> renderer;
};

/// Health numbers (a consistent snapshot).
struct HostStatus {
  double sim_time_s = 0.0;
  double speed = 1.0;
  bool paused = false, finished = false;
  bool running() const { return !paused && !finished; }
  std::uint64_t run_id = 0;
  long steps = 0;
  std::optional<std::string> failure;  ///< why the run ended early
  bool survived = false;               ///< meaningful when finished
};

/// Why the simulation thread refused or could not finish a command. Transport-neutral: the API maps the kind
/// to a status code (docs/server.md "Status codes").
struct HostError {
  enum class Kind {
    Invalid,      ///< the command cannot be carried out as given (a scenario that does not build)
    Conflict,     ///< the run's state forbids it (stepping a finished run)
    Unavailable,  ///< the host is stopping
  };
  Kind kind = Kind::Invalid;
  std::string code;     ///< machine-readable ("invalid_scenario", "run_finished", "shutting_down")
  std::string message;  ///< for people
  std::string field;    ///< the request key at fault, "" when none
};

/// What a completed control or load command reports (the API turns it into its answer).
struct CommandResult {
  std::uint64_t id = 0;
  bool interrupted = false;            ///< a step cut short by a newer step request (`status` then unset)
  HostStatus status;                   ///< after the command (and its steps)
  std::shared_ptr<const RunInfo> run;  ///< load: the new run
};

/// One fault the host follows from its request (or the scenario's timeline) through its application to its
/// detection (docs/server.md "Endpoints", the faults list). Not telemetry::FaultRecord, which is one entry of
/// summary.json's fault timeline.
struct TrackedFault {
  enum class State { Scheduled, Pending, Applied, Dropped };
  std::uint64_t id = 0;  ///< the command id (0 for the scenario's faults)
  bool from_scenario = false;
  signals::FaultEvent event;
  std::optional<double> at_s;
  State state = State::Scheduled;
  std::chrono::steady_clock::time_point received;
  std::optional<double> applied_t_s, apply_latency_ms;
  telemetry::DetectionLatch detection;
  std::string note;  ///< why it was dropped
};

/// A change of one jet's detector status.
struct DetectorChange {
  double t_s = 0.0;
  Eigen::Index jet = 0;
  std::string jet_name;
  int status = 0, previous = 0;
};

/// The faults of the current run, with its detector log (a consistent snapshot).
struct FaultsSnapshot {
  std::shared_ptr<const RunInfo> run;
  std::vector<TrackedFault> faults;
  std::vector<DetectorChange> detector;  ///< at most kMaxDetectorLog, oldest first
  static constexpr std::size_t kMaxDetectorLog = 10000;
};

class SimulationHost {
 public:
  /// Called on the simulation thread once a control or load command is done (`result`, or `error`).
  using Done = std::function<void(const CommandResult& result, const std::optional<HostError>& error)>;

  /// Builds the first session (throws InputError like session::Session) and its run directory.
  SimulationHost(const scenario::Scenario& initial, HostSettings settings);
  ~SimulationHost();
  SimulationHost(const SimulationHost&) = delete;
  SimulationHost& operator=(const SimulationHost&) = delete;

  void start();
  /// Stops the thread, closes log.csv and writes summary.json of the current run. Idempotent.
  void stop();

  TelemetryHub& hub() { return hub_; }
  /// Where the runs go (each run a directory in it).
  const std::string& runsDir() const { return settings_.runs_dir; }

  // ---- commands (any thread; return at once) ----
  /// Queues a fault (validated against `jet_names` of run()); applied at the next step or at at_s.
  std::uint64_t injectFault(const FaultRequest& request);
  std::uint64_t trajectory(const TrajectoryRequest& request);
  /// Pause/resume/step/reset/speed; `done` runs on the simulation thread once applied (after the steps).
  std::uint64_t control(const SimRequest& request, Done done);
  /// Replaces the session; `done` reports the new run or the scenario's error.
  std::uint64_t load(const scenario::Scenario& scenario, Done done);

  // ---- snapshots (any thread) ----
  std::shared_ptr<const RunInfo> run() const;
  HostStatus status() const;
  FaultsSnapshot faults() const;
  /// The current live renderer, nullptr when rendering is off (HostSettings::render or GL unavailable).
  std::shared_ptr<LiveView> live() const;
  bool renderEnabled() const { return static_cast<bool>(live()); }

 private:
  struct Command;
  void loop();
  void apply(Command& command);
  void buildSession(const scenario::Scenario& scenario, const std::string& reason);
  void finishRun(const char* why);
  void writeSummary();
  void tickOnce();
  void afterTick(std::chrono::steady_clock::time_point tick_start, std::int64_t tick_start_unix_us);
  void pushFault(TrackedFault& fault);
  void publishStatus();
  void buildRenderer(const session::Session& session, const scenario::Scenario& scenario, bool same_robot);
  std::uint64_t enqueue(Command command);
  nlohmann::json eventBase(const char* kind) const;

  HostSettings settings_;
  TelemetryHub hub_;
  std::thread thread_;

  // command list (any thread → simulation thread)
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Command> pending_;
  bool stop_ = false, started_ = false, stopped_ = false;
  std::uint64_t next_id_ = 0;

  // snapshots (simulation thread → readers), under snapshot_mutex_
  mutable std::mutex snapshot_mutex_;
  HostStatus status_;
  std::shared_ptr<const RunInfo> run_;
  std::vector<TrackedFault> faults_;
  std::vector<DetectorChange> detector_log_;
  std::shared_ptr<LiveView> live_;
  std::uint64_t live_generation_ = 0;

  // simulation thread only
  std::unique_ptr<scenario::Scenario> scenario_;
  std::unique_ptr<session::Session> session_;
  std::unique_ptr<telemetry::CsvLog> log_;
  std::unique_ptr<session::McapRecorder> recorder_;  ///< run.mcap (HostSettings::mcap)
  std::uint64_t recorded_events_ = 0;                ///< the hub's event cursor of the recorder
  bool run_closed_ = false;
  double speed_ = 1.0;
  bool paused_ = false;
  long step_budget_ = 0;
  Done step_done_;
  std::uint64_t step_id_ = 0;
  std::uint64_t frame_seq_ = 0;
  std::uint64_t run_counter_ = 0;
  Eigen::VectorXi previous_status_;
  int previous_qp_status_ = 0;
  std::chrono::steady_clock::time_point wall_anchor_, last_summary_;
  double sim_anchor_ = 0.0;
};

}  // namespace jetsim::service
