// `jetsim serve`: the simulation service (HTTP + WebSocket, docs/server.md). Runs until SIGINT/SIGTERM,
// then finishes the current run's log.csv and summary.json and exits 0.
#include <signal.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"
#include "service/protocol.hpp"
#include "service/service.hpp"

namespace jetsim::cli {

namespace {

double parseNumber(const std::string& flag, const std::string& text) {
  double v = 0.0;
  if (!parseFiniteNumber(text, v)) throwInputError("jetsim serve: " + flag, "expected a number, got '" + text + "'");
  return v;
}

}  // namespace

int cmdServe(const std::vector<std::string>& args) {
  service::ServiceOptions o;
  std::string root = service::findProjectRoot(service::executableDir());
  if (root.empty()) root = service::findProjectRoot(".");
  std::string scenario, scenarios_dir, web_root;
  bool token_given = false;
  o.host.render = true;  // live rendering (GET /api/frame.*, /api/stream.mjpg) unless --no-render
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throwInputError("jetsim serve", std::string(flag) + " needs a value");
      return args[++i];
    };
    auto sizeMiB = [&](const char* flag) {  // a file cap: MiB in [0, 1e6], 0 unbounded; in bytes
      const double mb = parseNumber(flag, value(flag));
      if (!(mb >= 0.0) || mb > 1e6)
        throwInputError(std::string("jetsim serve: ") + flag, "expected a size in MiB in [0, 1e6] (0: unbounded)");
      return mb * 1024.0 * 1024.0;
    };
    if (a == "--scenario") {
      scenario = value("--scenario");
    } else if (a == "--bind") {
      o.server.bind = value("--bind");
    } else if (a == "--port") {
      const double p = parseNumber("--port", value("--port"));
      if (p < 0 || p > 65535 || p != std::floor(p)) throwInputError("jetsim serve: --port", "expected 0 … 65535");
      o.server.port = static_cast<unsigned short>(p);
    } else if (a == "--speed") {
      const std::string s = value("--speed");
      const nlohmann::json v = s == "max" ? nlohmann::json("max") : nlohmann::json(parseNumber("--speed", s));
      const service::Parsed<double> speed = service::parseSpeed(v, "--speed");
      if (!service::ok(speed)) throwInputError("jetsim serve: --speed", std::get<service::ApiError>(speed).message);
      o.host.speed = std::get<double>(speed);
    } else if (a == "--token") {
      o.api.token = value("--token");
      token_given = true;
    } else if (a == "--web-root") {
      web_root = value("--web-root");
    } else if (a == "--scenarios-dir") {
      scenarios_dir = value("--scenarios-dir");
    } else if (a == "--runs-dir") {
      o.host.runs_dir = value("--runs-dir");
    } else if (a == "--set") {
      o.overrides.push_back(value("--set"));
    } else if (a == "--log-cap-mb") {
      o.host.log_cap_bytes = static_cast<std::size_t>(sizeMiB("--log-cap-mb"));
    } else if (a == "--no-mcap") {
      o.host.mcap = false;
    } else if (a == "--mcap-cap-mb") {
      o.host.mcap_cap_bytes = static_cast<std::uint64_t>(sizeMiB("--mcap-cap-mb"));
    } else if (a == "--no-render") {
      o.host.render = false;
    } else if (a == "--paused") {
      o.host.start_paused = true;
    } else if (a == "--allow-origin") {
      o.server.access.allow_origins.push_back(value("--allow-origin"));
    } else if (a == "--allow-host") {
      o.server.access.allow_hosts.push_back(value("--allow-host"));
    } else if (a == "--data-root") {
      o.api.data_roots.push_back(value("--data-root"));
    } else if (a == "--max-connections") {
      const double n = parseNumber("--max-connections", value("--max-connections"));
      if (n < 1 || n > 100000 || n != std::floor(n))
        throwInputError("jetsim serve: --max-connections", "expected a whole number in 1 … 100000");
      o.server.max_connections = static_cast<int>(n);
    } else if (a == "--header-timeout-s") {
      o.server.header_timeout_s = parseNumber("--header-timeout-s", value("--header-timeout-s"));
      if (!(o.server.header_timeout_s > 0.0) || o.server.header_timeout_s > 3600.0)
        throwInputError("jetsim serve: --header-timeout-s", "expected a number of seconds in (0, 3600]");
    } else if (a == "--ws-stall-timeout") {
      o.server.ws_stall_timeout_s = parseNumber("--ws-stall-timeout", value("--ws-stall-timeout"));
      if (!(o.server.ws_stall_timeout_s > 0.0)) throwInputError("jetsim serve: --ws-stall-timeout", "must be > 0");
    } else {
      throwInputError("jetsim serve", "unknown option '" + a + "'");
    }
  }
  if (!token_given) {
    if (const char* env = std::getenv("JETSIM_TOKEN")) o.api.token = env;
  }
  if (token_given && o.api.token.empty()) throwInputError("jetsim serve: --token", "the token is empty");
  o.scenario_path = !scenario.empty() ? scenario : root + "/scenarios/hover-until-stopped.json";
  o.api.scenarios_dir = !scenarios_dir.empty() ? scenarios_dir : root + "/scenarios";
  o.api.web_root = !web_root.empty() ? web_root : (root.empty() ? "" : root + "/web");

  // SIGINT/SIGTERM are taken by sigwait below; block them before any thread starts (threads inherit it)
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  service::Service service(o);
  const std::string shown = o.server.bind == "0.0.0.0" || o.server.bind == "::" ? "127.0.0.1" : o.server.bind;
  std::cout << "jetsim serve: listening on http://" << shown << ":" << service.port() << "/  (scenario "
            << service.host().run()->scenario_name << ", speed " << service::speedJson(o.host.speed).dump()
            << (o.api.token.empty() ? "" : ", token required for changes")
            << (service.host().renderEnabled() ? "" : ", rendering off") << ")\n"
            << "  runs in " << o.host.runs_dir << "; API: http://" << shown << ":" << service.port()
            << "/api/openapi.json; stop with Ctrl-C" << std::endl;
  int received = 0;
  sigwait(&signals, &received);
  std::cout << "jetsim serve: " << (received == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping" << std::endl;
  service.stop();
  std::cout << "jetsim serve: wrote " << service.host().run()->run_dir << "/log.csv and summary.json" << std::endl;
  return 0;
}

