#include "api.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "jetsim/common/error.hpp"
#include "jetsim/render/camera.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/signals/jet_status.hpp"

namespace jetsim::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kBuiltinPage = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>jetsim</title></head>
<body style="font-family: sans-serif; max-width: 40em; margin: 2em auto">
<h1>jetsim</h1>
<p>The simulation service is running. The browser dashboard is not built yet
(no <code>index.html</code> in the web root).</p>
<ul>
<li><a href="/api/health">/api/health</a> &mdash; status</li>
<li><a href="/api/state">/api/state</a> &mdash; the latest telemetry frame</li>
<li><a href="/api/openapi.json">/api/openapi.json</a> &mdash; the API (OpenAPI 3)</li>
<li>WebSocket telemetry: <code>ws://HOST:PORT/ws?rate_hz=30</code></li>
</ul>
</body></html>
)";

struct Route {
  const char* path;
  const char* methods;  // "GET", "POST" or "GET, POST"
};

constexpr Route kRoutes[] = {
    {"/api/health", "GET"},
    {"/api/state", "GET"},
    {"/api/scenarios", "GET"},
    {"/api/session", "GET, POST"},
    {"/api/sim", "POST"},
    {"/api/jets", "GET"},
    {"/api/faults", "GET, POST"},
    {"/api/trajectory", "POST"},
    {"/api/openapi.json", "GET"},
    {"/api/runs/current/log.csv", "GET"},
    {"/api/runs/current/summary.json", "GET"},
    {"/api/runs/current/history", "GET"},
    {"/api/runs", "GET"},
    {"/api/frame.png", "GET"},
    {"/api/frame.jpg", "GET"},
    {"/api/stream.mjpg", "GET"},
    {"/api/robot.urdf", "GET"},
};

const char* contentTypeFor(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html" || ext == ".htm") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".txt" || ext == ".md") return "text/plain; charset=utf-8";
  if (ext == ".wasm") return "application/wasm";
  return "application/octet-stream";
}

/// Bytes of a growing CSV up to and including its last newline (a reader never sees half a row).
std::uint64_t completeLinesSize(const std::string& path) {
  std::error_code ec;
  const std::uint64_t size = fs::file_size(path, ec);
  if (ec || size == 0) return 0;
  std::ifstream in(path, std::ios::binary);
  const std::uint64_t block = std::min<std::uint64_t>(size, 1 << 16);
  std::string tail(static_cast<std::size_t>(block), '\0');
  in.seekg(static_cast<std::streamoff>(size - block));
  in.read(tail.data(), static_cast<std::streamsize>(block));
  const auto nl = tail.rfind('\n');
  if (nl == std::string::npos) return 0;
  return size - block + nl + 1;
}

/// width/height of GET /api/frame.*: absent or "" = the default, else digits only within [16, max].
std::optional<ApiError> checkSize(const std::optional<std::string>& value, const char* field, int max) {
  if (!value || value->empty()) return std::nullopt;
  const bool digits =
      value->size() <= 6 && std::all_of(value->begin(), value->end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits)
    return ApiError{400, "invalid_number",
                    std::string(field) + " must be a whole number of pixels, got '" + *value + "'", field};
  const int v = std::stoi(*value);
  if (v < 16 || v > max)
    return ApiError{400, "out_of_range",
                    std::string(field) + " must be in [16, " + std::to_string(max) + "], got " + std::to_string(v),
                    field};
  return std::nullopt;
}

/// The HTTP status of a host error (docs/server.md "Status codes").
int statusOf(HostError::Kind kind) {
  switch (kind) {
    case HostError::Kind::Invalid:
      return 400;
    case HostError::Kind::Conflict:
      return 409;
    case HostError::Kind::Unavailable:
      return 503;
  }
  return 500;
}

ApiError toApiError(const HostError& e) {
  return ApiError{statusOf(e.kind), e.code, e.message, e.field};
}

