// The Origin and Host allow-lists end to end (docs/server.md "Security"): a foreign page's requests and
// WebSocket upgrades are refused before anything reaches the simulation, rebound names are refused, the
// service's own pages, curl-like clients and --allow-origin pages are served.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "jetsim/common/error.hpp"
#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;

namespace {

const json kFault = {{"jet", 1}, {"kind", "stuck"}};

std::string upgradeRequest(unsigned short port, const std::string& extra) {
  return "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
         "Sec-WebSocket-Version: 13\r\n" +
         extra + "\r\n";
}

std::size_t faultCount(unsigned short port) {
  return get(port, "/api/faults").json()["faults"].size();
}

}  // namespace

TEST(OriginCheck, ForeignPagesAreRefusedOwnPagesServed) {
  service::ServiceOptions o = serviceOptions("origin", kMaxSpeed);
  o.host.start_paused = true;
  service::Service s(o);
  const unsigned short port = s.port();
  const std::string self = "http://127.0.0.1:" + std::to_string(port);

  for (const char* origin : {"http://evil.example", "null", "http://127.0.0.1:1", "https://127.0.0.1"}) {
    for (const char* path : {"/api/faults", "/api/sim", "/api/session", "/api/trajectory"}) {
      const HttpResult r = post(port, path, kFault, {{"Origin", origin}});
      EXPECT_EQ(r.status, 403) << origin << " " << path;
      EXPECT_EQ(r.json()["error"]["code"], "origin_not_allowed") << origin << " " << path;
      EXPECT_EQ(r.header("Access-Control-Allow-Origin"), "") << origin;
    }
    for (const char* method : {"PUT", "PATCH", "DELETE"})
      EXPECT_EQ(http(port, method, "/api/faults", "{}", {{"Origin", origin}}).status, 403) << method;
    EXPECT_EQ(http(port, "GET", "/api/state", "", {{"Origin", origin}}).status, 403) << origin;
    // a preflight from a foreign page is refused: the browser then sends nothing
    const HttpResult pre = http(port, "OPTIONS", "/api/faults", "",
                                {{"Origin", origin}, {"Access-Control-Request-Method", "POST"},
                                 {"Access-Control-Request-Headers", "content-type"}});
    EXPECT_EQ(pre.status, 403) << origin;
    EXPECT_EQ(pre.header("Access-Control-Allow-Origin"), "") << origin;
    // no WebSocket for it: 403 before the upgrade
    const std::string answer = rawExchange(port, upgradeRequest(port, std::string("Origin: ") + origin + "\r\n"), 3.0);
    EXPECT_EQ(rawStatus(answer), 403) << origin << ": " << answer.substr(0, 200);
    EXPECT_NE(answer.find("origin_not_allowed"), std::string::npos) << origin;
  }
  EXPECT_EQ(faultCount(port), 0u);  // nothing reached the simulation

  // the service's own origins, in any spelling, and clients without an Origin
  for (const std::string& origin : std::vector<std::string>{self, "http://localhost:" + std::to_string(port),
                                    "http://LOCALHOST.:" + std::to_string(port), "http://[::1]:" + std::to_string(port)})
    EXPECT_EQ(post(port, "/api/faults", kFault, {{"Origin", origin}}).status, 201) << origin;
  EXPECT_EQ(post(port, "/api/faults", kFault).status, 201);
  // the simulation thread records accepted faults: wait for them
  EXPECT_TRUE(pollUntil([&] { return faultCount(port) == 5u; }, 5.0)) << faultCount(port);
  WsClient own(port, "/ws", {{"Origin", self}});
  ASSERT_TRUE(own.connected()) << own.error();
  own.send(R"({"type": "command", "command": "faults", "request_id": 7, "jet": 2, "kind": "stuck"})");
  EXPECT_TRUE(own.waitFor([&](const auto&) { return !own.ofType("ack").empty(); }, 5.0));
  EXPECT_TRUE(pollUntil([&] { return faultCount(port) == 6u; }, 5.0)) << faultCount(port);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(faultCount(port), 6u);  // no refused request arrived late
  WsClient plain(port);
  EXPECT_TRUE(plain.connected()) << plain.error();
}

