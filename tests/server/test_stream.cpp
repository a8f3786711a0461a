// WebSocket streaming against an in-process server: frame rates, commands with acks and errors, events, the
// acceptance scenario of a turbine loss while hovering, and a trajectory command the CoM follows.
#include <gtest/gtest.h>

#include <cmath>

#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;

namespace {

/// Telemetry frames with t_s in [t0, t1).
long framesBetween(const std::vector<json>& frames, double t0, double t1) {
  return std::count_if(frames.begin(), frames.end(), [&](const json& f) {
    const double t = f["t_s"].get<double>();
    return t >= t0 - 1e-9 && t < t1 - 1e-9;
  });
}

bool hasEvent(const WsClient& c, const std::string& kind) {
  for (const json& e : c.ofType("event"))
    if (e.value("kind", "") == kind) return true;
  return false;
}

}  // namespace

TEST(Stream, FramesAtTheRequestedRate) {
  service::Service s(serviceOptions("rate", 1.0));  // real time: the rate is per wall second = per sim second
  WsClient fast(s.port(), "/ws?rate_hz=50");
  WsClient standard(s.port(), "/ws");  // default 30 Hz
  WsClient changed(s.port(), "/ws");
  ASSERT_TRUE(fast.connected() && standard.connected() && changed.connected()) << fast.error();
  changed.send(R"({"type": "subscribe", "rate_hz": 10, "request_id": "r1"})");
  ASSERT_TRUE(changed.waitFor([](const auto& m) { return m.size() > 1; }, 5.0));

  const double t0 = simTime(s.port()) + 0.5;
  ASSERT_TRUE(waitForSimTimeAdvancing(s.port(), t0 + 5.0 + 0.2));
  const auto acks = changed.ofType("ack");
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(acks[0]["request_id"], "r1");
  EXPECT_EQ(acks[0]["rate_hz"], 10.0);
  struct Expect {
    const WsClient* client;
    double rate;
  };
  for (const Expect& e : {Expect{&fast, 50.0}, Expect{&standard, 30.0}, Expect{&changed, 10.0}}) {
    const auto frames = e.client->ofType("telemetry");
    const long n = framesBetween(frames, t0, t0 + 5.0);
    EXPECT_NEAR(static_cast<double>(n) / 5.0, e.rate, 0.1 * e.rate) << n << " frames in 5 s of sim time";
    // the schema of every frame
    ASSERT_FALSE(frames.empty());
    EXPECT_EQ(frames.back()["version"], 1);
    EXPECT_EQ(frames.back()["jets"].size(), 4u);
    // frames are in order and never repeated
    for (std::size_t i = 1; i < frames.size(); ++i) ASSERT_GT(frames[i]["seq"], frames[i - 1]["seq"]);
  }
}

