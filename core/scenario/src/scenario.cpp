#include "jetsim/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/common/error.hpp"
#include "jetsim/common/json_depth.hpp"
#include "jetsim/common/validate.hpp"
#include "jetsim/scenario/json_reader.hpp"

namespace jetsim::scenario {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string brief(const json& j) {
  return briefJson(j);
}

/// The scenario file's reader: the shared JsonReader plus the scenario's own value shapes and where its files
/// may be.
class Reader : public JsonReader {
 public:
  Reader(std::string source, std::vector<std::string> set_paths, const FileAccess& access = {})
      : JsonReader(std::move(source), std::move(set_paths)), access_(access) {
    redactValues(access.redact_values);
  }
  const FileAccess& access() const { return access_; }

  double nonNegative(const json& j, const std::string& path) const {
    return number(j, path, 0.0, std::numeric_limits<double>::max());
  }
  double positive(const json& j, const std::string& path) const {
    return number(j, path, 0.0, std::numeric_limits<double>::max(), true);
  }
  Vec3 vec3(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "expected an array of 3 numbers, got " + brief(j));
    Vec3 v;
    for (int i = 0; i < 3; ++i)
      v[i] = number(j[static_cast<std::size_t>(i)], element(path, static_cast<std::size_t>(i)));
    return v;
  }
  Vec3 positiveVec3(const json& j, const std::string& path) const {
    const Vec3 v = vec3(j, path);
    for (int i = 0; i < 3; ++i)
      if (!(v[i] > 0.0)) fail(element(path, static_cast<std::size_t>(i)), "value out of range (expected > 0)");
    return v;
  }

 private:
  FileAccess access_;
};

// ---- overrides ----------------------------------------------------------------------------------------

struct Override {
  std::vector<std::string> tokens;  // object keys or array indices
  std::string display;              // normalized "a.b[0].c"
  std::string text;                 // the whole argument
  json value;
};

Override parseOverride(const std::string& arg) {
  Override o;
  o.text = arg;
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) throwInputError("--set " + arg, "expected path.to.key=value");
  const std::string path = arg.substr(0, eq), value = arg.substr(eq + 1);
  std::string token;
  auto flush = [&] {
    if (token.empty()) throwInputError("--set " + arg, "empty key in path '" + path + "'");
    o.tokens.push_back(token);
    token.clear();
  };
  for (std::size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '.') {
      if (i > 0 && path[i - 1] == ']') continue;
      flush();
    } else if (c == '[') {
      flush();
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) throwInputError("--set " + arg, "unclosed '[' in path '" + path + "'");
      token = path.substr(i + 1, close - i - 1);
      flush();
      i = close;
    } else {
      token += c;
    }
  }
  if (!token.empty() || path.back() == '.') flush();
  for (const std::string& t : o.tokens) {
    const bool index = std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (index && !o.display.empty())
      o.display += "[" + t + "]";
    else
      o.display += (o.display.empty() ? "" : ".") + t;
  }
  if (jsonNestingDepth(value) > kMaxJsonDepth)
    throwInputError("--set " + arg, "the value nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  try {
    o.value = json::parse(value);
  } catch (const json::exception&) {
    o.value = value;  // a bare word (or a number no double holds) is a string
  }
  return o;
}

void applyOverride(json& doc, const Override& o, const std::string& source) {
  json* node = &doc;
  std::string where;
  for (std::size_t i = 0; i < o.tokens.size(); ++i) {
    const std::string& t = o.tokens[i];
    const bool last = i + 1 == o.tokens.size();
    if (node->is_array()) {
      const bool index = std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }) && !t.empty();
      if (!index)
        throwInputError(source + ": --set " + o.text, "'" + where + "' is an array; '" + t + "' is not an index");
      const std::size_t k = std::stoul(t);
      if (k >= node->size())
        throwInputError(source + ": --set " + o.text, "index " + t + " out of range ('" + where + "' has " +
                                                          std::to_string(node->size()) + " elements)");
      where += "[" + t + "]";
      node = &(*node)[k];
    } else {
      if (node->is_null()) *node = json::object();
      if (!node->is_object())
        throwInputError(source + ": --set " + o.text, "'" + where + "' is not an object (it is " + brief(*node) + ")");
      where += (where.empty() ? "" : ".") + t;
      if (!last && !node->contains(t)) (*node)[t] = json::object();
      node = &(*node)[t];
    }
  }
  *node = o.value;
}

// ---- paths --------------------------------------------------------------------------------------------

/// True when `p` (canonical) is `root` (canonical) or inside it, compared component by component.
bool within(const fs::path& p, const fs::path& root) {
  auto pi = p.begin();
  for (auto ri = root.begin(); ri != root.end(); ++ri, ++pi) {
    if (ri->empty()) continue;  // a trailing separator
    if (pi == p.end() || *pi != *ri) return false;
  }
  return true;
}

