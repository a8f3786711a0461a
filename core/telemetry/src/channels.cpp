#include "jetsim/telemetry/channels.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "jetsim/common/error.hpp"
#include "jetsim/signals/jet_status.hpp"

namespace jetsim::telemetry {

namespace {

using nlohmann::json;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// ---- JSON schemas (self-contained: no $ref, so any viewer reads them without a resolver) -------------------

json number() {
  return {{"type", "number"}};
}
json nullableNumber() {
  return {{"type", json::array({"number", "null"})}};
}
json integer(bool non_negative = false) {
  json j = {{"type", "integer"}};
  if (non_negative) j["minimum"] = 0;
  return j;
}
json string() {
  return {{"type", "string"}};
}
json object(json properties, json required, const char* title = nullptr) {
  json j = {{"type", "object"}, {"properties", std::move(properties)}, {"required", std::move(required)}};
  if (title) j["title"] = title;
  return j;
}
json array(json items) {
  return {{"type", "array"}, {"items", std::move(items)}};
}
json xyz(bool nullable) {
  const json n = nullable ? nullableNumber() : number();
  return object({{"x", n}, {"y", n}, {"z", n}}, {"x", "y", "z"}, "foxglove.Vector3");
}
json quaternion() {
  return object({{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}}, {"x", "y", "z", "w"},
                "foxglove.Quaternion");
}
json time() {
  json nsec = integer(true);
  nsec["maximum"] = 999999999;
  return object({{"sec", integer(true)}, {"nsec", nsec}}, {"sec", "nsec"}, "time");
}
json pose() {
  return object({{"position", xyz(false)}, {"orientation", quaternion()}}, {"position", "orientation"},
                "foxglove.Pose");
}
json color() {
  return object({{"r", number()}, {"g", number()}, {"b", number()}, {"a", number()}}, {"r", "g", "b", "a"},
                "foxglove.Color");
}

json telemetrySchema() {
  const json n = nullableNumber();
  json jet = object({{"name", string()},
                     {"thrust_N", n},
                     {"thrust_rate_cmd_Nps", n},
                     {"rpm_meas", n},
                     {"rpm_ref", n},
                     {"window_mean_rpm", n},
                     {"status", integer()},
                     {"status_name", string()},
                     {"capacity", n}},
                    {"name", "thrust_N", "rpm_meas", "rpm_ref", "status", "capacity"});
  json s = object(
      {{"t_s", number()},
       {"run_id", integer(true)},
       {"scenario", string()},
       {"jets", array(jet)},
       {"momentum_error", object({{"linear", n}, {"angular", n}}, {"linear", "angular"})},
       {"errors",
        object({{"com_m", n}, {"attitude_deg", n}, {"joint_rad", n}}, {"com_m", "attitude_deg", "joint_rad"})},
       {"com_m", xyz(true)},
       {"com_ref_m", xyz(true)},
       {"rpy_deg", xyz(true)},
       {"rpy_ref_deg", xyz(true)},
       {"base_position_m", xyz(true)},
       {"contact_phase", integer()},
       {"qp_status", integer()}},
      {"t_s", "jets", "momentum_error", "errors", "com_m", "com_ref_m", "rpy_deg", "rpy_ref_deg"}, "jetsim.Telemetry");
  return s;
}

json eventSchema() {
  json s = object({{"kind", string()},
                   {"t_s", number()},
                   {"run_id", integer(true)},
                   {"seq", integer(true)},
                   {"jet", integer()},
                   {"jet_name", string()},
                   {"status", integer()},
                   {"previous", integer()},
                   {"fault", string()}},
                  {"kind"}, "jetsim.Event");
  s["additionalProperties"] = true;  // each kind adds its own keys (docs/server.md "WebSocket protocol")
  return s;
}

json frameTransformsSchema() {
  json transform =
      object({{"timestamp", time()},
              {"parent_frame_id", string()},
              {"child_frame_id", string()},
              {"translation", xyz(false)},
              {"rotation", quaternion()}},
             {"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"}, "foxglove.FrameTransform");
  return object({{"transforms", array(transform)}}, {"transforms"}, "foxglove.FrameTransforms");
}

json sceneUpdateSchema() {
  const json vec3 = xyz(false);
  json cube = object({{"pose", pose()}, {"size", vec3}, {"color", color()}}, {"pose", "size", "color"},
                     "foxglove.CubePrimitive");
  json sphere = cube;
  sphere["title"] = "foxglove.SpherePrimitive";
  json cylinder = object(
      {{"pose", pose()}, {"size", vec3}, {"bottom_scale", number()}, {"top_scale", number()}, {"color", color()}},
      {"pose", "size", "bottom_scale", "top_scale", "color"}, "foxglove.CylinderPrimitive");
  json arrow = object({{"pose", pose()},
                       {"shaft_length", number()},
                       {"shaft_diameter", number()},
                       {"head_length", number()},
                       {"head_diameter", number()},
                       {"color", color()}},
                      {"pose", "shaft_length", "shaft_diameter", "head_length", "head_diameter", "color"},
                      "foxglove.ArrowPrimitive");
  json duration = object({{"sec", integer()}, {"nsec", integer(true)}}, {"sec", "nsec"}, "duration");
  json kv = object({{"key", string()}, {"value", string()}}, {"key", "value"}, "foxglove.KeyValuePair");
  json any_array = {{"type", "array"}};  // lines, triangles, texts, models: always empty here
  json entity = object({{"timestamp", time()},
                        {"frame_id", string()},
                        {"id", string()},
                        {"lifetime", duration},
                        {"frame_locked", {{"type", "boolean"}}},
                        {"metadata", array(kv)},
                        {"arrows", array(arrow)},
                        {"cubes", array(cube)},
                        {"spheres", array(sphere)},
                        {"cylinders", array(cylinder)},
                        {"lines", any_array},
                        {"triangles", any_array},
                        {"texts", any_array},
                        {"models", any_array}},
                       {"timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata", "arrows", "cubes",
                        "spheres", "cylinders", "lines", "triangles", "texts", "models"},
                       "foxglove.SceneEntity");
  json deletion = object({{"timestamp", time()}, {"type", integer(true)}, {"id", string()}},
                         {"timestamp", "type", "id"}, "foxglove.SceneEntityDeletion");
  return object({{"deletions", array(deletion)}, {"entities", array(entity)}}, {"deletions", "entities"},
                "foxglove.SceneUpdate");
}

// ---- writing JSON into a reused buffer --------------------------------------------------------------------

void escapeInto(std::string_view text, std::string& out) {
  static constexpr char kHex[] = "0123456789abcdef";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      out += "\\u00";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
}

std::string jsonString(std::string_view text) {
  std::string out = "\"";
  escapeInto(text, out);
  out += '"';
  return out;
}

/// Appends to a std::string without allocating once it has the capacity (std::to_chars, no streams).
struct Writer {
  std::string& out;
  void raw(std::string_view s) { out.append(s.data(), s.size()); }
  /// Six decimals are below every sensor's resolution and keep the text short; non-finite → null.
  void num(double x) {
    if (!std::isfinite(x)) return raw("null");
    if (std::abs(x) < 1e9) x = std::round(x * 1e6) / 1e6;
    if (x == 0.0) x = 0.0;  // no "-0"
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    out.append(buf, static_cast<std::size_t>(r.ptr - buf));
  }
  /// Quaternions and unit vectors keep full precision (a rounded quaternion is no longer unit).
  void exact(double x) {
    if (!std::isfinite(x)) return raw("0");
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    out.append(buf, static_cast<std::size_t>(r.ptr - buf));
  }
  void integer(long long v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, static_cast<std::size_t>(r.ptr - buf));
  }
  void key(std::string_view k) {
    out += '"';
    raw(k);
    raw("\":");
  }
  void vec3(const Vec3& v, double scale = 1.0) {
    raw("{\"x\":");
    num(v.x() * scale);
    raw(",\"y\":");
    num(v.y() * scale);
    raw(",\"z\":");
    num(v.z() * scale);
    out += '}';
  }
  void quat(const Eigen::Quaterniond& q) {
    raw("{\"x\":");
    exact(q.x());
    raw(",\"y\":");
    exact(q.y());
    raw(",\"z\":");
    exact(q.z());
    raw(",\"w\":");
    exact(q.w());
    out += '}';
  }
  void pose(const SE3& X) {
    raw("{\"position\":");
    vec3(X.p);
    raw(",\"orientation\":");
    quat(Eigen::Quaterniond(X.R).normalized());
    out += '}';
  }
  void stamp(std::uint64_t ns) {
    raw("{\"sec\":");
    integer(static_cast<long long>(ns / 1000000000ull));
    raw(",\"nsec\":");
    integer(static_cast<long long>(ns % 1000000000ull));
    out += '}';
  }
  void color(double r, double g, double b, double a) {
    raw("{\"r\":");
    num(r);
    raw(",\"g\":");
    num(g);
    raw(",\"b\":");
    num(b);
    raw(",\"a\":");
    num(a);
    out += '}';
  }
};

double at(const Eigen::VectorXd& v, std::size_t k) {
  // a vector the session does not fill (yet) reads as null
  return static_cast<Eigen::Index>(k) < v.size() ? v[static_cast<Eigen::Index>(k)]
                                                 : std::numeric_limits<double>::quiet_NaN();
}

/// Plume colours by detector status (docs/architecture.md "Jet statuses").
Vec4 statusColor(int status) {
  switch (status) {
    case 0:
      return {1.0, 0.6, 0.1, 0.9};  // healthy: flame orange
    case 1:
      return {0.9, 0.1, 0.1, 0.9};  // fault
    case 2:
      return {0.4, 0.4, 0.4, 0.9};  // off
    case 3:
      return {0.9, 0.9, 0.1, 0.9};  // sensor fault
    case 4:
      return {0.9, 0.3, 0.7, 0.9};  // degraded
    case 5:
      return {0.5, 0.2, 0.9, 0.9};  // stuck
  }
  return {1.0, 1.0, 1.0, 0.9};
}

}  // namespace

