// Files of the reference generator: the robot's refgen.json (spheres, cones, initial guess), the robot
// directory layout, and the "jetsim-references/1" output document.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/common/error.hpp"
#include "jetsim/model/loader.hpp"
#include "jetsim/optim/reference_generator.hpp"

namespace jetsim::optim {

namespace {

using nlohmann::json;

json readJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInputError(path, "cannot open the reference-generator file");
  std::ostringstream ss;
  ss << in.rdbuf();
  try {
    return json::parse(ss.str());
  } catch (const json::exception& e) {
    throwInputError(path, std::string("invalid JSON: ") + withoutQuotedInput(e.what()));
  }
}

double number(const json& j, const std::string& where) {
  if (!j.is_number()) throwInputError(where, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throwInputError(where, "expected a finite number");
  return v;
}

Vec3 vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throwInputError(where, "expected [x, y, z]");
  return Vec3(number(j[0], where + "[0]"), number(j[1], where + "[1]"), number(j[2], where + "[2]"));
}

void allowOnly(const json& j, const std::string& where, std::initializer_list<const char*> keys) {
  if (!j.is_object()) throwInputError(where, "expected an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) throwInputError(where, "unknown key '" + it.key() + "'");
  }
}

json vecJson(const Vec3& v) {
  return json::array({v.x(), v.y(), v.z()});
}

}  // namespace

