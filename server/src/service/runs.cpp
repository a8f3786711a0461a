#include "runs.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include "jetsim/common/error.hpp"

namespace jetsim::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool plainName(std::string_view name) {
  if (name.empty() || name.size() > 255 || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  });
}

/// "YYYYmmdd-HHMMSS-…" (the service's run names) → "YYYY-mm-ddTHH:MM:SS"; empty for other names.
std::string startedOf(const std::string& name) {
  if (name.size() < 15 || name[8] != '-') return "";
  for (int i : {0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14})
    if (name[static_cast<std::size_t>(i)] < '0' || name[static_cast<std::size_t>(i)] > '9') return "";
  return name.substr(0, 4) + "-" + name.substr(4, 2) + "-" + name.substr(6, 2) + "T" + name.substr(9, 2) + ":" +
         name.substr(11, 2) + ":" + name.substr(13, 2);
}

}  // namespace

json RunArchive::list(const std::string& current_dir) const {
  std::vector<fs::path> dirs;
  std::error_code ec;
  for (fs::directory_iterator it(runs_dir_, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec) && plainName(it->path().filename().string())) dirs.push_back(it->path());
  std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) { return a.filename() > b.filename(); });
  if (dirs.size() > kMaxListed) dirs.resize(kMaxListed);
  std::error_code same_ec;
  json runs = json::array();
  for (const fs::path& d : dirs) {
    const std::string name = d.filename().string();
    json entry = {{"name", name},
                  {"started", startedOf(name)},
                  {"current", !current_dir.empty() && fs::equivalent(d, current_dir, same_ec)},
                  {"scenario", nullptr},
                  {"sim_duration_s", nullptr},
                  {"survived", nullptr},
                  {"failure_reason", nullptr},
                  {"faults", 0}};
    const fs::path log = d / "log.csv";
    entry["log_bytes"] = fs::is_regular_file(log, ec) ? fs::file_size(log, ec) : 0;
    std::ifstream in(d / "summary.json");
    const json s = in ? json::parse(in, nullptr, false) : json();
    if (s.is_object()) {  // an unreadable summary leaves the fields null; it is not an error of the list
      for (const char* key : {"scenario", "sim_duration_s", "survived", "failure_reason"})
        if (s.contains(key)) entry[key] = s[key];
      if (s.contains("faults") && s["faults"].is_array()) entry["faults"] = s["faults"].size();
    }
    runs.push_back(std::move(entry));
  }
  return {{"runs", runs}};
}

std::optional<std::string> RunArchive::dirOf(std::string_view name, std::string* why) const {
  if (!plainName(name)) {
    if (why) *why = "a run name has only letters, digits, '.', '_' and '-'";
    return std::nullopt;
  }
  const fs::path dir = fs::path(runs_dir_) / std::string(name);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (why) *why = "no such run";
    return std::nullopt;
  }
  return dir.string();
}

std::shared_ptr<const telemetry::TelemetryFrame> RunArchive::frameAt(const std::string& dir, double t,
                                                                     const model::RobotModel& model) {
  std::shared_ptr<const render::RunLog> log;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::error_code ec;
    const std::uintmax_t bytes = fs::file_size(fs::path(dir) / "log.csv", ec);
    if (cached_ && cached_dir_ == dir && cached_bytes_ == bytes) {
      log = cached_;
    } else {
      log = std::make_shared<const render::RunLog>(render::readRunLog(dir, model));
      cached_ = log;
      cached_dir_ = dir;
      cached_bytes_ = bytes;
    }
  }
  if (log->frames.empty()) throwInputError(fs::path(dir).filename().string() + "/log.csv", "the log has no rows");
  const auto& frames = log->frames;
  auto after = std::upper_bound(frames.begin(), frames.end(), t,
                                [](double x, const telemetry::TelemetryFrame& f) { return x < f.t; });
  const auto& f = after == frames.begin() ? frames.front() : *(after - 1);
  return std::shared_ptr<const telemetry::TelemetryFrame>(log, &f);
}

}  // namespace jetsim::service