const std::array<ChannelSpec, kChannelCount>& channelSpecs() {
  static const std::array<std::string, kChannelCount> schemas = {
      telemetrySchema().dump(), eventSchema().dump(), frameTransformsSchema().dump(), sceneUpdateSchema().dump()};
  static const std::array<ChannelSpec, kChannelCount> specs = {
      ChannelSpec{Channel::Telemetry, "/telemetry", "jetsim.Telemetry", "json", "jsonschema", schemas[0]},
      ChannelSpec{Channel::Events, "/events", "jetsim.Event", "json", "jsonschema", schemas[1]},
      ChannelSpec{Channel::Tf, "/tf", "foxglove.FrameTransforms", "json", "jsonschema", schemas[2]},
      ChannelSpec{Channel::Scene, "/scene", "foxglove.SceneUpdate", "json", "jsonschema", schemas[3]},
  };
  return specs;
}

const ChannelSpec* findChannel(std::string_view topic) {
  for (const ChannelSpec& s : channelSpecs())
    if (s.topic == topic) return &s;
  return nullptr;
}

std::uint64_t simTimeNs(double t_s) {
  if (!(t_s > 0.0)) return 0;
  if (t_s > 1.8e10) return std::numeric_limits<std::uint64_t>::max();  // beyond uint64 ns (570 years)
  return static_cast<std::uint64_t>(std::llround(t_s * 1e9));
}