ReferenceConfig readReferenceConfig(const std::string& path) {
  const json j = readJsonFile(path);
  allowOnly(
      j, path,
      {"description", "world_frame", "spheres", "self_collision_excluded_pairs", "exhaust_cone", "initial_guess"});
  ReferenceConfig c;
  c.where = path;
  if (j.contains("world_frame")) {
    if (!j["world_frame"].is_string()) throwInputError(path, "world_frame: expected a frame name (or \"\")");
    c.world_frame = j["world_frame"].get<std::string>();
  }
  if (!j.contains("spheres") || !j["spheres"].is_array()) throwInputError(path, "spheres: expected an array");
  for (std::size_t i = 0; i < j["spheres"].size(); ++i) {
    const json& s = j["spheres"][i];
    const std::string w = path + ": spheres[" + std::to_string(i) + "]";
    allowOnly(s, w, {"link", "centres_m", "radii_m"});
    SphereSet set;
    if (!s.contains("link") || !s["link"].is_string()) throwInputError(w, "link: expected a frame name");
    set.link = s["link"].get<std::string>();
    if (!s.contains("centres_m") || !s["centres_m"].is_array() || !s.contains("radii_m") || !s["radii_m"].is_array() ||
        s["centres_m"].size() != s["radii_m"].size() || s["radii_m"].empty())
      throwInputError(w, "expected 'centres_m' and 'radii_m' arrays of the same, non-zero length");
    for (std::size_t k = 0; k < s["radii_m"].size(); ++k) {
      set.centres_L.push_back(vec3(s["centres_m"][k], w + ".centres_m[" + std::to_string(k) + "]"));
      const double r = number(s["radii_m"][k], w + ".radii_m[" + std::to_string(k) + "]");
      if (r <= 0.0) throwInputError(w + ".radii_m[" + std::to_string(k) + "]", "expected a radius > 0");
      set.radii.push_back(r);
    }
    for (const SphereSet& other : c.sphere_sets)
      if (other.link == set.link) throwInputError(w, "link '" + set.link + "' listed twice");
    c.sphere_sets.push_back(set);
  }
  auto known_link = [&](const std::string& name, const std::string& where) {
    for (const SphereSet& s : c.sphere_sets)
      if (s.link == name) return;
    throwInputError(where, "'" + name + "' has no spheres");
  };
  if (j.contains("self_collision_excluded_pairs")) {
    const json& e = j["self_collision_excluded_pairs"];
    if (!e.is_array()) throwInputError(path, "self_collision_excluded_pairs: expected [[link, link], ...]");
    for (std::size_t i = 0; i < e.size(); ++i) {
      const std::string w = path + ": self_collision_excluded_pairs[" + std::to_string(i) + "]";
      if (!e[i].is_array() || e[i].size() != 2 || !e[i][0].is_string() || !e[i][1].is_string())
        throwInputError(w, "expected [link, link]");
      c.excluded_pairs.emplace_back(e[i][0].get<std::string>(), e[i][1].get<std::string>());
      known_link(c.excluded_pairs.back().first, w);
      known_link(c.excluded_pairs.back().second, w);
    }
  }
  if (j.contains("exhaust_cone")) {
    const json& e = j["exhaust_cone"];
    const std::string w = path + ": exhaust_cone";
    allowOnly(e, w, {"half_angle_deg", "nozzle_radius_m", "lines", "checked_links"});
    if (e.contains("half_angle_deg")) {
      const double a = number(e["half_angle_deg"], w + ".half_angle_deg");
      if (a < 0.0 || a >= 90.0) throwInputError(w + ".half_angle_deg", "expected an angle in [0, 90)");
      c.cone_half_angle_rad = a * M_PI / 180.0;
    }
    if (e.contains("nozzle_radius_m")) {
      c.cone_nozzle_radius_m = number(e["nozzle_radius_m"], w + ".nozzle_radius_m");
      if (c.cone_nozzle_radius_m < 0.0) throwInputError(w + ".nozzle_radius_m", "expected a radius ≥ 0");
    }
    if (e.contains("lines")) {
      if (!e["lines"].is_number_integer() || e["lines"].get<int>() < 1)
        throwInputError(w + ".lines", "expected an integer ≥ 1");
      c.cone_lines = e["lines"].get<int>();
    }
    if (e.contains("checked_links")) {
      if (!e["checked_links"].is_array()) throwInputError(w + ".checked_links", "expected an array of link names");
      for (const json& l : e["checked_links"]) {
        if (!l.is_string()) throwInputError(w + ".checked_links", "expected link names");
        known_link(l.get<std::string>(), w + ".checked_links");
        c.cone_links.push_back(l.get<std::string>());
      }
    }
  }
  if (j.contains("initial_guess")) {
    const json& g = j["initial_guess"];
    const std::string w = path + ": initial_guess";
    allowOnly(g, w, {"joint_positions_deg", "joint_positions_rad", "thrusts_N"});
    for (const auto& [key, scale] : {std::pair<const char*, double>{"joint_positions_deg", M_PI / 180.0},
                                     std::pair<const char*, double>{"joint_positions_rad", 1.0}}) {
      if (!g.contains(key)) continue;
      if (!g[key].is_object()) throwInputError(w + "." + key, "expected an object joint → value");
      c.has_initial_posture = true;
      for (auto it = g[key].begin(); it != g[key].end(); ++it)
        c.initial_joint_positions_rad[it.key()] = scale * number(*it, w + "." + key + "." + it.key());
    }
    if (g.contains("thrusts_N")) {
      if (!g["thrusts_N"].is_object()) throwInputError(w + ".thrusts_N", "expected an object jet → N");
      for (auto it = g["thrusts_N"].begin(); it != g["thrusts_N"].end(); ++it) {
        const double t = number(*it, w + ".thrusts_N." + it.key());
        if (t < 0.0) throwInputError(w + ".thrusts_N." + it.key(), "expected a thrust ≥ 0");
        c.initial_thrusts_N[it.key()] = t;
      }
    }
  }
  return c;
}

ReferenceFiles referenceFilesInDirectory(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throwInputError(dir, "not a robot directory");
  ReferenceFiles f;
  const fs::path d(dir);
  if (fs::exists(d / "model.urdf")) {
    f.urdf = (d / "model.urdf").string();
  } else {
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().extension() == ".urdf") {
        if (!f.urdf.empty()) throwInputError(dir, "more than one *.urdf and no model.urdf; pass --urdf");
        f.urdf = e.path().string();
      }
  }
  // A missing URDF is reported by the caller (the real robot's URDF lives outside the project: --urdf).
  auto need = [&](const char* name) {
    const fs::path p = d / name;
    if (!fs::exists(p)) throwInputError(dir, std::string("missing ") + name);
    return p.string();
  };
  f.jets = need("jets.json");
  f.joints = need("joints.json");
  f.config = need("refgen.json");
  if (fs::exists(d / "initial_posture.json")) f.posture = (d / "initial_posture.json").string();
  return f;
}

