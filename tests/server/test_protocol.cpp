// The protocol as pure functions (no sockets): JSON in, a command or {status, code, message, field} out.
#include <gtest/gtest.h>

#include <cmath>

#include "jetsim/common/json_depth.hpp"
#include "service/protocol.hpp"

using namespace jetsim;
using namespace jetsim::service;
using nlohmann::json;

namespace {

const std::vector<std::string> kJets = {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine",
                                        "chest_r_jet_turbine"};

template <class T>
ApiError errorOf(const Parsed<T>& p) {
  EXPECT_FALSE(ok(p));
  return ok(p) ? ApiError{} : std::get<ApiError>(p);
}

}  // namespace

TEST(Protocol, JsonBodyMustBeOneObject) {
  EXPECT_TRUE(ok(parseJsonObject(R"({"a": 1})")));
  EXPECT_EQ(errorOf(parseJsonObject("")).code, "malformed_json");
  EXPECT_EQ(errorOf(parseJsonObject("{\"a\": ")).code, "malformed_json");
  EXPECT_EQ(errorOf(parseJsonObject("[1, 2]")).code, "not_an_object");
  EXPECT_EQ(errorOf(parseJsonObject("\"text\"")).code, "not_an_object");
  EXPECT_EQ(errorOf(parseJsonObject(std::string(kMaxBodyBytes + 1, ' '))).status, 413);
  // deep nesting within the size limit is rejected or accepted, never a crash
  const std::string deep = std::string(20000, '[') + std::string(20000, ']');
  EXPECT_FALSE(ok(parseJsonObject(deep)));
}

TEST(Protocol, ErrorJsonHasCodeMessageField) {
  const json e = errorJson({404, "unknown_jet", "no jet", "jet"});
  EXPECT_EQ(e["error"]["code"], "unknown_jet");
  EXPECT_EQ(e["error"]["message"], "no jet");
  EXPECT_EQ(e["error"]["field"], "jet");
}

TEST(Protocol, FaultByNameOrIndex) {
  Parsed<FaultRequest> p = parseFault(json{{"jet", "r_arm_jet_turbine"}, {"kind", "shutdown"}}, kJets);
  ASSERT_TRUE(ok(p));
  EXPECT_EQ(std::get<FaultRequest>(p).jet, 1);
  EXPECT_EQ(std::get<FaultRequest>(p).kind, signals::FaultKind::Shutdown);
  EXPECT_FALSE(std::get<FaultRequest>(p).at_s.has_value());

  p = parseFault(json{{"jet", 3}, {"kind", "partial"}, {"fraction", 0.25}, {"at_s", 12.5}}, kJets);
  ASSERT_TRUE(ok(p));
  EXPECT_EQ(std::get<FaultRequest>(p).jet, 3);
  EXPECT_DOUBLE_EQ(std::get<FaultRequest>(p).fraction, 0.25);
  EXPECT_DOUBLE_EQ(*std::get<FaultRequest>(p).at_s, 12.5);

  p = parseFault(json{{"jet", 0}, {"kind", "rpm_sensor"}, {"rpm_mode", "zero"}}, kJets);
  ASSERT_TRUE(ok(p));
  EXPECT_EQ(std::get<FaultRequest>(p).rpm_mode, signals::RpmSensorMode::Zero);
}

TEST(Protocol, FaultErrorsNameTheField) {
  struct Case {
    json body;
    int status;
    std::string code, field;
  };
  const std::vector<Case> cases = {
      {{{"jet", "nose_jet"}, {"kind", "shutdown"}}, 404, "unknown_jet", "jet"},
      {{{"jet", 4}, {"kind", "shutdown"}}, 404, "unknown_jet", "jet"},
      {{{"jet", -1}, {"kind", "shutdown"}}, 404, "unknown_jet", "jet"},
      {{{"jet", 1.5}, {"kind", "shutdown"}}, 400, "wrong_type", "jet"},
      {{{"jet", true}, {"kind", "shutdown"}}, 400, "wrong_type", "jet"},
      {{{"kind", "shutdown"}}, 400, "missing_field", "jet"},
      {{{"jet", 1}}, 400, "missing_field", "kind"},
      {{{"jet", 1}, {"kind", "explode"}}, 400, "unknown_kind", "kind"},
      {{{"jet", 1}, {"kind", 3}}, 400, "wrong_type", "kind"},
      {{{"jet", 1}, {"kind", "partial"}}, 400, "missing_field", "fraction"},
      {{{"jet", 1}, {"kind", "partial"}, {"fraction", 1.0}}, 400, "out_of_range", "fraction"},
      {{{"jet", 1}, {"kind", "partial"}, {"fraction", 0.0}}, 400, "out_of_range", "fraction"},
      {{{"jet", 1}, {"kind", "partial"}, {"fraction", "half"}}, 400, "wrong_type", "fraction"},
      {{{"jet", 1}, {"kind", "shutdown"}, {"fraction", 0.5}}, 400, "unexpected_field", "fraction"},
      {{{"jet", 1}, {"kind", "shutdown"}, {"at_s", -1}}, 400, "out_of_range", "at_s"},
      {{{"jet", 1}, {"kind", "rpm_sensor"}, {"rpm_mode", "melt"}}, 400, "unknown_rpm_mode", "rpm_mode"},
      {{{"jet", 1}, {"kind", "shutdown"}, {"colour", "red"}}, 400, "unknown_field", "colour"},
  };
  for (const Case& c : cases) {
    const ApiError e = errorOf(parseFault(c.body, kJets));
    EXPECT_EQ(e.status, c.status) << c.body.dump();
    EXPECT_EQ(e.code, c.code) << c.body.dump();
    EXPECT_EQ(e.field, c.field) << c.body.dump();
    EXPECT_FALSE(e.message.empty());
  }
}

