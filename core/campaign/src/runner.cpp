// The campaign runner: worker threads, one Session per run, atomic completion markers, resume, progress,
// DIR/campaign.json; and the merge of shard directories.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/mcap_recorder.hpp"
#include "jetsim/session/session.hpp"
#include "jetsim/telemetry/csv_log.hpp"
#include "jetsim/telemetry/summary.hpp"
#include "state.hpp"

namespace jetsim::campaign {

namespace fs = std::filesystem;
using nlohmann::json;

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throwInputError(tmp, "cannot open for writing");
    out << text;
    out.flush();
    if (!out) throwInputError(tmp, "write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throwInputError(path, "cannot rename the temporary file into place");
  }
}

namespace detail {

json definitionJson(const Campaign& c) {
  json cases = json::array();
  for (const Case& k : c.cases) {
    json variants = json::array();
    for (const Variant& v : k.variants)
      variants.push_back({{"name", v.name}, {"title", v.title}, {"scenario", v.scenario}, {"set", v.set}});
    cases.push_back({{"name", k.name}, {"title", k.title}, {"variants", variants}});
  }
  json sweeps = json::array();
  for (const Sweep& s : c.sweeps) {
    json points = json::array();
    for (const SweepPoint& p : s.points) {
      json point = {{"label", p.label}, {"set", p.set}};
      if (!p.axis.empty()) point["axis"] = p.axis;
      if (p.value) point["value"] = *p.value;
      if (p.nominal) point["nominal"] = true;
      points.push_back(std::move(point));
    }
    sweeps.push_back({{"name", s.name}, {"points", points}});
  }
  const ReportSettings& r = c.report;
  json axes = json::array();
  for (const EnvelopeAxis& a : r.envelope.axes)
    axes.push_back({{"name", a.name},
                    {"title", a.title},
                    {"unit", a.unit},
                    {"categorical", a.categorical},
                    {"nominal", a.nominal}});
  json definition = {{"name", c.name},
                     {"cases", cases},
                     {"seeds", c.seeds},
                     {"set", c.set},
                     {"sweeps", sweeps},
                     {"report",
                      {{"post_fault_window_s", r.post_fault_window_s},
                       {"paper_detection_s", r.paper_detection_s},
                       {"paper_shutdown_s", r.paper_shutdown_s},
                       {"paper_survival_rate", r.paper_survival_rate},
                       {"detection_tolerance_s", r.detection_tolerance_s},
                       {"shutdown_tolerance_s", r.shutdown_tolerance_s}}}};
  if (!r.group_figures) definition["report"]["group_figures"] = false;
  if (!axes.empty()) definition["report"]["envelope"] = {{"promise", r.envelope.promise}, {"axes", axes}};
  if (!r.roc.sweep.empty())
    definition["report"]["roc"] = {
        {"sweep", r.roc.sweep}, {"healthy_cases", r.roc.healthy_cases}, {"detect_within_s", r.roc.detect_within_s}};
  return definition;
}

Campaign definitionFromJson(const json& j, const std::string& source) {
  Campaign c;
  c.source = source;
  c.name = j.at("name").get<std::string>();
  for (const json& k : j.at("cases")) {
    Case kc{k.at("name").get<std::string>(), k.at("title").get<std::string>(), {}};
    for (const json& v : k.at("variants"))
      kc.variants.push_back({v.at("name").get<std::string>(), v.at("title").get<std::string>(),
                             v.at("scenario").get<std::string>(), v.at("set").get<std::vector<std::string>>()});
    c.cases.push_back(std::move(kc));
  }
  c.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
  c.set = j.at("set").get<std::vector<std::string>>();
  for (const json& s : j.at("sweeps")) {
    Sweep sw{s.at("name").get<std::string>(), {}};
    for (const json& p : s.at("points"))
      sw.points.push_back({p.at("label").get<std::string>(), p.at("set").get<std::vector<std::string>>(),
                           p.value("axis", std::string()),
                           p.contains("value") ? std::optional<double>(p.at("value").get<double>()) : std::nullopt,
                           p.value("nominal", false)});
    c.sweeps.push_back(std::move(sw));
  }
  const json& r = j.at("report");
  c.report.post_fault_window_s = r.at("post_fault_window_s").get<double>();
  c.report.paper_detection_s = r.at("paper_detection_s").get<double>();
  c.report.paper_shutdown_s = r.at("paper_shutdown_s").get<double>();
  c.report.paper_survival_rate = r.at("paper_survival_rate").get<double>();
  c.report.detection_tolerance_s = r.at("detection_tolerance_s").get<double>();
  c.report.shutdown_tolerance_s = r.at("shutdown_tolerance_s").get<double>();
  c.report.group_figures = r.value("group_figures", true);
  if (r.contains("envelope")) {
    c.report.envelope.promise = r["envelope"].at("promise").get<double>();
    for (const json& a : r["envelope"].at("axes"))
      c.report.envelope.axes.push_back({a.at("name").get<std::string>(), a.at("title").get<std::string>(),
                                        a.at("unit").get<std::string>(), a.at("categorical").get<bool>(),
                                        a.at("nominal").get<double>()});
  }
  if (r.contains("roc")) {
    c.report.roc.sweep = r["roc"].at("sweep").get<std::string>();
    c.report.roc.healthy_cases = r["roc"].at("healthy_cases").get<std::vector<std::string>>();
    c.report.roc.detect_within_s = r["roc"].at("detect_within_s").get<double>();
  }
  return c;
}

json runJson(const Run& run, const RunOutcome& outcome) {
  json j = {{"index", run.index},
            {"name", run.name},
            {"group", run.group},
            {"case", run.case_name},
            {"variant", run.variant},
            {"sweep", run.sweep_labels},
            {"seed", run.seed},
            {"scenario", run.scenario},
            {"overrides", run.overrides},
            {"status", toString(outcome.status)},
            {"wall_time_s", outcome.wall_time_s}};
  if (!outcome.message.empty()) j["message"] = outcome.message;
  return j;
}

Run runFromJson(const json& j) {
  Run r;
  r.index = j.at("index").get<int>();
  r.name = j.at("name").get<std::string>();
  r.group = j.at("group").get<std::string>();
  r.case_name = j.at("case").get<std::string>();
  r.variant = j.at("variant").get<std::string>();
  r.sweep_labels = j.at("sweep").get<std::vector<std::string>>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.scenario = j.at("scenario").get<std::string>();
  r.overrides = j.at("overrides").get<std::vector<std::string>>();
  return r;
}

RunOutcome outcomeFromJson(const json& j) {
  RunOutcome o;
  const std::string s = j.at("status").get<std::string>();
  o.status = s == "survived" ? RunStatus::Survived
             : s == "failed" ? RunStatus::Failed
             : s == "error"  ? RunStatus::Error
                             : RunStatus::Pending;
  o.wall_time_s = j.value("wall_time_s", 0.0);
  o.message = j.value("message", std::string());
  return o;
}

std::string stateText(const Campaign& campaign, Shard shard, int total_runs, const std::vector<Run>& runs,
                      const std::vector<RunOutcome>& outcomes) {
  json list = json::array();
  int counts[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    list.push_back(runJson(runs[i], outcomes[i]));
    ++counts[static_cast<int>(outcomes[i].status)];
  }
  json j = {{"format", kStateFormat},
            {"campaign", definitionJson(campaign)},
            {"shard", {{"index", shard.index}, {"count", shard.count}}},
            {"total_runs", total_runs},
            {"counts", {{"pending", counts[0]}, {"survived", counts[1]}, {"failed", counts[2]}, {"error", counts[3]}}},
            {"runs", list}};
  return j.dump(2) + "\n";
}

State readState(const std::string& dir) {
  const std::string path = (fs::path(dir) / "campaign.json").string();
  std::ifstream in(path);
  if (!in) throwInputError(path, "cannot open (not a campaign directory?)");
  try {
    const json j = json::parse(in);
    if (j.value("format", std::string()) != kStateFormat)
      throwInputError(path, std::string("format: expected \"") + kStateFormat + "\"");
    State s;
    s.campaign = definitionFromJson(j.at("campaign"), path);
    s.shard = {j.at("shard").at("index").get<int>(), j.at("shard").at("count").get<int>()};
    s.total_runs = j.at("total_runs").get<int>();
    for (const json& r : j.at("runs")) {
      s.runs.push_back(runFromJson(r));
      s.outcomes.push_back(outcomeFromJson(r));
    }
    return s;
  } catch (const json::exception& e) {
    throwInputError(path, std::string("malformed: ") + e.what());
  }
}

}  // namespace detail

