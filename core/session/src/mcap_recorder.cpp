#include "jetsim/session/mcap_recorder.hpp"

#include <algorithm>
#include <cstdio>

#include "jetsim/common/error.hpp"
#include "jetsim/signals/jet_status.hpp"

namespace jetsim::session {

using telemetry::Channel;

namespace {

std::string rotatedPath(const std::string& path) {
  const std::string::size_type dot = path.rfind(".mcap");
  const bool suffix = dot != std::string::npos && dot + 5 == path.size();
  return (suffix ? path.substr(0, dot) : path) + ".1.mcap";
}

}  // namespace

McapRecorder::McapRecorder(const std::string& path, const model::RobotModel& robot, telemetry::ChannelRun run,
                           std::vector<signals::FaultEvent> faults, McapRecorderOptions options)
    : path_(path),
      rotated_path_(rotatedPath(path)),
      encoder_(robot, std::move(run)),
      poses_(robot),
      faults_(std::move(faults)),
      options_(options) {
  if (options_.tf_every < 1 || options_.scene_every < 1)
    throwInputError(path, "the /tf and /scene periods must be at least one step");
  std::stable_sort(faults_.begin(), faults_.end(),
                   [](const signals::FaultEvent& a, const signals::FaultEvent& b) { return a.t < b.t; });
  for (const model::Jet& j : robot.jets) jet_names_.push_back(j.name);
  buffer_.reserve(64 * 1024);
  event_buffer_.reserve(1024);
  previous_status_ = Eigen::VectorXi::Zero(static_cast<Eigen::Index>(robot.jets.size()));
  openFile();
}

McapRecorder::~McapRecorder() {
  close();
}

void McapRecorder::openFile() {
  writer_.open(path_);
  writer_.setSizeLimit(options_.size_limit_bytes);
  for (const telemetry::ChannelSpec& c : telemetry::channelSpecs()) {
    const std::uint16_t schema = writer_.addSchema(c.schema_name, c.schema_encoding, c.schema);
    channel_ids_[static_cast<std::size_t>(c.channel)] = writer_.addChannel(schema, c.topic, c.encoding);
  }
  open_ = true;
}

void McapRecorder::put(Channel channel, std::uint64_t t_ns, const std::string& payload) {
  if (!open_) return;
  const auto c = static_cast<std::size_t>(channel);
  const auto sequence = static_cast<std::uint32_t>(counts_[c]);
  if (!writer_.write(channel_ids_[c], sequence, t_ns, t_ns, payload.data(), payload.size())) {
    if (writer_.status() != telemetry::McapWriter::Status::size_limit) return;  // a failed disk: stop quietly
    // bounded (docs/mcap.md "Recordings"): the full part is kept as <name>.1.mcap, a new one begins
    writer_.close();
    std::rename(path_.c_str(), rotated_path_.c_str());
    ++rotations_;
    openFile();
    if (!writer_.write(channel_ids_[c], sequence, t_ns, t_ns, payload.data(), payload.size())) return;
  }
  ++counts_[c];
}

void McapRecorder::write(const telemetry::TelemetryFrame& f) {
  if (!open_) return;
  const std::uint64_t t_ns = std::max(last_t_ns_, telemetry::simTimeNs(f.t));
  last_t_ns_ = t_ns;
  encoder_.telemetry(f, buffer_);
  put(Channel::Telemetry, t_ns, buffer_);
  if (options_.derive_events) {
    char text[512];
    while (next_fault_ < faults_.size() && faults_[next_fault_].t <= f.t + 1e-9) {
      const signals::FaultEvent& e = faults_[next_fault_++];
      const int jet = e.jet;
      const std::string_view kind = signals::toString(e.kind);
      std::snprintf(text, sizeof text,
                    "{\"kind\":\"fault_injected\",\"source\":\"scenario\",\"t_s\":%.6g,\"jet\":%d,\"jet_name\":\"%s\","
                    "\"fault\":\"%.*s\"}",
                    e.t, jet, jet >= 0 && jet < static_cast<int>(jet_names_.size()) ? jet_names_[jet].c_str() : "",
                    static_cast<int>(kind.size()), kind.data());
      event_buffer_.assign(text);
      put(Channel::Events, t_ns, event_buffer_);
    }
    for (Eigen::Index k = 0; k < f.status.size() && k < previous_status_.size(); ++k) {
      if (f.status[k] == previous_status_[k]) continue;
      const std::string_view name = signals::jetStatusName(f.status[k]);
      std::snprintf(text, sizeof text,
                    "{\"kind\":\"detector_status\",\"t_s\":%.6g,\"jet\":%d,\"jet_name\":\"%s\",\"status\":%d,"
                    "\"status_name\":\"%.*s\",\"previous\":%d}",
                    f.t, static_cast<int>(k), jet_names_[static_cast<std::size_t>(k)].c_str(), f.status[k],
                    static_cast<int>(name.size()), name.data(), previous_status_[k]);
      previous_status_[k] = f.status[k];
      event_buffer_.assign(text);
      put(Channel::Events, t_ns, event_buffer_);
    }
  }
  const bool tf = steps_ % options_.tf_every == 0, scene = steps_ % options_.scene_every == 0;
  if (tf || scene) {
    const std::span<const SE3> poses = poses_.compute(f);
    if (tf) {
      encoder_.frameTransforms(f.t, poses, buffer_);
      put(Channel::Tf, t_ns, buffer_);
    }
    if (scene) {
      encoder_.sceneUpdate(f, poses, buffer_);
      put(Channel::Scene, t_ns, buffer_);
    }
  }
  ++steps_;
}

void McapRecorder::event(std::string_view event_json, double t_s) {
  if (!open_ || !telemetry::ChannelEncoder::event(event_json, event_buffer_)) return;
  const std::uint64_t t_ns = std::max(last_t_ns_, telemetry::simTimeNs(t_s));
  last_t_ns_ = t_ns;
  put(Channel::Events, t_ns, event_buffer_);
}

void McapRecorder::close() {
  if (!open_) return;
  writer_.close();
  open_ = false;
}

}  // namespace jetsim::session