json optionalNumber(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

const char* stateName(TrackedFault::State state) {
  switch (state) {
    case TrackedFault::State::Scheduled:
      return "scheduled";
    case TrackedFault::State::Pending:
      return "pending";
    case TrackedFault::State::Applied:
      return "applied";
    case TrackedFault::State::Dropped:
      return "dropped";
  }
  return "unknown";
}

/// GET /api/faults: {"run_id", "faults": [...], "detector": [...]}
json faultsBody(const FaultsSnapshot& snapshot) {
  const std::vector<std::string> no_jets;
  const std::vector<std::string>& jet_names = snapshot.run ? snapshot.run->jet_names : no_jets;
  json faults = json::array();
  for (const TrackedFault& r : snapshot.faults) {
    const signals::FaultEvent& e = r.event;
    json j = {
        {"id", r.id},
        {"source", r.from_scenario ? "scenario" : "api"},
        {"jet", e.jet},
        {"jet_name", static_cast<std::size_t>(e.jet) < jet_names.size() ? jet_names[static_cast<std::size_t>(e.jet)]
                                                                        : std::string()},
        {"kind", signals::toString(e.kind)},
        {"state", stateName(r.state)},
        {"at_s", optionalNumber(r.at_s)},
        {"applied_t_s", optionalNumber(r.applied_t_s)},
        {"apply_latency_ms", optionalNumber(r.apply_latency_ms)}};
    if (e.kind == signals::FaultKind::Partial) j["fraction"] = e.fraction;
    if (e.kind == signals::FaultKind::RpmSensor) j["rpm_mode"] = signals::toString(e.rpm_mode);
    if (e.kind != signals::FaultKind::Clear) {
      auto latency = [&](const std::optional<double>& t) {
        return t && r.applied_t_s ? json(*t - *r.applied_t_s) : json(nullptr);
      };
      j["detection"] = {{"status1_t_s", optionalNumber(r.detection.status1_t_s)},
                        {"status2_t_s", optionalNumber(r.detection.status2_t_s)},
                        {"latency_status1_s", latency(r.detection.status1_t_s)},
                        {"latency_status2_s", latency(r.detection.status2_t_s)}};
    }
    if (!r.note.empty()) j["note"] = r.note;
    faults.push_back(std::move(j));
  }
  json detector = json::array();
  for (const DetectorChange& c : snapshot.detector)
    detector.push_back(
        {{"t_s", c.t_s}, {"jet", c.jet}, {"jet_name", c.jet_name}, {"status", c.status}, {"previous", c.previous}});
  return {{"run_id", snapshot.run ? snapshot.run->run_id : 0}, {"faults", faults}, {"detector", detector}};
}

/// POST /api/sim once applied: {id, action, sim_time_s, paused, running, speed, run_id}, or {id, action,
/// interrupted} for a step a newer step request cut short.
json simBody(const CommandResult& r, SimRequest::Action action) {
  if (r.interrupted) return {{"id", r.id}, {"action", actionName(action)}, {"interrupted", true}};
  const HostStatus& st = r.status;
  return {{"id", r.id},          {"action", actionName(action)}, {"sim_time_s", st.sim_time_s},
          {"paused", st.paused}, {"running", st.running()},      {"speed", speedJson(st.speed)},
          {"run_id", st.run_id}};
}

/// A multipart/x-mixed-replace body of the live renderer's JPEG frames: one part per new stream frame
/// (LiveRenderer::waitNext), the latest one again after a second without any (keep-alive while paused).
/// It follows a scenario load to the new renderer. Holding it counts as one of the Api's open streams.
class MjpegStream final : public PartStream {
 public:
  MjpegStream(const SimulationHost& host, std::shared_ptr<std::atomic<int>> open)
      : host_(host), open_(std::move(open)) {}
  ~MjpegStream() override { --*open_; }

  std::string next(std::chrono::milliseconds timeout) override {
    std::shared_ptr<LiveView> view = host_.live();
    if (!view) {  // no renderer for this session (it could not be built): wait, do not spin
      std::this_thread::sleep_for(timeout);
      return {};
    }
    if (!view_ || view->generation != view_->generation) seq_ = 0;  // a new renderer counts from 1
    view_ = std::move(view);
    std::shared_ptr<const render::EncodedFrame> f = view_->renderer->waitNext(seq_, timeout);
    const auto now = std::chrono::steady_clock::now();
    if (!f && now - last_sent_ >= std::chrono::seconds(1)) f = view_->renderer->latest();
    if (!f) return {};
    seq_ = f->sequence;
    last_sent_ = now;
    char t[32];
    std::snprintf(t, sizeof t, "%.3f", f->t);
    std::string part = "--" + std::string(kBoundary) +
                       "\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(f->jpeg.size()) +
                       "\r\nX-Sim-Time: " + t + "\r\nX-Frame-Sequence: " + std::to_string(f->sequence) + "\r\n\r\n";
    part.append(reinterpret_cast<const char*>(f->jpeg.data()), f->jpeg.size());
    part += "\r\n";
    return part;
  }

  static constexpr const char* kBoundary = "jetsimframe";

 private:
  const SimulationHost& host_;
  std::shared_ptr<std::atomic<int>> open_;
  std::shared_ptr<LiveView> view_;
  std::uint64_t seq_ = 0;
  std::chrono::steady_clock::time_point last_sent_{};
};

}  // namespace

