#include "jetsim/render/replay.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/common/error.hpp"

namespace jetsim::render {

namespace fs = std::filesystem;

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    std::size_t b = 0;
    while (b < cell.size() && cell[b] == ' ') ++b;
    out.push_back(cell.substr(b));
  }
  return out;
}

/// A column and the factor that turns its values into SI (1, or deg → rad).
struct Column {
  int index = -1;
  double scale = 1.0;
};

class Header {
 public:
  explicit Header(const std::vector<std::string>& names) {
    for (std::size_t i = 0; i < names.size(); ++i) index_.emplace(names[i], static_cast<int>(i));
  }
  std::optional<int> find(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) return std::nullopt;
    return it->second;
  }
  /// The first of `names` present.
  std::optional<int> any(std::initializer_list<std::string> names) const {
    for (const std::string& n : names)
      if (auto i = find(n)) return i;
    return std::nullopt;
  }
  /// A joint position column: by name or 1-based index, in rad or deg.
  std::optional<Column> joint(const std::string& name, int k) const {
    const std::string ks = std::to_string(k);
    for (const char* prefix : {"s_", "", "q_", "joint_", "joint_pos_", "joint_position_", "pos_"})
      for (const std::string& id : {name, ks}) {
        if (id == ks && std::string(prefix).empty()) continue;  // a bare number is no name
        for (const auto& [suffix, scale] :
             {std::pair<const char*, double>{"_rad", 1.0}, {"", 1.0}, {"_deg", kDegToRad}})
          if (auto i = find(prefix + id + suffix)) return Column{*i, scale};
      }
    return std::nullopt;
  }

 private:
  std::map<std::string, int> index_;
};

}  // namespace

std::vector<FaultMark> readSummaryFaults(const std::string& path, std::string* scenario_name) {
  std::vector<FaultMark> out;
  std::ifstream in(path);
  if (!in) return out;
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throwInputError(path, std::string("not valid JSON: ") + e.what());
  }
  if (scenario_name && j.contains("scenario") && j["scenario"].is_string()) *scenario_name = j["scenario"];
  if (j.contains("faults") && j["faults"].is_array())
    for (const auto& f : j["faults"]) {
      // an entry without a jet index and a time in numbers is none of the faults `jetsim run` writes
      if (!f.is_object() || !f.contains("jet") || !f.contains("t_s")) continue;
      if (!f["jet"].is_number_integer() || !f["t_s"].is_number()) continue;
      const auto jet = f["jet"].get<std::int64_t>();
      if (jet < 0 || jet > std::numeric_limits<int>::max()) continue;
      FaultMark m;
      m.jet = static_cast<int>(jet);
      m.t_s = f["t_s"].get<double>();
      if (f.contains("kind") && f["kind"].is_string()) m.kind = f["kind"];
      out.push_back(m);
    }
  return out;
}

std::optional<std::string> findRunScenario(const std::string& dir) {
  std::error_code ec;
  if (fs::is_regular_file(fs::path(dir) / "scenario.json", ec)) return (fs::path(dir) / "scenario.json").string();
  const fs::path summary = fs::path(dir) / "summary.json";
  std::ifstream in(summary);
  if (!in) return std::nullopt;
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception&) {
    return std::nullopt;
  }
  std::vector<std::string> names;
  for (const char* key : {"scenario_path", "scenario_file", "scenario"})
    if (j.contains(key) && j[key].is_string()) names.push_back(j[key]);
  std::vector<fs::path> roots = {fs::current_path(ec)};
  // the run directory's ancestors, then the program's (a build tree inside the project finds scenarios/)
  for (const fs::path& start : {fs::absolute(fs::path(dir), ec), fs::read_symlink("/proc/self/exe", ec).parent_path()})
    for (fs::path d = start; !d.empty(); d = d.parent_path()) {
      roots.push_back(d);
      if (d == d.root_path()) break;
    }
  for (const std::string& n : names) {
    if (fs::path(n).extension() == ".json" && fs::is_regular_file(n, ec)) return n;
    for (const fs::path& r : roots) {
      const fs::path p = r / "scenarios" / (n + ".json");
      if (fs::is_regular_file(p, ec)) return p.string();
    }
  }
  return std::nullopt;
}

