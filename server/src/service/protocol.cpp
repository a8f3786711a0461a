#include "protocol.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>

#include "jetsim/common/json_depth.hpp"

namespace jetsim::service {

namespace {

using nlohmann::json;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

ApiError badRequest(std::string code, std::string message, std::string field) {
  return ApiError{400, std::move(code), std::move(message), std::move(field)};
}

std::string typeName(const json& v) {
  return v.type_name();
}

/// Every key of `body` must be in `allowed`.
std::optional<ApiError> checkKeys(const json& body, std::initializer_list<std::string_view> allowed,
                                  const std::string& prefix = "") {
  for (auto it = body.begin(); it != body.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
      std::string names;
      for (std::string_view a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
      return badRequest("unknown_field", "unknown key '" + it.key() + "' (expected: " + names + ")", prefix + it.key());
    }
  }
  return std::nullopt;
}

/// A finite JSON number.
std::optional<ApiError> finiteNumber(const json& v, const std::string& field, double& out) {
  if (!v.is_number()) return badRequest("wrong_type", "expected a number, got " + typeName(v), field);
  out = v.get<double>();
  if (!std::isfinite(out)) return badRequest("out_of_range", "expected a finite number", field);
  return std::nullopt;
}

std::optional<ApiError> requiredString(const json& body, const char* key, std::string& out) {
  const auto it = body.find(key);
  if (it == body.end()) return badRequest("missing_field", std::string("'") + key + "' is required", key);
  if (!it->is_string()) return badRequest("wrong_type", "expected a string, got " + typeName(*it), key);
  out = it->get<std::string>();
  return std::nullopt;
}

}  // namespace

std::string toText(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

json errorJson(const ApiError& e) {
  return json{{"error", {{"code", e.code}, {"message", e.message}, {"field", e.field}}}};
}

Parsed<json> parseJsonObject(std::string_view text) {
  if (text.size() > kMaxBodyBytes)
    return ApiError{413, "body_too_large", "the body exceeds " + std::to_string(kMaxBodyBytes) + " bytes", ""};
  if (text.empty()) return badRequest("malformed_json", "the body is empty (expected a JSON object)", "");
  if (jsonNestingDepth(text) > kMaxJsonDepth)
    return badRequest("malformed_json",
                      "the body nests arrays and objects deeper than " + std::to_string(kMaxJsonDepth) + " levels", "");
  json body;
  try {
    // the parser is iterative; what recurses on the value (copies, dumps) is bounded by the depth check
    body = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    return badRequest("malformed_json", std::string("the body is not valid JSON: ") + e.what(), "");
  }
  if (!body.is_object()) return badRequest("not_an_object", "expected a JSON object, got " + typeName(body), "");
  return body;
}

Parsed<FaultRequest> parseFault(const json& body, const std::vector<std::string>& jet_names) {
  if (auto e = checkKeys(body, {"jet", "kind", "fraction", "rpm_mode", "at_s"})) return *e;
  FaultRequest r;
  const auto jet = body.find("jet");
  if (jet == body.end()) return badRequest("missing_field", "'jet' is required (a jet name or 0-based index)", "jet");
  if (jet->is_string()) {
    const std::string name = jet->get<std::string>();
    const auto it = std::find(jet_names.begin(), jet_names.end(), name);
    if (it == jet_names.end()) {
      std::string names;
      for (const std::string& n : jet_names) names += (names.empty() ? "" : ", ") + n;
      return ApiError{404, "unknown_jet", "no jet named '" + name + "' (jets: " + names + ")", "jet"};
    }
    r.jet = static_cast<int>(it - jet_names.begin());
  } else if (jet->is_number_integer()) {
    const auto index = jet->get<std::int64_t>();
    if (index < 0 || index >= static_cast<std::int64_t>(jet_names.size()))
      return ApiError{404, "unknown_jet",
                      "jet index " + std::to_string(index) + " is not in [0, " + std::to_string(jet_names.size()) + ")",
                      "jet"};
    r.jet = static_cast<int>(index);
  } else {
    return badRequest("wrong_type", "expected a jet name (string) or a 0-based index (integer), got " + typeName(*jet),
                      "jet");
  }

  std::string kind;
  if (auto e = requiredString(body, "kind", kind)) return *e;
  try {
    r.kind = signals::faultKindFromString(kind);
  } catch (const std::exception& e) {
    return badRequest("unknown_kind", e.what(), "kind");
  }

  const auto fraction = body.find("fraction");
  if (fraction != body.end()) {
    if (r.kind != signals::FaultKind::Partial)
      return badRequest("unexpected_field", "'fraction' applies to kind 'partial' only", "fraction");
    if (auto e = finiteNumber(*fraction, "fraction", r.fraction)) return *e;
    if (!(r.fraction > 0.0 && r.fraction < 1.0))
      return badRequest("out_of_range", "fraction must be in the open interval (0, 1)", "fraction");
  } else if (r.kind == signals::FaultKind::Partial) {
    return badRequest("missing_field", "kind 'partial' needs 'fraction' in (0, 1)", "fraction");
  }

  const auto mode = body.find("rpm_mode");
  if (mode != body.end()) {
    if (r.kind != signals::FaultKind::RpmSensor)
      return badRequest("unexpected_field", "'rpm_mode' applies to kind 'rpm_sensor' only", "rpm_mode");
    if (!mode->is_string()) return badRequest("wrong_type", "expected a string, got " + typeName(*mode), "rpm_mode");
    try {
      r.rpm_mode = signals::rpmSensorModeFromString(mode->get<std::string>());
    } catch (const std::exception& e) {
      return badRequest("unknown_rpm_mode", e.what(), "rpm_mode");
    }
  }

  const auto at = body.find("at_s");
  if (at != body.end() && !at->is_null()) {
    double t = 0.0;
    if (auto e = finiteNumber(*at, "at_s", t)) return *e;
    if (t < 0.0 || t > 86400.0) return badRequest("out_of_range", "at_s must be in [0, 86400] s", "at_s");
    r.at_s = t;
  }
  return r;
}

std::string_view actionName(SimRequest::Action action) {
  switch (action) {
    case SimRequest::Action::Pause:
      return "pause";
    case SimRequest::Action::Resume:
      return "resume";
    case SimRequest::Action::Step:
      return "step";
    case SimRequest::Action::Reset:
      return "reset";
    case SimRequest::Action::None:
      break;
  }
  return "speed";
}

Parsed<double> parseSpeed(const json& value, const std::string& field) {
  if (value.is_string()) {
    if (value.get<std::string>() == "max") return std::numeric_limits<double>::infinity();
    return badRequest("out_of_range", "speed must be a number in [0.01, 1000] or \"max\"", field);
  }
  double speed = 0.0;
  if (auto e = finiteNumber(value, field, speed)) return *e;
  if (!(speed >= 0.01 && speed <= 1000.0))
    return badRequest("out_of_range", "speed must be a number in [0.01, 1000] or \"max\"", field);
  return speed;
}

json speedJson(double speed) {
  if (std::isinf(speed)) return "max";
  return speed;
}

Parsed<SimRequest> parseSim(const json& body) {
  if (auto e = checkKeys(body, {"action", "steps", "speed"})) return *e;
  SimRequest r;
  const auto action = body.find("action");
  if (action != body.end()) {
    if (!action->is_string()) return badRequest("wrong_type", "expected a string, got " + typeName(*action), "action");
    const std::string a = action->get<std::string>();
    if (a == "pause") {
      r.action = SimRequest::Action::Pause;
    } else if (a == "resume") {
      r.action = SimRequest::Action::Resume;
    } else if (a == "step") {
      r.action = SimRequest::Action::Step;
    } else if (a == "reset") {
      r.action = SimRequest::Action::Reset;
    } else {
      return badRequest("unknown_action", "unknown action '" + a + "' (expected: pause, resume, step, reset)",
                        "action");
    }
  }
  const auto steps = body.find("steps");
  if (steps != body.end()) {
    if (r.action != SimRequest::Action::Step)
      return badRequest("unexpected_field", "'steps' applies to action 'step' only", "steps");
    if (!steps->is_number_integer())
      return badRequest("wrong_type", "expected an integer, got " + typeName(*steps), "steps");
    const auto n = steps->get<std::int64_t>();
    if (n < 1 || n > kMaxSteps)
      return badRequest("out_of_range", "steps must be in [1, " + std::to_string(kMaxSteps) + "]", "steps");
    r.steps = static_cast<int>(n);
  }
  const auto speed = body.find("speed");
  if (speed != body.end()) {
    Parsed<double> s = parseSpeed(*speed, "speed");
    if (!ok(s)) return std::get<ApiError>(s);
    r.speed = std::get<double>(s);
  }
  if (r.action == SimRequest::Action::None && !r.speed)
    return badRequest("missing_field", "'action' (pause, resume, step, reset) or 'speed' is required", "action");
  return r;
}

Parsed<TrajectoryRequest> parseTrajectory(const json& body) {
  TrajectoryRequest r;
  if (body.contains("waypoints")) {
    if (auto e = checkKeys(body, {"waypoints"})) return *e;
    const json& list = body["waypoints"];
    if (!list.is_array()) return badRequest("wrong_type", "expected an array, got " + typeName(list), "waypoints");
    const std::size_t capacity = static_cast<std::size_t>(control::ReferenceGenerator::capacity()) - 1;
    if (list.empty() || list.size() > capacity)
      return badRequest("out_of_range", "expected 1 to " + std::to_string(capacity) + " waypoints", "waypoints");
    r.waypoints_given = true;
    double previous = 0.0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string f = "waypoints[" + std::to_string(i) + "]";
      const json& w = list[i];
      if (!w.is_object()) return badRequest("wrong_type", "expected an object, got " + typeName(w), f);
      if (auto e = checkKeys(w, {"t_s", "com_m", "yaw_deg"}, f + ".")) return *e;
      control::Waypoint wp;
      if (!w.contains("t_s")) return badRequest("missing_field", "'t_s' is required", f + ".t_s");
      if (auto e = finiteNumber(w["t_s"], f + ".t_s", wp.t_s)) return *e;
      if (!(wp.t_s > previous) || wp.t_s > kMaxManeuverS)
        return badRequest("out_of_range",
                          "t_s (seconds from now) must be > 0, increasing and at most " +
                              std::to_string(static_cast<int>(kMaxManeuverS)),
                          f + ".t_s");
      previous = wp.t_s;
      if (!w.contains("com_m")) return badRequest("missing_field", "'com_m' [x, y, z] is required", f + ".com_m");
      const json& c = w["com_m"];
      if (!c.is_array() || c.size() != 3)
        return badRequest("wrong_type", "expected an array of 3 numbers [x, y, z] in metres", f + ".com_m");
      for (int k = 0; k < 3; ++k) {
        const std::string fk = f + ".com_m[" + std::to_string(k) + "]";
        if (auto e = finiteNumber(c[static_cast<std::size_t>(k)], fk, wp.com_m[k])) return *e;
        if (std::abs(wp.com_m[k]) > 1000.0) return badRequest("out_of_range", "|coordinate| must be ≤ 1000 m", fk);
      }
      double yaw_deg = 0.0;
      if (w.contains("yaw_deg")) {
        if (auto e = finiteNumber(w["yaw_deg"], f + ".yaw_deg", yaw_deg)) return *e;
        if (std::abs(yaw_deg) > 3600.0) return badRequest("out_of_range", "|yaw_deg| must be ≤ 3600", f + ".yaw_deg");
      }
      wp.yaw_rad = yaw_deg * kDegToRad;
      r.waypoints.push_back(wp);
    }
    return r;
  }
  if (auto e = checkKeys(body, {"maneuver", "duration_s"})) return *e;
  std::string name;
  if (!body.contains("maneuver"))
    return badRequest("missing_field", "'maneuver' or 'waypoints' is required", "maneuver");
  if (auto e = requiredString(body, "maneuver", name)) return *e;
  if (!control::parseManeuver(name, r.maneuver))
    return badRequest("unknown_maneuver",
                      "unknown maneuver '" + name + "' (expected: " + control::maneuverNames() + ")", "maneuver");
  const auto duration = body.find("duration_s");
  if (duration == body.end()) {
    if (r.maneuver != control::Maneuver::Hover)
      return badRequest("missing_field", "'duration_s' is required", "duration_s");
  } else {
    if (auto e = finiteNumber(*duration, "duration_s", r.duration_s)) return *e;
    if (!(r.duration_s > 0.0 && r.duration_s <= kMaxManeuverS))
      return badRequest("out_of_range",
                        "duration_s must be in (0, " + std::to_string(static_cast<int>(kMaxManeuverS)) + "]",
                        "duration_s");
  }
  return r;
}

bool validScenarioName(std::string_view name) {
  if (name.empty() || name.size() > 100 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  });
}

