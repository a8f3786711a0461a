// `jetsim run SCENARIO.json [--out DIR] [--seed N] [--set path.to.key=value]... [--no-mcap]`: runs a scenario
// headless, as fast as it can, and writes DIR/log.csv (one row per control step), DIR/run.mcap (the same
// steps on the viewers' channels, docs/mcap.md) and DIR/summary.json.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/mcap_recorder.hpp"
#include "jetsim/session/session.hpp"
#include "jetsim/telemetry/csv_log.hpp"
#include "jetsim/telemetry/summary.hpp"

namespace jetsim::cli {

namespace {

void progress(double fraction, double t, double duration) {
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(fraction * kWidth);
  std::fprintf(stderr, "\r[");
  for (int i = 0; i < kWidth; ++i) std::fputc(i < filled ? '#' : '.', stderr);
  std::fprintf(stderr, "] %5.1f / %.1f s", t, duration);
  std::fflush(stderr);
}

}  // namespace

int cmdRun(const std::vector<std::string>& args) {
  std::string scenario_path, out_dir = "out";
  std::vector<std::string> overrides;
  bool mcap = true;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throwInputError("jetsim run", std::string(flag) + " needs a value");
      return args[++i];
    };
    if (a == "--out") {
      out_dir = value("--out");
    } else if (a == "--seed") {
      const std::string s = value("--seed");
      if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
        throwInputError("jetsim run: --seed", "expected a non-negative integer, got '" + s + "'");
      overrides.push_back("seed=" + s);
    } else if (a == "--no-mcap") {
      mcap = false;
    } else if (a == "--set") {
      overrides.push_back(value("--set"));
    } else if (a.rfind("--set=", 0) == 0) {
      overrides.push_back(a.substr(6));
    } else if (!a.empty() && a[0] == '-') {
      throwInputError("jetsim run", "unknown option '" + a + "'");
    } else if (scenario_path.empty()) {
      scenario_path = a;
    } else {
      throwInputError("jetsim run", "more than one scenario given ('" + scenario_path + "', '" + a + "')");
    }
  }
  if (scenario_path.empty()) throwInputError("jetsim run", "missing SCENARIO.json");

  const scenario::Scenario sc = scenario::loadScenario(scenario_path, overrides);
  if (sc.openEnded())
    throwInputError(scenario_path + ": duration_s",
                    "the scenario is open-ended (flown by `jetsim serve` until stopped): give `jetsim run` a "
                    "duration with --set duration_s=SECONDS");
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throwInputError(out_dir, "cannot create the output directory: " + ec.message());

  session::Session run(sc);
  telemetry::CsvLog log(out_dir + "/log.csv", run.robot(), sc.plant.world.gravity);
  std::unique_ptr<session::McapRecorder> recorder;
  if (mcap)
    recorder = std::make_unique<session::McapRecorder>(out_dir + "/run.mcap", run.robot(),
                                                       telemetry::ChannelRun{0, sc.name}, sc.faults);
  const bool tty = isatty(STDERR_FILENO) != 0;
  const long total = run.totalSteps();
  const long every = std::max<long>(1, total / 200);
  run.run([&](const telemetry::TelemetryFrame& frame) {
    log.write(frame);
    if (recorder) recorder->write(frame);
    if (tty && (run.steps() % every == 0 || run.steps() == total))
      progress(static_cast<double>(run.steps()) / static_cast<double>(total), frame.t + 1.0 / sc.rates.control_hz,
               sc.duration_s);
  });
  if (tty) std::fputc('\n', stderr);
  log.close();
  if (recorder) recorder->close();

  const telemetry::Summary summary = run.summary();
  const std::string summary_path = out_dir + "/summary.json";
  std::ofstream out(summary_path);
  if (!out) throwInputError(summary_path, "cannot open for writing");
  out << telemetry::summaryJson(summary);
  out.close();

  std::cout << sc.name << ": " << (summary.survived ? "survived" : "FAILED") << ", " << summary.sim_duration_s
            << " s simulated in " << summary.wall_time_s << " s (x" << summary.realtime_factor << " real time)";
  if (summary.failure_reason) std::cout << ": " << *summary.failure_reason;
  std::cout << "\n  wrote " << out_dir << "/log.csv" << (recorder ? ", " + out_dir + "/run.mcap" : std::string())
            << " and " << summary_path << "\n";
  return summary.survived ? 0 : 4;
}

namespace {
const CommandRegistration kRegistration{
    {"run",
     "  run SCENARIO.json [--out DIR] [--seed N] [--set path.to.key=value]... [--no-mcap]\n"
     "      run a scenario headless as fast as possible; writes DIR/log.csv, DIR/run.mcap (unless --no-mcap;\n"
     "      docs/mcap.md) and DIR/summary.json\n"
     "      (DIR defaults to ./out; exit code 0 survived, 4 did not survive, 1 bad input)\n",
     cmdRun, 20}};
}  // namespace

}  // namespace jetsim::cli