/// The confined resolution (FileAccess::roots): the candidates of the open resolution, each with symlinks and
/// ".." resolved, count only inside a root, so nothing is learnt of files elsewhere (not even that they exist).
std::string resolveConfined(const Reader& r, const fs::path& p, const std::string& key_path,
                            const std::string& base_dir) {
  std::vector<fs::path> roots;
  for (const std::string& root : r.access().roots) {
    std::error_code ec;
    const fs::path c = fs::canonical(root, ec);
    if (!ec) roots.push_back(c);
  }
  std::vector<fs::path> candidates;
  std::error_code ec;
  if (p.is_absolute()) {
    candidates.push_back(p);
  } else {
    fs::path dir = fs::absolute(base_dir.empty() ? fs::path(".") : fs::path(base_dir), ec);
    for (; !dir.empty(); dir = dir.parent_path()) {
      candidates.push_back(dir / p);
      if (dir == dir.parent_path()) break;
    }
  }
  bool inside = false;
  for (const fs::path& candidate : candidates) {
    const fs::path c = fs::weakly_canonical(candidate, ec);
    if (ec || std::none_of(roots.begin(), roots.end(), [&](const fs::path& root) { return within(c, root); }))
      continue;
    inside = true;
    if (fs::is_regular_file(c, ec)) return c.string();
  }
  if (!inside)
    throw PathNotAllowedError(r.source() + ": " + key_path +
                                  ": the file is outside the service's data roots (the scenarios directory and each "
                                  "--data-root DIR)",
                              key_path);
  r.fail(key_path, "file not found: \"" + p.string() + "\" (relative paths are taken from the project root)");
}

std::string resolvePath(const Reader& r, const std::string& given, const std::string& key_path,
                        const std::string& base_dir) {
  if (given.empty()) r.fail(key_path, "empty path");
  const fs::path p(given);
  if (r.access().confined()) return resolveConfined(r, p, key_path, base_dir);
  std::error_code ec;  // a name the system refuses (too long, say) is a file not found, not an exception
  if (p.is_absolute()) {
    if (!fs::exists(p, ec)) r.fail(key_path, "file not found: \"" + given + "\"");
    return p.string();
  }
  fs::path dir = fs::absolute(base_dir.empty() ? fs::path(".") : fs::path(base_dir), ec);
  for (; !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / p, ec)) return (dir / p).lexically_normal().string();
    if (dir == dir.parent_path()) break;
  }
  const fs::path cwd = fs::current_path(ec);
  if (!cwd.empty() && fs::exists(cwd / p, ec)) return (cwd / p).lexically_normal().string();
  r.fail(key_path, "file not found: \"" + given + "\" (relative paths are taken from the project root)");
}

// ---- sections -----------------------------------------------------------------------------------------

void readTurbine(const Reader& r, const json& j, sim::TurbineSettings& t) {
  const std::string path = "turbine";
  r.object(j, path, {"model", "K_P", "K_I", "u_min", "u_max", "shutdown_rate_Nps", "engine_flameout_thrust_N"});
  if (j.contains("model")) {
    const std::string m = r.text(j["model"], path + ".model");
    if (m == "ideal")
      t.model = sim::TurbineModel::Ideal;
    else if (m == "engine")
      t.model = sim::TurbineModel::Engine;
    else
      r.fail(path + ".model", "unknown turbine model \"" + m + "\" (expected ideal, engine)");
  }
  if (j.contains("K_P")) t.K_P = r.nonNegative(j["K_P"], path + ".K_P");
  if (j.contains("K_I")) t.K_I = r.nonNegative(j["K_I"], path + ".K_I");
  if (j.contains("u_min")) t.u_min = r.nonNegative(j["u_min"], path + ".u_min");
  if (j.contains("u_max")) t.u_max = r.positive(j["u_max"], path + ".u_max");
  if (j.contains("shutdown_rate_Nps"))
    t.shutdown_rate_Nps = r.number(j["shutdown_rate_Nps"], path + ".shutdown_rate_Nps", -1e6, 0.0);
  if (j.contains("engine_flameout_thrust_N"))
    t.engine_flameout_thrust_N = r.nonNegative(j["engine_flameout_thrust_N"], path + ".engine_flameout_thrust_N");
  r.validated(t, path);
}

void readNoise(const Reader& r, const json& j, sim::PlantSettings& p) {
  const std::string path = "sensor_noise";
  r.object(j, path,
           {"base_position_m", "base_orientation_rad", "base_linear_velocity_mps", "base_angular_velocity_radps",
            "joint_position_rad", "joint_velocity_radps", "thrust_N", "contact_force_N", "rpm"});
  auto opt = [&](const char* key, double& out) {
    if (j.contains(key)) out = r.nonNegative(j[key], Reader::child(path, key));
  };
  opt("base_position_m", p.noise.base_position_m);
  opt("base_orientation_rad", p.noise.base_orientation_rad);
  opt("base_linear_velocity_mps", p.noise.base_linear_velocity_mps);
  opt("base_angular_velocity_radps", p.noise.base_angular_velocity_radps);
  opt("joint_position_rad", p.noise.joint_position_rad);
  opt("joint_velocity_radps", p.noise.joint_velocity_radps);
  opt("thrust_N", p.noise.thrust_N);
  opt("contact_force_N", p.noise.contact_force_N);
  opt("rpm", p.rpm.noise_std_rpm);
  r.validated(p.noise, path);
}