Api::Api(SimulationHost& host, ApiSettings settings)
    : host_(host), settings_(std::move(settings)), render_jobs_(settings_.max_queued_frames), runs_(host.runsDir()) {}

Api::~Api() {
  stop();
}

void Api::stop() {
  render_jobs_.stop();
}

void Api::frame(const HttpRequest& req, bool png, const Reply& reply,
                std::shared_ptr<const telemetry::TelemetryFrame> recorded) {
  const std::optional<std::string> width = queryValue(req.target, "width"), height = queryValue(req.target, "height"),
                                   camera = queryValue(req.target, "camera");
  if (auto e = checkSize(width, "width", settings_.max_frame_width)) return reply(error(*e));
  if (auto e = checkSize(height, "height", settings_.max_frame_height)) return reply(error(*e));
  if (camera && !camera->empty()) {
    try {
      (void)render::parseCamera(*camera);
    } catch (const std::exception& e) {
      return reply(error({400, "unknown_camera", e.what(), "camera"}));
    }
  }
  render::FrameRequest request;
  try {
    request = render::parseFrameRequest(width.value_or(""), height.value_or(""), camera.value_or(""),
                                        png ? render::FrameRequest::Format::Png : render::FrameRequest::Format::Jpeg);
  } catch (const std::exception& e) {
    return reply(error({400, "invalid_value", e.what(), ""}));
  }
  request.frame = std::move(recorded);
  std::shared_ptr<LiveView> view = host_.live();
  if (!view) return reply(error({503, "render_off", "rendering is off (the server was started with --no-render)", ""}));
  auto done = [png, reply](RenderOutcome outcome) {
    switch (outcome.kind) {
      case RenderOutcome::Kind::Rendered: {
        HttpReply r;
        r.body.assign(reinterpret_cast<const char*>(outcome.image.data()), outcome.image.size());
        r.content_type = png ? "image/png" : "image/jpeg";
        return reply(std::move(r));
      }
      case RenderOutcome::Kind::InvalidRequest:
        return reply(error({400, "invalid_value", outcome.message, ""}));
      case RenderOutcome::Kind::Failed:
        return reply(error({500, "render_failed", outcome.message, ""}));
      case RenderOutcome::Kind::Stopped:
        break;
    }
    reply(error({503, "shutting_down", "the server is stopping", ""}));
  };
  switch (render_jobs_.submit(std::move(view), request, std::move(done))) {
    case RenderJobs::Submitted::Queued:
      return;
    case RenderJobs::Submitted::Stopped:
      return reply(error({503, "shutting_down", "the server is stopping", ""}));
    case RenderJobs::Submitted::Full:
      break;
  }
  HttpReply busy = error({503, "busy", "too many frame requests are waiting; try again", ""});
  busy.headers.emplace_back("Retry-After", "1");
  reply(std::move(busy));
}

HttpReply Api::stream() {
  if (!host_.live())
    return error({503, "render_off", "rendering is off (the server was started with --no-render)", ""});
  if (++*streams_ > settings_.max_streams) {
    --*streams_;
    HttpReply r =
        error({503, "too_many_streams",
               "at most " + std::to_string(settings_.max_streams) + " streams at a time; try again later", ""});
    r.headers.emplace_back("Retry-After", "5");
    return r;
  }
  HttpReply r;
  r.content_type = std::string("multipart/x-mixed-replace; boundary=") + MjpegStream::kBoundary;
  r.stream = std::make_shared<MjpegStream>(host_, streams_);
  return r;
}

nlohmann::json Api::renderJson() const {
  std::shared_ptr<LiveView> view = host_.live();
  if (!view) return nullptr;
  const render::LiveRenderer::Stats s = view->renderer->stats();
  return {{"streams", streams_->load()},        {"published", s.published}, {"skipped", s.skipped},
          {"stream_frames", s.stream_frames},   {"on_demand", s.on_demand}, {"last_render_ms", s.last_render_ms},
          {"last_encode_ms", s.last_encode_ms}, {"renderer", s.renderer}};
}

HttpReply Api::json(int status, const nlohmann::json& body) {
  HttpReply r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, kReplaceInvalidUtf8);
  return r;
}

HttpReply Api::error(const ApiError& e) {
  return json(e.status, errorJson(e));
}