namespace {
const CommandRegistration kRegistration{
    {"serve",
     "  serve [--scenario FILE] [--bind 127.0.0.1] [--port 8080] [--speed X|max] [--token TOKEN]\n"
     "        [--web-root DIR] [--scenarios-dir DIR] [--runs-dir DIR] [--set path.to.key=value]... [--paused]\n"
     "        [--ws-stall-timeout S] [--no-render] [--allow-origin URL]... [--allow-host NAME]...\n"
     "        [--data-root DIR]... [--max-connections N] [--header-timeout-s S] [--log-cap-mb MB]\n"
     "        [--no-mcap] [--mcap-cap-mb MB]\n"
     "      the simulation service: REST + WebSocket (docs/server.md); default scenario\n"
     "      scenarios/hover-until-stopped.json (open-ended: it hovers until stopped), loopback only, real time;\n"
     "      a non-loopback --bind needs --token or JETSIM_TOKEN; runs go to --runs-dir (default out/runs), each\n"
     "      log.csv rotated to log.1.csv at --log-cap-mb (default 256, 0: unbounded), run.mcap to run.1.mcap\n"
     "      at --mcap-cap-mb (default 512; --no-mcap: none); stops cleanly on\n"
     "      SIGINT/SIGTERM; --no-render: no live rendering\n"
     "      (GET /api/frame.png|jpg and /api/stream.mjpg answer 503; saves the GL cost); pages of other origins,\n"
     "      other Host names and files outside the scenarios directory are refused unless allowed by\n"
     "      --allow-origin, --allow-host and --data-root (docs/server.md \"Security\")\n",
     cmdServe, 40}};
}  // namespace

}  // namespace jetsim::cli