/// The optional keys of one JSON object: each setter keeps the default when its key is absent.
struct OptionalKeys {
  const Reader& r;
  const json& j;
  const std::string& path;
  void nonneg(const char* key, double& out) const {
    if (j.contains(key)) out = r.nonNegative(j[key], Reader::child(path, key));
  }
  void pos(const char* key, double& out) const {
    if (j.contains(key)) out = r.positive(j[key], Reader::child(path, key));
  }
  void flag(const char* key, bool& out) const {
    if (j.contains(key)) out = r.boolean(j[key], Reader::child(path, key));
  }
};

void readController(const Reader& r, const json& j, control::FlightControllerSettings& c) {
  const std::string path = "controller";
  r.object(j, path,
           {"weight_momentum",
            "weight_consistency",
            "weight_postural",
            "weight_joint_velocity",
            "weight_thrust_rate",
            "hessian_regularization",
            "thrust_rate_max_Nps",
            "joint_velocity_max_radps",
            "epsilon_T",
            "epsilon_s",
            "thrust_bound_decay_rate",
            "K_P",
            "K_D",
            "K_O",
            "c0",
            "c1",
            "schedule",
            "weight_feet_velocity",
            "weight_contact_rate",
            "contact_rate_max",
            "takeoff_epsilon_step",
            "takeoff_force_threshold_N",
            "contact_wrench_from_measurement",
            "contact_wrench_projection",
            "contact_load_N",
            "hold_legs_in_contact",
            "weight_contact_jet_moment",
            "contact_jet_moment_gain",
            "settle_thrust_decay_rate",
            "settle_thrust_decay_floor_Nps",
            "settle_momentum_fade_power",
            "settle_linear_weight_scale",
            "settle_rate_max",
            "settle_idle_thrust_N",
            "settle_share_after_fault",
            "weight_settle_cop",
            "settle_cop_gain",
            "weight_settle_decay",
            "settle_cop_ratio_lo",
            "settle_cop_ratio_hi",
            "settle_shared_holds_posture",
            "settle_joint_integral_leak",
            "landing_posture_limit_margin_deg",
            "weight_feet_level",
            "feet_level_gain",
            "weight_feet_centring",
            "weight_feet_centring_landing_posture",
            "weight_feet_centring_one_sole_posture",
            "feet_centring_gain"});
  const OptionalKeys keys{r, j, path};
  auto vec = [&](const char* key, Vec3& out) {
    if (j.contains(key)) out = r.positiveVec3(j[key], Reader::child(path, key));
  };
  keys.nonneg("weight_momentum", c.weight_momentum);
  keys.nonneg("weight_consistency", c.weight_consistency);
  keys.nonneg("weight_postural", c.weight_postural);
  keys.nonneg("weight_joint_velocity", c.weight_joint_velocity);
  keys.nonneg("weight_thrust_rate", c.weight_thrust_rate);
  keys.pos("hessian_regularization", c.hessian_regularization);
  keys.pos("thrust_rate_max_Nps", c.thrust_rate_max_Nps);
  keys.pos("joint_velocity_max_radps", c.joint_velocity_max_radps);
  keys.pos("epsilon_T", c.epsilon_T);
  keys.pos("epsilon_s", c.epsilon_s);
  keys.nonneg("thrust_bound_decay_rate", c.thrust_bound_decay_rate);
  keys.pos("K_O", c.K_O);
  vec("K_P", c.K_P);
  vec("K_D", c.K_D);
  vec("c0", c.c0);
  vec("c1", c.c1);
  // ground phases (docs/ground.md)
  keys.nonneg("weight_feet_velocity", c.weight_feet_velocity);
  keys.nonneg("weight_contact_rate", c.weight_contact_rate);
  keys.pos("contact_rate_max", c.contact_rate_max);
  keys.nonneg("takeoff_epsilon_step", c.takeoff_epsilon_step);
  keys.nonneg("takeoff_force_threshold_N", c.takeoff_force_threshold_N);
  keys.flag("contact_wrench_from_measurement", c.contact_wrench_from_measurement);
  keys.flag("contact_wrench_projection", c.contact_wrench_projection);
  keys.nonneg("contact_load_N", c.contact_load_N);
  keys.flag("hold_legs_in_contact", c.hold_legs_in_contact);
  keys.nonneg("weight_contact_jet_moment", c.weight_contact_jet_moment);
  keys.nonneg("contact_jet_moment_gain", c.contact_jet_moment_gain);
  keys.nonneg("settle_thrust_decay_rate", c.settle_thrust_decay_rate);
  keys.nonneg("settle_thrust_decay_floor_Nps", c.settle_thrust_decay_floor_Nps);
  keys.nonneg("settle_momentum_fade_power", c.settle_momentum_fade_power);
  keys.nonneg("settle_linear_weight_scale", c.settle_linear_weight_scale);
  keys.nonneg("settle_rate_max", c.settle_rate_max);
  keys.nonneg("settle_idle_thrust_N", c.settle_idle_thrust_N);
  keys.flag("settle_share_after_fault", c.settle_share_after_fault);
  keys.nonneg("weight_settle_cop", c.weight_settle_cop);
  keys.nonneg("settle_cop_gain", c.settle_cop_gain);
  keys.nonneg("weight_settle_decay", c.weight_settle_decay);
  keys.nonneg("settle_cop_ratio_lo", c.settle_cop_ratio_lo);
  keys.nonneg("settle_cop_ratio_hi", c.settle_cop_ratio_hi);
  keys.flag("settle_shared_holds_posture", c.settle_shared_holds_posture);
  keys.flag("settle_joint_integral_leak", c.settle_joint_integral_leak);
  keys.nonneg("landing_posture_limit_margin_deg", c.landing_posture_limit_margin_deg);
  keys.nonneg("weight_feet_level", c.weight_feet_level);
  keys.nonneg("feet_level_gain", c.feet_level_gain);
  keys.nonneg("weight_feet_centring", c.weight_feet_centring);
  keys.nonneg("weight_feet_centring_landing_posture", c.weight_feet_centring_landing_posture);
  keys.nonneg("weight_feet_centring_one_sole_posture", c.weight_feet_centring_one_sole_posture);
  keys.nonneg("feet_centring_gain", c.feet_centring_gain);
  if (j.contains("schedule")) {
    const json& s = j["schedule"];
    const std::string sp = path + ".schedule";
    r.object(s, sp, {"alpha", "ramp_s", "hold_s"});
    if (s.contains("alpha")) c.schedule.alpha = r.number(s["alpha"], sp + ".alpha", 1.0, 1e6);
    if (s.contains("ramp_s")) c.schedule.ramp_s = r.nonNegative(s["ramp_s"], sp + ".ramp_s");
    if (s.contains("hold_s")) c.schedule.hold_s = r.nonNegative(s["hold_s"], sp + ".hold_s");
  }
}

