// The Foxglove WebSocket protocol without sockets (service/foxglove.hpp): the binary framing both ways, the
// server's JSON messages, and one client's state fed good and bad messages (truncated frames, unknown opcodes,
// malformed JSON, unknown channels and services). Bad input gets a status or a serviceCallFailure naming the
// problem and never the client's bytes.
#include <gtest/gtest.h>

#include "service/foxglove.hpp"

using namespace jetsim;
using namespace jetsim::service;
using namespace jetsim::service::foxglove;
using nlohmann::json;

namespace {

std::string u32(std::uint32_t v) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}

std::string callRequest(std::uint32_t service, std::uint32_t call, const std::string& encoding,
                        const std::string& payload) {
  return std::string(1, '\x02') + u32(service) + u32(call) + u32(static_cast<std::uint32_t>(encoding.size())) +
         encoding + payload;
}

/// The single status message `out` must hold (level error), as JSON.
json onlyError(const std::vector<Outgoing>& out) {
  EXPECT_EQ(out.size(), 1u);
  if (out.empty()) return {};
  EXPECT_FALSE(out[0].binary);
  const json j = json::parse(out[0].data);
  EXPECT_EQ(j["op"], "status");
  EXPECT_EQ(j["level"], 2);
  return j;
}

}  // namespace

TEST(Foxglove, ChoosesTheOfferedSubprotocol) {
  EXPECT_EQ(chooseSubprotocol("foxglove.websocket.v1"), "foxglove.websocket.v1");
  EXPECT_EQ(chooseSubprotocol("foxglove.sdk.v1"), "foxglove.sdk.v1");
  EXPECT_EQ(chooseSubprotocol("other, foxglove.sdk.v1 ,foxglove.websocket.v1"), "foxglove.sdk.v1");
  EXPECT_EQ(chooseSubprotocol(""), "");
  EXPECT_EQ(chooseSubprotocol("foxglove.websocket.v2, chat"), "");
}

TEST(Foxglove, MessageDataIsLittleEndianAndRoundTrips) {
  const std::string frame = messageData(0x01020304u, 0x1122334455667788ull, "{\"a\":1}");
  ASSERT_EQ(frame.size(), 13u + 7u);
  EXPECT_EQ(static_cast<unsigned char>(frame[0]), 0x01);
  EXPECT_EQ(static_cast<unsigned char>(frame[1]), 0x04);  // least significant byte first
  EXPECT_EQ(static_cast<unsigned char>(frame[4]), 0x01);
  EXPECT_EQ(static_cast<unsigned char>(frame[5]), 0x88);
  EXPECT_EQ(static_cast<unsigned char>(frame[12]), 0x11);
  std::string error;
  const auto back = parseMessageData(frame, &error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->subscription_id, 0x01020304u);
  EXPECT_EQ(back->timestamp_ns, 0x1122334455667788ull);
  EXPECT_EQ(back->payload, "{\"a\":1}");
  const auto header = messageDataHeader(7, 1500000000ull);
  EXPECT_EQ(std::string(header.data(), header.size()), messageData(7, 1500000000ull, "").substr(0, 13));
}

