// The channels a run publishes to viewers and recorders (docs/server.md "Foxglove WebSocket"): one place for
// each channel's topic, schema name and self-contained JSON schema, and the encoders that turn a
// TelemetryFrame (plus the run's names and the robot's link poses) into the channel's JSON message. The
// service's /foxglove endpoint sends them; an MCAP writer records the same ones. Encoders write into a caller's
// std::string that is cleared and reused, so a reserved buffer makes them allocation free in steady state.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "jetsim/common/spatial.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/telemetry/frame.hpp"

namespace jetsim::telemetry {

/// The channels, in advertise order (their index is their id on the Foxglove WebSocket).
enum class Channel : int { Telemetry = 0, Events = 1, Tf = 2, Scene = 3 };
inline constexpr std::size_t kChannelCount = 4;

/// What a viewer needs to decode a channel: encoding "json", schema encoding "jsonschema".
struct ChannelSpec {
  Channel channel = Channel::Telemetry;
  std::string_view topic;  ///< "/telemetry", "/events", "/tf", "/scene"
  /// "jetsim.Telemetry", "jetsim.Event", "foxglove.FrameTransforms", "foxglove.SceneUpdate"
  std::string_view schema_name;
  std::string_view encoding = "json";
  std::string_view schema_encoding = "jsonschema";
  std::string_view schema;  ///< an object JSON schema without $ref
};

/// The channel set, indexed by Channel.
const std::array<ChannelSpec, kChannelCount>& channelSpecs();
/// The channel with this topic, nullptr when none.
const ChannelSpec* findChannel(std::string_view topic);

/// The frame every /tf transform and /scene entity is given in.
inline constexpr std::string_view kWorldFrame = "world";

/// Simulation time as nanoseconds (the message timestamps of every channel); negative or NaN → 0.
std::uint64_t simTimeNs(double t_s);

/// The run's names the channels carry (fixed for a run).
struct ChannelRun {
  std::uint64_t run_id = 0;
  std::string scenario;
};

/// Encodes the channels of one robot. Built once per run (allocates); the encode calls allocate nothing
/// once `out` has grown to the message's size. `link_poses` holds X_W,link for every model.frames entry (the
/// URDF links), in that order (session::LinkPoses computes them from a frame).
class ChannelEncoder {
 public:
  ChannelEncoder(const model::RobotModel& model, ChannelRun run);

  /// /telemetry: time, per-jet thrust, RPM measured and reference, detector status and capacity, momentum and
  /// tracking errors, CoM and attitude with their references.
  void telemetry(const TelemetryFrame& frame, std::string& out) const;
  /// /tf: foxglove.FrameTransforms along the URDF's own tree (world → URDF root, then parent link → link for every
  /// joint, fixed or moving), so a viewer's URDF layer and this channel agree on every frame's parent (docs/server.md
  /// "Foxglove WebSocket"). Throws InputError when the pose count is wrong.
  void frameTransforms(double t_s, std::span<const SE3> link_poses, std::string& out) const;
  /// /scene: foxglove.SceneUpdate, the bodies' visual primitives and one arrow per jet plume (length ∝ thrust,
  /// colour by detector status). Throws InputError when the pose count is wrong.
  void sceneUpdate(const TelemetryFrame& frame, std::span<const SE3> link_poses, std::string& out) const;
  /// /events: an event message (a JSON object's text, as the service publishes them), copied. False (and `out`
  /// empty) when the text is not an object.
  static bool event(std::string_view event_json, std::string& out);

  std::size_t linkCount() const { return link_names_.size(); }
  const std::vector<std::string>& linkNames() const { return link_names_; }

 private:
  struct Primitive {
    model::Geometry::Type type = model::Geometry::Type::Box;
    int frame = 0;  ///< index into link_poses (the body's own link frame)
    SE3 X_FG;       ///< the geometry in that frame
    Vec3 size = Vec3::Zero();
    Vec4 rgba = Vec4::Ones();
  };
  struct Plume {
    int frame = 0;
    Vec3 axis_F = -Vec3::UnitZ();  ///< thrust axis in the jet frame; the plume points the other way
    double max_thrust_N = 1.0;
  };
  void checkPoses(std::span<const SE3> link_poses, const char* channel) const;

  ChannelRun run_;
  std::vector<std::string> jet_names_, link_names_;  ///< JSON-escaped
  std::vector<int> link_parents_;                    ///< model::Frame::parent, -1 for world
  std::string scenario_escaped_;
  std::vector<Primitive> primitives_;
  std::vector<Plume> plumes_;
};

}  // namespace jetsim::telemetry