TEST(Protocol, SimActionsAndSpeed) {
  Parsed<SimRequest> p = parseSim(json{{"action", "step"}, {"steps", 25}});
  ASSERT_TRUE(ok(p));
  EXPECT_EQ(std::get<SimRequest>(p).action, SimRequest::Action::Step);
  EXPECT_EQ(std::get<SimRequest>(p).steps, 25);
  p = parseSim(json{{"speed", "max"}});
  ASSERT_TRUE(ok(p));
  EXPECT_TRUE(std::isinf(*std::get<SimRequest>(p).speed));
  p = parseSim(json{{"action", "resume"}, {"speed", 2.5}});
  ASSERT_TRUE(ok(p));
  EXPECT_DOUBLE_EQ(*std::get<SimRequest>(p).speed, 2.5);

  EXPECT_EQ(errorOf(parseSim(json::object())).field, "action");
  EXPECT_EQ(errorOf(parseSim(json{{"action", "rewind"}})).code, "unknown_action");
  EXPECT_EQ(errorOf(parseSim(json{{"action", "step"}, {"steps", 0}})).field, "steps");
  EXPECT_EQ(errorOf(parseSim(json{{"action", "step"}, {"steps", 2.5}})).code, "wrong_type");
  EXPECT_EQ(errorOf(parseSim(json{{"action", "pause"}, {"steps", 3}})).code, "unexpected_field");
  EXPECT_EQ(errorOf(parseSim(json{{"speed", 0}})).field, "speed");
  EXPECT_EQ(errorOf(parseSim(json{{"speed", "fast"}})).field, "speed");
  EXPECT_EQ(speedJson(std::numeric_limits<double>::infinity()), "max");
  EXPECT_EQ(speedJson(2.0), 2.0);
}

TEST(Protocol, TrajectoryManeuverOrWaypoints) {
  Parsed<TrajectoryRequest> p = parseTrajectory(json{{"maneuver", "yaw_left"}, {"duration_s", 3}});
  ASSERT_TRUE(ok(p));
  EXPECT_EQ(std::get<TrajectoryRequest>(p).maneuver, control::Maneuver::YawLeft);
  EXPECT_DOUBLE_EQ(std::get<TrajectoryRequest>(p).duration_s, 3.0);
  EXPECT_TRUE(ok(parseTrajectory(json{{"maneuver", "hover"}})));

  p = parseTrajectory(json::parse(R"({"waypoints": [{"t_s": 1, "com_m": [0, 0, 5.5], "yaw_deg": 90},
                                                    {"t_s": 2, "com_m": [1, 0, 5.5]}]})"));
  ASSERT_TRUE(ok(p));
  const auto& w = std::get<TrajectoryRequest>(p).waypoints;
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0].yaw_rad, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(w[1].com_m.x(), 1.0);

  EXPECT_EQ(errorOf(parseTrajectory(json{{"maneuver", "loop"}, {"duration_s", 1}})).code, "unknown_maneuver");
  EXPECT_EQ(errorOf(parseTrajectory(json{{"maneuver", "up"}})).field, "duration_s");
  EXPECT_EQ(errorOf(parseTrajectory(json{{"maneuver", "up"}, {"duration_s", -2}})).field, "duration_s");
  EXPECT_EQ(errorOf(parseTrajectory(json::object())).field, "maneuver");
  EXPECT_EQ(errorOf(parseTrajectory(json{{"waypoints", json::array()}})).field, "waypoints");
  EXPECT_EQ(errorOf(parseTrajectory(json::parse(R"({"waypoints": [{"t_s": 1, "com_m": [0, 0]}]})"))).field,
            "waypoints[0].com_m");
  EXPECT_EQ(errorOf(parseTrajectory(json::parse(R"({"waypoints": [{"t_s": 2, "com_m": [0, 0, 1]},
                                                                {"t_s": 1, "com_m": [0, 0, 1]}]})")))
                .field,
            "waypoints[1].t_s");
  EXPECT_EQ(errorOf(parseTrajectory(json::parse(R"({"waypoints": [{"t_s": 1, "com_m": [0, "x", 1]}]})"))).field,
            "waypoints[0].com_m[1]");
}

