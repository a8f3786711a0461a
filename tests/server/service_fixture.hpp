// Starting an in-process service for a test: the default robot hovering (scenarios/hover.json, 600 s so no
// test reaches its end), any free loopback port, runs under the build tree, as fast as possible unless a
// test asks for real time.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "client.hpp"
#include "service/service.hpp"
#include "test_support.hpp"

namespace jetsim::test {

inline service::ServiceOptions serviceOptions(const std::string& name, double speed) {
  service::ServiceOptions o;
  o.scenario_path = sourcePath("scenarios/hover.json");
  o.overrides = test::withFirstWaveSurvival({"duration_s=600"});
  o.host.speed = speed;
  // one directory per process: ctest runs the tests of this binary in parallel processes
  o.host.runs_dir = binaryPath("test-server-runs/" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(o.host.runs_dir);
  o.api.scenarios_dir = sourcePath("scenarios");
  o.api.web_root = "";
  o.server.port = 0;
  return o;
}

constexpr double kMaxSpeed = std::numeric_limits<double>::infinity();

inline nlohmann::json health(unsigned short port) {
  return get(port, "/api/health").json();
}

inline double simTime(unsigned short port) {
  const nlohmann::json h = health(port);
  return h.is_object() && h["sim_time_s"].is_number() ? h["sim_time_s"].get<double>() : -1.0;
}

/// Waits until the simulation time reaches t (false on timeout).
inline bool waitForSimTime(unsigned short port, double t, double timeout_s) {
  return pollUntil([&] { return simTime(port) >= t; }, timeout_s);
}

/// Waits until the simulation time reaches t, however slowly it advances; false only if it stops advancing
/// for `stall_s` of wall time.
inline bool waitForSimTimeAdvancing(unsigned short port, double t, double stall_s = 30.0) {
  double now = -1.0;
  return pollWhileAdvancing(
      [&] {
        now = simTime(port);
        return now >= t;
      },
      [&] { return now; }, stall_s);
}

}  // namespace jetsim::test