signals::FaultEvent readFault(const Reader& r, const json& j, const std::string& path, double duration) {
  r.object(j, path, {"t_s", "jet", "kind", "fraction", "rpm_mode"});
  for (const char* required : {"t_s", "jet", "kind"})
    if (!j.contains(required)) r.fail(Reader::child(path, required), "missing (required)");
  signals::FaultEvent e;
  e.t = r.number(j["t_s"], path + ".t_s", 0.0, duration);
  e.jet = static_cast<int>(r.integer(j["jet"], path + ".jet", 0, 1000000));
  const std::string kind = r.text(j["kind"], path + ".kind");
  try {
    e.kind = signals::faultKindFromString(kind);
  } catch (const InputError&) {
    r.fail(path + ".kind",
           "unknown fault kind \"" + kind + "\" (expected shutdown, partial, stuck, rpm_sensor, clear)");
  }
  if (j.contains("fraction")) {
    if (e.kind != signals::FaultKind::Partial) r.fail(path + ".fraction", "only allowed for kind \"partial\"");
    e.fraction = r.number(j["fraction"], path + ".fraction", 0.0, 1.0, true);
    if (e.fraction >= 1.0) r.fail(path + ".fraction", "value out of range (expected in the open interval (0, 1))");
  }
  if (j.contains("rpm_mode")) {
    if (e.kind != signals::FaultKind::RpmSensor) r.fail(path + ".rpm_mode", "only allowed for kind \"rpm_sensor\"");
    const std::string mode = r.text(j["rpm_mode"], path + ".rpm_mode");
    if (mode == "freeze")
      e.rpm_mode = signals::RpmSensorMode::Freeze;
    else if (mode == "zero")
      e.rpm_mode = signals::RpmSensorMode::Zero;
    else
      r.fail(path + ".rpm_mode", "unknown RPM sensor mode \"" + mode + "\" (expected freeze, zero)");
  }
  return e;
}