ReferenceInputs loadReferenceInputs(const ReferenceFiles& files) {
  if (files.urdf.empty()) throwInputError("robot", "no URDF (give a directory with model.urdf, or --urdf FILE)");
  ReferenceInputs in{
      files.urdf,
      model::loadRobotModel(files.urdf, model::readControlledJoints(files.joints), model::readJets(files.jets)),
      readReferenceConfig(files.config),
      {},
      {}};
  const model::RobotModel& m = in.model;
  in.s0 = Eigen::VectorXd::Zero(m.dofs());
  if (in.config.has_initial_posture) {
    for (const auto& [name, value] : in.config.initial_joint_positions_rad) {
      const auto j = m.jointIndex(name);
      if (!j) throwInputError(files.config, "initial_guess: '" + name + "' is not a controlled joint of the model");
      in.s0[*j] = value;
    }
  } else if (!files.posture.empty()) {
    in.s0 = model::readPosture(files.posture, m);
  }
  // Thrusts: the file's values by jet name; jets it does not name share the weight equally.
  const int K = static_cast<int>(m.jets.size());
  in.T0 = Eigen::VectorXd::Constant(K, K > 0 ? m.totalMass() * 9.81 / K : 0.0);
  for (const auto& [name, value] : in.config.initial_thrusts_N) {
    int found = -1;
    for (int k = 0; k < K; ++k)
      if (m.jets[k].name == name) found = k;
    if (found < 0) throwInputError(files.config, "initial_guess.thrusts_N: '" + name + "' is not a jet of the model");
    in.T0[found] = value;
  }
  return in;
}

std::optional<int> jetByName(const model::RobotModel& model, const std::string& name, const std::string& where) {
  if (name == "none") return std::nullopt;
  std::string names;
  for (std::size_t k = 0; k < model.jets.size(); ++k) {
    if (model.jets[k].name == name) return static_cast<int>(k);
    names += (k ? ", " : "") + model.jets[k].name;
  }
  throwInputError(where, "'" + name + "' is not a jet of the robot (expected none or one of: " + names + ")");
}

