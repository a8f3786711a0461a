// A corpus of malformed and hostile requests, each with the status it must get, then a flood of 1000 requests;
// afterwards the server answers, the simulation still runs and nothing recorded before is lost.
#include <gtest/gtest.h>

#include <thread>

#include "jetsim/common/error.hpp"
#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;

namespace {

struct Case {
  std::string name;
  std::string method, target, body;
  Headers headers;
  int status;
};

struct RawCase {
  std::string name;
  std::string bytes;
  int status;
};

std::vector<Case> corpus() {
  const std::string big(100 * 1024, ' ');
  std::string many;
  json waypoints = json::array();
  for (int i = 1; i <= 100; ++i) waypoints.push_back({{"t_s", i}, {"com_m", {0, 0, 5}}});
  many = json{{"waypoints", waypoints}}.dump();
  const std::string deep = std::string(30000, '[') + std::string(30000, ']');
  return {
      {"truncated json", "POST", "/api/faults", "{", {}, 400},
      {"empty body", "POST", "/api/faults", "", {}, 400},
      {"array body", "POST", "/api/faults", "[]", {}, 400},
      {"null body", "POST", "/api/faults", "null", {}, 400},
      {"string body", "POST", "/api/sim", "\"pause\"", {}, 400},
      {"missing value", "POST", "/api/faults", R"({"jet": })", {}, 400},
      {"trailing garbage", "POST", "/api/faults", R"({"jet": 1, "kind": "stuck"} xyz)", {}, 400},
      {"invalid utf-8", "POST", "/api/faults", "{\"jet\": \"\xff\xfe\", \"kind\": \"stuck\"}", {}, 400},
      {"deep nesting", "POST", "/api/sim", deep, {}, 400},
      {"unknown jet name", "POST", "/api/faults", R"({"jet": "tail_jet", "kind": "shutdown"})", {}, 404},
      {"jet index out of range", "POST", "/api/faults", R"({"jet": 99, "kind": "shutdown"})", {}, 404},
      {"jet as array", "POST", "/api/faults", R"({"jet": [1], "kind": "shutdown"})", {}, 400},
      {"fraction above 1", "POST", "/api/faults", R"({"jet": 1, "kind": "partial", "fraction": 1.5})", {}, 400},
      {"negative fraction", "POST", "/api/faults", R"({"jet": 1, "kind": "partial", "fraction": -0.1})", {}, 400},
      {"fraction as text", "POST", "/api/faults", R"({"jet": 1, "kind": "partial", "fraction": "0.5"})", {}, 400},
      {"kind missing", "POST", "/api/faults", R"({"jet": 1})", {}, 400},
      {"unknown kind", "POST", "/api/faults", R"({"jet": 1, "kind": "explode"})", {}, 400},
      {"at_s as text", "POST", "/api/faults", R"({"jet": 1, "kind": "stuck", "at_s": "soon"})", {}, 400},
      {"at_s overflow", "POST", "/api/faults", R"({"jet": 1, "kind": "stuck", "at_s": 1e999})", {}, 400},
      {"unknown key", "POST", "/api/faults", R"({"jet": 1, "kind": "stuck", "sudo": true})", {}, 400},
      {"unknown action", "POST", "/api/sim", R"({"action": "rewind"})", {}, 400},
      {"negative steps", "POST", "/api/sim", R"({"action": "step", "steps": -5})", {}, 400},
      {"too many steps", "POST", "/api/sim", R"({"action": "step", "steps": 1000000000})", {}, 400},
      {"zero speed", "POST", "/api/sim", R"({"speed": 0})", {}, 400},
      {"speed as word", "POST", "/api/sim", R"({"speed": "turbo"})", {}, 400},
      {"unknown maneuver", "POST", "/api/trajectory", R"({"maneuver": "backflip", "duration_s": 1})", {}, 400},
      {"negative duration", "POST", "/api/trajectory", R"({"maneuver": "up", "duration_s": -1})", {}, 400},
      {"waypoints not a list", "POST", "/api/trajectory", R"({"waypoints": {"t_s": 1}})", {}, 400},
      {"waypoint of 2 coordinates",
       "POST",
       "/api/trajectory",
       R"({"waypoints": [{"t_s": 1, "com_m": [0, 1]}]})",
       {},
       400},
      {"100 waypoints", "POST", "/api/trajectory", many, {}, 400},
      {"scenario path traversal", "POST", "/api/session", R"({"scenario": "../../etc/passwd"})", {}, 400},
      {"scenario as number", "POST", "/api/session", R"({"scenario": 42})", {}, 400},
      {"unknown scenario", "POST", "/api/session", R"({"scenario": "moon-landing"})", {}, 404},
      {"inline scenario of nonsense", "POST", "/api/session", R"({"scenario": {"foo": 1}})", {}, 400},
      {"100 KiB body", "POST", "/api/faults", big, {}, 413},
      {"1 MiB body", "POST", "/api/sim", std::string(1 << 20, 'x'), {}, 413},
      {"text/plain body", "POST", "/api/sim", R"({"action": "pause"})", {{"Content-Type", "text/plain"}}, 415},
      {"unknown api route", "GET", "/api/nope", "", {}, 404},
      {"unknown api prefix", "GET", "/api", "", {}, 404},
      {"unknown file", "GET", "/nope.html", "", {}, 404},
      {"DELETE faults", "DELETE", "/api/faults", "", {}, 405},
      {"PUT sim", "PUT", "/api/sim", "{}", {}, 405},
      {"GET sim", "GET", "/api/sim", "", {}, 405},
      {"POST health", "POST", "/api/health", "{}", {}, 405},
      {"PATCH static", "PATCH", "/index.html", "", {}, 405},
      {"dot-dot path", "GET", "/../../etc/passwd", "", {}, 403},
      {"encoded dot-dot", "GET", "/%2e%2e/%2e%2e/etc/passwd", "", {}, 403},
      {"encoded slashes", "GET", "/..%2f..%2fetc%2fpasswd", "", {}, 403},
      {"bad escape", "GET", "/a%zz", "", {}, 400},
      {"encoded NUL", "GET", "/index.html%00.txt", "", {}, 400},
      {"ws without upgrade", "GET", "/ws", "", {}, 426},
  };
}

std::vector<RawCase> rawCorpus() {
  return {
      {"not HTTP", "GARBAGE\r\n\r\n", 400},
      {"bad version", "GET / HTTP/9.9\r\nHost: x\r\n\r\n", 400},
      {"huge header", "GET /api/health HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'a') + "\r\n\r\n", 431},
      {"bad content length", "POST /api/sim HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n", 400},
      {"declared huge body", "POST /api/sim HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n\r\n{}", 413},
      {"chunked huge body",
       "POST /api/sim HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n11000\r\n" + std::string(0x11000, 'x') +
           "\r\n0\r\n\r\n",
       413},
      {"upgrade elsewhere",
       "GET /other HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
       "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n",
       404},
      {"upgrade with a rate of 1000 Hz",
       "GET /ws?rate_hz=1000 HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
       "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n",
       400},
  };
}

void expectErrorBody(const std::string& name, const HttpResult& r) {
  const json j = r.json();
  ASSERT_TRUE(j.is_object()) << name << ": " << r.body.substr(0, 200);
  ASSERT_TRUE(j.contains("error")) << name;
  EXPECT_TRUE(j["error"]["code"].is_string()) << name;
  EXPECT_TRUE(j["error"]["message"].is_string()) << name;
  EXPECT_TRUE(j["error"]["field"].is_string()) << name;
}

}  // namespace

TEST(Hostile, EveryBadRequestGetsItsStatusAndNothingIsLost) {
  service::Service s(serviceOptions("hostile", 2.0));
  const unsigned short port = s.port();
  WsClient watcher(port, "/ws?rate_hz=20");
  ASSERT_TRUE(watcher.connected());
  ASSERT_TRUE(waitForSimTimeAdvancing(port, 0.5));
  const HttpResult fault = post(port, "/api/faults", {{"jet", "chest_l_jet_turbine"}, {"kind", "clear"}});
  ASSERT_EQ(fault.status, 201);
  ASSERT_TRUE(pollUntil([&] { return get(port, "/api/faults").json()["faults"][0]["state"] == "applied"; }, 5.0));

  const auto cases = corpus();
  const auto raw = rawCorpus();
  ASSERT_GE(cases.size() + raw.size(), 40u);
  for (const Case& c : cases) {
    const HttpResult r = http(port, c.method, c.target, c.body, c.headers);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.body.substr(0, 300) << r.error;
    expectErrorBody(c.name, r);
  }
  for (const RawCase& c : raw) {
    const std::string answer = rawExchange(port, c.bytes, 3.0);
    EXPECT_EQ(rawStatus(answer), c.status) << c.name << ": " << answer.substr(0, 300);
    const auto body = answer.find("\r\n\r\n");
    ASSERT_NE(body, std::string::npos) << c.name;
    HttpResult r;
    r.body = answer.substr(body + 4);
    expectErrorBody(c.name, r);
  }

  // a flood: 1000 requests on 4 keep-alive connections, good and bad mixed, all answered correctly
  std::atomic<int> wrong{0}, answered{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      HttpConnection c(port);
      for (int i = 0; i < 250; ++i) {
        HttpResult r;
        int expected = 200;
        switch ((i + t) % 4) {
          case 0:
            r = c.request("GET", "/api/health");
            break;
          case 1:
            r = c.request("POST", "/api/faults", R"({"jet": "nose", "kind": "shutdown"})");
            expected = 404;
            break;
          case 2:
            r = c.request("POST", "/api/sim", "{oops");
            expected = 400;
            break;
          default:
            r = c.request("GET", "/api/state");
        }
        ++answered;
        if (r.status != expected) ++wrong;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(answered, 1000);
  EXPECT_EQ(wrong, 0);

  // still healthy: answers, the simulation advances, the earlier fault and the log are intact
  const double t1 = simTime(port);
  ASSERT_GT(t1, 0.5);
  EXPECT_TRUE(waitForSimTime(port, t1 + 0.2, 5.0));
  const json h = health(port);
  EXPECT_EQ(h["status"], "ok");
  EXPECT_EQ(h["running"], true);
  EXPECT_GE(h["http_requests"].get<long>(), 1000);
  const json faults = get(port, "/api/faults").json()["faults"];
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0]["id"], fault.json()["id"]);
  const HttpResult log = get(port, "/api/runs/current/log.csv");
  ASSERT_EQ(log.status, 200);
  EXPECT_GT(std::count(log.body.begin(), log.body.end(), '\n'), 50);
  // the WebSocket client saw frames the whole time, in order
  const auto frames = watcher.ofType("telemetry");
  ASSERT_GT(frames.size(), 10u);
  for (std::size_t i = 1; i < frames.size(); ++i) ASSERT_GT(frames[i]["seq"], frames[i - 1]["seq"]);
  EXPECT_FALSE(watcher.closed());
}

TEST(Hostile, OversizedWebSocketMessagesCloseOnlyThatClient) {
  service::Service s(serviceOptions("hostile-ws", 2.0));
  WsClient bad(s.port()), good(s.port());
  ASSERT_TRUE(bad.connected() && good.connected());
  bad.send(std::string(200 * 1024, 'x'));
  EXPECT_TRUE(pollUntil([&] { return bad.closed(); }, 5.0));
  const std::size_t n = good.count();
  EXPECT_TRUE(good.waitFor([&](const auto& m) { return m.size() > n + 5; }, 5.0));
  EXPECT_FALSE(good.closed());
  EXPECT_EQ(health(s.port())["status"], "ok");
}

TEST(Security, TokenGuardsMutationsOnly) {
  service::ServiceOptions o = serviceOptions("token", kMaxSpeed);
  o.host.start_paused = true;
  o.api.token = "s3cret-token";
  service::Service s(o);
  const unsigned short port = s.port();
  const json fault = {{"jet", 1}, {"kind", "stuck"}};
  HttpResult r = post(port, "/api/faults", fault);
  EXPECT_EQ(r.status, 401);
  EXPECT_EQ(r.json()["error"]["code"], "unauthorized");
  EXPECT_EQ(r.header("WWW-Authenticate"), "Bearer");
  EXPECT_EQ(post(port, "/api/faults", fault, {{"Authorization", "Bearer wrong"}}).status, 401);
  EXPECT_EQ(post(port, "/api/faults", fault, {{"Authorization", "Basic czNjcmV0LXRva2Vu"}}).status, 401);
  EXPECT_EQ(post(port, "/api/sim", {{"action", "step"}}).status, 401);
  EXPECT_EQ(post(port, "/api/session", {{"scenario", "hover"}}).status, 401);
  EXPECT_EQ(post(port, "/api/trajectory", {{"maneuver", "up"}, {"duration_s", 1}}).status, 401);
  EXPECT_EQ(get(port, "/api/faults").json()["faults"].size(), 0u);  // nothing slipped through
  for (const char* path : {"/api/health", "/api/state", "/api/jets", "/api/faults", "/api/scenarios", "/"})
    EXPECT_EQ(get(port, path).status, 200) << path;
  EXPECT_EQ(post(port, "/api/faults", fault, {{"Authorization", "Bearer s3cret-token"}}).status, 201);

  // WebSocket: streaming is open, commands need the header or a token key
  WsClient anonymous(port), with_header(port, "/ws", {{"Authorization", "Bearer s3cret-token"}});
  ASSERT_TRUE(anonymous.connected() && with_header.connected());
  const std::string command = R"({"type": "command", "command": "sim", "action": "step", "request_id": 1)";
  anonymous.send(command + "}");
  anonymous.send(command + R"(, "token": "s3cret-token", "request_id": 2})");
  with_header.send(command + "}");
  auto reply = [](const WsClient& c, int id) {
    json found;
    c.waitFor(
        [&](const auto&) {
          for (const char* type : {"ack", "error"})
            for (const json& m : c.ofType(type))
              if (m["request_id"] == id) found = m;
          return !found.is_null();
        },
        5.0);
    return found;
  };
  const json denied = reply(anonymous, 1);
  EXPECT_EQ(denied["type"], "error");
  EXPECT_EQ(denied["status"], 401);
  EXPECT_EQ(reply(anonymous, 2)["type"], "ack");
  EXPECT_EQ(reply(with_header, 1)["type"], "ack");
}

TEST(Security, NonLoopbackNeedsAToken) {
  service::ServiceOptions o = serviceOptions("public", kMaxSpeed);
  o.server.bind = "0.0.0.0";
  EXPECT_THROW(service::Service{o}, InputError);
  o.api.token = "t0ken";
  service::Service s(o);
  EXPECT_EQ(get(s.port(), "/api/health").status, 200);
  EXPECT_EQ(post(s.port(), "/api/sim", {{"action", "pause"}}).status, 401);
  EXPECT_TRUE(service::isLoopbackAddress("127.0.0.1"));
  EXPECT_TRUE(service::isLoopbackAddress("::1"));
  EXPECT_FALSE(service::isLoopbackAddress("0.0.0.0"));
  EXPECT_FALSE(service::isLoopbackAddress("192.168.1.10"));
  EXPECT_FALSE(service::isLoopbackAddress("not-an-address"));
}