ChannelEncoder::ChannelEncoder(const model::RobotModel& model, ChannelRun run)
    : run_(std::move(run)), scenario_escaped_(jsonString(run_.scenario)) {
  for (const model::Jet& j : model.jets) jet_names_.push_back(jsonString(j.name));
  for (const model::Frame& f : model.frames) {
    link_names_.push_back(jsonString(f.name));
    link_parents_.push_back(f.parent);
  }
  for (const model::Body& b : model.bodies) {
    const std::optional<int> frame = model.frameIndex(b.name);
    if (!frame) continue;  // every body is named after its URDF link (model/robot_model.hpp)
    const SE3 X_BF = model.frames[static_cast<std::size_t>(*frame)].X_BF;
    for (const model::Geometry& g : b.visuals) {
      Primitive p;
      p.type = g.type;
      p.frame = *frame;
      p.X_FG = X_BF.inverse() * g.X_BG;
      p.rgba = g.rgba;
      switch (g.type) {
        case model::Geometry::Type::Box:
          p.size = g.box_size;
          break;
        case model::Geometry::Type::Cylinder:
          p.size = Vec3(2 * g.radius, 2 * g.radius, g.length);
          break;
        case model::Geometry::Type::Sphere:
          p.size = Vec3::Constant(2 * g.radius);
          break;
        case model::Geometry::Type::Mesh:
          continue;  // meshes are for the URDF layer; the scene draws primitives only
      }
      primitives_.push_back(p);
    }
  }
  for (const model::Jet& j : model.jets)
    plumes_.push_back({j.frame, j.axis_F.normalized(), j.max_thrust_N > 0 ? j.max_thrust_N : 1.0});
}

