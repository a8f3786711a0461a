// libFuzzer target: the service's request parsing. The bytes go through Beast's HTTP request parser with the
// server's limits (server.cpp readRequest) and each parsed request's target, Authorization header and body
// through the protocol functions the service applies to them (protocol.hpp); the bytes themselves are also
// taken as a WebSocket message, a request body, a target and a header value.
#include <boost/asio/buffer.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "protocol.hpp"

namespace {

namespace http = boost::beast::http;
using jetsim::fuzz::finding;
using nlohmann::json;
using namespace jetsim::service;

const std::vector<std::string> kJetNames = {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine",
                                            "chest_r_jet_turbine"};
constexpr std::string_view kToken = "s3cret-token";

void checkError(const ApiError& e) {
  if (e.code.empty() || e.message.empty()) finding("an ApiError without code or message");
  if (e.status != 400 && e.status != 404 && e.status != 413) finding("ApiError status " + std::to_string(e.status));
  (void)toText(errorJson(e));  // the reply the client gets
}

template <class T>
bool accepted(const Parsed<T>& p) {
  if (!ok(p)) checkError(std::get<ApiError>(p));
  return ok(p);
}

/// A REST/WebSocket command body through every resource's parser, with the ranges they promise.
void commandBody(const json& body) {
  if (const auto fault = parseFault(body, kJetNames); accepted(fault)) {
    const FaultRequest& f = std::get<FaultRequest>(fault);
    if (f.jet < 0 || f.jet >= static_cast<int>(kJetNames.size())) finding("fault jet out of range");
    if (!(f.fraction > 0.0 && f.fraction < 1.0)) finding("fault fraction out of (0, 1)");
    if (f.at_s && !(*f.at_s >= 0.0 && *f.at_s <= 86400.0)) finding("fault at_s out of range");
  }
  if (const auto sim = parseSim(body); accepted(sim)) {
    const SimRequest& s = std::get<SimRequest>(sim);
    if (s.steps < 1 || s.steps > kMaxSteps) finding("sim steps out of range");
    if (s.speed && !(*s.speed >= 0.01)) finding("sim speed below 0.01");
    (void)actionName(s.action);
    if (s.speed) (void)speedJson(*s.speed).dump();
  }
  if (const auto trajectory = parseTrajectory(body); accepted(trajectory)) {
    const TrajectoryRequest& t = std::get<TrajectoryRequest>(trajectory);
    double previous = 0.0;
    for (const auto& w : t.waypoints) {
      if (!(w.t_s > previous) || !w.com_m.allFinite() || !std::isfinite(w.yaw_rad)) finding("bad waypoint");
      previous = w.t_s;
    }
    if (t.waypoints_given == t.waypoints.empty()) finding("waypoints_given disagrees with the list");
  }
  if (const auto session = parseSession(body); accepted(session)) {
    const SessionRequest& s = std::get<SessionRequest>(session);
    if (s.isInline() ? !s.inline_scenario.is_object() : !validScenarioName(s.name)) finding("bad session request");
  }
}

void wsMessage(std::string_view text) {
  const Parsed<WsMessage> parsed = parseWsMessage(text);
  if (!accepted(parsed)) return;
  const WsMessage& m = std::get<WsMessage>(parsed);
  (void)toText(m.request_id);
  if (m.type == WsMessage::Type::Subscribe && !(m.rate_hz > 0.0 && m.rate_hz <= kMaxRateHz))
    finding("subscribe rate out of range");
  if (m.type == WsMessage::Type::Command) {
    if (!m.body.is_object()) finding("command body is not an object");
    commandBody(m.body);
    (void)bearerMatches("Bearer " + m.token, m.token);
  }
}

/// What the service does with one request: the target's path and query, the bearer check, the body.
void request(std::string_view target, std::string_view authorization, std::string_view body) {
  const std::string_view path = targetPath(target);
  if (path.size() > target.size() || path.find('?') != std::string_view::npos) finding("targetPath kept a query");
  if (const auto decoded = percentDecode(path); decoded && decoded->find('\0') != std::string::npos)
    finding("percentDecode let a NUL through");
  for (const char* key : {"rate_hz", "rate", "token", ""}) {
    const auto value = queryValue(target, key);
    if (!value) continue;
    if (value->find('\0') != std::string::npos) finding("queryValue let a NUL through");
    const json number = json::parse(*value, nullptr, false);
    const Parsed<double> rate = parseRate(number.is_discarded() ? json(*value) : number, key);
    if (accepted(rate) && !(std::get<double>(rate) > 0.0 && std::get<double>(rate) <= kMaxRateHz))
      finding("query rate out of range");
  }
  if (!bearerMatches(authorization, "")) finding("an empty token refused a request");
  if (bearerMatches(authorization, kToken) != (authorization == "Bearer " + std::string(kToken)))
    finding("bearerMatches disagrees with an exact comparison");

  const Parsed<json> parsed = parseJsonObject(body);
  if (accepted(parsed)) {
    if (!std::get<json>(parsed).is_object()) finding("parseJsonObject returned a non-object");
    commandBody(std::get<json>(parsed));
  }
  wsMessage(body);
}

/// Parses consecutive requests (a keep-alive connection) with a fresh parser each, as readRequest does.
void httpRequests(std::string_view bytes) {
  for (int n = 0; n < 8 && !bytes.empty(); ++n) {
    http::request_parser<http::string_body> parser;
    parser.body_limit(kMaxBodyBytes);
    parser.header_limit(16 * 1024);
    parser.eager(true);
    boost::beast::error_code ec;
    while (!parser.is_done()) {
      const std::size_t used = parser.put(boost::asio::buffer(bytes.data(), bytes.size()), ec);
      bytes.remove_prefix(used);
      if (ec == http::error::need_more) {
        ec = {};
        if (used > 0) continue;
        parser.put_eof(ec);  // the peer closed the connection
        break;
      }
      if (ec || used == 0) return;
    }
    if (ec || !parser.is_done()) return;
    const http::request<http::string_body>& req = parser.get();
    (void)boost::beast::websocket::is_upgrade(req);
    (void)req.keep_alive();
    const auto view = [](boost::beast::string_view v) { return std::string_view(v.data(), v.size()); };
    request(view(req.target()), view(req[http::field::authorization]), req.body());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  httpRequests(bytes);
  request(bytes, bytes, bytes);
  return 0;
}