namespace {

bool complete(const std::string& run_dir) {
  return fs::exists(fs::path(run_dir) / "summary.json");
}

/// Status of a completed run from its summary.json.
RunOutcome outcomeFromSummary(const std::string& run_dir) {
  RunOutcome o;
  std::ifstream in(fs::path(run_dir) / "summary.json");
  try {
    const json j = json::parse(in);
    o.status = j.at("survived").get<bool>() ? RunStatus::Survived : RunStatus::Failed;
    if (j.contains("failure_reason") && j["failure_reason"].is_string()) o.message = j["failure_reason"];
    o.wall_time_s = j.value("wall_time_s", 0.0);
  } catch (const std::exception& e) {
    o.status = RunStatus::Error;
    o.message = std::string("unreadable summary.json: ") + e.what();
  }
  return o;
}

std::string formatDuration(double s) {
  char buf[32];
  if (s < 0 || !std::isfinite(s)) return "--";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

/// One run, as `jetsim run` does it: DIR/runs/<name>/log.csv, then summary.json (atomically).
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

RunOutcome executeRun(const Run& run, const std::string& run_dir, std::atomic<double>& fraction, bool mcap) {
  RunOutcome o;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = threadCpuSeconds();
  const scenario::Scenario sc = scenario::loadScenario(run.scenario, run.overrides);
  if (sc.openEnded())  // it would never end (docs/campaign.md)
    throwInputError(run.scenario + ": duration_s", "the scenario is open-ended: a campaign's runs need a duration");
  session::Session s(sc);
  {
    telemetry::CsvLog log(run_dir + "/log.csv", s.robot(), sc.plant.world.gravity);
    std::unique_ptr<session::McapRecorder> recorder;
    if (mcap)
      recorder = std::make_unique<session::McapRecorder>(run_dir + "/run.mcap", s.robot(),
                                                         telemetry::ChannelRun{0, sc.name}, sc.faults);
    const long total = std::max(1L, s.totalSteps());
    s.run([&](const telemetry::TelemetryFrame& frame) {
      log.write(frame);
      if (recorder) recorder->write(frame);
      if (s.steps() % 50 == 0) fraction.store(static_cast<double>(s.steps()) / static_cast<double>(total));
    });
    log.close();
    if (recorder) recorder->close();
  }
  const telemetry::Summary summary = s.summary();
  writeFileAtomically(run_dir + "/summary.json", telemetry::summaryJson(summary));
  o.status = summary.survived ? RunStatus::Survived : RunStatus::Failed;
  o.message = summary.failure_reason.value_or("");
  o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  o.cpu_time_s = threadCpuSeconds() - cpu_start;
  return o;
}

/// Appends this invocation to DIR/throughput.json (docs/campaign.md "Throughput"); a broken file is replaced.
void appendThroughput(const std::string& out_dir, int jobs, const CampaignResult& result) {
  const fs::path path = fs::path(out_dir) / "throughput.json";
  json doc = {{"format", "jetsim-campaign-throughput/1"}, {"invocations", json::array()}};
  if (fs::exists(path)) {
    try {
      std::ifstream in(path);
      json old = json::parse(in);
      if (old.value("format", std::string()) == "jetsim-campaign-throughput/1" && old["invocations"].is_array())
        doc = std::move(old);
    } catch (const std::exception&) {
    }
  }
  double run_wall = 0.0, run_cpu = 0.0;
  for (const RunOutcome& o : result.outcomes)
    if (!o.skipped && o.status != RunStatus::Pending) {
      run_wall += o.wall_time_s;
      run_cpu += o.cpu_time_s;
    }
  doc["invocations"].push_back({{"jobs", jobs},
                                {"hardware_threads", std::thread::hardware_concurrency()},
                                {"executed", result.executed},
                                {"wall_time_s", result.wall_time_s},
                                {"run_wall_time_s", run_wall},
                                {"run_cpu_time_s", run_cpu}});
  writeFileAtomically(path.string(), doc.dump(2) + "\n");
}

}  // namespace

CampaignResult runCampaign(const Campaign& campaign, const std::string& out_dir, const RunnerOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Run> all = expand(campaign);
  CampaignResult result;
  result.runs = shardRuns(all, options.shard);
  result.outcomes.assign(result.runs.size(), RunOutcome{});

  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "runs", ec);
  if (ec) throwInputError(out_dir, "cannot create the output directory: " + ec.message());
  const std::string state_path = (fs::path(out_dir) / "campaign.json").string();