void ChannelEncoder::checkPoses(std::span<const SE3> link_poses, const char* channel) const {
  if (link_poses.size() != link_names_.size())
    throwInputError(channel, "got " + std::to_string(link_poses.size()) + " link poses, the robot has " +
                                 std::to_string(link_names_.size()) + " links");
}

void ChannelEncoder::telemetry(const TelemetryFrame& f, std::string& out) const {
  out.clear();
  Writer w{out};
  w.raw("{\"t_s\":");
  w.num(f.t);
  w.raw(",\"run_id\":");
  w.integer(static_cast<long long>(run_.run_id));
  w.raw(",\"scenario\":");
  w.raw(scenario_escaped_);
  w.raw(",\"jets\":[");
  for (std::size_t k = 0; k < jet_names_.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const int status = i < f.status.size() ? f.status[i] : 0;
    if (k) w.out += ',';
    w.raw("{\"name\":");
    w.raw(jet_names_[k]);
    w.raw(",\"thrust_N\":");
    w.num(at(f.thrust_N, k));
    w.raw(",\"thrust_rate_cmd_Nps\":");
    w.num(at(f.thrust_rate_cmd_Nps, k));
    w.raw(",\"rpm_meas\":");
    w.num(at(f.rpm_meas, k));
    w.raw(",\"rpm_ref\":");
    w.num(at(f.rpm_ref, k));
    w.raw(",\"window_mean_rpm\":");
    w.num(at(f.window_mean_rpm, k));
    w.raw(",\"status\":");
    w.integer(status);
    w.raw(",\"status_name\":\"");
    w.raw(signals::jetStatusName(status));
    w.raw("\",\"capacity\":");
    w.num(at(f.capacity, k));
    w.out += '}';
  }
  w.raw("],\"momentum_error\":{\"linear\":");
  w.num(f.linear_momentum_error);
  w.raw(",\"angular\":");
  w.num(f.angular_momentum_error);
  w.raw("},\"errors\":{\"com_m\":");
  w.num(f.com_error);
  w.raw(",\"attitude_deg\":");
  w.num(f.attitude_error_rad * kRadToDeg);
  w.raw(",\"joint_rad\":");
  w.num(f.joint_error);
  w.raw("},\"com_m\":");
  w.vec3(f.com);
  w.raw(",\"com_ref_m\":");
  w.vec3(f.com_ref);
  w.raw(",\"rpy_deg\":");
  w.vec3(f.rpy, kRadToDeg);
  w.raw(",\"rpy_ref_deg\":");
  w.vec3(f.rpy_ref, kRadToDeg);
  w.raw(",\"base_position_m\":");
  w.vec3(f.base_position);
  w.raw(",\"contact_phase\":");
  w.integer(f.contact_phase);
  w.raw(",\"qp_status\":");
  w.integer(f.qp_status);
  w.out += '}';
}

void ChannelEncoder::frameTransforms(double t_s, std::span<const SE3> link_poses, std::string& out) const {
  checkPoses(link_poses, "/tf");
  out.clear();
  Writer w{out};
  const std::uint64_t ns = simTimeNs(t_s);
  w.raw("{\"transforms\":[");
  for (std::size_t i = 0; i < link_names_.size(); ++i) {
    if (i) w.out += ',';
    w.raw("{\"timestamp\":");
    w.stamp(ns);
    const int parent = link_parents_[i];
    const SE3 X_PL =
        parent < 0 ? link_poses[i] : link_poses[static_cast<std::size_t>(parent)].inverse() * link_poses[i];
    w.raw(",\"parent_frame_id\":");
    if (parent < 0) {
      w.out += '"';
      w.raw(kWorldFrame);
      w.out += '"';
    } else {
      w.raw(link_names_[static_cast<std::size_t>(parent)]);
    }
    w.raw(",\"child_frame_id\":");
    w.raw(link_names_[i]);
    w.raw(",\"translation\":");
    w.vec3(X_PL.p);
    w.raw(",\"rotation\":");
    w.quat(Eigen::Quaterniond(X_PL.R).normalized());
    w.out += '}';
  }
  w.raw("]}");
}