void Api::setNetworkStats(const NetworkStats& stats) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  stats_ = stats;
}

void Api::handle(const HttpRequest& req, Reply reply) {
  // a bug here must not take the io thread down: answer 500 instead (once)
  auto replied = std::make_shared<bool>(false);
  Reply once = [replied, reply](HttpReply r) {
    if (*replied) return;
    *replied = true;
    reply(std::move(r));
  };
  try {
    route(req, once);
  } catch (const std::exception& e) {
    once(error({500, "internal_error", e.what(), ""}));
  }
}

void Api::route(const HttpRequest& req, const Reply& reply) {
  const std::string_view path = targetPath(req.target);
  if (req.target.empty() || req.target[0] != '/')
    return reply(error({400, "bad_target", "the request target must be an absolute path", ""}));

  if (path.rfind("/api/", 0) == 0 || path == "/api") {
    const Route* route = nullptr;
    for (const Route& r : kRoutes)
      if (path == r.path) route = &r;
    if (!route && path.rfind("/api/runs/", 0) == 0 && path.rfind("/api/runs/current/", 0) != 0) {
      if (req.method != "GET") {
        HttpReply r = error({405, "method_not_allowed",
                             req.method + " is not allowed on " + std::string(path) + " (allowed: GET)", ""});
        r.headers.emplace_back("Allow", "GET");
        return reply(std::move(r));
      }
      return pastRun(req, path, reply);
    }
    if (!route) return reply(error({404, "not_found", "no such endpoint: " + std::string(path), ""}));
    const std::string methods = route->methods;
    const bool allowed = (req.method == "GET" && methods.find("GET") != std::string::npos) ||
                         (req.method == "POST" && methods.find("POST") != std::string::npos);
    if (!allowed) {
      HttpReply r = error({405, "method_not_allowed",
                           req.method + " is not allowed on " + std::string(path) + " (allowed: " + methods + ")", ""});
      r.headers.emplace_back("Allow", methods);
      return reply(std::move(r));
    }
    if (req.method == "GET") {
      if (path == "/api/health") return reply(health());
      if (path == "/api/state") return reply(state());
      if (path == "/api/scenarios") return reply(scenarios());
      if (path == "/api/session") {
        const auto run = host_.run();
        return reply(json(200, run->toJson()));
      }
      if (path == "/api/jets") return reply(jets());
      if (path == "/api/faults") return reply(json(200, faultsBody(host_.faults())));
      if (path == "/api/openapi.json") return reply(json(200, openApi()));
      if (path == "/api/runs/current/log.csv") return reply(runFile("log.csv"));
      if (path == "/api/runs/current/history") return reply(history(req));
      if (path == "/api/runs") return reply(json(200, runs_.list(host_.run()->run_dir)));
      if (path == "/api/frame.png") return frame(req, true, reply);
      if (path == "/api/frame.jpg") return frame(req, false, reply);
      if (path == "/api/stream.mjpg") return reply(stream());
      if (path == "/api/robot.urdf") return reply(robotUrdf());
      return reply(runFile("summary.json"));
    }
    // POST: mutating
    if (!authorized(req.authorization)) {
      HttpReply r =
          error({401, "unauthorized", "this server needs 'Authorization: Bearer TOKEN' for changes", "Authorization"});
      r.headers.emplace_back("WWW-Authenticate", "Bearer");
      return reply(std::move(r));
    }
    if (!req.content_type.empty() && req.content_type.rfind("application/json", 0) != 0)
      return reply(error({415, "unsupported_media_type",
                          "expected Content-Type: application/json, got '" + req.content_type + "'", "Content-Type"}));
    Parsed<nlohmann::json> body = parseJsonObject(req.body);
    if (!ok(body)) return reply(error(std::get<ApiError>(body)));
    return post(std::string(path.substr(5)), std::get<nlohmann::json>(body), reply);
  }

  if (path == "/ws" || path == "/foxglove")
    return reply(
        error({426, "upgrade_required", std::string(path) + " is a WebSocket endpoint (send an Upgrade request)", ""}));
  if (req.method != "GET") {
    HttpReply r = error({405, "method_not_allowed", "static files are GET only", ""});
    r.headers.emplace_back("Allow", "GET");
    return reply(std::move(r));
  }
  return reply(staticFile(std::string(path)));
}

