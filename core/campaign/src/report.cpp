// Aggregation of a campaign directory: statistics, resampled curves, gnuplot figures, summary.md, index.html.
#include "jetsim/campaign/report.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "state.hpp"

extern char** environ;

namespace jetsim::campaign {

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
constexpr double kGrid = 0.01;  // common resampling grid [s]
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The columns of one run's log.csv that the report needs, on the 10 ms grid (NaN after the run ended).
struct RunCurves {
  std::vector<std::vector<double>> thrust;        // per jet
  std::vector<double> momentum, joint;            // ‖(l̃, k̃)‖, ‖s − s_d‖
  std::vector<double> rpm_meas, rpm_ref, status;  // of the faulty jet
};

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

/// Mean and max over runs at each grid time (NaN where no run has a value).
struct Band {
  std::vector<double> mean, max;
};
Band band(const std::vector<const std::vector<double>*>& curves, std::size_t n) {
  Band b{std::vector<double>(n, kNaN), std::vector<double>(n, kNaN)};
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0.0, mx = -std::numeric_limits<double>::infinity();
    int count = 0;
    for (const auto* c : curves) {
      const double v = (*c)[i];
      if (!std::isfinite(v)) continue;
      sum += v;
      mx = std::max(mx, v);
      ++count;
    }
    if (count > 0) {
      b.mean[i] = sum / count;
      b.max[i] = mx;
    }
  }
  return b;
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

std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return "NaN";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string statText(const Stat& s, int digits = 3, const char* unit = "") {
  if (s.n == 0) return "–";
  return fmt(s.mean, digits) + unit + " (" + fmt(s.min, digits) + " – " + fmt(s.max, digits) + ")";
}

json statJson(const Stat& s) {
  if (s.n == 0) return {{"n", 0}};
  return {{"n", s.n}, {"mean", s.mean}, {"min", s.min}, {"max", s.max}};
}

const char* kColors[] = {"#1f4fbf", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};
const char* color(std::size_t v) {
  return kColors[v % (sizeof kColors / sizeof kColors[0])];
}

std::string gnuplotQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Runs `program script` in `dir` with its output in log; true on exit status 0.
bool runGnuplot(const std::string& program, const std::string& dir, const std::string& script, const std::string& log,
                std::string& error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  const std::string cd_script = script;
  std::vector<std::string> args = {program, "-e", "cd " + gnuplotQuote(dir), cd_script};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    error = "cannot start '" + program + "' (install the Debian package gnuplot-nox): " + std::strerror(rc);
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    error = "'" + program + " " + script + "' failed (see " + log + ")";
    return false;
  }
  return true;
}

/// Column layout of data/<group>.dat: 1 = t, then per variant v a block of (n_jets·2 + 4·2 + 3) columns.
struct Layout {
  int n_jets = 4;
  int block() const { return 2 * n_jets + 4 + 3 + 1; }
  int base(std::size_t v) const { return 2 + static_cast<int>(v) * block(); }
  int thrustMean(std::size_t v, int k) const { return base(v) + 2 * k; }
  int thrustMax(std::size_t v, int k) const { return base(v) + 2 * k + 1; }
  int momMean(std::size_t v) const { return base(v) + 2 * n_jets; }
  int momMax(std::size_t v) const { return momMean(v) + 1; }
  int jointMean(std::size_t v) const { return momMean(v) + 2; }
  int jointMax(std::size_t v) const { return momMean(v) + 3; }
  int rpmMeas(std::size_t v) const { return momMean(v) + 4; }
  int rpmRef(std::size_t v) const { return momMean(v) + 5; }
  int status(std::size_t v) const { return momMean(v) + 6; }
  int count(std::size_t v) const { return momMean(v) + 7; }
};

