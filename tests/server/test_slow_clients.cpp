// Slow and idle clients (docs/server.md "Security"): a slowloris of 200 sockets sending partial headers does not
// stop /api/health from answering or the simulation from running, and its sockets are closed once their
// header time is up; one connection over the limit gets 503 and is closed.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using Clock = std::chrono::steady_clock;

namespace {

void sendText(int fd, const std::string& text) {
  (void)::send(fd, text.data(), text.size(), MSG_NOSIGNAL);
}

/// True when the server closed `fd` (end of stream or reset) within `timeout_s`; what it sent goes to `got`.
bool closedByServer(int fd, double timeout_s, std::string* got = nullptr) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  char buf[4096];
  while (Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return true;
    if (got) got->append(buf, static_cast<std::size_t>(n));
  }
  return false;
}

}  // namespace

TEST(SlowClients, SlowlorisDoesNotStopTheService) {
  service::ServiceOptions o = serviceOptions("slowloris", 1.0);
  o.server.header_timeout_s = 3.0;
  service::Service s(o);
  const unsigned short port = s.port();
  std::vector<int> sockets;
  for (int i = 0; i < 200; ++i) {
    const int fd = connectLoopback(port);
    ASSERT_GE(fd, 0) << "connection " << i;
    sendText(fd, "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n");
    sockets.push_back(fd);
  }
  const double t0 = simTime(port);
  // while they trickle one header line a second, health answers within a second every time
  double worst_s = 0.0;
  for (int round = 0; round < 2; ++round) {
    for (int fd : sockets) sendText(fd, "X-Slow: 1\r\n");
    for (int k = 0; k < 4; ++k) {
      const auto start = Clock::now();
      const HttpResult h = get(port, "/api/health");
      worst_s = std::max(worst_s, std::chrono::duration<double>(Clock::now() - start).count());
      EXPECT_EQ(h.status, 200) << h.error;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  }
  EXPECT_LT(worst_s, 1.0);
  EXPECT_GT(simTime(port), t0);  // the simulation ran on
  // 3 s after its headers began each one is closed (the trickle does not extend it)
  std::size_t closed = 0;
  for (int fd : sockets) closed += closedByServer(fd, 4.0) ? 1 : 0;
  EXPECT_EQ(closed, sockets.size());
  for (int fd : sockets) ::close(fd);
  EXPECT_EQ(get(port, "/api/health").status, 200);
}

TEST(SlowClients, OneOverTheLimitGets503) {
  service::ServiceOptions o = serviceOptions("limit", kMaxSpeed);
  o.server.max_connections = 8;
  service::Service s(o);
  const unsigned short port = s.port();
  std::vector<int> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(connectLoopback(port));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // accepted before the next one
  const int extra = connectLoopback(port);
  ASSERT_GE(extra, 0);
  sendText(extra, "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  std::string answer;
  EXPECT_TRUE(closedByServer(extra, 5.0, &answer));
  EXPECT_EQ(rawStatus(answer), 503) << answer;
  EXPECT_NE(answer.find("too_many_connections"), std::string::npos) << answer;
  ::close(extra);
  for (int fd : idle) ::close(fd);
  EXPECT_TRUE(pollUntil([&] { return get(port, "/api/health").status == 200; }, 5.0));
}