void Api::command(const std::string& resource, const nlohmann::json& body, bool authorized, Reply reply) {
  auto replied = std::make_shared<bool>(false);
  Reply once = [replied, reply](HttpReply r) {
    if (*replied) return;
    *replied = true;
    reply(std::move(r));
  };
  if (!authorized)
    return once(error(
        {401, "unauthorized", "this server needs its token for changes (a 'token' key in the request)", "token"}));
  try {
    post(resource, body, once);
  } catch (const std::exception& e) {
    once(error({500, "internal_error", e.what(), ""}));
  }
}

HttpReply Api::robotUrdf() const {
  const auto run = host_.run();
  std::error_code ec;
  if (run->urdf_path.empty() || !fs::is_regular_file(run->urdf_path, ec))
    return error({404, "not_found", "the robot's URDF file cannot be read", ""});
  HttpReply r;
  r.file_path = run->urdf_path;
  r.file_bytes = fs::file_size(run->urdf_path, ec);
  r.content_type = "application/xml";
  r.headers.emplace_back("X-Jetsim-Run", std::to_string(run->run_id));
  return r;
}

void Api::post(const std::string& resource, const nlohmann::json& body, Reply reply) {
  const HostStatus st = host_.status();
  if (resource == "faults") {
    const auto run = host_.run();
    Parsed<FaultRequest> r = parseFault(body, run->jet_names);
    if (!ok(r)) return reply(error(std::get<ApiError>(r)));
    if (st.finished) return reply(error({409, "run_finished", "the run is over; reset or load a scenario first", ""}));
    const FaultRequest& f = std::get<FaultRequest>(r);
    const std::uint64_t id = host_.injectFault(f);
    nlohmann::json out = {{"id", id},
                          {"jet", f.jet},
                          {"jet_name", run->jet_names[static_cast<std::size_t>(f.jet)]},
                          {"kind", signals::toString(f.kind)},
                          {"state", f.at_s && *f.at_s > st.sim_time_s ? "scheduled" : "queued"},
                          {"at_s", f.at_s ? nlohmann::json(*f.at_s) : nlohmann::json(nullptr)},
                          {"run_id", run->run_id}};
    if (f.kind == signals::FaultKind::Partial) out["fraction"] = f.fraction;
    return reply(json(201, out));
  }
  if (resource == "trajectory") {
    Parsed<TrajectoryRequest> r = parseTrajectory(body);
    if (!ok(r)) return reply(error(std::get<ApiError>(r)));
    if (st.finished) return reply(error({409, "run_finished", "the run is over; reset or load a scenario first", ""}));
    const TrajectoryRequest& t = std::get<TrajectoryRequest>(r);
    const std::uint64_t id = host_.trajectory(t);
    nlohmann::json out = {{"id", id}, {"run_id", st.run_id}};
    if (t.waypoints_given) {
      out["waypoints"] = t.waypoints.size();
    } else {
      out["maneuver"] = control::maneuverName(t.maneuver);
      out["duration_s"] = t.duration_s;
    }
    return reply(json(202, out));
  }
  if (resource == "sim") {
    Parsed<SimRequest> r = parseSim(body);
    if (!ok(r)) return reply(error(std::get<ApiError>(r)));
    const SimRequest::Action action = std::get<SimRequest>(r).action;
    host_.control(std::get<SimRequest>(r),
                  [reply, action](const CommandResult& result, const std::optional<HostError>& e) {
                    reply(e ? error(toApiError(*e)) : json(200, simBody(result, action)));
                  });
    return;
  }
  if (resource == "session") return postSession(body, std::move(reply));
  reply(error({404, "not_found", "no such command: " + resource, "command"}));
}

void Api::postSession(const nlohmann::json& body, Reply reply) {
  Parsed<SessionRequest> r = parseSession(body);
  if (!ok(r)) return reply(error(std::get<ApiError>(r)));
  const SessionRequest& s = std::get<SessionRequest>(r);
  scenario::Scenario sc;
  // the files it names must lie under the data roots; errors show keys, never bytes of files (docs/server.md
  // "Security")
  scenario::FileAccess access;
  access.roots = settings_.data_roots;
  access.roots.insert(access.roots.begin(), settings_.scenarios_dir);
  try {
    if (s.isInline()) {
      sc = scenario::parseScenario(s.inline_scenario.dump(-1, ' ', false, kReplaceInvalidUtf8), "inline scenario",
                                   settings_.scenarios_dir, {}, access);
    } else {
      const std::string path = settings_.scenarios_dir + "/" + s.name + ".json";
      std::ifstream in(path);
      if (!fs::is_regular_file(path) || !in)
        return reply(error(
            {404, "unknown_scenario", "no scenario named '" + s.name + "' (see GET /api/scenarios)", "scenario"}));
      std::ostringstream text;
      text << in.rdbuf();
      access.redact_values = true;
      sc = scenario::parseScenario(text.str(), s.name + ".json", settings_.scenarios_dir, {}, access);
    }
  } catch (const PathNotAllowedError& e) {
    const std::string key = "scenario." + e.key();
    return reply(error({403, "path_not_allowed",
                        key + ": the file is outside the directories this service reads (the scenarios directory "
                              "and each --data-root DIR)",
                        key}));
  } catch (const std::exception& e) {
    return reply(error({400, "invalid_scenario", publicMessage(e), "scenario"}));
  }
  host_.load(sc, [reply](const CommandResult& result, const std::optional<HostError>& e) {
    reply(e ? error(toApiError(*e)) : json(200, {{"id", result.id}, {"run", result.run->toJson()}}));
  });
}

