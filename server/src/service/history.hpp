// The plotted values of the last minute of a run, kept by the telemetry hub so that a dashboard opened
// mid-run or after a run can backfill its plots (docs/server.md "History"). Pushing copies into preallocated
// columns under the hub's lock: the simulation thread allocates nothing after a run's first frame.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "jetsim/telemetry/frame.hpp"

namespace jetsim::service {

class PlotHistory {
 public:
  static constexpr std::size_t kCapacity = 6000;  ///< frames kept: 60 s at 100 Hz
  static constexpr double kMaxSeconds = 60.0;     ///< the longest window a request may ask for
  static constexpr std::size_t kMaxRows = 2000;   ///< rows in one answer at most (evenly thinned)

  /// Appends a frame of run `run_id`; a new run (or robot) starts the history over.
  void push(const telemetry::TelemetryFrame& frame, std::uint64_t run_id);
  /// The frames of the last `seconds` of simulation time, at most kMaxRows of them, as
  /// {run_id, jets, columns, t_s: [...], rows: [[...], ...]} (columns name each row's values).
  nlohmann::json toJson(double seconds) const;
  std::size_t size() const { return size_; }

 private:
  std::size_t width() const { return 4 * static_cast<std::size_t>(n_jets_) + 5; }
  std::uint64_t run_id_ = 0;
  int n_jets_ = -1;
  std::vector<double> t_, v_;  // kCapacity times, kCapacity × width() values
  std::size_t start_ = 0, size_ = 0;
};

}  // namespace jetsim::service
