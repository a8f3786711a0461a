#include "telemetry.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "protocol.hpp"

namespace jetsim::service {

namespace {

using nlohmann::json;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

/// Six decimals are below every sensor's resolution and keep the text short; non-finite → null.
json num(double x) {
  if (!std::isfinite(x)) return nullptr;
  return std::round(x * 1e6) / 1e6;
}

json vec3(const Vec3& v, double scale = 1.0) {
  return json::array({num(v.x() * scale), num(v.y() * scale), num(v.z() * scale)});
}

json vector(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(num(v[i]));
  return a;
}

double at(const Eigen::VectorXd& v, std::size_t k) {
  // a vector the session does not fill (yet) reads as null
  return static_cast<Eigen::Index>(k) < v.size() ? v[static_cast<Eigen::Index>(k)]
                                                 : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::int64_t unixMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

json RunInfo::toJson() const {
  json jets = json::array();
  for (std::size_t k = 0; k < jet_names.size(); ++k)
    jets.push_back({{"index", k},
                    {"name", jet_names[k]},
                    {"engine", jet_engines[k]},
                    {"max_thrust_N", jet_max_thrust_N[k]},
                    {"max_thrust_rate_Nps", jet_max_thrust_rate_Nps[k]}});
  return {{"run_id", run_id},
          {"run_dir", run_dir},
          {"scenario", scenario_name},
          {"source", scenario_source},
          {"duration_s", duration_s},
          {"control_hz", control_hz},
          {"jets", jets},
          {"joints", joint_names}};
}

json telemetryJson(const telemetry::TelemetryFrame& f, const RunInfo& run, const FrameMeta& meta) {
  json jets = json::array();
  for (std::size_t k = 0; k < run.jet_names.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    jets.push_back({{"name", run.jet_names[k]},
                    {"thrust_N", num(at(f.thrust_N, k))},
                    {"thrust_true_N", num(at(f.thrust_true_N, k))},
                    {"thrust_rate_cmd_Nps", num(at(f.thrust_rate_cmd_Nps, k))},
                    {"rpm_meas", num(at(f.rpm_meas, k))},
                    {"rpm_ref", num(at(f.rpm_ref, k))},
                    {"window_mean_rpm", num(at(f.window_mean_rpm, k))},
                    {"status", i < f.status.size() ? f.status[i] : 0},
                    {"capacity", num(at(f.capacity, k))}});
  }
  return {{"type", "telemetry"},
          {"version", kProtocolVersion},
          {"seq", meta.seq},
          {"run_id", run.run_id},
          {"scenario", run.scenario_name},
          {"t_s", num(f.t)},
          {"wall_unix_us", meta.wall_unix_us},
          {"speed", speedJson(meta.speed)},
          {"paused", meta.paused},
          {"finished", meta.finished},
          {"jets", jets},
          {"errors",
           {{"linear_momentum", num(f.linear_momentum_error)},
            {"angular_momentum", num(f.angular_momentum_error)},
            {"joint_rad", num(f.joint_error)},
            {"com_m", num(f.com_error)},
            {"attitude_deg", num(f.attitude_error_rad * kRadToDeg)}}},
          {"com_m", vec3(f.com)},
          {"com_ref_m", vec3(f.com_ref)},
          {"rpy_deg", vec3(f.rpy, kRadToDeg)},
          {"rpy_ref_deg", vec3(f.rpy_ref, kRadToDeg)},
          {"base_position_m", vec3(f.base_position)},
          {"joint_positions_rad", vector(f.joint_positions)},
          {"joint_references_rad", vector(f.joint_references)},
          {"weight_momentum", num(f.weight_momentum)},
          {"qp", {{"status", f.qp_status}, {"iterations", f.qp_iterations}, {"solve_us", num(f.qp_solve_time_us)}}},
          {"controller_step_us", num(f.controller_step_us)}};
}

// ---- TelemetryHub -------------------------------------------------------------------------------------

void TelemetryHub::setListener(std::function<void()> listener) {
  std::lock_guard<std::mutex> lock(listener_mutex_);
  listener_ = std::move(listener);
}

void TelemetryHub::notify() {
  // under its own mutex: setListener(nullptr) waits for a call in progress (the listener only posts)
  std::lock_guard<std::mutex> lock(listener_mutex_);
  if (listener_) listener_();
}

void TelemetryHub::publishFrame(const telemetry::TelemetryFrame& frame, const std::shared_ptr<const RunInfo>& run,
                                const FrameMeta& meta) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame_ = frame;  // same sizes after the first frame of a robot: no allocation
    meta_ = meta;
    if (run_ != run) run_ = run;
    have_frame_ = true;
    history_.push(frame, run ? run->run_id : 0);
  }
  notify();
}

std::uint64_t TelemetryHub::publishEvent(json body) {
  std::uint64_t seq = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    seq = ++event_seq_;
    body["type"] = "event";
    body["version"] = kProtocolVersion;
    body["seq"] = seq;
    body["wall_unix_us"] = unixMicros();
    events_.emplace_back(seq, std::make_shared<const std::string>(body.dump(-1, ' ', false, kReplaceInvalidUtf8)));
    while (events_.size() > kEventLog) events_.pop_front();
  }
  notify();
  return seq;
}

std::shared_ptr<const std::string> TelemetryHub::frameText(std::uint64_t* seq) {
  telemetry::TelemetryFrame frame;
  FrameMeta meta;
  std::shared_ptr<const RunInfo> run;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!have_frame_) return nullptr;
    if (seq) *seq = meta_.seq;
    if (cached_ && cached_seq_ == meta_.seq) return cached_;
    frame = frame_;
    meta = meta_;
    run = run_;
  }
  auto text =
      std::make_shared<const std::string>(telemetryJson(frame, *run, meta).dump(-1, ' ', false, kReplaceInvalidUtf8));
  std::lock_guard<std::mutex> lock(mutex_);
  if (meta.seq >= cached_seq_) {
    cached_seq_ = meta.seq;
    cached_ = text;
  }
  return text;
}

bool TelemetryHub::latest(telemetry::TelemetryFrame& frame, FrameMeta& meta,
                          std::shared_ptr<const RunInfo>& run) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!have_frame_) return false;
  frame = frame_;
  meta = meta_;
  run = run_;
  return true;
}

std::vector<std::shared_ptr<const std::string>> TelemetryHub::eventsSince(std::uint64_t& cursor) const {
  std::vector<std::shared_ptr<const std::string>> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [seq, text] : events_)
    if (seq > cursor) out.push_back(text);
  cursor = event_seq_;
  return out;
}

nlohmann::json TelemetryHub::historyJson(double seconds) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return history_.toJson(seconds);
}

std::uint64_t TelemetryHub::eventSeq() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return event_seq_;
}

}  // namespace jetsim::service