  // Resume: the directory must hold this campaign and shard (or nothing yet).
  if (fs::exists(state_path)) {
    const detail::State old = detail::readState(out_dir);
    if (detail::definitionJson(old.campaign) != detail::definitionJson(campaign))
      throwInputError(out_dir, "holds a different campaign ('" + old.campaign.name +
                                   "' with other cases, seeds, sweeps or overrides); use another --out");
    if (old.shard.index != options.shard.index || old.shard.count != options.shard.count)
      throwInputError(out_dir, "holds shard " + std::to_string(old.shard.index) + "/" +
                                   std::to_string(old.shard.count) + "; use another --out for this shard");
  }

  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < result.runs.size(); ++i) {
    const std::string dir = (fs::path(out_dir) / "runs" / result.runs[i].name).string();
    if (complete(dir)) {
      result.outcomes[i] = outcomeFromSummary(dir);
      result.outcomes[i].skipped = true;
      ++result.skipped;
    } else {
      todo.push_back(i);
    }
  }

  std::mutex mutex;  // guards result.outcomes, counters and campaign.json
  auto writeState = [&] {
    writeFileAtomically(state_path, detail::stateText(campaign, options.shard, static_cast<int>(all.size()),
                                                      result.runs, result.outcomes));
  };
  writeState();

  int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, todo.size()))));
  const int limit =
      options.max_runs < 0 ? static_cast<int>(todo.size()) : std::min(options.max_runs, static_cast<int>(todo.size()));
  std::atomic<int> next{0};
  std::vector<std::unique_ptr<std::atomic<double>>> fractions;
  for (int w = 0; w < jobs; ++w) fractions.push_back(std::make_unique<std::atomic<double>>(0.0));
  int done = 0, failed = 0, errors = 0;
  for (const RunOutcome& o : result.outcomes)
    if (o.skipped) {
      failed += o.status == RunStatus::Failed;
      errors += o.status == RunStatus::Error;
    }
  const int total = static_cast<int>(result.runs.size());
  const bool tty = isatty(STDERR_FILENO) != 0;

  auto drawProgress = [&](bool final) {  // caller holds the mutex
    if (!options.progress) return;
    double partial = 0.0;
    for (const auto& f : fractions) partial += f->load();
    const int finished = result.skipped + done;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double work_done = static_cast<double>(done) + partial;
    const double remaining = static_cast<double>(limit - done) - partial;
    const double eta = work_done > 0.05 ? elapsed / work_done * std::max(0.0, remaining) : -1.0;
    constexpr int kWidth = 30;
    const double frac = total > 0 ? (static_cast<double>(finished) + partial) / total : 1.0;
    const int filled = std::min(kWidth, static_cast<int>(frac * kWidth));
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(kWidth - filled), '.');
    std::fprintf(stderr, "%s[%s] %d/%d runs, %d failed, %d errors, elapsed %s, ETA %s   %s", tty ? "\r" : "",
                 bar.c_str(), finished, total, failed, errors, formatDuration(elapsed).c_str(),
                 formatDuration(final ? 0.0 : eta).c_str(), tty ? "" : "\n");
    if (final && tty) std::fputc('\n', stderr);
    std::fflush(stderr);
  };

  auto worker = [&](int w) {
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= limit) return;
      const std::size_t i = todo[static_cast<std::size_t>(k)];
      const Run& run = result.runs[i];
      const std::string dir = (fs::path(out_dir) / "runs" / run.name).string();
      RunOutcome o;
      const auto run_start = std::chrono::steady_clock::now();
      try {
        fs::create_directories(dir);
        fs::remove(fs::path(dir) / "error.txt");
        writeFileAtomically(dir + "/run.json", detail::runJson(run, RunOutcome{}).dump(2) + "\n");
        if (options.before_run) options.before_run(run);
        o = executeRun(run, dir, *fractions[static_cast<std::size_t>(w)], options.mcap);
      } catch (const std::exception& e) {
        o.status = RunStatus::Error;
        o.message = e.what();
        o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
        std::error_code ignore;
        std::ofstream(dir + "/error.txt") << e.what() << "\n";
        fs::remove(fs::path(dir) / "summary.json", ignore);
      }
      fractions[static_cast<std::size_t>(w)]->store(0.0);
      std::lock_guard<std::mutex> lock(mutex);
      result.outcomes[i] = o;
      ++done;
      failed += o.status == RunStatus::Failed;
      errors += o.status == RunStatus::Error;
      try {
        writeState();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\njetsim campaign: warning: %s\n", e.what());
      }
      if (!tty) drawProgress(false);
    }
  };

  std::atomic<bool> stop_progress{false};
  std::thread progress_thread;
  if (options.progress && tty)
    progress_thread = std::thread([&] {
      while (!stop_progress.load()) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          drawProgress(false);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
      }
    });
  std::vector<std::thread> threads;
  for (int w = 0; w < jobs; ++w) threads.emplace_back(worker, w);
  for (auto& t : threads) t.join();
  stop_progress.store(true);
  if (progress_thread.joinable()) progress_thread.join();
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (tty) drawProgress(true);
  }

  result.executed = done;
  for (const RunOutcome& o : result.outcomes) {
    result.survived += o.status == RunStatus::Survived;
    result.failed += o.status == RunStatus::Failed;
    result.errors += o.status == RunStatus::Error;
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (result.executed > 0) {
    try {
      appendThroughput(out_dir, jobs, result);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "jetsim campaign: warning: %s\n", e.what());
    }
  }
  return result;
}