void readReferences(const Reader& r, const json& j, const std::string& base_dir, Scenario& sc) {
  const std::string path = "references";
  r.object(j, path,
           {"post_fault",
            "landing_after_fault",
            "landing_posture_blend_s",
            "landing_posture_settle_s",
            "landing_posture_blend_headroom_N",
            "landing_posture_blend_max_s",
            "step_m",
            "step_rpy_deg",
            "fault_slowdown_rate",
            "fault_slowdown_s",
            "roll_limit_deg",
            "pitch_min_deg",
            "pitch_max_deg",
            "com_settling_s",
            "jerk_settling_s",
            "joint_settling_s",
            "omega_settling_s",
            "rotation_gain",
            "landing_gain",
            "landing_speed_min",
            "landing_speed_max",
            "feet_level_start_m",
            "feet_level_full_m",
            "feet_level_start_after_fault_m",
            "feet_level_full_after_fault_m",
            "stand_on_level_soles"});
  control::ReferenceGeneratorSettings& g = sc.references;
  const OptionalKeys keys{r, j, path};
  auto nonnegVec = [&](const char* key, Vec3& out) {
    if (!j.contains(key)) return;
    out = r.vec3(j[key], Reader::child(path, key));
    for (int i = 0; i < 3; ++i)
      if (out[i] < 0.0)
        r.fail(Reader::element(Reader::child(path, key), static_cast<std::size_t>(i)),
               "value out of range (expected ≥ 0)");
  };
  nonnegVec("step_m", g.step_m);
  nonnegVec("step_rpy_deg", g.step_rpy_deg);
  keys.nonneg("fault_slowdown_rate", g.fault_slowdown_rate);
  keys.nonneg("fault_slowdown_s", g.fault_slowdown_s);
  keys.nonneg("landing_gain", g.landing_gain);
  keys.pos("landing_speed_min", g.landing_speed_min);
  keys.pos("landing_speed_max", g.landing_speed_max);
  keys.nonneg("feet_level_start_m", g.feet_level_start_m);
  keys.nonneg("feet_level_full_m", g.feet_level_full_m);
  keys.nonneg("feet_level_start_after_fault_m", g.feet_level_start_after_fault_m);
  keys.nonneg("feet_level_full_after_fault_m", g.feet_level_full_after_fault_m);
  keys.flag("stand_on_level_soles", g.stand_on_level_soles);
  if (j.contains("roll_limit_deg")) g.roll_limit_deg = r.number(j["roll_limit_deg"], path + ".roll_limit_deg", 0, 90);
  if (j.contains("pitch_min_deg")) g.pitch_min_deg = r.number(j["pitch_min_deg"], path + ".pitch_min_deg", -90, 90);
  if (j.contains("pitch_max_deg")) g.pitch_max_deg = r.number(j["pitch_max_deg"], path + ".pitch_max_deg", -90, 90);
  if (g.pitch_min_deg > g.pitch_max_deg)
    r.fail(path + ".pitch_min_deg", "must not exceed pitch_max_deg (" + numberText(g.pitch_max_deg) + ")");
  keys.pos("com_settling_s", g.com_settling_s);
  keys.pos("jerk_settling_s", g.jerk_settling_s);
  keys.pos("joint_settling_s", g.joint_settling_s);
  keys.pos("omega_settling_s", g.omega_settling_s);
  keys.nonneg("rotation_gain", g.rotation_gain);
  keys.nonneg("landing_posture_blend_s", g.landing_posture_blend_s);
  keys.nonneg("landing_posture_blend_headroom_N", g.landing_posture_blend_headroom_N);
  keys.nonneg("landing_posture_blend_max_s", g.landing_posture_blend_max_s);
  keys.nonneg("landing_posture_settle_s", g.landing_posture_settle_s);
  auto files = [&](const char* key, std::vector<PostFaultReferenceFile>& out, bool landing) {
    if (!j.contains(key)) return;
    const json& list = j[key];
    const std::string fp = Reader::child(path, key);
    if (!list.is_array()) r.fail(fp, "expected an array of file paths, got " + r.brief(list));
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string ep = Reader::element(fp, i);
      const std::string file = resolvePath(r, r.text(list[i], ep), ep, base_dir);
      try {
        out.push_back(readPostFaultReferenceFile(file));
      } catch (const InputError& e) {
        throwFileInputError(r.source(), ep, "references file", e.what());
      }
      if (landing && !out.back().landing)
        r.fail(ep, "the file is not a landing posture (it has no \"landing\" object; jetsim refgen --landing writes one)");
      if (!landing && out.back().landing)
        r.fail(ep, "the file is a landing posture (jetsim refgen --landing): list it under references.landing_after_fault");
      for (std::size_t k = 0; k + 1 < out.size(); ++k)
        if (out[k].failed_jet == out.back().failed_jet)
          r.fail(ep, "a second references file for the jet of " + Reader::element(fp, k));
    }
  };
  files("post_fault", sc.post_fault_references, false);
  files("landing_after_fault", sc.landing_references, true);
}

void readManeuvers(const Reader& r, const json& j, Scenario& sc) {
  if (!j.is_array()) r.fail("maneuvers", "expected an array, got " + r.brief(j));
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string path = Reader::element("maneuvers", i);
    const json& m = j[i];
    r.object(m, path, {"start_s", "end_s", "maneuver"});
    for (const char* required : {"start_s", "end_s", "maneuver"})
      if (!m.contains(required)) r.fail(Reader::child(path, required), "missing (required)");
    control::ManeuverInterval interval;
    // intervals past duration_s are allowed (a shortened run simply ends before them)
    interval.start_s = r.number(m["start_s"], path + ".start_s", 0.0, 86400.0);
    interval.end_s = r.number(m["end_s"], path + ".end_s", 0.0, 86400.0);
    if (!(interval.end_s > interval.start_s))
      r.fail(path + ".end_s", "must be later than start_s (" + numberText(interval.start_s) + ")");
    const std::string name = r.text(m["maneuver"], path + ".maneuver");
    if (!control::parseManeuver(name, interval.maneuver))
      r.fail(path + ".maneuver",
             "unknown maneuver \"" + name + "\" (expected one of: " + control::maneuverNames() + ")");
    sc.maneuvers.push_back(interval);
  }
  std::stable_sort(sc.maneuvers.begin(), sc.maneuvers.end(),
                   [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
}

int countJets(const Reader& r, const std::string& jets_file) {
  std::ifstream in(jets_file);
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throwFileInputError(r.source(), "robot.jets", "jets file", "cannot read \"" + jets_file + "\": " + e.what());
  }
  if (j.is_object() && j.contains("jets") && j["jets"].is_array()) return static_cast<int>(j["jets"].size());
  r.fail("robot.jets", "the jets file has no \"jets\" array");
}

