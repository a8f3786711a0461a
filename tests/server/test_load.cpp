// Acceptance: 50 concurrent WebSocket clients for 10 s keep the real-time pacing within 5 % of the pacing with
// no client, each gets its rate, and a stalled client (never reads) neither blocks the others nor survives.
#include <gtest/gtest.h>

#include <chrono>

#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

/// Sim seconds per wall second over `wall_s`, measured through /api/health.
double pacing(unsigned short port, double wall_s) {
  const double t0 = simTime(port);
  const auto w0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(wall_s));  // the measurement window itself
  const double t1 = simTime(port);
  return (t1 - t0) / std::chrono::duration<double>(Clock::now() - w0).count();
}

bool isTelemetry(const WsMessage& m) {
  return m.text.find("\"type\":\"telemetry\"") != std::string::npos;
}

}  // namespace

TEST(Load, FiftyClientsAndAStalledOne) {
  service::ServiceOptions o = serviceOptions("load", 1.0);
  o.server.ws_stall_timeout_s = 1.5;
  service::Service s(o);
  const unsigned short port = s.port();
  ASSERT_TRUE(waitForSimTimeAdvancing(port, 0.2));
  const double alone = pacing(port, 3.0);
  EXPECT_NEAR(alone, 1.0, 0.05);

  StalledWsClient stalled(port, "/ws?rate_hz=100");
  ASSERT_TRUE(stalled.upgraded());
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int i = 0; i < 50; ++i) {
    clients.push_back(std::make_unique<WsClient>(port, "/ws?rate_hz=30", Headers{}, false));
    ASSERT_TRUE(clients.back()->connected()) << i << ": " << clients.back()->error();
  }
  const auto start = Clock::now();
  const double loaded = pacing(port, 10.0);
  const auto end = Clock::now();
  EXPECT_GE(loaded, 0.95 * alone) << "pacing with 50 clients " << loaded << " vs alone " << alone;

  // every client got ~30 frames per second over the middle 8 s of the window
  const auto from = start + std::chrono::seconds(1), to = end - std::chrono::seconds(1);
  const double window = std::chrono::duration<double>(to - from).count();
  for (std::size_t i = 0; i < clients.size(); ++i) {
    const auto messages = clients[i]->messages();
    const long n = std::count_if(messages.begin(), messages.end(), [&](const WsMessage& m) {
      return isTelemetry(m) && m.received >= from && m.received < to;
    });
    EXPECT_NEAR(static_cast<double>(n) / window, 30.0, 3.0) << "client " << i;
    EXPECT_FALSE(clients[i]->closed()) << "client " << i;
  }
  // the stalled client was cut off, after its old frames were dropped
  const json h = health(port);
  EXPECT_GE(h["ws_closed_stalled"].get<long>(), 1) << h.dump();
  EXPECT_GT(h["ws_frames_dropped"].get<long>(), 0) << h.dump();
  EXPECT_EQ(h["ws_clients"], 50);
}
