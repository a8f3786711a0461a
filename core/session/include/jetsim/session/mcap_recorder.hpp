// run.mcap beside log.csv (docs/mcap.md "Recordings"): the channels of telemetry/channels.hpp recorded from a
// run's frames, so that the tools that read MCAP (Foxglove, Lichtblick, PlotJuggler) open a jetsim run. One
// /telemetry message per control step (as many as log.csv rows), /tf and /scene thinned to a viewer's rate,
// /events from the detector's status changes and the scenario's faults, or from the caller (the service).
// Allocation free per step once its buffers have grown (the writer's chunk index aside, docs/mcap.md "Cost").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/session/link_poses.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/telemetry/channels.hpp"
#include "jetsim/telemetry/mcap.hpp"

namespace jetsim::session {

struct McapRecorderOptions {
  int tf_every = 10;     ///< a /tf message every this many steps (10 Hz at 100 Hz control)
  int scene_every = 50;  ///< a /scene message every this many steps (2 Hz)
  /// events from the frames (detector status changes) and from `faults`; off when the caller brings its own
  bool derive_events = true;
  /// the file is rotated to <name>.1.mcap (replacing the one before) when it would pass this size; 0: unbounded
  std::uint64_t size_limit_bytes = 0;
};

class McapRecorder {
 public:
  /// Opens `path` (InputError naming it when it cannot) with the schemas and channels. `faults`: the scenario's
  /// scheduled faults, recorded as events when their time comes (derive_events).
  McapRecorder(const std::string& path, const model::RobotModel& robot, telemetry::ChannelRun run,
               std::vector<signals::FaultEvent> faults = {}, McapRecorderOptions options = {});
  ~McapRecorder();
  McapRecorder(const McapRecorder&) = delete;
  McapRecorder& operator=(const McapRecorder&) = delete;

  /// One control step's frame.
  void write(const telemetry::TelemetryFrame& frame);
  /// An event (a JSON object's text) at simulation time `t_s` (not before the last frame's).
  void event(std::string_view event_json, double t_s);
  /// Finishes the file; further writes are ignored.
  void close();

  /// Messages written per channel (telemetry::Channel order), over every part of a rotated recording.
  const std::array<std::uint64_t, telemetry::kChannelCount>& messages() const { return counts_; }
  int rotations() const { return rotations_; }

 private:
  void openFile();
  void put(telemetry::Channel channel, std::uint64_t t_ns, const std::string& payload);

  std::string path_, rotated_path_;
  telemetry::ChannelEncoder encoder_;
  LinkPoses poses_;
  std::vector<signals::FaultEvent> faults_;
  std::size_t next_fault_ = 0;
  McapRecorderOptions options_;
  telemetry::McapWriter writer_;
  std::array<std::uint16_t, telemetry::kChannelCount> channel_ids_{};
  std::array<std::uint64_t, telemetry::kChannelCount> counts_{};
  std::uint64_t last_t_ns_ = 0;
  long steps_ = 0;
  Eigen::VectorXi previous_status_;
  std::string buffer_, event_buffer_;
  std::vector<std::string> jet_names_;
  bool open_ = false;
  int rotations_ = 0;
};

}  // namespace jetsim::session