Scenario read(const Reader& r, const json& doc, const std::string& base_dir) {
  Scenario sc;
  sc.source = r.source();
  r.object(doc, "",
           {"name", "description", "duration_s", "seed", "robot", "turbine", "initial_state", "faults", "sensor_noise",
            "rates", "world", "detector", "controller", "maneuvers", "references"});
  sc.name = fs::path(r.source()).stem().string();
  if (doc.contains("name")) sc.name = r.text(doc["name"], "name");
  if (doc.contains("description")) (void)r.text(doc["description"], "description");
  if (!doc.contains("duration_s")) r.fail("duration_s", "missing (required)");
  sc.duration_s = r.number(doc["duration_s"], "duration_s", 0.0, 86400.0, true);
  if (doc.contains("seed"))
    sc.seed = static_cast<std::uint64_t>(r.integer(doc["seed"], "seed", 0, std::numeric_limits<long long>::max()));

  // robot
  if (!doc.contains("robot")) r.fail("robot", "missing (required)");
  const json& robot = doc["robot"];
  r.object(robot, "robot", {"urdf", "jets", "controlled_joints"});
  for (const char* key : {"urdf", "jets", "controlled_joints"})
    if (!robot.contains(key)) r.fail(Reader::child("robot", key), "missing (required)");
  sc.robot.urdf = resolvePath(r, r.text(robot["urdf"], "robot.urdf"), "robot.urdf", base_dir);
  sc.robot.jets = resolvePath(r, r.text(robot["jets"], "robot.jets"), "robot.jets", base_dir);
  sc.robot.controlled_joints = resolvePath(r, r.text(robot["controlled_joints"], "robot.controlled_joints"),
                                           "robot.controlled_joints", base_dir);

  // plant defaults for flight scenarios
  sc.plant.world.ground = false;
  sc.plant.turbine.model = sim::TurbineModel::Ideal;
  if (doc.contains("turbine")) readTurbine(r, doc["turbine"], sc.plant.turbine);

  if (doc.contains("initial_state")) {
    const json& is = doc["initial_state"];
    r.object(is, "initial_state", {"posture", "base_position_m", "base_rpy_deg", "on_ground"});
    if (is.contains("on_ground")) sc.initial.on_ground = r.boolean(is["on_ground"], "initial_state.on_ground");
    if (is.contains("posture"))
      sc.initial.posture =
          resolvePath(r, r.text(is["posture"], "initial_state.posture"), "initial_state.posture", base_dir);
    if (is.contains("base_position_m"))
      sc.initial.base_position_m = r.vec3(is["base_position_m"], "initial_state.base_position_m");
    if (is.contains("base_rpy_deg")) {
      sc.initial.base_rpy_deg = r.vec3(is["base_rpy_deg"], "initial_state.base_rpy_deg");
      for (int i = 0; i < 2; ++i)
        if (std::abs(sc.initial.base_rpy_deg[i]) >= 90.0)
          r.fail(Reader::element("initial_state.base_rpy_deg", static_cast<std::size_t>(i)),
                 "value out of range (expected |roll|, |pitch| < 90)");
    }
  }

  if (doc.contains("sensor_noise")) readNoise(r, doc["sensor_noise"], sc.plant);

  if (doc.contains("rates")) {
    const json& rt = doc["rates"];
    r.object(rt, "rates", {"control_hz", "physics_hz"});
    if (rt.contains("control_hz")) sc.rates.control_hz = r.number(rt["control_hz"], "rates.control_hz", 1.0, 10000.0);
    if (rt.contains("physics_hz")) sc.rates.physics_hz = r.number(rt["physics_hz"], "rates.physics_hz", 1.0, 1000000.0);
    r.validated(sc.rates, "rates");
  }

  if (doc.contains("world")) {
    const json& w = doc["world"];
    r.object(w, "world",
             {"ground", "gravity_mps2", "momentum_projection", "servo_period_s", "servo_contact_period_s",
              "servo_balancing", "servo_balancing_feet_weight", "servo_balancing_wrench_weight"});
    if (w.contains("ground")) sc.plant.world.ground = r.boolean(w["ground"], "world.ground");
    if (w.contains("servo_period_s"))
      sc.plant.servo.period_s = r.number(w["servo_period_s"], "world.servo_period_s", 1e-6, 1.0);
    if (w.contains("servo_contact_period_s"))
      sc.plant.servo.contact_period_s =
          r.number(w["servo_contact_period_s"], "world.servo_contact_period_s", 1e-6, 1.0);
    if (w.contains("servo_balancing"))
      sc.plant.servo.balancing = r.boolean(w["servo_balancing"], "world.servo_balancing");
    if (w.contains("servo_balancing_feet_weight"))
      sc.plant.servo.balancing_feet_weight =
          r.positive(w["servo_balancing_feet_weight"], "world.servo_balancing_feet_weight");
    if (w.contains("servo_balancing_wrench_weight"))
      sc.plant.servo.balancing_wrench_weight =
          r.positive(w["servo_balancing_wrench_weight"], "world.servo_balancing_wrench_weight");
    if (w.contains("momentum_projection"))
      sc.plant.momentum_projection = r.boolean(w["momentum_projection"], "world.momentum_projection");
    if (w.contains("gravity_mps2"))
      sc.plant.world.gravity = r.number(w["gravity_mps2"], "world.gravity_mps2", 0.0, 100.0);
  }

  if (sc.initial.on_ground && !sc.plant.world.ground)
    r.fail("initial_state.on_ground", "a robot standing at t = 0 needs \"world\": {\"ground\": true}");

  if (doc.contains("detector")) {
    const json& d = doc["detector"];
    r.object(d, "detector", {"rpm_threshold", "confirmation_time_s", "window"});
    if (d.contains("rpm_threshold"))
      sc.detector.rpm_threshold = r.positive(d["rpm_threshold"], "detector.rpm_threshold");
    if (d.contains("confirmation_time_s"))
      sc.detector.confirmation_time_s = r.nonNegative(d["confirmation_time_s"], "detector.confirmation_time_s");
    if (d.contains("window"))
      sc.detector.window = static_cast<int>(r.integer(d["window"], "detector.window", 1, 100000));
  }

  if (doc.contains("controller")) readController(r, doc["controller"], sc.controller);
  if (doc.contains("maneuvers")) readManeuvers(r, doc["maneuvers"], sc);
  if (doc.contains("references")) readReferences(r, doc["references"], base_dir, sc);

  // consistent timing and seeds
  const double Ts = 1.0 / sc.rates.control_hz;
  sc.plant.world.dt = 1.0 / sc.rates.physics_hz;
  sc.plant.seed = sc.seed;
  sc.plant.rpm.seed = sc.seed;
  sc.detector.Ts = Ts;
  sc.controller.Ts = Ts;
  sc.controller.gravity = sc.plant.world.gravity;
  sc.plant.servo.contact = sc.controller.contact;  // the balancing servo keeps the controller's sole rows
  sc.references.Ts = Ts;
  r.validated(sc.references, "references");
  r.validated(sc.plant.world, "world");
  r.validated(sc.detector, "detector");
  r.validated(sc.controller, "controller");
  r.validated(sc.plant, "");

  if (doc.contains("faults")) {
    const json& f = doc["faults"];
    if (!f.is_array()) r.fail("faults", "expected an array, got " + r.brief(f));
    const int n_jets = countJets(r, sc.robot.jets);
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string path = Reader::element("faults", i);
      signals::FaultEvent e = readFault(r, f[i], path, sc.duration_s);
      if (e.jet >= n_jets)
        r.fail(path + ".jet", "jet index " + std::to_string(e.jet) + " out of range (the robot has " +
                                  std::to_string(n_jets) + " jets, indices 0 to " + std::to_string(n_jets - 1) + ")");
      try {
        e.validate(n_jets);
      } catch (const InputError& err) {
        r.fail(path, err.what());
      }
      sc.faults.push_back(e);
    }
    std::stable_sort(sc.faults.begin(), sc.faults.end(),
                     [](const signals::FaultEvent& a, const signals::FaultEvent& b) { return a.t < b.t; });
  }
  return sc;
}

}  // namespace