HttpReply Api::health() const {
  const HostStatus st = host_.status();
  NetworkStats net;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    net = stats_;
  }
  const auto run = host_.run();
  return json(200, {{"status", "ok"},
                    {"sim_time_s", st.sim_time_s},
                    {"running", st.running()},
                    {"speed", speedJson(st.speed)},
                    {"paused", st.paused},
                    {"finished", st.finished},
                    {"survived", st.finished ? nlohmann::json(st.survived) : nlohmann::json(nullptr)},
                    {"failure_reason", st.failure ? nlohmann::json(*st.failure) : nlohmann::json(nullptr)},
                    {"run_id", st.run_id},
                    {"scenario", run->scenario_name},
                    {"steps", st.steps},
                    {"version", kProtocolVersion},
                    {"ws_clients", net.ws_clients},
                    {"ws_frames_sent", net.ws_frames_sent},
                    {"ws_frames_dropped", net.ws_frames_dropped},
                    {"ws_closed_stalled", net.ws_closed_stalled},
                    {"http_requests", net.http_requests},
                    {"render", static_cast<bool>(host_.live())},
                    {"render_stats", renderJson()},
                    {"mjpeg_parts_sent", net.mjpeg_parts_sent},
                    {"mjpeg_parts_skipped", net.mjpeg_parts_skipped}});
}

HttpReply Api::state() const {
  auto text = host_.hub().frameText();
  if (!text) return error({503, "no_frame", "no telemetry yet", ""});
  HttpReply r;
  r.body = *text;
  return r;
}

namespace {

/// A finite number in the request's query (nullopt when the key is absent); `bad` when present but not one.
std::optional<double> queryNumber(std::string_view target, std::string_view key, bool& bad) {
  const std::optional<std::string> text = queryValue(target, key);
  if (!text) return std::nullopt;
  char* end = nullptr;
  const double x = std::strtod(text->c_str(), &end);
  bad = text->empty() || end != text->c_str() + text->size() || !std::isfinite(x);
  return x;
}

}  // namespace

void Api::pastRun(const HttpRequest& req, std::string_view path, const Reply& reply) {
  const std::string_view rest = path.substr(std::string_view("/api/runs/").size());
  const std::size_t slash = rest.find('/');
  const std::string_view name = rest.substr(0, slash),
                         file = slash == std::string_view::npos ? "" : rest.substr(slash + 1);
  std::string why;
  const std::optional<std::string> dir = runs_.dirOf(name, &why);
  if (!dir) return reply(error({why == "no such run" ? 404 : 400, "unknown_run", why, "run"}));
  if (file == "log.csv" || file == "summary.json") {
    const std::string p = *dir + "/" + std::string(file);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) return reply(error({404, "not_found", "the run has no " + std::string(file), ""}));
    HttpReply r;
    r.file_path = p;
    r.file_bytes = file == "log.csv" ? completeLinesSize(p) : fs::file_size(p, ec);
    if (file == "log.csv") r.content_type = "text/csv; charset=utf-8";
    return reply(std::move(r));
  }
  if (file != "frame.jpg" && file != "frame.png")
    return reply(error({404, "not_found", "a run has log.csv, summary.json, frame.jpg and frame.png", ""}));
  bool bad = false;
  const double t = queryNumber(req.target, "t", bad).value_or(0.0);
  if (bad) return reply(error({400, "invalid_value", "t must be a time in seconds", "t"}));
  const std::shared_ptr<LiveView> view = host_.live();
  if (!view) return reply(error({503, "render_off", "rendering is off (the server was started with --no-render)", ""}));
  std::shared_ptr<const telemetry::TelemetryFrame> recorded;
  try {
    recorded = runs_.frameAt(*dir, t, *view->model);
  } catch (const InputError& e) {
    return reply(
        error({409, "unreplayable_run", std::string("cannot redraw this run with the live robot: ") + e.what(), ""}));
  }
  frame(req, file == "frame.png", reply, std::move(recorded));
}