TEST(Stream, CommandsGetAcksOrErrorsAndEventsReachEveryone) {
  service::ServiceOptions o = serviceOptions("ws-commands", kMaxSpeed);
  o.host.start_paused = true;
  service::Service s(o);
  WsClient a(s.port()), b(s.port());
  ASSERT_TRUE(a.connected() && b.connected());
  a.send(R"({"type": "command", "command": "faults", "request_id": 1, "jet": "r_arm_jet_turbine", "kind": "stuck"})");
  a.send(R"({"type": "command", "command": "faults", "request_id": 2, "jet": "tail_jet", "kind": "stuck"})");
  a.send(R"({"type": "command", "command": "sim", "request_id": 3, "action": "step", "steps": 5})");
  a.send("{not json");
  a.send(R"({"type": "ping", "request_id": "p"})");
  ASSERT_TRUE(a.waitFor(
      [](const auto& m) {
        int replies = 0;
        for (const auto& x : m) replies += x.json.value("type", "") == "ack" || x.json.value("type", "") == "error";
        return replies >= 5;
      },
      10.0));
  std::map<json, json> by_id;
  for (const json& m : a.ofType("ack")) by_id[m["request_id"]] = m;
  for (const json& m : a.ofType("error")) by_id[m["request_id"]] = m;
  ASSERT_TRUE(by_id.count(1) && by_id.count(2) && by_id.count(3) && by_id.count("p"));
  EXPECT_EQ(by_id[1]["type"], "ack");
  EXPECT_EQ(by_id[1]["status"], 201);
  EXPECT_TRUE(by_id[1]["event_id"].is_number_integer());
  EXPECT_EQ(by_id[2]["type"], "error");
  EXPECT_EQ(by_id[2]["status"], 404);
  EXPECT_EQ(by_id[2]["error"]["code"], "unknown_jet");
  EXPECT_EQ(by_id[2]["error"]["field"], "jet");
  EXPECT_EQ(by_id[3]["type"], "ack");
  EXPECT_NEAR(by_id[3]["result"]["sim_time_s"].get<double>(), 0.05, 1e-9);
  const auto errors = a.ofType("error");
  EXPECT_TRUE(
      std::any_of(errors.begin(), errors.end(), [](const json& e) { return e["error"]["code"] == "malformed_json"; }));

  // the fault the first client injected is announced to both clients
  for (const WsClient* c : {&a, &b})
    EXPECT_TRUE(c->waitFor(
        [&](const auto&) {
          for (const json& e : c->ofType("event"))
            if (e.value("kind", "") == "fault_injected" && e["command_id"] == by_id[1]["event_id"]) return true;
          return false;
        },
        5.0));
  // a reset is an event too
  ASSERT_EQ(post(s.port(), "/api/sim", {{"action", "reset"}}).status, 200);
  EXPECT_TRUE(b.waitFor([&](const auto&) { return hasEvent(b, "scenario_loaded"); }, 5.0));
}

// Acceptance: shutdown of the right-arm turbine through REST while hovering; within 1 s of sim time the stream
// shows the detector at status 1, then 2; the robot still flies 10 s later; GET /api/faults has the latency.
TEST(Stream, TurbineLossWhileHovering) {
  service::Service s(serviceOptions("turbine-loss", 1.0));
  WsClient ws(s.port(), "/ws?rate_hz=100");
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(waitForSimTimeAdvancing(s.port(), 1.0));  // hovering for a second

  // every wait below ends on an event or on sim time, never on a wall-clock deadline: a slow or sanitizer
  // build only waits longer (docs/testing.md, "Waiting in tests")
  const HttpResult r = post(s.port(), "/api/faults", {{"jet", "r_arm_jet_turbine"}, {"kind", "shutdown"}});
  ASSERT_EQ(r.status, 201) << r.body;
  const auto id = r.json()["id"];
  double applied = -1.0;
  ASSERT_TRUE(ws.waitWhileReceiving([&](const std::vector<WsMessage>& m) {
    for (const WsMessage& e : m)
      if (e.json.value("type", "") == "event" && e.json.value("kind", "") == "fault_injected" &&
          e.json["command_id"] == id)
        applied = e.json["applied_t_s"];
    return applied >= 0.0;
  }));
  // frames of the right-arm jet until 1 s after the fault
  ASSERT_TRUE(ws.waitWhileReceiving([&](const std::vector<WsMessage>& m) {
    for (auto it = m.rbegin(); it != m.rend(); ++it)
      if (it->json.value("type", "") == "telemetry") return it->json["t_s"].get<double>() > applied + 1.0;
    return false;
  }));
  double first1 = -1.0, first2 = -1.0;
  for (const json& f : ws.ofType("telemetry")) {
    const double t = f["t_s"];
    if (t < applied || t > applied + 1.0) continue;
    const int status = f["jets"][1]["status"];
    if (status == 1 && first1 < 0.0) first1 = t;
    if (status == 2 && first2 < 0.0) first2 = t;
    EXPECT_EQ(f["jets"][0]["status"], 0);  // the other jets stay healthy
  }
  ASSERT_GE(first1, 0.0) << "no frame showed status 1 within 1 s";
  ASSERT_GE(first2, 0.0) << "no frame showed status 2 within 1 s";
  EXPECT_LT(first1, first2);
  // the detector's events say the same
  std::vector<int> statuses;
  for (const json& e : ws.ofType("event"))
    if (e.value("kind", "") == "detector_status" && e["jet"] == 1) statuses.push_back(e["status"]);
  ASSERT_GE(statuses.size(), 2u);
  EXPECT_EQ(statuses[0], 1);
  EXPECT_EQ(statuses[1], 2);

  // 10 s later (fast forward) the robot still flies
  ASSERT_EQ(post(s.port(), "/api/sim", {{"speed", "max"}}).status, 200);
  ASSERT_TRUE(waitForSimTimeAdvancing(s.port(), applied + 10.5));
  const json h = health(s.port());
  EXPECT_EQ(h["finished"], false) << h.dump();
  const json state = get(s.port(), "/api/state").json();
  EXPECT_LT(state["errors"]["com_m"].get<double>(), 0.5);
  EXPECT_LT(std::abs(state["rpy_deg"][0].get<double>()), 45.0);
  EXPECT_LT(std::abs(state["rpy_deg"][1].get<double>()), 45.0);
  EXPECT_NEAR(state["jets"][1]["thrust_N"].get<double>(), 0.0, 1.0);  // the lost turbine delivers nothing

  const json faults = get(s.port(), "/api/faults").json();
  ASSERT_EQ(faults["faults"].size(), 1u);
  const json& f = faults["faults"][0];
  EXPECT_EQ(f["id"], id);
  EXPECT_EQ(f["state"], "applied");
  EXPECT_NEAR(f["detection"]["status1_t_s"].get<double>(), first1, 1e-9);
  EXPECT_NEAR(f["detection"]["status2_t_s"].get<double>(), first2, 1e-9);
  EXPECT_GT(f["detection"]["latency_status1_s"].get<double>(), 0.0);
  EXPECT_LT(f["detection"]["latency_status2_s"].get<double>(), 1.0);
  EXPECT_GE(f["apply_latency_ms"].get<double>(), 0.0);
  EXPECT_LT(f["apply_latency_ms"].get<double>(), 1000.0);
  EXPECT_FALSE(faults["detector"].empty());
}

