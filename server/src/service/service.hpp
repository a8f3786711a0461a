// `jetsim serve` as a library (docs/server.md): the simulation thread (SimulationHost), the API and the
// network layer (Server), started and stopped together. The CLI (server/src/cmd_serve.cpp) and the tests
// (tests/server) build one of these.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "api.hpp"
#include "server.hpp"
#include "sim_host.hpp"

namespace jetsim::service {

struct ServiceOptions {
  std::string scenario_path;           ///< the scenario to start with
  std::vector<std::string> overrides;  ///< "path.to.key=value" applied to it (as `jetsim run --set`)
  HostSettings host;
  ApiSettings api;  ///< token, web_root, scenarios_dir
  ServerSettings server;
};

/// The project root: the nearest ancestor of `start` that holds scenarios/hover.json ("" when none).
std::string findProjectRoot(const std::string& start);
/// The directory of the running executable (/proc/self/exe), "" when unknown.
std::string executableDir();

class Service {
 public:
  /// Loads the scenario, binds the port and starts both threads. Throws InputError on bad options (also
  /// when the address is not loopback and no token is given).
  explicit Service(const ServiceOptions& options);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  unsigned short port() const { return server_->port(); }
  SimulationHost& host() { return *host_; }
  /// Stops the simulation (writing the run's log and summary), then the network. Idempotent.
  void stop();

 private:
  std::unique_ptr<SimulationHost> host_;
  std::unique_ptr<Api> api_;
  std::unique_ptr<Server> server_;
};

}  // namespace jetsim::service
