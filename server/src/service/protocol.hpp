// The service's wire protocol as pure functions: JSON text or values in, a validated command or an ApiError
// out (docs/server.md "Requests", "WebSocket protocol"). Nothing here touches a socket, a thread or the
// simulation, so every rule is unit-tested directly (tests/server/test_protocol.cpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "jetsim/control/reference_generator.hpp"
#include "jetsim/signals/fault_event.hpp"

namespace jetsim::service {

/// Version of every JSON message the server pushes (the "version" key of telemetry, event, ack, error).
inline constexpr int kProtocolVersion = 1;
/// Largest accepted HTTP body or WebSocket message [bytes].
inline constexpr std::size_t kMaxBodyBytes = 64 * 1024;
/// Largest accepted telemetry rate [Hz] and the default one.
inline constexpr double kMaxRateHz = 100.0, kDefaultRateHz = 30.0;
/// Most ticks one "step" request may run, most waypoints, longest maneuver [s].
inline constexpr int kMaxSteps = 100000;
inline constexpr double kMaxManeuverS = 3600.0;

/// A rejected request: HTTP status, a machine-readable code, a human message and the offending field
/// (a JSON key path such as "waypoints[2].com_m", "" when the whole body is at fault).
struct ApiError {
  int status = 400;
  std::string code;
  std::string message;
  std::string field;
};

/// JSON text that never throws: invalid UTF-8 (which can only come from error messages quoting the input)
/// is replaced by U+FFFD.
std::string toText(const nlohmann::json& value);
inline constexpr auto kReplaceInvalidUtf8 = nlohmann::json::error_handler_t::replace;

/// {"error": {"code", "message", "field"}}
nlohmann::json errorJson(const ApiError& error);

/// Either a value or the reason it could not be built.
template <class T>
using Parsed = std::variant<T, ApiError>;

template <class T>
bool ok(const Parsed<T>& p) {
  return std::holds_alternative<T>(p);
}

/// Parses a request body that must be one JSON object (400 malformed_json / not_an_object,
/// 413 body_too_large over kMaxBodyBytes; nested deeper than kMaxJsonDepth is malformed_json).
Parsed<nlohmann::json> parseJsonObject(std::string_view text);

/// POST /api/faults {jet: NAME or index, kind, fraction?, rpm_mode?, at_s?}
struct FaultRequest {
  int jet = 0;
  signals::FaultKind kind = signals::FaultKind::Shutdown;
  double fraction = 0.5;
  signals::RpmSensorMode rpm_mode = signals::RpmSensorMode::Freeze;
  std::optional<double> at_s;  ///< absolute simulation time; none = the next physics step
};
/// Unknown jet → 404 unknown_jet; fraction outside (0, 1) → 400 out_of_range; unknown kind → 400.
Parsed<FaultRequest> parseFault(const nlohmann::json& body, const std::vector<std::string>& jet_names);

/// POST /api/sim {action?: pause|resume|step|reset, steps?, speed?: number or "max"}
struct SimRequest {
  enum class Action { None, Pause, Resume, Step, Reset };
  Action action = Action::None;
  int steps = 1;                ///< Step only, 1 … kMaxSteps
  std::optional<double> speed;  ///< sim seconds per wall second; +inf = "max"
};
Parsed<SimRequest> parseSim(const nlohmann::json& body);
std::string_view actionName(SimRequest::Action action);

/// A speed value: a number in [0.01, 1000] or the string "max" (+inf).
Parsed<double> parseSpeed(const nlohmann::json& value, const std::string& field);
/// Speed as JSON: the number, or "max".
nlohmann::json speedJson(double speed);

/// POST /api/trajectory {maneuver, duration_s} or {waypoints: [{t_s, com_m: [x, y, z], yaw_deg}]}
struct TrajectoryRequest {
  bool waypoints_given = false;
  control::Maneuver maneuver = control::Maneuver::Hover;
  double duration_s = 0.0;
  std::vector<control::Waypoint> waypoints;  ///< t_s from now, yaw in rad
};
Parsed<TrajectoryRequest> parseTrajectory(const nlohmann::json& body);

/// POST /api/session {scenario: NAME or an inline scenario object}
struct SessionRequest {
  std::string name;                ///< a file stem in the scenarios directory
  nlohmann::json inline_scenario;  ///< or the scenario itself (an object)
  bool isInline() const { return !inline_scenario.is_null(); }
};
Parsed<SessionRequest> parseSession(const nlohmann::json& body);
/// A scenario name is 1–100 characters of [A-Za-z0-9_.-], not starting with '.'.
bool validScenarioName(std::string_view name);

/// A client → server WebSocket message.
///   {type: "command", command: "faults"|"sim"|"trajectory"|"session", request_id?, token?, ...body}
///   {type: "subscribe", rate_hz, request_id?}
///   {type: "ping", request_id?}
struct WsMessage {
  enum class Type { Command, Subscribe, Ping };
  Type type = Type::Ping;
  std::string command;        ///< the REST resource the command goes to
  nlohmann::json body;        ///< the command's REST body (type, command, request_id, token removed)
  nlohmann::json request_id;  ///< echoed in the reply (null when absent)
  std::string token;          ///< optional bearer token for clients that cannot set headers
  double rate_hz = kDefaultRateHz;
};
Parsed<WsMessage> parseWsMessage(std::string_view text);

/// A telemetry rate in Hz, (0, kMaxRateHz] (from a subscribe message or the /ws?rate_hz= query).
Parsed<double> parseRate(const nlohmann::json& value, const std::string& field);

/// Splits "/path?a=1&b=2" into the path and the raw value of one query key (percent-decoded); nullopt when
/// the key is absent or the encoding is invalid.
std::string_view targetPath(std::string_view target);
std::optional<std::string> queryValue(std::string_view target, std::string_view key);
/// Percent-decodes a URL path; nullopt on malformed escapes or a decoded NUL.
std::optional<std::string> percentDecode(std::string_view text);

/// Checks an "Authorization" header value against the token ("Bearer TOKEN"), in constant time over the
/// token's length. An empty token accepts everything.
bool bearerMatches(std::string_view authorization, std::string_view token);

}  // namespace jetsim::service