std::string referenceJson(ReferenceProblem& problem, const ReferenceSolution& sol, const std::string& robot_source) {
  const model::RobotModel& m = problem.model();
  const Eigen::VectorXd& x = sol.x;
  const int n = m.dofs(), K = static_cast<int>(m.jets.size());
  json j;
  j["format"] = "jetsim-references/1";
  j["robot"] = robot_source;
  const auto failed = problem.failedJet();
  j["failed_jet"] = failed ? json(m.jets[*failed].name) : json(nullptr);
  j["failed_jet_index"] = failed ? json(*failed) : json(nullptr);
  json names = json::array(), positions = json::array(), joints = json::object();
  for (int i = 0; i < n; ++i) {
    names.push_back(m.joints[i].name);
    positions.push_back(x[ReferenceProblem::kJoints + i]);
    joints[m.joints[i].name] = x[ReferenceProblem::kJoints + i];
  }
  j["joint_names"] = names;
  j["joint_positions_rad"] = positions;
  j["joints"] = joints;
  j["rpy_rad"] = vecJson(x.segment<3>(ReferenceProblem::kRpy));
  j["base_position_m"] = vecJson(x.segment<3>(ReferenceProblem::kPosition));
  // The world of base_position_m and rpy_rad: this frame at the initial guess (spec §6.1; "" = the base there).
  j["world_frame"] = problem.config().world_frame;
  json jet_names = json::array(), thrusts = json::array();
  for (int k = 0; k < K; ++k) {
    jet_names.push_back(m.jets[k].name);
    thrusts.push_back(x[problem.thrustOffset() + k]);
  }
  j["jet_names"] = jet_names;
  j["thrusts_N"] = thrusts;
  const double eps = problem.settings().epsilon;
  j["balance_residual"] = {
      {"norm", sol.L_dot.norm()},
      {"squared", sol.L_dot.squaredNorm()},
      {"epsilon", eps},
      {"L_dot", json::array({sol.L_dot[0], sol.L_dot[1], sol.L_dot[2], sol.L_dot[3], sol.L_dot[4], sol.L_dot[5]})}};
  j["clearance"] = {{"self_collision_min_m", sol.self_collision_min_m}, {"exhaust_cone_min_m", sol.exhaust_cone_min_m}};
  j["manipulability"] = {{"initial", sol.manipulability_initial}, {"final", sol.manipulability_final}};
  j["ipopt"] = {{"status", sol.status},
                {"success", sol.success},
                {"iterations", sol.iterations},
                {"objective_evaluations", sol.objective_evaluations},
                {"gradient_evaluations", sol.gradient_evaluations},
                {"constraint_evaluations", sol.constraint_evaluations},
                {"jacobian_evaluations", sol.jacobian_evaluations},
                {"solve_time_s", sol.solve_time_s},
                {"objective", sol.objective}};
  const ReferenceSettings& s = problem.settings();
  j["settings"] = {{"W_Lambda", s.W_Lambda},
                   {"det_offset", s.det_offset},
                   {"regularization", s.regularization},
                   {"thrust_margin", s.thrust_margin},
                   {"tilt_range_rad", s.tilt_range_rad},
                   {"deviations_from_spec",
                    "healthy jets' thrust upper bound (1 - thrust_margin) T_max instead of T_max (spec 6.4): "
                    "the manipulability grows like T^12, so the unmodified optimum puts every healthy jet at "
                    "T_max and leaves the controller no thrust margin"},
                   {"gravity_mps2", s.gravity},
                   {"landing", s.landing},
                   {"self_collision_constraints", problem.selfCollisionCount()},
                   {"exhaust_cone_constraints", problem.coneCount()}};
  // Initial guess and bounds, so that a reader can see what moved and what is at a bound.
  json x0 = json::array(), lo = json::array(), hi = json::array();
  for (int i = 0; i < problem.nx(); ++i) {
    x0.push_back(problem.x0()[i]);
    lo.push_back(problem.lower()[i]);
    hi.push_back(problem.upper()[i]);
  }
  j["initial_guess"] = {{"x", x0}, {"layout", "base_position_m[3], rpy_rad[3], joint_positions_rad[n], thrusts_N[K]"}};
  j["bounds"] = {{"lower", lo}, {"upper", hi}};
  json spheres = json::array();
  for (const SphereWorld& sp : problem.spheres(x))
    spheres.push_back({{"link", sp.link}, {"centre_m", vecJson(sp.centre_W)}, {"radius_m", sp.radius}});
  j["spheres"] = spheres;
  json lines = json::array();
  for (const ConeLineWorld& l : problem.coneLines(x))
    lines.push_back({{"jet", l.jet}, {"origin_m", vecJson(l.origin_W)}, {"direction", vecJson(l.direction_W)}});
  j["cone_lines"] = lines;
  if (s.landing) {
    const ReferenceProblem::LandingGeometry geo = problem.landingGeometry(x);
    j["landing"] = {{"soles", json::array({s.landing_soles[0], s.landing_soles[1]})},
                    {"sole_centre_in_sole_frame_m", vecJson(s.landing_sole_centre_S)},
                    {"sole_tilt_rad", json::array({geo.sole_tilt_rad[0], geo.sole_tilt_rad[1]})},
                    {"sole_height_difference_m", geo.height_difference_m},
                    {"com_offset_m", json::array({geo.com_offset_m.x(), geo.com_offset_m.y()})},
                    {"com_box_m", s.landing_com_box_m},
                    {"com_sole_weights", json::array({s.landing_com_sole_weights[0], s.landing_com_sole_weights[1]})},
                    {"leg_range", s.landing_leg_range}};
  }
  return j.dump(2) + "\n";
}

}  // namespace jetsim::optim