TEST(Foxglove, TruncatedOrForeignBinaryFramesAreNamed) {
  std::string error;
  EXPECT_FALSE(parseMessageData(messageData(1, 2, "x").substr(0, 12), &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  EXPECT_FALSE(parseMessageData(std::string("\x03", 1) + std::string(20, '\0'), &error));
  EXPECT_NE(error.find("opcode 3"), std::string::npos) << error;
  EXPECT_FALSE(parseMessageData("", &error));
  EXPECT_NE(error.find("empty"), std::string::npos);
}

TEST(Foxglove, ServiceCallRequestAndResponseRoundTrip) {
  std::string error;
  const auto r = parseServiceCallRequest(callRequest(1, 42, "json", "{\"jet\":1}"), &error);
  ASSERT_TRUE(r) << error;
  EXPECT_EQ(r->service_id, 1u);
  EXPECT_EQ(r->call_id, 42u);
  EXPECT_EQ(r->encoding, "json");
  EXPECT_EQ(r->payload, "{\"jet\":1}");
  const std::string response = serviceCallResponse(3, 9, "json", "{}");
  ASSERT_EQ(response.size(), 1u + 12u + 4u + 2u);
  EXPECT_EQ(static_cast<unsigned char>(response[0]), 0x03);
  EXPECT_EQ(response.substr(1, 4), u32(3));
  EXPECT_EQ(response.substr(5, 4), u32(9));
  EXPECT_EQ(response.substr(9, 4), u32(4));
  EXPECT_EQ(response.substr(13, 4), "json");
  EXPECT_EQ(response.substr(17), "{}");
}

TEST(Foxglove, BadServiceCallRequestsAreNamed) {
  std::string error;
  EXPECT_FALSE(parseServiceCallRequest(callRequest(1, 2, "json", "{}").substr(0, 10), &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  std::string lying = callRequest(1, 2, "json", "{}");
  lying.replace(9, 4, u32(1000));  // an encoding longer than the message
  EXPECT_FALSE(parseServiceCallRequest(lying, &error));
  EXPECT_NE(error.find("encoding length 1000"), std::string::npos) << error;
  EXPECT_FALSE(parseServiceCallRequest(std::string("\x07") + std::string(20, 'a'), &error));
  EXPECT_NE(error.find("unknown binary opcode 7"), std::string::npos) << error;
  EXPECT_FALSE(parseServiceCallRequest(std::string("\x01") + u32(5) + "data", &error));
  EXPECT_NE(error.find("clientPublish"), std::string::npos) << error;
}

TEST(Foxglove, HelloIsServerInfoAdvertiseAndServices) {
  const std::vector<Outgoing> hello = ClientState::hello("jetsim", "123");
  ASSERT_EQ(hello.size(), 3u);
  const json info = json::parse(hello[0].data);
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "jetsim");
  EXPECT_EQ(info["capabilities"], json::array({"services"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"json"}));
  EXPECT_EQ(info["sessionId"], "123");
  const json adv = json::parse(hello[1].data);
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), telemetry::kChannelCount);
  for (const json& c : adv["channels"]) {
    EXPECT_EQ(c["encoding"], "json");
    EXPECT_EQ(c["schemaEncoding"], "jsonschema");
    EXPECT_EQ(json::parse(c["schema"].get<std::string>())["type"], "object");
  }
  EXPECT_EQ(adv["channels"][2]["topic"], "/tf");
  const json svc = json::parse(hello[2].data);
  EXPECT_EQ(svc["op"], "advertiseServices");
  ASSERT_EQ(svc["services"].size(), services().size());
  EXPECT_EQ(svc["services"][0]["name"], "/fault");
  EXPECT_EQ(svc["services"][0]["request"]["encoding"], "json");
  EXPECT_EQ(json::parse(svc["services"][0]["request"]["schema"].get<std::string>())["required"],
            json::array({"jet", "kind"}));
  EXPECT_TRUE(svc["services"][0]["requestSchema"].is_string());
}

TEST(Foxglove, SubscribeAndUnsubscribe) {
  ClientState state;
  std::vector<Outgoing> out;
  EXPECT_FALSE(state.handle(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":0},{"id":6,"channelId":2}]})",
                            false, out));
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(state.subscription(telemetry::Channel::Telemetry), 5u);
  EXPECT_EQ(state.subscription(telemetry::Channel::Tf), 6u);
  EXPECT_FALSE(state.subscription(telemetry::Channel::Scene));
  EXPECT_TRUE(state.subscribedToFrames());
  state.handle(R"({"op":"unsubscribe","subscriptionIds":[5, 6]})", false, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(state.subscriptionCount(), 0u);
  EXPECT_FALSE(state.subscribedToFrames());
  state.handle(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":1}]})", false, out);  // ids are reusable
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(state.subscribedToFrames());
}

TEST(Foxglove, BadSubscriptionsGetAnErrorStatusNamingThem) {
  ClientState state;
  std::vector<Outgoing> out;
  state.handle(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("unknown channel id 99"), std::string::npos);
  out.clear();
  state.handle(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":0}]})", false, out);
  state.handle(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":3}]})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("subscription id 1 is already in use"),
            std::string::npos);
  out.clear();
  state.handle(R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":0}]})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("already subscribed to channel 0"), std::string::npos);
  out.clear();
  state.handle(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":0}]})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("subscriptions[0].id"), std::string::npos);
  out.clear();
  state.handle(R"({"op":"subscribe","subscriptions":{}})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("'subscriptions' must be an array"), std::string::npos);
  out.clear();
  state.handle(R"({"op":"unsubscribe","subscriptionIds":[77]})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("no subscription with id 77"), std::string::npos);
  EXPECT_EQ(state.subscriptionCount(), 1u);
}

TEST(Foxglove, MalformedJsonAndUnknownOpsAreNamedWithoutEchoingTheInput) {
  ClientState state;
  std::vector<Outgoing> out;
  state.handle("{\"op\": \"subscribe\", SECRET_MARKER", false, out);
  std::string message = onlyError(out)["message"];
  EXPECT_NE(message.find("malformed_json"), std::string::npos) << message;
  EXPECT_EQ(message.find("SECRET_MARKER"), std::string::npos) << message;
  out.clear();
  state.handle(R"({"op":"SECRET_MARKER_OP"})", false, out);
  message = onlyError(out)["message"];
  EXPECT_NE(message.find("unknown op"), std::string::npos) << message;
  EXPECT_EQ(message.find("SECRET_MARKER"), std::string::npos) << message;
  out.clear();
  state.handle(R"([1, 2])", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("not_an_object"), std::string::npos);
  out.clear();
  state.handle(R"({"subscriptions": []})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("'op'"), std::string::npos);
  out.clear();
  state.handle(R"({"op":"getParameters","parameterNames":[]})", false, out);
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("not supported"), std::string::npos);
  out.clear();
  state.handle(std::string(20000, '[') + std::string(20000, ']'), false, out);  // deep nesting: an error, no crash
  onlyError(out);
  out.clear();
  state.handle(std::string("\x07SECRET_MARKER", 14), true, out);
  message = onlyError(out)["message"];
  EXPECT_NE(message.find("unknown binary opcode 7"), std::string::npos);
  EXPECT_EQ(message.find("SECRET_MARKER"), std::string::npos);
}

TEST(Foxglove, ServiceCallsBecomeRestCommandsWithTheTokenRemoved) {
  ClientState state;
  std::vector<Outgoing> out;
  const auto call = state.handle(
      callRequest(1, 11, "json", R"({"jet":"r_arm_jet_turbine","kind":"shutdown","token":"t0k"})"), true, out);
  EXPECT_TRUE(out.empty());
  ASSERT_TRUE(call);
  EXPECT_EQ(call->resource, "faults");
  EXPECT_EQ(call->call_id, 11u);
  EXPECT_EQ(call->token, "t0k");
  EXPECT_FALSE(call->body.contains("token"));
  EXPECT_EQ(call->body["kind"], "shutdown");
  const auto trajectory = state.handle(callRequest(2, 12, "json", R"({"maneuver":"up","duration_s":1})"), true, out);
  ASSERT_TRUE(trajectory);
  EXPECT_EQ(trajectory->resource, "trajectory");
  EXPECT_EQ(trajectory->token, "");
}

TEST(Foxglove, BadServiceCallsFailNamingTheProblem) {
  ClientState state;
  std::vector<Outgoing> out;
  auto failure = [&](const std::string& bytes) {
    out.clear();
    EXPECT_FALSE(state.handle(bytes, true, out));
    EXPECT_EQ(out.size(), 1u);
    const json j = out.empty() ? json() : json::parse(out[0].data);
    EXPECT_EQ(j["op"], "serviceCallFailure");
    return j;
  };
  json j = failure(callRequest(99, 5, "json", "{}"));
  EXPECT_EQ(j["serviceId"], 99);
  EXPECT_EQ(j["callId"], 5);
  EXPECT_NE(j["message"].get<std::string>().find("unknown service id 99"), std::string::npos);
  j = failure(callRequest(1, 6, "cbor", "{}"));
  EXPECT_NE(j["message"].get<std::string>().find("unsupported encoding"), std::string::npos);
  j = failure(callRequest(1, 7, "json", "{\"jet\": SECRET_MARKER"));
  EXPECT_NE(j["message"].get<std::string>().find("malformed_json"), std::string::npos);
  EXPECT_EQ(j["message"].get<std::string>().find("SECRET_MARKER"), std::string::npos);
  j = failure(callRequest(1, 8, "json", "{\"jet\": 1, \"kind\": \"stuck\", \"token\": 5}"));
  EXPECT_NE(j["message"].get<std::string>().find("'token' must be a string"), std::string::npos);
  out.clear();
  state.handle(callRequest(1, 2, "json", "{}").substr(0, 8), true, out);  // truncated: no call id to answer
  EXPECT_NE(onlyError(out)["message"].get<std::string>().find("truncated"), std::string::npos);
}

TEST(Foxglove, ServiceAnswersFromTheRestStatusAndBody) {
  ServiceCall call;
  call.service_id = 1;
  call.call_id = 4;
  call.encoding = "json";
  const Outgoing ok = answerServiceCall(call, 201, R"({"id": 3, "kind": "shutdown"})");
  ASSERT_TRUE(ok.binary);
  EXPECT_EQ(static_cast<unsigned char>(ok.data[0]), 0x03);
  EXPECT_EQ(ok.data.substr(1, 4), u32(1));
  EXPECT_EQ(ok.data.substr(5, 4), u32(4));
  const json body = json::parse(ok.data.substr(17));
  EXPECT_EQ(body["status"], 201);
  EXPECT_EQ(body["result"]["id"], 3);
  const Outgoing bad = answerServiceCall(
      call, 404, R"({"error": {"code": "unknown_jet", "message": "no jet named 'x'", "field": "jet"}})");
  ASSERT_FALSE(bad.binary);
  const json failure = json::parse(bad.data);
  EXPECT_EQ(failure["op"], "serviceCallFailure");
  EXPECT_EQ(failure["callId"], 4);
  const std::string message = failure["message"];
  EXPECT_NE(message.find("404 unknown_jet"), std::string::npos) << message;
  EXPECT_NE(message.find("field 'jet'"), std::string::npos) << message;
}

TEST(Foxglove, EventTimestampsAreTheirSimulationTime) {
  EXPECT_EQ(eventTimeNs(R"({"kind":"x","t_s":2.5})", 7), 2500000000ull);
  EXPECT_EQ(eventTimeNs(R"({"kind":"x"})", 7), 7u);
  EXPECT_EQ(eventTimeNs("not json", 7), 7u);
}