PostFaultReferenceFile readPostFaultReferenceFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwInputError(path, "cannot open the references file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throwInputError(path, std::string("invalid JSON: ") + e.what());
  }
  const Reader r(path, {});
  if (!j.is_object()) r.fail("", "expected a JSON object at the top level");
  for (const char* key : {"failed_jet", "joint_names", "joint_positions_rad", "rpy_rad"})
    if (!j.contains(key)) r.fail(key, "missing (required)");
  PostFaultReferenceFile f;
  f.path = path;
  if (j["failed_jet"].is_null()) r.fail("failed_jet", "null: a no-failure file has no post-fault references");
  f.failed_jet = r.text(j["failed_jet"], "failed_jet");
  const json& names = j["joint_names"];
  const json& values = j["joint_positions_rad"];
  if (!names.is_array()) r.fail("joint_names", "expected an array of names, got " + brief(names));
  if (!values.is_array()) r.fail("joint_positions_rad", "expected an array of numbers, got " + brief(values));
  if (names.size() != values.size())
    r.fail("joint_positions_rad",
           "has " + std::to_string(values.size()) + " values for " + std::to_string(names.size()) + " joint_names");
  for (std::size_t i = 0; i < names.size(); ++i) {
    f.joint_names.push_back(r.text(names[i], Reader::element("joint_names", i)));
    f.joint_positions_rad.push_back(r.number(values[i], Reader::element("joint_positions_rad", i)));
  }
  f.rpy_rad = r.vec3(j["rpy_rad"], "rpy_rad");
  f.landing = j.contains("landing");
  if (f.landing) {
    const json& l = j["landing"];
    if (!l.is_object()) r.fail("landing", "expected an object, got " + brief(l));
    if (l.contains("soles")) {
      const json& soles = l["soles"];
      if (!soles.is_array() || soles.size() != 2) r.fail("landing.soles", "expected two sole frame names");
      for (std::size_t i = 0; i < 2; ++i)
        f.landing_soles.push_back(r.text(soles[i], Reader::element("landing.soles", i)));
    }
    if (l.contains("com_sole_weights")) {
      const json& w = l["com_sole_weights"];
      if (!w.is_array() || w.size() != 2) r.fail("landing.com_sole_weights", "expected two numbers, got " + brief(w));
      for (std::size_t i = 0; i < 2; ++i)
        f.landing_com_sole_weights[static_cast<Eigen::Index>(i)] =
            r.nonNegative(w[i], Reader::element("landing.com_sole_weights", i));
      if (std::abs(f.landing_com_sole_weights.sum() - 1.0) > 1e-6)
        r.fail("landing.com_sole_weights", "the two weights must sum to 1");
      f.landing_com_sole_weights /= f.landing_com_sole_weights.sum();  // the controller checks the sum to 1e-9
      if (f.landing_soles.empty()) r.fail("landing.soles", "missing: com_sole_weights needs the soles it weights");
    }
  }
  return f;
}