Parsed<SessionRequest> parseSession(const json& body) {
  if (auto e = checkKeys(body, {"scenario"})) return *e;
  const auto it = body.find("scenario");
  if (it == body.end())
    return badRequest("missing_field", "'scenario' (a name or an inline scenario object) is required", "scenario");
  SessionRequest r;
  if (it->is_string()) {
    r.name = it->get<std::string>();
    if (!validScenarioName(r.name))
      return badRequest("invalid_name", "a scenario name is a file stem of [A-Za-z0-9_.-] (see GET /api/scenarios)",
                        "scenario");
  } else if (it->is_object()) {
    r.inline_scenario = *it;
  } else {
    return badRequest("wrong_type", "expected a scenario name or an object, got " + typeName(*it), "scenario");
  }
  return r;
}

Parsed<double> parseRate(const json& value, const std::string& field) {
  double rate = 0.0;
  if (auto e = finiteNumber(value, field, rate)) return *e;
  if (!(rate > 0.0 && rate <= kMaxRateHz))
    return badRequest("out_of_range", "rate must be in (0, " + std::to_string(static_cast<int>(kMaxRateHz)) + "] Hz",
                      field);
  return rate;
}

Parsed<WsMessage> parseWsMessage(std::string_view text) {
  Parsed<json> parsed = parseJsonObject(text);
  if (!ok(parsed)) return std::get<ApiError>(parsed);
  json body = std::move(std::get<json>(parsed));
  WsMessage m;
  if (body.contains("request_id")) {
    m.request_id = body["request_id"];
    if (!m.request_id.is_string() && !m.request_id.is_number_integer())
      return badRequest("wrong_type", "request_id must be a string or an integer", "request_id");
    if (m.request_id.is_string() && m.request_id.get<std::string>().size() > 200)
      return badRequest("out_of_range", "request_id is longer than 200 characters", "request_id");
    body.erase("request_id");
  }
  std::string type;
  if (auto e = requiredString(body, "type", type)) return *e;
  body.erase("type");
  if (type == "ping") {
    if (auto e = checkKeys(body, {})) return *e;
    m.type = WsMessage::Type::Ping;
    return m;
  }
  if (type == "subscribe") {
    if (auto e = checkKeys(body, {"rate_hz"})) return *e;
    if (!body.contains("rate_hz")) return badRequest("missing_field", "'rate_hz' is required", "rate_hz");
    Parsed<double> rate = parseRate(body["rate_hz"], "rate_hz");
    if (!ok(rate)) return std::get<ApiError>(rate);
    m.type = WsMessage::Type::Subscribe;
    m.rate_hz = std::get<double>(rate);
    return m;
  }
  if (type != "command")
    return badRequest("unknown_type", "unknown message type '" + type + "' (expected: command, subscribe, ping)",
                      "type");
  m.type = WsMessage::Type::Command;
  if (auto e = requiredString(body, "command", m.command)) return *e;
  body.erase("command");
  if (m.command != "faults" && m.command != "sim" && m.command != "trajectory" && m.command != "session")
    return badRequest("unknown_command",
                      "unknown command '" + m.command + "' (expected: faults, sim, trajectory, session)", "command");
  if (body.contains("token")) {
    if (!body["token"].is_string()) return badRequest("wrong_type", "token must be a string", "token");
    m.token = body["token"].get<std::string>();
    body.erase("token");
  }
  m.body = std::move(body);
  return m;
}

std::string_view targetPath(std::string_view target) {
  const auto q = target.find('?');
  return q == std::string_view::npos ? target : target.substr(0, q);
}

std::optional<std::string> percentDecode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex(text[i + 1]), lo = hex(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+') {
      c = ' ';
    }
    if (c == '\0') return std::nullopt;
    out.push_back(c);
  }
  return out;
}

std::optional<std::string> queryValue(std::string_view target, std::string_view key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == key) return percentDecode(eq == std::string_view::npos ? "" : pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return std::nullopt;
}

bool bearerMatches(std::string_view authorization, std::string_view token) {
  if (token.empty()) return true;
  constexpr std::string_view kPrefix = "Bearer ";
  if (authorization.size() < kPrefix.size() || authorization.substr(0, kPrefix.size()) != kPrefix) return false;
  const std::string_view given = authorization.substr(kPrefix.size());
  unsigned diff = given.size() == token.size() ? 0u : 1u;
  for (std::size_t i = 0; i < token.size(); ++i)
    diff |= static_cast<unsigned>(static_cast<unsigned char>(i < given.size() ? given[i] : 0) ^
                                  static_cast<unsigned char>(token[i]));
  return diff == 0;
}

}  // namespace jetsim::service
