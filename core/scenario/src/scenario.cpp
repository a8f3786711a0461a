#include "jetsim/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fields.hpp"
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

using detail::childrenOf;
using detail::Reader;
using detail::readSection;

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
    if (ec || std::none_of(roots.begin(), roots.end(), [&](const fs::path& root) { return within(c, root); })) continue;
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

/// controller.joint_limits_deg: [{joint, lower_deg, upper_deg}, ...]
void readJointLimits(const Reader& r, const json& j, std::vector<control::JointLimitDeg>& out) {
  const std::string path = "controller.joint_limits_deg";
  r.array(j, path, false);
  out.clear();
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string ep = Reader::element(path, i);
    r.object(j[i], ep, {"joint", "lower_deg", "upper_deg"});
    for (const char* required : {"joint", "lower_deg", "upper_deg"})
      if (!j[i].contains(required)) r.fail(Reader::child(ep, required), "missing (required)");
    control::JointLimitDeg limit;
    limit.joint = r.text(j[i]["joint"], ep + ".joint");
    limit.lower_deg = r.number(j[i]["lower_deg"], ep + ".lower_deg");
    limit.upper_deg = r.number(j[i]["upper_deg"], ep + ".upper_deg");
    out.push_back(limit);
  }
}

signals::FaultEvent readFault(const Reader& r, const json& j, const std::string& path, double duration) {
  r.object(j, path, childrenOf("faults[]"));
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
  readSection(r, j, path, sc);
  const control::ReferenceGeneratorSettings& g = sc.references;
  if (g.pitch_min_deg > g.pitch_max_deg)
    r.fail(path + ".pitch_min_deg", "must not exceed pitch_max_deg (" + numberText(g.pitch_max_deg) + ")");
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
        r.fail(ep,
               "the file is not a landing posture (it has no \"landing\" object; jetsim refgen --landing writes one)");
      if (!landing && out.back().landing)
        r.fail(ep,
               "the file is a landing posture (jetsim refgen --landing): list it under references.landing_after_fault");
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
    r.object(m, path, childrenOf("maneuvers[]"));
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
  Scenario sc = detail::defaultScenario();
  sc.source = r.source();
  r.object(doc, "", childrenOf(""));
  sc.name = fs::path(r.source()).stem().string();
  if (doc.contains("name")) sc.name = r.text(doc["name"], "name");
  if (doc.contains("description")) (void)r.text(doc["description"], "description");
  // absent or null: open-ended, the service flies it until stopped (docs/scenarios.md "Open-ended runs")
  sc.duration_s = std::numeric_limits<double>::infinity();
  if (doc.contains("duration_s") && !doc["duration_s"].is_null())
    sc.duration_s = r.number(doc["duration_s"], "duration_s", 0.0, 86400.0, true);
  if (doc.contains("seed"))
    sc.seed = static_cast<std::uint64_t>(r.integer(doc["seed"], "seed", 0, std::numeric_limits<long long>::max()));

  // robot
  if (!doc.contains("robot")) r.fail("robot", "missing (required)");
  const json& robot = doc["robot"];
  r.object(robot, "robot", childrenOf("robot"));
  for (const char* key : {"urdf", "jets", "controlled_joints"})
    if (!robot.contains(key)) r.fail(Reader::child("robot", key), "missing (required)");
  sc.robot.urdf = resolvePath(r, r.text(robot["urdf"], "robot.urdf"), "robot.urdf", base_dir);
  sc.robot.jets = resolvePath(r, r.text(robot["jets"], "robot.jets"), "robot.jets", base_dir);
  sc.robot.controlled_joints = resolvePath(r, r.text(robot["controlled_joints"], "robot.controlled_joints"),
                                           "robot.controlled_joints", base_dir);

  if (doc.contains("turbine")) {
    readSection(r, doc["turbine"], "turbine", sc);
    r.validated(sc.plant.turbine, "turbine");
  }

  if (doc.contains("initial_state")) {
    const json& is = doc["initial_state"];
    readSection(r, is, "initial_state", sc);  // on_ground, base_position_m
    if (is.contains("posture"))
      sc.initial.posture =
          resolvePath(r, r.text(is["posture"], "initial_state.posture"), "initial_state.posture", base_dir);
    if (is.contains("base_rpy_deg")) {
      sc.initial.base_rpy_deg = r.vec3(is["base_rpy_deg"], "initial_state.base_rpy_deg");
      for (int i = 0; i < 2; ++i)
        if (std::abs(sc.initial.base_rpy_deg[i]) >= 90.0)
          r.fail(Reader::element("initial_state.base_rpy_deg", static_cast<std::size_t>(i)),
                 "value out of range (expected |roll|, |pitch| < 90)");
    }
  }

  if (doc.contains("sensor_noise")) {
    readSection(r, doc["sensor_noise"], "sensor_noise", sc);
    r.validated(sc.plant.noise, "sensor_noise");
  }
  if (doc.contains("rates")) {
    readSection(r, doc["rates"], "rates", sc);
    r.validated(sc.rates, "rates");
  }
  if (doc.contains("world")) readSection(r, doc["world"], "world", sc);
  if (doc.contains("survival")) readSection(r, doc["survival"], "survival", sc);
  if (doc.contains("plant")) readSection(r, doc["plant"], "plant", sc);
  if (doc.contains("sensors")) readSection(r, doc["sensors"], "sensors", sc);

  if (sc.initial.on_ground && !sc.plant.world.ground)
    r.fail("initial_state.on_ground", "a robot standing at t = 0 needs \"world\": {\"ground\": true}");

  if (doc.contains("detector")) readSection(r, doc["detector"], "detector", sc);
  if (doc.contains("controller")) {
    readSection(r, doc["controller"], "controller", sc);
    if (doc["controller"].contains("joint_limits_deg"))
      readJointLimits(r, doc["controller"]["joint_limits_deg"], sc.controller.bounds.joint_limits_deg);
  }
  if (doc.contains("maneuvers")) readManeuvers(r, doc["maneuvers"], sc);
  if (doc.contains("references")) readReferences(r, doc["references"], base_dir, sc);

  // consistent timing and seeds
  const double Ts = 1.0 / sc.rates.control_hz;
  sc.plant.world.dt = 1.0 / sc.rates.physics_hz;
  sc.plant.seed = sc.seed;
  sc.plant.rpm.seed = sc.seed;
  sc.detector.Ts = Ts;
  // the detector and the controller know the turbines the robot has (docs/architecture.md "Engine-aware ...")
  const bool engine = sc.plant.turbine.model == sim::TurbineModel::Engine;
  sc.detector.model = sc.detector_model == "engine" || (sc.detector_model == "auto" && engine)
                          ? fault::ThrustPrediction::Engine
                          : fault::ThrustPrediction::Ideal;
  sc.detector.engine_substeps = std::max(1, static_cast<int>(std::lround(sc.rates.physics_hz / sc.rates.control_hz)));
  const signals::ThrustRateTracker& tracker = sc.plant.turbine.tracker;
  sc.detector.tracker = tracker;
  sc.controller.bounds.engine_rate_envelope =
      sc.engine_rate_envelope == "on" || (sc.engine_rate_envelope == "auto" && engine);
  sc.controller.bounds.engine_tracker = tracker;
  sc.controller.Ts = Ts;
  sc.controller.gravity = sc.plant.world.gravity;
  sc.joint_servo.contact = sc.controller.contact.rows;  // the balancing servo keeps the controller's sole rows
  sc.joint_servo.left_foot_frame = sc.plant.left_foot_frame;
  sc.joint_servo.right_foot_frame = sc.plant.right_foot_frame;
  sc.plant.drive.torque_limit_Nm = sc.joint_servo.torque_limit_Nm;  // the drives' limit is the servo's
  sc.references.Ts = Ts;
  r.validated(sc.references, "references");
  r.validated(sc.plant.world, "world");
  r.validated(sc.detector, "detector");
  r.validated(sc.controller, "controller");
  r.validated(sc.plant, "");
  struct ServoPeriods {  // the joint servo's periods against the physics step
    const control::JointServoSettings& servo;
    double dt;
    void validate() const {
      servo.validate();
      servo.stepsPerPeriod(dt);
    }
  };
  r.validated(ServoPeriods{sc.joint_servo, sc.plant.world.dt}, "");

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
    throwInputError(path, std::string("invalid JSON: ") + withoutQuotedInput(e.what()));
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
  if (!(duration_s > 0.0)) throwInputError(source + ": duration_s", "expected > 0 (or absent: open-ended)");
  check(rates, "rates");
  check(plant, "plant");
  check(joint_servo, "joint_servo");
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
    throwInputError(source, std::string("invalid JSON: ") + withoutQuotedInput(e.what()));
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
