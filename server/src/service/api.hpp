// The REST API and WebSocket command handling over plain types (docs/server.md "Endpoints"): the network
// layer (server.cpp, the only Beast translation unit) turns a parsed HTTP request into an HttpRequest,
// calls Api::handle and writes whatever HttpReply comes back — possibly later and from the simulation
// thread, for commands the simulation completes (sim actions, scenario loads).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol.hpp"
#include "render_jobs.hpp"
#include "runs.hpp"
#include "sim_host.hpp"

namespace jetsim::service {

struct HttpRequest {
  std::string method;  ///< "GET", "POST", …
  std::string target;  ///< path and query as sent
  std::string body;
  std::string authorization;  ///< the Authorization header ("" when absent)
  std::string content_type;   ///< the Content-Type header ("" when absent)
};

/// An endless body (GET /api/stream.mjpg): the network layer writes `content_type` with no length, then
/// asks for parts from a thread of its own (next() may block) and writes each one as it comes, until the
/// client goes away or the server stops.
class PartStream {
 public:
  virtual ~PartStream() = default;
  /// The next part (all its bytes, boundary included); "" when `timeout` passed without one.
  virtual std::string next(std::chrono::milliseconds timeout) = 0;
};

struct HttpReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  /// When set, the body is this file's first `file_bytes` bytes, streamed by the network layer.
  std::string file_path;
  std::uint64_t file_bytes = 0;
  std::vector<std::pair<std::string, std::string>> headers;
  /// When set, the body is this stream's parts (see PartStream); `body` and `file_path` are ignored.
  std::shared_ptr<PartStream> stream;
};

/// Counters the network layer keeps (shown by GET /api/health).
struct NetworkStats {
  long ws_clients = 0;
  long ws_frames_sent = 0;
  long ws_frames_dropped = 0;
  long ws_closed_stalled = 0;
  long http_requests = 0;
  long mjpeg_parts_sent = 0;     ///< stream parts written to clients
  long mjpeg_parts_skipped = 0;  ///< parts a slow client missed (its previous part was still being written)
};

struct ApiSettings {
  std::string token;          ///< bearer token for mutating requests; empty = none required
  std::string web_root;       ///< static files; "" = built-in page only
  std::string scenarios_dir;  ///< *.json directly in it are the named scenarios
  /// besides scenarios_dir, where files named by scenarios loaded through the API may be (--data-root)
  std::vector<std::string> data_roots;
  int max_streams = 8;                                  ///< concurrent GET /api/stream.mjpg clients; more get 503
  int max_frame_width = 1920, max_frame_height = 1080;  ///< GET /api/frame.* size limits (min 16)
  std::size_t max_queued_frames = 16;                   ///< on-demand frames waiting to render; more get 503
};

class Api {
 public:
  using Reply = std::function<void(HttpReply)>;

  Api(SimulationHost& host, ApiSettings settings);
  ~Api();
  Api(const Api&) = delete;
  Api& operator=(const Api&) = delete;
  /// Stops the render jobs (waiting frame requests get 503). Before the network layer goes. Idempotent.
  void stop();

  /// Handles one request; `reply` is called exactly once (now, or later from the simulation thread).
  void handle(const HttpRequest& request, Reply reply);

  /// One WebSocket text message. `header_authorized`: the upgrade request carried the token. `rate_hz` is
  /// updated by subscribe messages. `reply` gets the ack or error message (exactly once).
  void handleWsMessage(const std::string& text, bool header_authorized, double& rate_hz,
                       std::function<void(std::string)> reply);

  /// A command from another transport (the Foxglove services): POST /api/<resource>'s rules and answers, with
  /// `authorized` from the transport (the upgrade's header or the request's token). `reply` is called once.
  void command(const std::string& resource, const nlohmann::json& body, bool authorized, Reply reply);

  bool authorized(const std::string& authorization) const { return bearerMatches(authorization, settings_.token); }
  bool tokenRequired() const { return !settings_.token.empty(); }

  /// The network layer refreshes these; health reports them.
  void setNetworkStats(const NetworkStats& stats);

  static HttpReply json(int status, const nlohmann::json& body);
  static HttpReply error(const ApiError& e);

  /// The OpenAPI 3 document of every endpoint (GET /api/openapi.json).
  static const nlohmann::json& openApi();

 private:
  void route(const HttpRequest& request, const Reply& reply);
  void routeWs(const std::string& text, bool header_authorized, double& rate_hz,
               const std::function<void(std::string)>& reply);
  void post(const std::string& resource, const nlohmann::json& body, Reply reply);
  HttpReply health() const;
  HttpReply state() const;
  HttpReply history(const HttpRequest& req) const;
  HttpReply jets() const;
  HttpReply scenarios() const;
  HttpReply runFile(const std::string& which) const;
  HttpReply staticFile(const std::string& path) const;
  void postSession(const nlohmann::json& body, Reply reply);
  /// `recorded`: draw that frame (a replayed run, "Run browser") instead of the latest telemetry.
  void frame(const HttpRequest& request, bool png, const Reply& reply,
             std::shared_ptr<const telemetry::TelemetryFrame> recorded = nullptr);
  /// GET /api/runs/<name>/<file>: an earlier run's log.csv, summary.json or frame.jpg|png?t=… (docs/server.md).
  void pastRun(const HttpRequest& request, std::string_view path, const Reply& reply);
  HttpReply stream();
  HttpReply robotUrdf() const;
  nlohmann::json renderJson() const;

  SimulationHost& host_;
  ApiSettings settings_;
  mutable std::mutex stats_mutex_;
  NetworkStats stats_;

  RenderJobs render_jobs_;  ///< on-demand frames, rendered off the io thread
  RunArchive runs_;         ///< earlier runs (the run browser)
  std::shared_ptr<std::atomic<int>> streams_ = std::make_shared<std::atomic<int>>(0);
};

}  // namespace jetsim::service
