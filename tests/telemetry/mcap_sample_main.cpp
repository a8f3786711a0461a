// jetsim_mcap_sample: writes a known MCAP file for tests/web/mcap_read.test.mjs, which reads it with @mcap/core.
// Three JSON channels with JSON schemas, 20 s from t = 1 s: /jetsim/state at 100 Hz, /jetsim/jets at 50 Hz and
// /jetsim/events at 2 Hz (2000, 1000 and 40 messages), in 16 KiB chunks. Each payload is
// {"topic":…,"seq":…,"t_ns":"…","value":…}; t_ns is a string because JSON numbers lose nanoseconds.
//
//   jetsim_mcap_sample OUT.mcap
#include <cstdint>
#include <cstdio>
#include <exception>

#include "jetsim/telemetry/mcap.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.mcap\n", argv[0]);
    return 2;
  }
  try {
    jetsim::telemetry::McapWriter w;
    w.setChunkSize(16 * 1024);
    w.open(argv[1], "x-jetsim");
    const char* object = R"({"type":"object","properties":{"topic":{"type":"string"},"seq":{"type":"integer"}}})";
    struct Stream {
      const char* topic;
      std::uint64_t period_ns;
      std::uint16_t id;
      std::uint32_t seq;
    } streams[] = {
        {"/jetsim/state", 10'000'000, 0, 0}, {"/jetsim/jets", 20'000'000, 0, 0}, {"/jetsim/events", 500'000'000, 0, 0}};
    for (Stream& s : streams)
      s.id = w.addChannel(w.addSchema(s.topic + 1, "jsonschema", object), s.topic, "json", {{"source", "sample"}});
    const std::uint64_t t0 = 1'000'000'000, duration = 20'000'000'000;
    char buffer[256];
    for (std::uint64_t t = t0; t < t0 + duration; t += 10'000'000)
      for (Stream& s : streams) {
        if ((t - t0) % s.period_ns != 0) continue;
        const int n = std::snprintf(buffer, sizeof buffer, R"({"topic":"%s","seq":%u,"t_ns":"%llu","value":%.6f})",
                                    s.topic, s.seq, static_cast<unsigned long long>(t), 1e-9 * static_cast<double>(t));
        w.write(s.id, s.seq++, t, t, buffer, static_cast<std::size_t>(n));
      }
    w.close();
    std::printf("{\"messages\":%llu,\"chunks\":%u}\n", static_cast<unsigned long long>(w.messageCount()),
                w.chunkCount());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jetsim_mcap_sample: %s\n", e.what());
    return 1;
  }
  return 0;
}