HttpReply Api::history(const HttpRequest& req) const {
  bool bad = false;
  const double seconds = queryNumber(req.target, "seconds", bad).value_or(30.0);
  if (bad || !(seconds > 0.0) || seconds > PlotHistory::kMaxSeconds)
    return error({400, "invalid_value",
                  "seconds must be a number in (0, " + std::to_string(static_cast<int>(PlotHistory::kMaxSeconds)) + "]",
                  "seconds"});
  return json(200, host_.hub().historyJson(seconds));
}

HttpReply Api::jets() const {
  telemetry::TelemetryFrame f;
  FrameMeta meta;
  std::shared_ptr<const RunInfo> run;
  if (!host_.hub().latest(f, meta, run)) return error({503, "no_frame", "no telemetry yet", ""});
  nlohmann::json jets = nlohmann::json::array();
  for (std::size_t k = 0; k < run->jet_names.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    auto value = [&](const Eigen::VectorXd& v) {
      return i < v.size() && std::isfinite(v[i]) ? nlohmann::json(v[i]) : nlohmann::json(nullptr);
    };
    const int status = i < f.status.size() ? f.status[i] : 0;
    jets.push_back({{"index", k},
                    {"name", run->jet_names[k]},
                    {"engine", run->jet_engines[k]},
                    {"max_thrust_N", run->jet_max_thrust_N[k]},
                    {"max_thrust_rate_Nps", run->jet_max_thrust_rate_Nps[k]},
                    {"thrust_N", value(f.thrust_N)},
                    {"thrust_rate_cmd_Nps", value(f.thrust_rate_cmd_Nps)},
                    {"rpm_meas", value(f.rpm_meas)},
                    {"rpm_ref", value(f.rpm_ref)},
                    {"window_mean_rpm", value(f.window_mean_rpm)},
                    {"status", status},
                    {"status_name", signals::jetStatusName(status)}});
  }
  return json(200, {{"t_s", f.t}, {"run_id", run->run_id}, {"jets", jets}});
}

HttpReply Api::scenarios() const {
  nlohmann::json list = nlohmann::json::array();
  std::error_code ec;
  std::vector<fs::path> files;
  for (fs::directory_iterator it(settings_.scenarios_dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file() && it->path().extension() == ".json" && validScenarioName(it->path().stem().string()))
      files.push_back(it->path());
  std::sort(files.begin(), files.end());
  for (const fs::path& p : files) {
    nlohmann::json entry = {{"name", p.stem().string()}};
    try {
      std::ifstream in(p);
      const nlohmann::json doc = nlohmann::json::parse(in);
      if (doc.contains("description") && doc["description"].is_string()) entry["description"] = doc["description"];
      if (doc.contains("duration_s") && doc["duration_s"].is_number()) entry["duration_s"] = doc["duration_s"];
      if (doc.contains("faults") && doc["faults"].is_array()) entry["faults"] = doc["faults"].size();
    } catch (const std::exception& e) {
      entry["error"] = std::string("not valid JSON") + lineColumnOf(e.what());  // no bytes of the file
    }
    list.push_back(std::move(entry));
  }
  return json(200, {{"scenarios", list}, {"current", host_.run()->scenario_name}});
}

HttpReply Api::runFile(const std::string& which) const {
  const auto run = host_.run();
  HttpReply r;
  if (which == "log.csv") {
    r.file_path = run->log_path;
    r.file_bytes = completeLinesSize(run->log_path);
    r.content_type = "text/csv; charset=utf-8";
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(run->summary_path, ec))
      return error({404, "not_ready", "summary.json is not written yet", ""});
    r.file_path = run->summary_path;
    r.file_bytes = fs::file_size(run->summary_path, ec);
  }
  r.headers.emplace_back("X-Jetsim-Run", std::to_string(run->run_id));
  return r;
}

