// The Foxglove WebSocket of a running service over loopback (docs/server.md "Foxglove WebSocket"): the
// subprotocol handshake, message data of a subscription, and the services behind the REST token rule (a token
// in the call, or the upgrade's Authorization header). tests/web/foxglove.test.mjs drives it with the real
// Foxglove client.
#include <gtest/gtest.h>

#include "service/foxglove.hpp"
#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;

namespace {

constexpr const char* kToken = "s3cret-token";

std::string u32(std::uint32_t v) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}

std::string faultCall(std::uint32_t call_id, const json& body) {
  const std::string payload = body.dump();
  return std::string(1, '\x02') + u32(1) + u32(call_id) + u32(4) + "json" + payload;
}

class FoxgloveService : public ::testing::Test {
 protected:
  void SetUp() override {
    service::ServiceOptions o = serviceOptions("foxglove", 1.0);
    o.api.token = kToken;
    service_ = std::make_unique<service::Service>(o);
    port_ = service_->port();
  }

  std::unique_ptr<WsClient> connect(Headers headers = {}) {
    headers.emplace_back("Sec-WebSocket-Protocol", "foxglove.sdk.v1");
    auto c = std::make_unique<WsClient>(port_, "/foxglove", headers, false);
    EXPECT_TRUE(c->connected()) << c->error();
    return c;
  }

  /// The answer to call `call_id`: a binary serviceCallResponse, or the text of its serviceCallFailure.
  static std::optional<WsMessage> answer(const WsClient& c, std::uint32_t call_id) {
    std::optional<WsMessage> found;
    c.waitFor(
        [&](const std::vector<WsMessage>& ms) {
          for (const WsMessage& m : ms) {
            if (m.binary && m.text.size() >= 9 && m.text[0] == '\x03' && m.text.substr(5, 4) == u32(call_id)) found = m;
            if (!m.binary) {
              const json j = json::parse(m.text, nullptr, false);
              if (j.is_object() && j.value("op", "") == "serviceCallFailure" && j.value("callId", 0u) == call_id)
                found = m;
            }
          }
          return found.has_value();
        },
        10.0);
    return found;
  }

  std::unique_ptr<service::Service> service_;
  unsigned short port_ = 0;
};

}  // namespace

TEST_F(FoxgloveService, TheUpgradeEchoesTheSubprotocolAndRefusesOthersAndForeignPages) {
  auto upgrade = [&](const std::string& extra) {
    return rawExchange(port_,
                       "GET /foxglove HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) +
                           "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                           "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n" +
                           extra + "\r\n",
                       1.0);
  };
  for (const char* offered : {"foxglove.websocket.v1", "foxglove.sdk.v1"}) {
    const std::string r = upgrade(std::string("Sec-WebSocket-Protocol: chat, ") + offered + "\r\n");
    EXPECT_EQ(r.rfind("HTTP/1.1 101", 0), 0u) << r;
    EXPECT_NE(r.find(std::string("Sec-WebSocket-Protocol: ") + offered + "\r\n"), std::string::npos) << r;
  }
  std::string r = upgrade("");
  EXPECT_EQ(r.rfind("HTTP/1.1 400", 0), 0u) << r;
  EXPECT_NE(r.find("unsupported_subprotocol"), std::string::npos);
  r = upgrade("Sec-WebSocket-Protocol: chat\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 400", 0), 0u) << r;
  r = upgrade("Sec-WebSocket-Protocol: foxglove.websocket.v1\r\nOrigin: http://evil.example\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 403", 0), 0u) << r;
  EXPECT_NE(r.find("origin_not_allowed"), std::string::npos);
  EXPECT_EQ(get(port_, "/foxglove").status, 426);
}

TEST_F(FoxgloveService, ASubscriptionGetsBinaryMessageDataStampedWithSimulationTime) {
  auto c = connect();
  ASSERT_TRUE(c->waitFor([](const std::vector<WsMessage>& ms) { return ms.size() >= 3; }, 10.0));
  EXPECT_EQ(json::parse(c->messages()[0].text)["op"], "serverInfo");
  c->send(R"({"op":"subscribe","subscriptions":[{"id":17,"channelId":0}]})");
  std::optional<service::foxglove::MessageDataFrame> frame;
  ASSERT_TRUE(c->waitFor(
      [&](const std::vector<WsMessage>& ms) {
        for (const WsMessage& m : ms)
          if (m.binary) frame = service::foxglove::parseMessageData(m.text, nullptr);
        return frame.has_value();
      },
      10.0));
  EXPECT_EQ(frame->subscription_id, 17u);
  const json body = json::parse(frame->payload);
  EXPECT_EQ(frame->timestamp_ns, telemetry::simTimeNs(body["t_s"].get<double>()));
  EXPECT_EQ(body["jets"].size(), 4u);
}

TEST_F(FoxgloveService, ServiceCallsNeedTheTokenLikeRest) {
  auto c = connect();
  c->sendBinary(faultCall(1, {{"jet", 1}, {"kind", "stuck"}}));
  auto a = answer(*c, 1);
  ASSERT_TRUE(a);
  ASSERT_FALSE(a->binary);
  EXPECT_NE(json::parse(a->text)["message"].get<std::string>().find("HTTP 401 unauthorized"), std::string::npos);
  c->sendBinary(faultCall(2, {{"jet", 1}, {"kind", "stuck"}, {"token", "wrong"}}));
  a = answer(*c, 2);
  ASSERT_TRUE(a);
  EXPECT_FALSE(a->binary);
  EXPECT_EQ(get(port_, "/api/faults").json()["faults"].size(), 0u);

  c->sendBinary(faultCall(3, {{"jet", 1}, {"kind", "stuck"}, {"token", kToken}}));
  a = answer(*c, 3);
  ASSERT_TRUE(a);
  ASSERT_TRUE(a->binary) << a->text;
  const json result = json::parse(a->text.substr(17));
  EXPECT_EQ(result["status"], 201);
  EXPECT_EQ(result["result"]["kind"], "stuck");
  EXPECT_TRUE(pollUntil([&] { return get(port_, "/api/faults").json()["faults"].size() == 1u; }, 10.0));

  // the upgrade's Authorization header authorizes every call of the connection
  auto authorized = connect({{"Authorization", std::string("Bearer ") + kToken}});
  authorized->sendBinary(faultCall(4, {{"jet", "no_such_jet"}, {"kind", "shutdown"}}));
  a = answer(*authorized, 4);
  ASSERT_TRUE(a);
  EXPECT_NE(json::parse(a->text)["message"].get<std::string>().find("404 unknown_jet"), std::string::npos) << a->text;
  authorized->sendBinary(faultCall(5, {{"jet", 0}, {"kind", "stuck"}}));
  a = answer(*authorized, 5);
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->binary);
}