TEST(Protocol, SessionByNameOrInline) {
  Parsed<SessionRequest> p = parseSession(json{{"scenario", "hover"}});
  ASSERT_TRUE(ok(p));
  EXPECT_EQ(std::get<SessionRequest>(p).name, "hover");
  p = parseSession(json{{"scenario", {{"duration_s", 1}}}});
  ASSERT_TRUE(ok(p));
  EXPECT_TRUE(std::get<SessionRequest>(p).isInline());
  EXPECT_EQ(errorOf(parseSession(json{{"scenario", "../etc/passwd"}})).code, "invalid_name");
  EXPECT_EQ(errorOf(parseSession(json{{"scenario", ".hidden"}})).code, "invalid_name");
  EXPECT_EQ(errorOf(parseSession(json{{"scenario", 7}})).code, "wrong_type");
  EXPECT_EQ(errorOf(parseSession(json::object())).code, "missing_field");
}

TEST(Protocol, WebSocketMessages) {
  Parsed<WsMessage> p = parseWsMessage(R"({"type": "command", "command": "faults", "request_id": 7,
                                           "jet": "r_arm_jet_turbine", "kind": "shutdown", "token": "s3"})");
  ASSERT_TRUE(ok(p));
  const WsMessage& m = std::get<WsMessage>(p);
  EXPECT_EQ(m.type, WsMessage::Type::Command);
  EXPECT_EQ(m.command, "faults");
  EXPECT_EQ(m.request_id, 7);
  EXPECT_EQ(m.token, "s3");
  EXPECT_EQ(m.body, json({{"jet", "r_arm_jet_turbine"}, {"kind", "shutdown"}}));  // routing keys removed

  p = parseWsMessage(R"({"type": "subscribe", "rate_hz": 50})");
  ASSERT_TRUE(ok(p));
  EXPECT_DOUBLE_EQ(std::get<WsMessage>(p).rate_hz, 50.0);

  EXPECT_EQ(errorOf(parseWsMessage(R"({"type": "subscribe", "rate_hz": 500})")).field, "rate_hz");
  EXPECT_EQ(errorOf(parseWsMessage(R"({"type": "subscribe", "rate_hz": 0})")).field, "rate_hz");
  EXPECT_EQ(errorOf(parseWsMessage(R"({"type": "dance"})")).code, "unknown_type");
  EXPECT_EQ(errorOf(parseWsMessage(R"({"command": "sim"})")).field, "type");
  EXPECT_EQ(errorOf(parseWsMessage(R"({"type": "command", "command": "reboot"})")).code, "unknown_command");
  EXPECT_EQ(errorOf(parseWsMessage("not json")).code, "malformed_json");
  EXPECT_EQ(errorOf(parseWsMessage(R"({"type": "ping", "request_id": {"a": 1}})")).field, "request_id");
}

TEST(Protocol, TargetsQueriesAndDecoding) {
  EXPECT_EQ(targetPath("/ws?rate_hz=50"), "/ws");
  EXPECT_EQ(targetPath("/api/health"), "/api/health");
  EXPECT_EQ(queryValue("/ws?a=1&rate_hz=50", "rate_hz"), "50");
  EXPECT_FALSE(queryValue("/ws?a=1", "rate_hz"));
  EXPECT_EQ(percentDecode("/a%20b/%2e%2e"), "/a b/..");
  EXPECT_FALSE(percentDecode("/a%2"));
  EXPECT_FALSE(percentDecode("/a%zz"));
  EXPECT_FALSE(percentDecode("/a%00b"));
}

TEST(Protocol, BearerToken) {
  EXPECT_TRUE(bearerMatches("Bearer s3cret", "s3cret"));
  EXPECT_FALSE(bearerMatches("Bearer s3cre", "s3cret"));
  EXPECT_FALSE(bearerMatches("Bearer s3cretX", "s3cret"));
  EXPECT_FALSE(bearerMatches("s3cret", "s3cret"));
  EXPECT_FALSE(bearerMatches("", "s3cret"));
  EXPECT_TRUE(bearerMatches("", ""));  // no token configured
}

// Inputs that broke the fuzz build (tests/fuzz/fuzz_protocol, kept in tests/fuzz/corpus/fuzz_protocol/).

TEST(ProtocolFuzzFindings, DeeplyNestedValuesAreRejectedBeforeTheyAreCopied) {
  // copying a request_id or an inline scenario that nests 32000 arrays overflowed the stack
  const std::string deep = std::string(32000, '[') + std::string(32000, ']');
  EXPECT_EQ(errorOf(parseWsMessage(R"({"type": "ping", "request_id": )" + deep + "}")).code, "malformed_json");
  EXPECT_EQ(errorOf(parseJsonObject(R"({"scenario": {"a": )" + deep + "}}")).code, "malformed_json");
  const std::size_t inner = kMaxJsonDepth - 1;  // inside the body's own object
  EXPECT_TRUE(ok(parseJsonObject("{\"a\": " + std::string(inner, '[') + std::string(inner, ']') + "}")));
  EXPECT_FALSE(ok(parseJsonObject("{\"a\": " + std::string(inner + 1, '[') + std::string(inner + 1, ']') + "}")));
  // brackets inside strings are text
  EXPECT_TRUE(ok(parseJsonObject("{\"a\": \"" + std::string(1000, '[') + "\"}")));
}
