// jetsim_server_bench: numbers for the service (docs/server.md "Performance"), measured against the real
// `jetsim serve` program over loopback:
//   - fault-injection latency: HTTP request sent → the tick that applies the fault starts (from the
//     fault_injected event's applied_unix_us), at real time and at --speed max;
//   - WebSocket frame latency: the simulation thread publishes a frame (wall_unix_us) → a client has read it,
//     p50/p99 with 1 and with 50 clients at 100 Hz;
//   - resident memory of the server idle and with 50 clients.
// Usage: build/jetsim_server_bench [--faults N] [--seconds S]
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "client.hpp"
#include "process.hpp"
#include "test_support.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;

namespace {

std::int64_t nowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5)];
}

/// Request → applied latencies [ms] of n faults ("clear" on jet 0: no effect on the flight).
std::vector<double> faultLatencies(unsigned short port, int n) {
  WsClient events(port, "/ws?rate_hz=1");
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const std::int64_t sent = nowUs();
    const HttpResult r = post(port, "/api/faults", {{"jet", 0}, {"kind", "clear"}});
    if (r.status != 201) continue;
    const json id = r.json()["id"];
    std::int64_t applied = 0;
    events.waitFor(
        [&](const auto& messages) {
          for (auto it = messages.rbegin(); it != messages.rend(); ++it)
            if (it->json.value("kind", "") == "fault_injected" && it->json["command_id"] == id) {
              applied = it->json["applied_unix_us"];
              return true;
            }
          return false;
        },
        5.0);
    if (applied > 0) out.push_back(static_cast<double>(applied - sent) / 1000.0);
  }
  return out;
}

/// Frame latencies [ms] of every telemetry message `clients` clients at 100 Hz receive in `seconds`.
std::vector<double> frameLatencies(unsigned short port, int clients, double seconds, int pid, long* rss_kib) {
  std::vector<std::unique_ptr<WsClient>> ws;
  for (int i = 0; i < clients; ++i) ws.push_back(std::make_unique<WsClient>(port, "/ws?rate_hz=100", Headers{}, false));
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  if (rss_kib) *rss_kib = residentKiB(pid);
  std::vector<double> out;
  const std::string key = "\"wall_unix_us\":";
  for (const auto& c : ws)
    for (const WsMessage& m : c->messages()) {
      if (m.text.find("\"type\":\"telemetry\"") == std::string::npos) continue;
      const auto at = m.text.find(key);
      if (at == std::string::npos) continue;
      const long long published = std::atoll(m.text.c_str() + at + key.size());
      out.push_back(static_cast<double>(m.received_unix_us - published) / 1000.0);
    }
  return out;
}

void report(const char* what, const std::vector<double>& v) {
  std::printf("%-52s n=%-6zu p50 %8.3f ms   p99 %8.3f ms   max %8.3f ms\n", what, v.size(), percentile(v, 0.5),
              percentile(v, 0.99), v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
}

}  // namespace

int main(int argc, char** argv) {
  int faults = 100;
  double seconds = 5.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--faults") faults = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--seconds") seconds = std::atof(argv[i + 1]);
  }
  const std::string runs = binaryPath("server-bench-runs");
  std::filesystem::remove_all(runs);
  ChildProcess server(binaryPath("jetsim"),
                      {"serve", "--port", "0", "--speed", "1", "--runs-dir", runs, "--set", "duration_s=3600"});
  if (!server.waitForOutput("stop with Ctrl-C", 30.0)) {
    std::fprintf(stderr, "the server did not start:\n%s\n", server.output().c_str());
    return 1;
  }
  const unsigned short port = listeningPort(server.output());
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const long rss_idle = residentKiB(server.pid());

  report("fault injection, request -> applied (speed 1)", faultLatencies(port, faults));
  post(port, "/api/sim", {{"speed", "max"}});
  report("fault injection, request -> applied (speed max)", faultLatencies(port, faults));
  post(port, "/api/sim", {{"speed", 1}});
  long rss_1 = 0, rss_50 = 0;
  report("WebSocket frame latency, 1 client at 100 Hz", frameLatencies(port, 1, seconds, server.pid(), &rss_1));
  report("WebSocket frame latency, 50 clients at 100 Hz", frameLatencies(port, 50, seconds, server.pid(), &rss_50));
  const json h = get(port, "/api/health").json();
  std::printf("server RSS: idle %.1f MiB, 1 client %.1f MiB, 50 clients %.1f MiB\n", rss_idle / 1024.0, rss_1 / 1024.0,
              rss_50 / 1024.0);
  std::printf("frames sent %ld, dropped %ld\n", h.value("ws_frames_sent", 0L), h.value("ws_frames_dropped", 0L));
  server.signal(SIGTERM);
  return server.wait(30.0) == 0 ? 0 : 1;
}
