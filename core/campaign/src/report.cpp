// The campaign report: the runs read into statistics and curves, DIR/report/ written (docs/campaign.md "The report").
#include "jetsim/campaign/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "report_detail.hpp"
#include "state.hpp"

namespace jetsim::campaign {

using detail::fmt;
using detail::kGrid;
using detail::kNaN;
using detail::RunCurves;

void Stat::add(double v) {
  if (!std::isfinite(v)) return;
  if (n == 0) min = max = v;
  min = std::min(min, v);
  max = std::max(max, v);
  sum += v;
  ++n;
}

void Stat::finish() {
  mean = n > 0 ? sum / n : 0.0;
}

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  return out;
}

/// Reads log.csv and resamples (linear interpolation) onto t = i·10 ms, i < n_grid.
RunCurves readCurves(const std::string& path, int n_jets, int faulty, std::size_t n_grid) {
  std::ifstream in(path);
  if (!in) throwInputError(path, "cannot open");
  std::string line;
  if (!std::getline(in, line)) throwInputError(path, "empty");
  const std::vector<std::string> header = splitCsv(line);
  auto column = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throwInputError(path, "no column '" + name + "'");
    return static_cast<int>(it - header.begin());
  };
  const int c_t = column("t_s"), c_l = column("linear_momentum_error"), c_k = column("angular_momentum_error"),
            c_j = column("joint_error_rad");
  std::vector<int> c_thrust;
  for (int k = 1; k <= n_jets; ++k) c_thrust.push_back(column("thrust_N_" + std::to_string(k)));
  const int f = std::max(0, faulty) + 1;
  const int c_rm = column("rpm_meas_" + std::to_string(f)), c_rr = column("rpm_ref_" + std::to_string(f)),
            c_st = column("status_" + std::to_string(f));
  // rows: t, thrust..., momentum, joint, rpm_meas, rpm_ref, status
  std::vector<double> t;
  std::vector<std::vector<double>> cols(static_cast<std::size_t>(n_jets) + 5);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    if (cells.size() < header.size()) break;  // a truncated last line
    auto num = [&](int c) { return std::strtod(cells[static_cast<std::size_t>(c)].c_str(), nullptr); };
    t.push_back(num(c_t));
    for (int k = 0; k < n_jets; ++k)
      cols[static_cast<std::size_t>(k)].push_back(num(c_thrust[static_cast<std::size_t>(k)]));
    const std::size_t b = static_cast<std::size_t>(n_jets);
    cols[b].push_back(std::hypot(num(c_l), num(c_k)));
    cols[b + 1].push_back(num(c_j));
    cols[b + 2].push_back(num(c_rm));
    cols[b + 3].push_back(num(c_rr));
    cols[b + 4].push_back(num(c_st));
  }
  std::vector<std::vector<double>> grid(cols.size(), std::vector<double>(n_grid, kNaN));
  std::size_t j = 0;
  for (std::size_t i = 0; i < n_grid && !t.empty(); ++i) {
    const double ti = static_cast<double>(i) * kGrid;
    if (ti < t.front() - 1e-9 || ti > t.back() + 1e-9) continue;
    while (j + 1 < t.size() && t[j + 1] <= ti + 1e-9) ++j;
    const double w =
        (j + 1 < t.size() && t[j + 1] > t[j]) ? std::clamp((ti - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0) : 0.0;
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const double a = cols[c][j], bval = j + 1 < t.size() ? cols[c][j + 1] : a;
      grid[c][i] = (c == cols.size() - 1) ? a : a + w * (bval - a);  // status: the sample at or before t
    }
  }
  RunCurves r;
  for (int k = 0; k < n_jets; ++k) r.thrust.push_back(std::move(grid[static_cast<std::size_t>(k)]));
  const std::size_t b = static_cast<std::size_t>(n_jets);
  r.momentum = std::move(grid[b]);
  r.joint = std::move(grid[b + 1]);
  r.rpm_meas = std::move(grid[b + 2]);
  r.rpm_ref = std::move(grid[b + 3]);
  r.status = std::move(grid[b + 4]);
  return r;
}

double windowMean(const std::vector<double>& v, double from, double to) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double t = static_cast<double>(i) * kGrid;
    if (t >= from - 1e-9 && t < to - 1e-9 && std::isfinite(v[i])) {
      sum += v[i];
      ++n;
    }
  }
  return n > 0 ? sum / n : kNaN;
}