MergeResult mergeShards(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  if (shard_dirs.empty()) throwInputError("--merge", "no shard directories given");
  std::vector<detail::State> states;
  for (const std::string& d : shard_dirs) states.push_back(detail::readState(d));
  const json def = detail::definitionJson(states[0].campaign);
  for (std::size_t i = 1; i < states.size(); ++i)
    if (detail::definitionJson(states[i].campaign) != def)
      throwInputError(shard_dirs[i], "is a shard of a different campaign than " + shard_dirs[0]);
  const Campaign& campaign = states[0].campaign;
  const std::vector<Run> all = expand(campaign);
  std::vector<RunOutcome> outcomes(all.size());
  std::vector<int> source(all.size(), -1);
  for (std::size_t s = 0; s < states.size(); ++s)
    for (std::size_t i = 0; i < states[s].runs.size(); ++i) {
      const Run& r = states[s].runs[i];
      if (r.index < 0 || static_cast<std::size_t>(r.index) >= all.size() || all[r.index].name != r.name)
        throwInputError(shard_dirs[s], "run '" + r.name + "' does not belong to the expanded campaign");
      const std::string dir = (fs::path(shard_dirs[s]) / "runs" / r.name).string();
      // A complete copy wins over an incomplete one (the same shard given twice is harmless).
      if (source[r.index] >= 0 && outcomes[r.index].status != RunStatus::Pending && !complete(dir)) continue;
      if (complete(dir)) {
        outcomes[r.index] = outcomeFromSummary(dir);
      } else if (source[r.index] < 0) {
        outcomes[r.index] = states[s].outcomes[i];
        if (outcomes[r.index].status != RunStatus::Error) outcomes[r.index].status = RunStatus::Pending;
      }
      source[r.index] = static_cast<int>(s);
    }

  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "runs", ec);
  if (ec) throwInputError(out_dir, "cannot create the output directory: " + ec.message());
  MergeResult m;
  m.runs = static_cast<int>(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (source[i] < 0) {
      ++m.missing;
      continue;
    }
    const fs::path from = fs::path(shard_dirs[static_cast<std::size_t>(source[i])]) / "runs" / all[i].name;
    const fs::path to = fs::path(out_dir) / "runs" / all[i].name;
    if (fs::weakly_canonical(from, ec) != fs::weakly_canonical(to, ec)) {
      fs::remove_all(to, ec);
      fs::copy(from, to, fs::copy_options::recursive, ec);
      if (ec) throwInputError(to.string(), "cannot copy the run from " + from.string() + ": " + ec.message());
    }
    if (complete(to.string())) ++m.complete;
  }
  writeFileAtomically((fs::path(out_dir) / "campaign.json").string(),
                      detail::stateText(campaign, Shard{0, 1}, static_cast<int>(all.size()), all, outcomes));
  // every shard's invocations, so the report counts the machines' time (docs/campaign.md "Throughput")
  json throughput = {{"format", "jetsim-campaign-throughput/1"}, {"invocations", json::array()}};
  for (const std::string& d : shard_dirs) {
    try {
      std::ifstream in(fs::path(d) / "throughput.json");
      if (!in) continue;
      const json t = json::parse(in);
      for (const json& i : t.at("invocations")) throughput["invocations"].push_back(i);
    } catch (const std::exception&) {
      // an unreadable record only loses throughput figures
    }
  }
  if (!throughput["invocations"].empty())
    writeFileAtomically((fs::path(out_dir) / "throughput.json").string(), throughput.dump(2) + "\n");
  return m;
}

}  // namespace jetsim::campaign