/// One figure drawn twice (PNG, SVG) by the script.
void emitFigure(std::ostream& gp, const std::string& name, const std::string& size_png, const std::string& size_svg,
                const std::string& body) {
  gp << "set terminal pngcairo size " << size_png << " enhanced font 'Liberation Sans,10'\n"
     << "set output " << gnuplotQuote(name + ".png") << "\n"
     << body << "unset multiplot\nset output\n"
     << "set terminal svg size " << size_svg << " enhanced font 'Liberation Sans,10' background '#ffffff'\n"
     << "set output " << gnuplotQuote(name + ".svg") << "\n"
     << body << "unset multiplot\nset output\nreset\n";
}

}  // namespace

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

    // Resampled bands, written as data/<group>.dat.
    Layout L{n_jets};
    std::vector<std::vector<std::vector<double>>> columns(kase->variants.size());
    for (std::size_t v = 0; v < kase->variants.size(); ++v) {
      auto pick = [&](auto member) {
        std::vector<const std::vector<double>*> out;
        for (const RunCurves& c : curves[v]) out.push_back(&member(c));
        return out;
      };
      auto& cols = columns[v];
      for (int k = 0; k < n_jets; ++k) {
        Band b = band(pick([k](const RunCurves& c) -> const std::vector<double>& {
                        return c.thrust[static_cast<std::size_t>(k)];
                      }),
                      n_grid);
        cols.push_back(std::move(b.mean));
        cols.push_back(std::move(b.max));
      }
      for (auto m : {&RunCurves::momentum, &RunCurves::joint}) {
        Band b = band(pick([m](const RunCurves& c) -> const std::vector<double>& { return c.*m; }), n_grid);
        cols.push_back(std::move(b.mean));
        cols.push_back(std::move(b.max));
      }
      for (auto m : {&RunCurves::rpm_meas, &RunCurves::rpm_ref, &RunCurves::status})
        cols.push_back(curves[v].empty() ? std::vector<double>(n_grid, kNaN) : curves[v].front().*m);
      std::vector<double> count(n_grid, 0.0);
      for (const RunCurves& c : curves[v])
        for (std::size_t i = 0; i < n_grid; ++i) count[i] += std::isfinite(c.momentum[i]) ? 1.0 : 0.0;
      cols.push_back(std::move(count));
    }
    const std::string data_name = "data/" + group + ".dat";
    {
      std::ostringstream d;
      d << "# " << group << ": runs resampled on the 10 ms grid. Column 1 t_s; then per variant:";
      for (std::size_t v = 0; v < kase->variants.size(); ++v)
        d << " [" << kase->variants[v].name << " from column " << L.base(v) << "]";
      d << "\n# per variant: thrust_N_k mean, max (k = 1.." << n_jets
        << "); momentum error norm mean, max; joint error norm mean, max; rpm_meas, rpm_ref and status of the "
           "faulty jet (lowest seed); runs with data\n";
      for (std::size_t i = 0; i < n_grid; ++i) {
        d << fmt(static_cast<double>(i) * kGrid, 2);
        for (const auto& cols : columns)
          for (const auto& c : cols) d << ' ' << fmt(c[i], 5);
        d << '\n';
      }
      writeFileAtomically((fs::path(report.dir) / data_name).string(), d.str());
    }

    // Figures.
    const std::string dat = gnuplotQuote(data_name);
    std::ostringstream common;
    common << "set grid lc rgb '#dddddd'\nset key top right opaque\nset xlabel 't [s]'\nset xrange [0:"
           << fmt(duration, 2) << "]\nset style fill transparent solid 0.25 noborder\n";
    if (g.fault_t_s)
      common << "set arrow from " << fmt(t_fault, 3) << ", graph 0 to " << fmt(t_fault, 3)
             << ", graph 1 nohead dt 2 lc rgb '#555555'\n";
    auto bandPlot = [&](auto meanCol, auto maxCol) {
      std::ostringstream p;
      p << "plot ";
      for (std::size_t v = 0; v < kase->variants.size(); ++v) {
        if (v) p << ", ";
        p << dat << " using 1:" << meanCol(v) << ":" << maxCol(v) << " with filledcurves lc rgb '" << color(v)
          << "' notitle, " << dat << " using 1:" << meanCol(v) << " with lines lw 3 lc rgb '" << color(v) << "' title "
          << gnuplotQuote(kase->variants[v].title + " (mean; band up to max)");
      }
      p << "\n";
      return p.str();
    };
    const std::string base = group;
    {  // thrust intensities, one panel per jet
      std::ostringstream b;
      b << common.str() << "set multiplot layout 2," << (n_jets + 1) / 2 << " title "
        << gnuplotQuote(g.title + ": thrust intensities (mean over runs, band up to the per-time max)") << "\n"
        << "set ylabel 'T [N]'\n";
      for (int k = 0; k < n_jets; ++k) {
        b << "set title " << gnuplotQuote(jets[static_cast<std::size_t>(k)]) << " noenhanced\n";
        b << bandPlot([&](std::size_t v) { return L.thrustMean(v, k); },
                      [&](std::size_t v) { return L.thrustMax(v, k); });
      }
      emitFigure(gp, base + "-thrust", "1200,800", "1200,800", b.str());
      g.figures.push_back(base + "-thrust");
    }
    {
      std::ostringstream b;
      b << common.str() << "set title " << gnuplotQuote(g.title + ": momentum error norm ||(l~, k~)||")
        << " noenhanced\n"
        << "set ylabel 'momentum error norm' noenhanced\n"
        << bandPlot([&](std::size_t v) { return L.momMean(v); }, [&](std::size_t v) { return L.momMax(v); });
      emitFigure(gp, base + "-momentum", "1000,450", "1000,450", b.str());
      g.figures.push_back(base + "-momentum");
    }
    {
      std::ostringstream b;
      b << common.str() << "set title " << gnuplotQuote(g.title + ": joint position error norm ||s - s_d||")
        << " noenhanced\nset ylabel '||s - s_d|| [rad]' noenhanced\n"
        << bandPlot([&](std::size_t v) { return L.jointMean(v); }, [&](std::size_t v) { return L.jointMax(v); });
      emitFigure(gp, base + "-joint", "1000,450", "1000,450", b.str());
      g.figures.push_back(base + "-joint");
    }
    if (g.fault_t_s && g.faulty_jet >= 0 && g.faulty_jet < n_jets) {  // detection (the paper's Fig. 3)
      const std::string jet = jets[static_cast<std::size_t>(g.faulty_jet)];
      std::ostringstream b;
      b << "set grid lc rgb '#dddddd'\nset lmargin 12\nset rmargin 3\nset key bottom left opaque\nset xrange ["
        << fmt(t_fault - 1.0, 2) << ":" << fmt(std::min(duration, t_fault + 2.0), 2) << "]\n"
        << "set arrow from " << fmt(t_fault, 3) << ", graph 0 to " << fmt(t_fault, 3)
        << ", graph 1 nohead dt 2 lc rgb '#555555'\n"
        << "set multiplot layout 2,1 title " << gnuplotQuote(g.title + ": detection of the " + jet + " fault")
        << " noenhanced\n"
        << "set title 'measured vs reference RPM of the faulty jet (lowest seed of each variant)'\nset ylabel 'RPM'\n"
        << "plot ";
      for (std::size_t v = 0; v < kase->variants.size(); ++v) {
        if (v) b << ", ";
        const std::string who = kase->variants[v].title + ", seed " + std::to_string(rep_seed[v]);
        b << dat << " using 1:" << L.rpmMeas(v) << " with lines lw 2 lc rgb '" << color(v) << "' title "
          << gnuplotQuote("measured (" + who + ")") << ", " << dat << " using 1:" << L.rpmRef(v)
          << " with lines lw 2 dt 2 lc rgb '" << color(v) << "' title " << gnuplotQuote("reference (" + who + ")");
      }
      b << "\nset title 'detector status of the faulty jet (0 healthy, 1 fault, 2 off)'\nset key top left opaque\n"
        << "set xlabel 't [s]'\nset ylabel 'status'\nset yrange [-0.2:2.4]\nset ytics 0,1,2\nplot ";
      for (std::size_t v = 0; v < kase->variants.size(); ++v) {
        if (v) b << ", ";
        b << dat << " using 1:(column(" << L.status(v) << ")+" << fmt(0.04 * static_cast<double>(v), 2)
          << ") with steps lw 2 lc rgb '" << color(v) << "' title " << gnuplotQuote(kase->variants[v].title);
      }
      b << "\n";
      emitFigure(gp, base + "-detection", "1000,700", "1000,700", b.str());
      g.figures.push_back(base + "-detection");
    }
    report.groups.push_back(std::move(g));
  }

  // gnuplot.
  const std::string script = (fs::path(report.dir) / "figures.gp").string();
  writeFileAtomically(script, gp.str());
  if (options.figures && !report.groups.empty()) {
    std::string program = options.gnuplot;
    if (program.empty()) program = std::getenv("JETSIM_GNUPLOT") ? std::getenv("JETSIM_GNUPLOT") : "gnuplot";
    const std::string log = (fs::path(report.dir) / "gnuplot.log").string();
    fs::remove(log, ec);
    std::string error;
    report.figures_drawn = runGnuplot(program, fs::absolute(report.dir).string(), "figures.gp", log, error);
    if (!report.figures_drawn) report.warnings.push_back("figures not drawn: " + error);
  }

  // aggregate.json / aggregate.csv.
  const ReportSettings& rs = campaign.report;
  json agg = {{"campaign", campaign.name},
              {"paper",
               {{"detection_s", rs.paper_detection_s},
                {"shutdown_s", rs.paper_shutdown_s},
                {"survival_rate", rs.paper_survival_rate}}},
              {"tolerance", {{"detection_s", rs.detection_tolerance_s}, {"shutdown_s", rs.shutdown_tolerance_s}}},
              {"post_fault_window_s", rs.post_fault_window_s},
              {"groups", json::array()}};
  std::ostringstream csv;
  csv << "group,variant,runs,complete,survived,errors,survival_rate,detection_mean_s,detection_min_s,detection_max_s,"
         "detection_within,shutdown_mean_s,shutdown_min_s,shutdown_max_s,shutdown_within,momentum_error_mean,"
         "momentum_error_mean_min,momentum_error_mean_max,momentum_error_max,joint_error_mean_rad,joint_error_max_rad,"
         "false_alarms,qp_failures,qp_solves,realtime_factor_mean,realtime_factor_min,realtime_factor_max\n";
  for (const GroupStats& g : report.groups) {
    json jg = {{"group", g.group},
               {"case", g.case_name},
               {"title", g.title},
               {"sweep", g.sweep_labels},
               {"fault_t_s", g.fault_t_s ? json(*g.fault_t_s) : json(nullptr)},
               {"faulty_jet", g.faulty_jet},
               {"figures", g.figures},
               {"variants", json::array()}};
    for (const VariantStats& v : g.variants) {
      const double rate = v.complete > 0 ? static_cast<double>(v.survived) / v.complete : kNaN;
      jg["variants"].push_back({{"variant", v.variant},
                                {"title", v.title},
                                {"runs", v.runs},
                                {"complete", v.complete},
                                {"survived", v.survived},
                                {"errors", v.errors},
                                {"survival_rate", std::isfinite(rate) ? json(rate) : json(nullptr)},
                                {"failures", v.failures},
                                {"detection_latency_s", statJson(v.detection_latency_s)},
                                {"detection_within_tolerance", v.detection_within},
                                {"detected", v.detected},
                                {"shutdown_s", statJson(v.shutdown_s)},
                                {"shutdown_within_tolerance", v.shutdown_within},
                                {"momentum_error_mean_after_fault", statJson(v.momentum_error_mean)},
                                {"momentum_error_max_after_fault", statJson(v.momentum_error_max)},
                                {"joint_error_mean_after_fault_rad", statJson(v.joint_error_mean)},
                                {"joint_error_max_after_fault_rad", statJson(v.joint_error_max)},
                                {"false_alarms", v.false_alarms},
                                {"qp_failures", v.qp_failures},
                                {"qp_solves", v.qp_solves},
                                {"realtime_factor", statJson(v.realtime_factor)}});
      auto s3 = [&](const Stat& s) {
        return s.n ? fmt(s.mean, 6) + "," + fmt(s.min, 6) + "," + fmt(s.max, 6) : std::string(",,");
      };
      csv << g.group << ',' << v.variant << ',' << v.runs << ',' << v.complete << ',' << v.survived << ',' << v.errors
          << ',' << fmt(rate, 4) << ',' << s3(v.detection_latency_s) << ',' << v.detection_within << ','
          << s3(v.shutdown_s) << ',' << v.shutdown_within << ',' << s3(v.momentum_error_mean) << ','
          << (v.momentum_error_max.n ? fmt(v.momentum_error_max.max, 6) : "") << ','
          << (v.joint_error_mean.n ? fmt(v.joint_error_mean.mean, 6) : "") << ','
          << (v.joint_error_max.n ? fmt(v.joint_error_max.max, 6) : "") << ',' << v.false_alarms << ',' << v.qp_failures
          << ',' << v.qp_solves << ',' << s3(v.realtime_factor) << '\n';
    }
    agg["groups"].push_back(jg);
  }
  agg["figures_drawn"] = report.figures_drawn;
  agg["warnings"] = report.warnings;
  writeFileAtomically((fs::path(report.dir) / "aggregate.json").string(), agg.dump(2) + "\n");
  writeFileAtomically((fs::path(report.dir) / "aggregate.csv").string(), csv.str());

  // summary.md and index.html: one table per group, the paper's values next to each variant.
  struct Row {
    std::string metric, paper;
    std::vector<std::string> values;
  };
  std::ostringstream md, html;
  md << "# Campaign " << campaign.name << "\n\n"
     << "Paper (Nava & Pucci, ICRA 2023): detection " << fmt(rs.paper_detection_s, 2) << " s after the fault, "
     << "complete shutdown " << fmt(rs.paper_shutdown_s, 2) << " s, all flights completed. Tolerances used here: "
     << "detection ± " << fmt(rs.detection_tolerance_s, 2) << " s, shutdown ± " << fmt(rs.shutdown_tolerance_s, 2)
     << " s. Errors after the fault are averaged over [t_fault, t_fault + " << fmt(rs.post_fault_window_s, 1)
     << " s). Values: mean (min – max) over runs.\n\n";
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Campaign "
       << htmlEscape(campaign.name)
       << "</title>\n<style>body{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em}"
          "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;text-align:left}"
          "th{background:#f0f0f0}img{max-width:100%;border:1px solid #ddd;margin:.5em 0}.bad{color:#b00}"
          "figcaption{color:#444;font-size:90%}</style></head><body>\n<h1>Campaign "
       << htmlEscape(campaign.name) << "</h1>\n<p>Paper (Nava &amp; Pucci, ICRA 2023): detection "
       << fmt(rs.paper_detection_s, 2) << " s after the fault, complete shutdown " << fmt(rs.paper_shutdown_s, 2)
       << " s, all flights completed. Tolerances: detection ± " << fmt(rs.detection_tolerance_s, 2) << " s, shutdown ± "
       << fmt(rs.shutdown_tolerance_s, 2) << " s. Errors after the fault averaged over "
       << "[t<sub>fault</sub>, t<sub>fault</sub> + " << fmt(rs.post_fault_window_s, 1)
       << " s). Values: mean (min – max) over runs.</p>\n";
  if (!report.warnings.empty()) {
    md << "**Warnings:**\n\n";
    html << "<p class=\"bad\"><b>Warnings:</b></p><ul>";
    for (const auto& w : report.warnings) {
      md << "- " << w << "\n";
      html << "<li>" << htmlEscape(w) << "</li>";
    }
    md << "\n";
    html << "</ul>\n";
  }
  const std::map<std::string, std::string> captions = {
      {"thrust",
       "Thrust intensities per jet: mean over runs (thick line) and band up to the per-time maximum; "
       "dashed line at the fault."},
      {"momentum", "Momentum error norm ‖(l̃, k̃)‖: mean over runs (thick line) and band up to the per-time maximum."},
      {"joint",
       "Joint position error norm ‖s − s_d‖: mean over runs (thick line) and band up to the per-time maximum."},
      {"detection",
       "Detection (cf. the paper's Fig. 3): measured (solid) vs reference (dashed) RPM of the faulty jet "
       "and the detector status 0/1/2, lowest seed of each variant."}};
  for (const GroupStats& g : report.groups) {
    std::vector<Row> rows;
    auto row = [&](const std::string& metric, const std::string& paper, auto value) {
      Row r{metric, paper, {}};
      for (const VariantStats& v : g.variants) r.values.push_back(value(v));
      rows.push_back(std::move(r));
    };
    row("runs complete", "", [](const VariantStats& v) {
      return std::to_string(v.complete) + " / " + std::to_string(v.runs) +
             (v.errors ? " (" + std::to_string(v.errors) + " errors)" : "");
    });
    row("survival rate", "all flights completed", [](const VariantStats& v) {
      return v.complete ? fmt(100.0 * v.survived / v.complete, 0) + " % (" + std::to_string(v.survived) + "/" +
                              std::to_string(v.complete) + ")"
                        : std::string("–");
    });
    row("detection latency [s]", fmt(rs.paper_detection_s, 2),
        [](const VariantStats& v) { return statText(v.detection_latency_s); });
    row("runs with detection within ± " + fmt(rs.detection_tolerance_s, 2) + " s", "",
        [](const VariantStats& v) { return std::to_string(v.detection_within) + " / " + std::to_string(v.complete); });
    row("shutdown time [s]", fmt(rs.paper_shutdown_s, 2), [](const VariantStats& v) { return statText(v.shutdown_s); });
    row("runs with shutdown within ± " + fmt(rs.shutdown_tolerance_s, 2) + " s", "",
        [](const VariantStats& v) { return std::to_string(v.shutdown_within) + " / " + std::to_string(v.complete); });
    row("momentum error ‖(l̃, k̃)‖, mean after fault", "",
        [](const VariantStats& v) { return statText(v.momentum_error_mean); });
    row("momentum error, max after fault", "", [](const VariantStats& v) { return statText(v.momentum_error_max); });
    row("joint error ‖s − s_d‖ [rad], mean after fault", "",
        [](const VariantStats& v) { return statText(v.joint_error_mean, 4); });
    row("joint error [rad], max after fault", "", [](const VariantStats& v) { return statText(v.joint_error_max, 4); });
    row("false alarms (total)", "", [](const VariantStats& v) { return std::to_string(v.false_alarms); });
    row("QP failures / solves (total)", "",
        [](const VariantStats& v) { return std::to_string(v.qp_failures) + " / " + std::to_string(v.qp_solves); });
    row("realtime factor", "", [](const VariantStats& v) { return statText(v.realtime_factor, 2); });

    md << "## " << g.title << "\n\n";
    if (g.fault_t_s) md << "Fault at t = " << fmt(*g.fault_t_s, 2) << " s on jet index " << g.faulty_jet << ".\n\n";
    md << "| metric | paper |";
    for (const VariantStats& v : g.variants) md << ' ' << v.title << " |";
    md << "\n|---|---|";
    for (std::size_t i = 0; i < g.variants.size(); ++i) md << "---|";
    md << "\n";
    for (const Row& r : rows) {
      md << "| " << r.metric << " | " << r.paper << " |";
      for (const auto& v : r.values) md << ' ' << v << " |";
      md << "\n";
    }
    md << "\n";
    for (const VariantStats& v : g.variants)
      for (const auto& f : v.failures) md << "- not survived (" << v.title << "): " << f << "\n";
    md << "\n";

    html << "<h2>" << htmlEscape(g.title) << "</h2>\n";
    if (g.fault_t_s)
      html << "<p>Fault at t = " << fmt(*g.fault_t_s, 2) << " s on jet index " << g.faulty_jet << ".</p>\n";
    html << "<table><tr><th>metric</th><th>paper</th>";
    for (std::size_t i = 0; i < g.variants.size(); ++i)
      html << "<th style=\"color:" << color(i) << "\">" << htmlEscape(g.variants[i].title) << "</th>";
    html << "</tr>\n";
    for (const Row& r : rows) {
      html << "<tr><td>" << htmlEscape(r.metric) << "</td><td>" << htmlEscape(r.paper) << "</td>";
      for (const auto& v : r.values) html << "<td>" << htmlEscape(v) << "</td>";
      html << "</tr>\n";
    }
    html << "</table>\n";
    for (const VariantStats& v : g.variants)
      for (const auto& f : v.failures)
        html << "<p class=\"bad\">not survived (" << htmlEscape(v.title) << "): " << htmlEscape(f) << "</p>\n";
    for (const std::string& f : g.figures) {
      const std::string kind = f.substr(f.rfind('-') + 1);
      const std::string caption = captions.count(kind) ? captions.at(kind) : f;
      md << "![" << caption << "](" << f << ".svg)\n\n*" << caption << "* ([PNG](" << f << ".png))\n\n";
      html << "<figure><img src=\"" << htmlEscape(f) << ".svg\" alt=\"" << htmlEscape(caption) << "\"><figcaption>"
           << htmlEscape(caption) << " (<a href=\"" << htmlEscape(f) << ".png\">PNG</a>)</figcaption></figure>\n";
    }
  }
  html << "</body></html>\n";
  writeFileAtomically((fs::path(report.dir) / "summary.md").string(), md.str());
  writeFileAtomically((fs::path(report.dir) / "index.html").string(), html.str());
  return report;
}

}  // namespace jetsim::campaign