int Rates::physicsStepsPerControl() const {
  return static_cast<int>(std::lround(physics_hz / control_hz));
}

void Rates::validate() const {
  if (!std::isfinite(control_hz) || !(control_hz > 0.0)) throwInputError("control_hz", "expected a finite value > 0");
  if (!std::isfinite(physics_hz) || !(physics_hz > 0.0)) throwInputError("physics_hz", "expected a finite value > 0");
  const double ratio = physics_hz / control_hz;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9)
    throwInputError("physics_hz", "must be a whole multiple (≥ 1) of control_hz (got " + std::to_string(physics_hz) +
                                      " and " + std::to_string(control_hz) + ")");
}

void Scenario::validate() const {
  auto check = [&](const auto& settings, const char* where) {
    try {
      settings.validate();
    } catch (const InputError& e) {
      throwInputError(source + ": " + where, e.what());
    }
  };
  if (!std::isfinite(duration_s) || !(duration_s > 0.0)) throwInputError(source + ": duration_s", "expected > 0");
  check(rates, "rates");
  check(plant, "plant");
  check(detector, "detector");
  check(controller, "controller");
  check(references, "references");
  for (std::size_t i = 0; i < maneuvers.size(); ++i)
    if (!(maneuvers[i].start_s >= 0.0 && maneuvers[i].start_s < maneuvers[i].end_s))
      throwInputError(source + ": maneuvers[" + std::to_string(i) + "]", "interval starts before 0 or is empty");
  for (std::size_t i = 0; i < faults.size(); ++i)
    if (!(faults[i].t >= 0.0 && faults[i].t <= duration_s))
      throwInputError(source + ": faults[" + std::to_string(i) + "].t_s", "outside [0, duration_s]");
}

Scenario parseScenario(const std::string& json_text, const std::string& source, const std::string& base_dir,
                       const std::vector<std::string>& overrides, const FileAccess& access) {
  std::vector<Override> parsed;
  std::vector<std::string> set_paths;
  for (const std::string& o : overrides) {
    parsed.push_back(parseOverride(o));
    set_paths.push_back(parsed.back().display);
  }
  if (jsonNestingDepth(json_text) > kMaxJsonDepth)
    throwInputError(source, "arrays and objects nest deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {
    if (access.redact_values) throwInputError(source, "invalid JSON" + lineColumnOf(e.what()));
    throwInputError(source, std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object()) throwInputError(source, "expected a JSON object at the top level");
  for (const Override& o : parsed) applyOverride(doc, o, source);
  const Reader reader(source, set_paths, access);
  return read(reader, doc, base_dir);
}

Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides, const FileAccess& access) {
  std::ifstream in(path);
  if (!in) throwInputError(path, "cannot open scenario file");
  std::stringstream text;
  text << in.rdbuf();
  const fs::path dir = fs::path(path).parent_path();
  return parseScenario(text.str(), path, dir.empty() ? std::string(".") : dir.string(), overrides, access);
}

}  // namespace jetsim::scenario