TEST(OriginCheck, AllowedOriginsGetCorsAnswers) {
  service::ServiceOptions o = serviceOptions("origin-allowed", kMaxSpeed);
  o.host.start_paused = true;
  o.server.access.allow_origins = {"http://notebook.localhost:8888", "https://Lab.Example"};
  service::Service s(o);
  const unsigned short port = s.port();
  const HttpResult pre = http(port, "OPTIONS", "/api/faults", "",
                              {{"Origin", "http://notebook.localhost:8888"},
                               {"Access-Control-Request-Method", "POST"},
                               {"Access-Control-Request-Headers", "content-type"}});
  EXPECT_EQ(pre.status, 204);
  EXPECT_EQ(pre.header("Access-Control-Allow-Origin"), "http://notebook.localhost:8888");
  EXPECT_NE(pre.header("Access-Control-Allow-Methods").find("POST"), std::string::npos);
  EXPECT_NE(pre.header("Access-Control-Allow-Headers").find("Content-Type"), std::string::npos);
  const HttpResult r = post(port, "/api/faults", kFault, {{"Origin", "https://lab.example:443"}});
  EXPECT_EQ(r.status, 201);
  EXPECT_EQ(r.header("Access-Control-Allow-Origin"), "https://lab.example:443");
  EXPECT_EQ(r.header("Vary"), "Origin");
  EXPECT_EQ(http(port, "GET", "/api/health", "", {{"Origin", "http://notebook.localhost:8888"}}).status, 200);
  EXPECT_EQ(post(port, "/api/faults", kFault, {{"Origin", "http://notebook.localhost:8889"}}).status, 403);
  EXPECT_TRUE(pollUntil([&] { return faultCount(port) == 1u; }, 5.0)) << faultCount(port);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(faultCount(port), 1u);
  // a wildcard is refused when the service starts
  o.server.access.allow_origins = {"*"};
  EXPECT_THROW(service::Service{o}, InputError);
}

TEST(HostCheck, RebindedNamesAreRefusedLoopbackNamesServed) {
  service::ServiceOptions o = serviceOptions("host", kMaxSpeed);
  o.host.start_paused = true;
  o.server.access.allow_hosts = {"jetsim.proxy.example"};
  service::Service s(o);
  const unsigned short port = s.port();
  const std::string p = std::to_string(port);
  for (const std::string& host : std::vector<std::string>{"evil.example:" + p, "evil.example", "EVIL.example.:" + p,
                                  "localhost.evil.example:" + p, "127.0.0.1.evil.example", "proxy.example"}) {
    const HttpResult r = http(port, "GET", "/api/health", "", {{"Host", host}});
    EXPECT_EQ(r.status, 403) << host;
    EXPECT_EQ(r.json()["error"]["code"], "host_not_allowed") << host;
    EXPECT_EQ(post(port, "/api/faults", kFault, {{"Host", host}}).status, 403) << host;
    // same-origin for the rebound page, so the Origin check alone would pass it
    EXPECT_EQ(post(port, "/api/faults", kFault, {{"Host", host}, {"Origin", "http://" + host}}).status, 403) << host;
    std::string upgrade = upgradeRequest(port, "");
    upgrade.replace(upgrade.find("Host: 127.0.0.1:" + p), 16 + p.size(), "Host: " + host);
    EXPECT_EQ(rawStatus(rawExchange(port, upgrade, 3.0)), 403) << host;
  }
  EXPECT_EQ(faultCount(port), 0u);
  for (const std::string& host : std::vector<std::string>{"127.0.0.1:" + p, "127.0.0.1", "localhost:" + p, "LocalHost:" + p,
                                  "localhost.:" + p, "[::1]:" + p, "[::1]", "127.0.0.2:" + p,
                                  "jetsim.proxy.example", "JetSim.Proxy.Example.:443"})
    EXPECT_EQ(http(port, "GET", "/api/health", "", {{"Host", host}}).status, 200) << host;
  // HTTP/1.1 without a Host is malformed; HTTP/1.0 may leave it out
  EXPECT_EQ(rawStatus(rawExchange(port, "GET /api/health HTTP/1.1\r\n\r\n", 3.0)), 403);
  EXPECT_EQ(rawStatus(rawExchange(port, "GET /api/health HTTP/1.0\r\n\r\n", 3.0)), 200);
}

TEST(HostCheck, OffLoopbackTheTokenGuardsCommands) {
  service::ServiceOptions o = serviceOptions("host-public", kMaxSpeed);
  o.host.start_paused = true;
  o.server.bind = "0.0.0.0";
  o.api.token = "t0ken";
  service::Service s(o);
  const unsigned short port = s.port();
  EXPECT_EQ(http(port, "GET", "/api/health", "", {{"Host", "jetsim.lab.example"}}).status, 200);
  EXPECT_EQ(post(port, "/api/faults", kFault, {{"Host", "jetsim.lab.example"}}).status, 401);
  EXPECT_EQ(post(port, "/api/faults", kFault,
                 {{"Host", "jetsim.lab.example:" + std::to_string(port)},
                  {"Origin", "http://jetsim.lab.example:" + std::to_string(port)},
                  {"Authorization", "Bearer t0ken"}})
                .status,
            201);
  EXPECT_EQ(post(port, "/api/faults", kFault,
                 {{"Origin", "http://evil.example"}, {"Authorization", "Bearer t0ken"}})
                .status,
            403);
}