HttpReply Api::staticFile(const std::string& raw_path) const {
  const std::optional<std::string> decoded = percentDecode(raw_path);
  if (!decoded) return error({400, "bad_path", "malformed percent-encoding in the path", ""});
  const std::string& path = *decoded;
  // no parent-directory segments, backslashes or empty segments beyond the leading slash
  if (path.find('\\') != std::string::npos)
    return error({403, "forbidden_path", "backslashes are not allowed in paths", ""});
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string segment = path.substr(start, end - start);
    if (segment == ".." || segment == ".")
      return error({403, "forbidden_path", "'.' and '..' segments are not allowed", ""});
    start = end + 1;
  }
  const bool index = path == "/" || path == "/index.html";
  if (!settings_.web_root.empty()) {
    std::error_code ec;
    const fs::path root = fs::canonical(settings_.web_root, ec);
    if (!ec) {
      std::string relative = path.substr(1);
      if (relative.empty() || relative.back() == '/') relative += "index.html";
      const fs::path wanted = fs::weakly_canonical(root / relative, ec);
      const std::string w = wanted.string(), r = root.string() + "/";
      if (ec || w.rfind(r, 0) != 0) return error({403, "forbidden_path", "the path leaves the web root", ""});
      if (fs::is_regular_file(wanted, ec)) {
        HttpReply reply;
        reply.file_path = w;
        reply.file_bytes = fs::file_size(wanted, ec);
        reply.content_type = contentTypeFor(wanted);
        return reply;
      }
    }
  }
  if (index) {
    HttpReply reply;
    reply.content_type = "text/html; charset=utf-8";
    reply.body = kBuiltinPage;
    return reply;
  }
  return error({404, "not_found", "no such file: " + path, ""});
}

void Api::handleWsMessage(const std::string& text, bool header_authorized, double& rate_hz,
                          std::function<void(std::string)> reply) {
  try {
    routeWs(text, header_authorized, rate_hz, reply);
  } catch (const std::exception& e) {
    reply(toText({{"type", "error"},
                  {"version", kProtocolVersion},
                  {"request_id", nullptr},
                  {"status", 500},
                  {"error", {{"code", "internal_error"}, {"message", e.what()}, {"field", ""}}}}));
  }
}

void Api::routeWs(const std::string& text, bool header_authorized, double& rate_hz,
                  const std::function<void(std::string)>& reply) {
  Parsed<WsMessage> parsed = parseWsMessage(text);
  auto errorMessage = [](const nlohmann::json& request_id, const std::string& command, int status,
                         const nlohmann::json& error_body) {
    nlohmann::json m = {{"type", "error"},
                        {"version", kProtocolVersion},
                        {"request_id", request_id},
                        {"command", command},
                        {"status", status}};
    m["error"] = error_body.contains("error") ? error_body["error"] : error_body;
    return m.dump(-1, ' ', false, kReplaceInvalidUtf8);
  };
  if (!ok(parsed)) {
    const ApiError& e = std::get<ApiError>(parsed);
    return reply(errorMessage(nullptr, "", e.status, errorJson(e)));
  }
  WsMessage m = std::move(std::get<WsMessage>(parsed));
  if (m.type == WsMessage::Type::Ping) {
    return reply(nlohmann::json{{"type", "ack"},
                                {"version", kProtocolVersion},
                                {"request_id", m.request_id},
                                {"command", "ping"},
                                {"sim_time_s", host_.status().sim_time_s}}
                     .dump(-1, ' ', false, kReplaceInvalidUtf8));
  }
  if (m.type == WsMessage::Type::Subscribe) {
    rate_hz = m.rate_hz;
    return reply(nlohmann::json{
        {"type", "ack"},
        {"version", kProtocolVersion},
        {"request_id", m.request_id},
        {"command", "subscribe"},
        {"rate_hz",
         rate_hz}}.dump(-1, ' ', false, kReplaceInvalidUtf8));
  }
  if (!header_authorized && !(tokenRequired() && bearerMatches("Bearer " + m.token, settings_.token))) {
    const ApiError e{401, "unauthorized", "commands need the token (Authorization header or a 'token' key)", "token"};
    return reply(errorMessage(m.request_id, m.command, 401, errorJson(e)));
  }
  const nlohmann::json request_id = m.request_id;
  const std::string command = m.command;
  post(m.command, m.body, [reply, request_id, command, errorMessage](HttpReply r) {
    nlohmann::json body = nlohmann::json::parse(r.body, nullptr, false);
    if (r.status >= 300) return reply(errorMessage(request_id, command, r.status, body));
    nlohmann::json ack = {{"type", "ack"},      {"version", kProtocolVersion}, {"request_id", request_id},
                          {"command", command}, {"status", r.status},          {"result", body}};
    if (body.is_object() && body.contains("id")) ack["event_id"] = body["id"];
    reply(ack.dump(-1, ' ', false, kReplaceInvalidUtf8));
  });
}

}  // namespace jetsim::service