// Acceptance: a trajectory command moves the CoM reference and the CoM follows.
TEST(Stream, TrajectoryMovesTheComReferenceAndTheComFollows) {
  service::ServiceOptions o = serviceOptions("trajectory", kMaxSpeed);
  o.host.start_paused = true;
  service::Service s(o);
  auto step = [&](int n) {
    const HttpResult r = post(s.port(), "/api/sim", {{"action", "step"}, {"steps", n}});
    ASSERT_EQ(r.status, 200) << r.body;
  };
  step(100);
  const json before = get(s.port(), "/api/state").json();
  const double z0 = before["com_ref_m"][2];

  ASSERT_EQ(post(s.port(), "/api/trajectory", {{"maneuver", "up"}, {"duration_s", 1.0}}).status, 202);
  step(100);  // 1 s of climbing
  const json climbing = get(s.port(), "/api/state").json();
  EXPECT_GT(climbing["com_ref_m"][2].get<double>(), z0 + 0.2) << "the reference did not move up";
  step(400);  // 4 s to settle
  const json settled = get(s.port(), "/api/state").json();
  const double z_ref = settled["com_ref_m"][2];
  EXPECT_GT(z_ref, z0 + 0.5);
  EXPECT_NEAR(settled["com_m"][2].get<double>(), z_ref, 0.1) << "the CoM did not follow";
  EXPECT_GT(settled["com_m"][2].get<double>(), before["com_m"][2].get<double>() + 0.4);

  // waypoints: 0.5 m along x in 2 s, then hold
  const double x0 = settled["com_m"][0];
  json waypoints = {
      {"waypoints", {{{"t_s", 2.0}, {"com_m", {x0 + 0.5, settled["com_ref_m"][1], z_ref}}, {"yaw_deg", 0}}}}};
  ASSERT_EQ(post(s.port(), "/api/trajectory", waypoints).status, 202);
  step(500);
  const json moved = get(s.port(), "/api/state").json();
  EXPECT_NEAR(moved["com_ref_m"][0].get<double>(), x0 + 0.5, 0.05);
  EXPECT_NEAR(moved["com_m"][0].get<double>(), x0 + 0.5, 0.1);
}