RunLog readRunLog(const std::string& dir, const model::RobotModel& model) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throwInputError(dir, "run directory not found");
  const std::string log_path = (fs::path(dir) / "log.csv").string();
  std::ifstream in(log_path);
  if (!in) throwInputError(log_path, "cannot open the run log (expected DIR/log.csv written by `jetsim run`)");
  RunLog out;
  out.faults = readSummaryFaults((fs::path(dir) / "summary.json").string(), &out.scenario_name);

  std::string line;
  if (!std::getline(in, line)) throwInputError(log_path, "empty file");
  const Header h(splitCsv(line));
  const int K = static_cast<int>(model.jets.size()), n = model.dofs();
  std::vector<std::string> missing;
  auto need = [&](std::initializer_list<std::string> names) {
    const auto i = h.any(names);
    if (!i) missing.push_back(*names.begin());
    return i.value_or(-1);
  };
  const int t_col = need({"t_s", "t"});
  const int bx = need({"base_x_m", "base_position_x_m", "p_WB_x_m"});
  const int by = need({"base_y_m", "base_position_y_m", "p_WB_y_m"});
  const int bz = need({"base_z_m", "base_position_z_m", "p_WB_z_m"});
  const int roll = need({"roll_deg"}), pitch = need({"pitch_deg"}), yaw = need({"yaw_deg"});
  std::vector<Column> joints(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const auto c = h.joint(model.joints[static_cast<std::size_t>(j)].name, j + 1);
    if (!c) missing.push_back("s_" + model.joints[static_cast<std::size_t>(j)].name + "_rad");
    joints[static_cast<std::size_t>(j)] = c.value_or(Column{});
  }
  std::vector<int> thrust(static_cast<std::size_t>(K)), status(static_cast<std::size_t>(K)),
      thrust_true(static_cast<std::size_t>(K));
  out.has_true_thrust = true;
  for (int k = 0; k < K; ++k) {
    const std::string ks = std::to_string(k + 1);
    thrust[static_cast<std::size_t>(k)] = need({"thrust_N_" + ks});
    status[static_cast<std::size_t>(k)] = need({"status_" + ks});
    thrust_true[static_cast<std::size_t>(k)] =
        h.any({"thrust_true_N_" + ks, "true_thrust_N_" + ks, "thrust_true_" + ks}).value_or(-1);
    if (thrust_true[static_cast<std::size_t>(k)] < 0) out.has_true_thrust = false;
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 8; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 8) list += ", … (" + std::to_string(missing.size()) + " in all)";
    throwInputError(log_path, "the log lacks columns needed to redraw the robot: " + list +
                                  " (record the run with a jetsim that logs base pose, joints, thrusts and statuses)");
  }
  const int cx = h.find("com_x_m").value_or(-1), cy = h.find("com_y_m").value_or(-1),
            cz = h.find("com_z_m").value_or(-1);
  const int rx = h.find("com_ref_x_m").value_or(-1), ry = h.find("com_ref_y_m").value_or(-1),
            rz = h.find("com_ref_z_m").value_or(-1);

  int row = 1;
  std::vector<double> v;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = splitCsv(line);
    v.assign(cells.size(), std::nan(""));
    for (std::size_t i = 0; i < cells.size(); ++i) {
      char* end = nullptr;
      const double x = std::strtod(cells[i].c_str(), &end);
      if (end != cells[i].c_str()) v[i] = x;
    }
    auto at = [&](int col) {
      return col >= 0 && col < static_cast<int>(v.size()) ? v[static_cast<std::size_t>(col)] : std::nan("");
    };
    telemetry::TelemetryFrame f;
    f.t = at(t_col);
    if (!std::isfinite(f.t)) throwInputError(log_path + ":" + std::to_string(row), "t_s is not a number");
    f.base_position = Vec3(at(bx), at(by), at(bz));
    f.rpy = Vec3(at(roll), at(pitch), at(yaw)) * kDegToRad;
    f.joint_positions.resize(n);
    for (int j = 0; j < n; ++j) {
      const Column& c = joints[static_cast<std::size_t>(j)];
      f.joint_positions[j] = at(c.index) * c.scale;
    }
    if (!f.base_position.allFinite() || !f.rpy.allFinite() || !f.joint_positions.allFinite())
      throwInputError(log_path + ":" + std::to_string(row), "base pose or joint positions are not numbers");
    f.thrust_N.resize(K);
    f.thrust_true_N.resize(K);
    f.status.resize(K);
    for (int k = 0; k < K; ++k) {
      f.thrust_N[k] = at(thrust[static_cast<std::size_t>(k)]);
      f.thrust_true_N[k] = at(thrust_true[static_cast<std::size_t>(k)]);
      const double s = at(status[static_cast<std::size_t>(k)]);
      f.status[k] = std::isfinite(s) ? static_cast<int>(std::lround(s)) : 0;
      if (!std::isfinite(f.thrust_N[k])) f.thrust_N[k] = 0.0;
    }
    f.com = Vec3(at(cx), at(cy), at(cz));
    f.com_ref = Vec3(at(rx), at(ry), at(rz));
    out.frames.push_back(std::move(f));
  }
  if (out.frames.empty()) throwInputError(log_path, "the log has no rows");
  return out;
}

}  // namespace jetsim::render
