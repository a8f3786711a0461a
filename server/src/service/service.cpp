#include "service.hpp"

#include <unistd.h>

#include <filesystem>

#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"

namespace jetsim::service {

namespace fs = std::filesystem;

std::string findProjectRoot(const std::string& start) {
  std::error_code ec;
  fs::path dir = fs::absolute(start.empty() ? fs::path(".") : fs::path(start), ec);
  if (ec) return "";
  for (; !dir.empty(); dir = dir.parent_path()) {
    if (fs::is_regular_file(dir / "scenarios" / "hover.json", ec)) return dir.string();
    if (dir == dir.root_path()) break;
  }
  return "";
}

std::string executableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

Service::Service(const ServiceOptions& options) {
  if (!isLoopbackAddress(options.server.bind) && options.api.token.empty())
    throwInputError("--bind " + options.server.bind,
                    "a non-loopback address needs a token (--token TOKEN or the JETSIM_TOKEN environment variable)");
  validateAccessSettings(options.server.access);
  for (const std::string& root : options.api.data_roots) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) throwInputError("jetsim serve: --data-root " + root, "not a directory");
  }
  const scenario::Scenario sc = scenario::loadScenario(options.scenario_path, options.overrides);
  host_ = std::make_unique<SimulationHost>(sc, options.host);
  api_ = std::make_unique<Api>(*host_, options.api);
  server_ = std::make_unique<Server>(*api_, host_->hub(), options.server);
  server_->start();
  host_->start();
}

Service::~Service() {
  stop();
}

void Service::stop() {
  if (host_) host_->stop();
  if (api_) api_->stop();  // the render worker's replies go through the network layer: stop it first
  if (server_) server_->stop();
}

}  // namespace jetsim::service
