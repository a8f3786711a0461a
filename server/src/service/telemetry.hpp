// Telemetry and events on their way from the simulation thread to the network (docs/server.md "Telemetry
// frame", "Events"). The simulation thread copies each TelemetryFrame into the hub (preallocated, same
// sizes: no allocation) and appends events; the network side reads the latest frame as JSON (serialized
// at most once per frame, on the reader's thread) and the events after a cursor. Nothing here blocks the
// simulation thread on a reader for longer than a copy under a mutex.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "history.hpp"
#include "jetsim/session/session.hpp"

namespace jetsim::service {

/// What a run is: the scenario, the robot's names and limits, and where its files go. Immutable once made.
struct RunInfo {
  std::uint64_t run_id = 0;
  std::string run_dir, log_path, summary_path;
  std::string scenario_name, scenario_source;
  double duration_s = 0.0, control_hz = 100.0;
  std::vector<std::string> jet_names, jet_engines, joint_names;
  std::vector<double> jet_max_thrust_N, jet_max_thrust_rate_Nps;
  std::string urdf_path;                           ///< the robot's URDF (GET /api/robot.urdf)
  std::shared_ptr<const model::RobotModel> model;  ///< the run's robot, for the Foxglove channels' poses and scene
  nlohmann::json toJson() const;
};

/// Per-frame state the session frame does not carry.
struct FrameMeta {
  std::uint64_t seq = 0;  ///< frame counter of this server (never reset)
  double speed = 1.0;     ///< +inf = max
  bool paused = false, finished = false;
  std::int64_t wall_unix_us = 0;  ///< when the simulation thread published it (system clock)
};

/// The telemetry message (type "telemetry", version kProtocolVersion).
nlohmann::json telemetryJson(const telemetry::TelemetryFrame& frame, const RunInfo& run, const FrameMeta& meta);

/// Microseconds since the Unix epoch (system clock).
std::int64_t unixMicros();

class TelemetryHub {
 public:
  /// Called after every publish (from the publishing thread, outside the lock); must not block.
  void setListener(std::function<void()> listener);

  /// Simulation thread: the latest frame (copied) of run `run`.
  void publishFrame(const telemetry::TelemetryFrame& frame, const std::shared_ptr<const RunInfo>& run,
                    const FrameMeta& meta);
  /// Any thread: an event message; `body` gets type, version, seq and wall_unix_us. Returns its seq.
  std::uint64_t publishEvent(nlohmann::json body);

  /// The latest frame as JSON text (nullptr before the first frame) and its seq.
  std::shared_ptr<const std::string> frameText(std::uint64_t* seq = nullptr);
  /// The latest frame, copied (false before the first frame).
  bool latest(telemetry::TelemetryFrame& frame, FrameMeta& meta, std::shared_ptr<const RunInfo>& run) const;
  /// Events published after `cursor` (oldest first; the hub keeps the last kEventLog); advances cursor.
  std::vector<std::shared_ptr<const std::string>> eventsSince(std::uint64_t& cursor) const;
  std::uint64_t eventSeq() const;
  /// The current (or last) run's plotted values over the last `seconds` (PlotHistory::toJson).
  nlohmann::json historyJson(double seconds) const;

  static constexpr std::size_t kEventLog = 4096;

 private:
  void notify();
  mutable std::mutex mutex_;
  std::mutex listener_mutex_;
  std::function<void()> listener_;
  telemetry::TelemetryFrame frame_;
  FrameMeta meta_;
  std::shared_ptr<const RunInfo> run_;
  bool have_frame_ = false;
  PlotHistory history_;
  std::uint64_t cached_seq_ = 0;
  std::shared_ptr<const std::string> cached_;
  std::deque<std::pair<std::uint64_t, std::shared_ptr<const std::string>>> events_;
  std::uint64_t event_seq_ = 0;
};

}  // namespace jetsim::service