void ChannelEncoder::sceneUpdate(const TelemetryFrame& f, std::span<const SE3> link_poses, std::string& out) const {
  checkPoses(link_poses, "/scene");
  out.clear();
  Writer w{out};
  const std::uint64_t ns = simTimeNs(f.t);
  auto entityHead = [&](std::string_view id) {
    w.raw("{\"timestamp\":");
    w.stamp(ns);
    w.raw(",\"frame_id\":\"");
    w.raw(kWorldFrame);
    w.raw("\",\"id\":\"");
    w.raw(id);
    w.raw("\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[]");
  };
  auto primitives = [&](model::Geometry::Type type, const char* key) {
    w.raw(",\"");
    w.raw(key);
    w.raw("\":[");
    bool first = true;
    for (const Primitive& p : primitives_) {
      if (p.type != type) continue;
      if (!first) w.out += ',';
      first = false;
      w.raw("{\"pose\":");
      w.pose(link_poses[static_cast<std::size_t>(p.frame)] * p.X_FG);
      w.raw(",\"size\":");
      w.vec3(p.size);
      if (type == model::Geometry::Type::Cylinder) w.raw(",\"bottom_scale\":1,\"top_scale\":1");
      w.raw(",\"color\":");
      w.color(p.rgba[0], p.rgba[1], p.rgba[2], p.rgba[3]);
      w.out += '}';
    }
    w.out += ']';
  };
  w.raw("{\"deletions\":[],\"entities\":[");
  entityHead("robot");
  w.raw(",\"arrows\":[]");
  primitives(model::Geometry::Type::Box, "cubes");
  primitives(model::Geometry::Type::Sphere, "spheres");
  primitives(model::Geometry::Type::Cylinder, "cylinders");
  w.raw(",\"lines\":[],\"triangles\":[],\"texts\":[],\"models\":[]},");
  entityHead("plumes");
  w.raw(",\"arrows\":[");
  for (std::size_t k = 0; k < plumes_.size(); ++k) {
    const Plume& pl = plumes_[k];
    const SE3& X_WJ = link_poses[static_cast<std::size_t>(pl.frame)];
    const double T = at(f.thrust_N, k);
    const double share = std::isfinite(T) ? std::clamp(T / pl.max_thrust_N, 0.0, 1.5) : 0.0;
    const auto i = static_cast<Eigen::Index>(k);
    const int status = i < f.status.size() ? f.status[i] : 0;
    // the exhaust leaves against the thrust axis; an arrow points along its pose's +x
    const Vec3 exhaust = -(X_WJ.R * pl.axis_F);
    SE3 X_WA;
    X_WA.p = X_WJ.p;
    X_WA.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), exhaust).toRotationMatrix();
    if (k) w.out += ',';
    w.raw("{\"pose\":");
    w.pose(X_WA);
    w.raw(",\"shaft_length\":");
    w.num(0.02 + 0.4 * share);
    w.raw(",\"shaft_diameter\":0.04,\"head_length\":0.06,\"head_diameter\":0.08,\"color\":");
    const Vec4 c = statusColor(status);
    w.color(c[0], c[1], c[2], c[3]);
    w.out += '}';
  }
  w.raw("],\"cubes\":[],\"spheres\":[],\"cylinders\":[],\"lines\":[],\"triangles\":[],\"texts\":[],\"models\":[]}]}");
}

bool ChannelEncoder::event(std::string_view event_json, std::string& out) {
  out.clear();
  std::size_t b = 0, e = event_json.size();
  while (b < e && std::isspace(static_cast<unsigned char>(event_json[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(event_json[e - 1]))) --e;
  if (e - b < 2 || event_json[b] != '{' || event_json[e - 1] != '}') return false;
  if (!json::accept(event_json.begin() + static_cast<std::ptrdiff_t>(b),
                    event_json.begin() + static_cast<std::ptrdiff_t>(e)))
    return false;
  out.append(event_json.data() + b, e - b);
  return true;
}

}  // namespace jetsim::telemetry