std::vector<std::string> jetNames(const std::string& jets_file, int n_fallback) {
  std::vector<std::string> names;
  try {
    std::ifstream in(jets_file);
    const json j = json::parse(in);
    for (const json& jet : j.at("jets")) names.push_back(jet.at("name").get<std::string>());
  } catch (const std::exception&) {
    names.clear();
  }
  if (names.empty())
    for (int k = 0; k < n_fallback; ++k) names.push_back("jet " + std::to_string(k));
  return names;
}

}  // namespace

namespace detail {

std::string fmt(double v, int digits) {
  if (!std::isfinite(v)) return "NaN";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace detail

Report writeReport(const std::string& dir, const ReportOptions& options) {
  const detail::State state = detail::readState(dir);
  const Campaign& campaign = state.campaign;
  Report report;
  report.dir = (fs::path(dir) / "report").string();
  std::error_code ec;
  fs::create_directories(fs::path(report.dir) / "data", ec);
  if (ec) throwInputError(report.dir, "cannot create: " + ec.message());

  // Groups in expansion order; runs of each group per variant (in the case's variant order).
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::size_t>> by_group;
  for (std::size_t i = 0; i < state.runs.size(); ++i) {
    if (!by_group.count(state.runs[i].group)) order.push_back(state.runs[i].group);
    by_group[state.runs[i].group].push_back(i);
  }
  std::ostringstream gp;  // one script for every figure
  gp << "# gnuplot script written by `jetsim campaign` (drawn from data/*.dat); rerun with: gnuplot figures.gp\n";

  for (const std::string& group : order) {
    const std::vector<std::size_t>& idx = by_group[group];
    const Run& first = state.runs[idx.front()];
    const Case* kase = nullptr;
    for (const Case& k : campaign.cases)
      if (k.name == first.case_name) kase = &k;
    if (!kase) continue;
    GroupStats g;
    g.group = group;
    g.case_name = kase->name;
    g.title = kase->title;
    g.sweep_labels = first.sweep_labels;
    if (!g.sweep_labels.empty()) {
      std::string s;
      for (const auto& l : g.sweep_labels) s += (s.empty() ? "" : ", ") + l;
      g.title += " (" + s + ")";
    }
    // Scenario facts of the group: fault time and jet, jets, duration.
    double duration = 0.0;
    std::vector<std::string> jets;
    try {
      const scenario::Scenario sc = scenario::loadScenario(first.scenario, first.overrides);
      duration = sc.duration_s;
      if (!sc.faults.empty()) {
        g.fault_t_s = sc.faults[0].t;
        g.faulty_jet = sc.faults[0].jet;
      }
      jets = jetNames(sc.robot.jets, 4);
      for (std::size_t i : idx) {  // the longest timeline of the group
        const Run& r = state.runs[i];
        if (r.scenario != first.scenario)
          duration = std::max(duration, scenario::loadScenario(r.scenario, r.overrides).duration_s);
      }
    } catch (const std::exception& e) {
      report.warnings.push_back(group + ": cannot load the scenario: " + e.what());
      continue;
    }
    const int n_jets = static_cast<int>(jets.size());
    const std::size_t n_grid = static_cast<std::size_t>(std::floor(duration / kGrid + 1e-6)) + 1;
    const double t_fault = g.fault_t_s.value_or(0.0);
    const double w_end = t_fault + campaign.report.post_fault_window_s;

    std::vector<std::vector<RunCurves>> curves(kase->variants.size());
    std::vector<std::uint64_t> rep_seed(kase->variants.size(), 0);
    for (std::size_t v = 0; v < kase->variants.size(); ++v) {
      VariantStats vs;
      vs.variant = kase->variants[v].name;
      vs.title = kase->variants[v].title;
      for (std::size_t i : idx) {
        const Run& r = state.runs[i];
        if (r.variant != vs.variant) continue;
        ++vs.runs;
        const fs::path rdir = fs::path(dir) / "runs" / r.name;
        if (fs::exists(rdir / "error.txt") && !fs::exists(rdir / "summary.json")) {
          std::ifstream in(rdir / "error.txt");
          std::string msg;
          std::getline(in, msg);
          ++vs.errors;
          vs.failures.push_back(r.name + ": error: " + msg);
          continue;
        }
        if (!fs::exists(rdir / "summary.json")) continue;  // not run (yet)
        try {
          std::ifstream in(rdir / "summary.json");
          const json s = json::parse(in);
          ++vs.complete;
          const bool survived = s.at("survived").get<bool>();
          vs.survived += survived;
          if (!survived)
            vs.failures.push_back(
                r.name + ": " + (s["failure_reason"].is_string() ? s["failure_reason"].get<std::string>() : "failed"));
          vs.false_alarms += s.value("false_alarms", 0L);
          vs.qp_failures += s.at("qp").value("failures", 0L);
          vs.qp_solves += s.at("qp").value("solves", 0L);
          vs.realtime_factor.add(s.value("realtime_factor", kNaN));
          vs.momentum_error_max.add(s.at("momentum_error").value("max_after_fault", kNaN));
          vs.joint_error_max.add(s.at("joint_error").value("max_after_fault", kNaN));
          if (!s["detection"].empty()) {
            const json& d = s["detection"][0];
            if (d["latency_s"].is_number()) {
              const double lat = d["latency_s"].get<double>();
              vs.detection_latency_s.add(lat);
              ++vs.detected;
              vs.detection_within +=
                  std::abs(lat - campaign.report.paper_detection_s) <= campaign.report.detection_tolerance_s + 1e-9;
            }
            if (d["off_latency_s"].is_number()) {
              const double off = d["off_latency_s"].get<double>();
              vs.shutdown_s.add(off);
              vs.shutdown_within +=
                  std::abs(off - campaign.report.paper_shutdown_s) <= campaign.report.shutdown_tolerance_s + 1e-9;
            }
          }
          RunCurves c = readCurves((rdir / "log.csv").string(), n_jets, g.faulty_jet, n_grid);
          if (g.fault_t_s) {
            vs.momentum_error_mean.add(windowMean(c.momentum, t_fault, w_end));
            vs.joint_error_mean.add(windowMean(c.joint, t_fault, w_end));
          }
          if (curves[v].empty()) rep_seed[v] = r.seed;  // runs are in seed order: the first is the lowest
          curves[v].push_back(std::move(c));
        } catch (const std::exception& e) {
          report.warnings.push_back(r.name + ": " + e.what());
        }
      }
      for (Stat* s : {&vs.detection_latency_s, &vs.shutdown_s, &vs.momentum_error_mean, &vs.momentum_error_max,
                      &vs.joint_error_mean, &vs.joint_error_max, &vs.realtime_factor})
        s->finish();
      g.variants.push_back(std::move(vs));
    }

    // Resampled bands, written as data/<group>.dat, and the figures drawn from them.
    const std::string data_name = detail::writeGroupData(report.dir, group, *kase, curves, n_jets, n_grid);
    if (campaign.report.group_figures)
      detail::writeGroupFigures(gp, g, *kase, data_name, jets, rep_seed, duration, t_fault);
    report.groups.push_back(std::move(g));
  }

  report.envelope = detail::envelopeCurves(campaign, report.groups);
  detail::writeEnvelopeFigures(gp, campaign, report);
  detail::detectionStats(dir, campaign, state.runs, report);
  detail::landingStats(dir, state.runs, report);
  detail::engineStats(dir, state.runs, report);
  detail::writeRocFiles(gp, campaign, report);
  report.throughput = detail::readThroughput(dir, report.warnings);

  // gnuplot.
  const std::string script = (fs::path(report.dir) / "figures.gp").string();
  writeFileAtomically(script, gp.str());
  if (options.figures && !report.groups.empty() &&
      (campaign.report.group_figures || !report.envelope_figures.empty() || !report.roc_figures.empty())) {
    std::string program = options.gnuplot;
    if (program.empty()) program = std::getenv("JETSIM_GNUPLOT") ? std::getenv("JETSIM_GNUPLOT") : "gnuplot";
    const std::string log = (fs::path(report.dir) / "gnuplot.log").string();
    fs::remove(log, ec);
    std::string error;
    report.figures_drawn = detail::runGnuplot(program, fs::absolute(report.dir).string(), "figures.gp", log, error);
    if (!report.figures_drawn) report.warnings.push_back("figures not drawn: " + error);
  }

  detail::writeAggregate(campaign, report);
  detail::writeSummary(campaign, report);
  return report;
}

}  // namespace jetsim::campaign
