// `jetsim campaign CAMPAIGN.json --out DIR [--jobs N] [--shard I/N] [--set key=value]... [--no-report]`:
// runs (or resumes) a campaign of scenario variants × seeds × sweeps in parallel and writes DIR/report/.
// `jetsim campaign --merge DIR1 DIR2 ... --out DIR`: merges shard directories and writes DIR/report/.
// `jetsim campaign --report DIR`: rewrites DIR/report/ from the runs there. See docs/campaign.md.
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jetsim/campaign/campaign.hpp"
#include "jetsim/campaign/report.hpp"
#include "jetsim/common/error.hpp"

namespace jetsim::cli {

namespace {

void printReport(const campaign::Report& report) {
  for (const auto& w : report.warnings) std::cerr << "jetsim campaign: warning: " << w << "\n";
  for (const auto& g : report.groups) {
    std::cout << "  " << g.title << ":";
    for (const auto& v : g.variants) {
      std::cout << " [" << v.title << "] " << v.survived << "/" << v.complete << " survived";
      if (v.detection_latency_s.n)
        std::cout << ", detection " << v.detection_latency_s.mean << " s (" << v.detection_latency_s.min << "-"
                  << v.detection_latency_s.max << ")";
      if (v.shutdown_s.n)
        std::cout << ", shutdown " << v.shutdown_s.mean << " s (" << v.shutdown_s.min << "-" << v.shutdown_s.max << ")";
      if (v.momentum_error_mean.n) std::cout << ", momentum error after fault " << v.momentum_error_mean.mean;
      std::cout << ";";
    }
    std::cout << "\n";
  }
  std::cout << "  wrote " << report.dir << "/{index.html, summary.md, aggregate.json, aggregate.csv}"
            << (report.figures_drawn ? " and the figures" : " (no figures)") << "\n";
}

int cmdCampaign(const std::vector<std::string>& args) {
  std::string campaign_path, out_dir, report_dir;
  std::vector<std::string> merge_dirs, overrides;
  bool merge = false, report = true;
  campaign::RunnerOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throwInputError("jetsim campaign", std::string(flag) + " needs a value");
      return args[++i];
    };
    if (a == "--out") {
      out_dir = value("--out");
    } else if (a == "--jobs" || a == "-j") {
      const std::string s = value("--jobs");
      if (s.empty() || s.size() > 4 || s.find_first_not_of("0123456789") != std::string::npos || std::stoi(s) < 1)
        throwInputError("jetsim campaign: --jobs", "expected a positive integer, got '" + s + "'");
      options.jobs = std::stoi(s);
    } else if (a == "--shard") {
      options.shard = campaign::parseShard(value("--shard"), "jetsim campaign: --shard");
    } else if (a == "--set") {
      overrides.push_back(value("--set"));
    } else if (a.rfind("--set=", 0) == 0) {
      overrides.push_back(a.substr(6));
    } else if (a == "--merge") {
      merge = true;
    } else if (a == "--report") {
      report_dir = value("--report");
    } else if (a == "--no-report") {
      report = false;
    } else if (a == "--no-mcap") {
      options.mcap = false;
    } else if (a == "--no-progress") {
      options.progress = false;
    } else if (!a.empty() && a[0] == '-') {
      throwInputError("jetsim campaign", "unknown option '" + a + "'");
    } else if (merge) {
      merge_dirs.push_back(a);
    } else if (campaign_path.empty()) {
      campaign_path = a;
    } else {
      throwInputError("jetsim campaign", "more than one campaign given ('" + campaign_path + "', '" + a + "')");
    }
  }

  if (!report_dir.empty()) {
    if (merge || !campaign_path.empty()) throwInputError("jetsim campaign", "--report DIR takes no other input");
    printReport(campaign::writeReport(report_dir));
    return 0;
  }
  if (out_dir.empty()) throwInputError("jetsim campaign", "missing --out DIR");
  if (merge) {
    if (!campaign_path.empty() && merge_dirs.empty()) merge_dirs.push_back(campaign_path);
    if (merge_dirs.empty()) throwInputError("jetsim campaign: --merge", "no shard directories given");
    if (options.shard.count != 1 || options.jobs != 0 || !overrides.empty())
      throwInputError("jetsim campaign: --merge", "takes only shard directories and --out");
    const campaign::MergeResult m = campaign::mergeShards(merge_dirs, out_dir);
    std::cout << "merged " << merge_dirs.size() << " shard directories into " << out_dir << ": " << m.complete << "/"
              << m.runs << " runs complete" << (m.missing ? ", " + std::to_string(m.missing) + " missing" : "") << "\n";
    if (report) printReport(campaign::writeReport(out_dir));
    return m.complete == m.runs ? 0 : 4;
  }
  if (campaign_path.empty()) throwInputError("jetsim campaign", "missing CAMPAIGN.json");

  const campaign::Campaign c = campaign::loadCampaign(campaign_path, overrides);
  const campaign::CampaignResult r = campaign::runCampaign(c, out_dir, options);
  std::cout << c.name
            << (options.shard.count > 1
                    ? " shard " + std::to_string(options.shard.index) + "/" + std::to_string(options.shard.count)
                    : std::string())
            << ": " << r.runs.size() << " runs (" << r.skipped << " already complete, " << r.executed
            << " run now): " << r.survived << " survived, " << r.failed << " failed, " << r.errors << " errors, in "
            << r.wall_time_s << " s\n  wrote " << out_dir << "/campaign.json and " << out_dir << "/runs/\n";
  for (std::size_t i = 0; i < r.runs.size(); ++i)
    if (r.outcomes[i].status == campaign::RunStatus::Failed || r.outcomes[i].status == campaign::RunStatus::Error)
      std::cout << "  " << campaign::toString(r.outcomes[i].status) << ": " << r.runs[i].name << ": "
                << r.outcomes[i].message << "\n";
  if (report) printReport(campaign::writeReport(out_dir));
  return r.errors > 0 ? 5 : r.failed > 0 ? 4 : 0;
}

const CommandRegistration kRegistration{
    {"campaign",
     "  campaign CAMPAIGN.json --out DIR [--jobs N] [--shard I/N] [--set key.path=value]... [--no-report]\n"
     "           [--no-mcap]\n"
     "      run scenario variants x seeds x sweeps in parallel (N worker threads, default: the cores), one\n"
     "      DIR/runs/<run>/ each as `run` writes it; resumes skipping completed runs; --shard runs the I-th\n"
     "      (0-based) of N deterministic slices; writes DIR/campaign.json and DIR/report/ (docs/campaign.md)\n"
     "      (exit code 0 all survived, 4 some did not survive, 5 some runs had errors, 1 bad input)\n"
     "  campaign --merge DIR1 DIR2 ... --out DIR\n"
     "      merge shard directories into DIR and aggregate them into DIR/report/\n"
     "  campaign --report DIR\n"
     "      rewrite DIR/report/ from the runs in DIR\n",
     cmdCampaign, 25}};

}  // namespace

}  // namespace jetsim::cli
