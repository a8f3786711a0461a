// Earlier runs of the runs directory for the dashboard's run browser (docs/server.md "Run browser"): the list
// with each run's scenario and outcome from its summary.json, the directory of a run named by a client (a
// direct child of the runs directory, nothing else), and the recorded frame at a time for a replayed 3D view.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/render/replay.hpp"

namespace jetsim::service {

class RunArchive {
 public:
  static constexpr std::size_t kMaxListed = 200;  ///< newest first

  explicit RunArchive(std::string runs_dir) : runs_dir_(std::move(runs_dir)) {}

  /// {runs: [{name, scenario, started, sim_duration_s, survived, failure_reason, faults, current, log_bytes}]},
  /// newest first; `current_dir` is the live run's directory.
  nlohmann::json list(const std::string& current_dir) const;

  /// The directory of the run `name`, or nullopt with `why` set: a name with anything but letters, digits,
  /// '.', '_' and '-', '.' or '..', or no such run.
  std::optional<std::string> dirOf(std::string_view name, std::string* why) const;

  /// The run's recorded frame at `t` (the last row at or before it; the first row before the log starts), its
  /// log read once for `model` and kept until the file changes. Throws InputError when the log cannot be read
  /// for this robot (another robot's run) or has no rows.
  std::shared_ptr<const telemetry::TelemetryFrame> frameAt(const std::string& dir, double t,
                                                           const model::RobotModel& model);

 private:
  std::string runs_dir_;
  std::mutex mutex_;
  std::string cached_dir_;
  std::uintmax_t cached_bytes_ = 0;
  std::shared_ptr<const render::RunLog> cached_;
};

}  // namespace jetsim::service
