// The report's figures: data/<group>.dat (mean and max bands), figures.gp, gnuplot (docs/campaign.md "The report").
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "report_detail.hpp"

extern char** environ;

namespace jetsim::campaign::detail {

namespace {

namespace fs = std::filesystem;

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

const char* kColors[] = {"#1f4fbf", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string gnuplotQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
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

const char* color(std::size_t v) {
  return kColors[v % (sizeof kColors / sizeof kColors[0])];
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

std::string writeGroupData(const std::string& report_dir, const std::string& group, const Case& kase,
                           const std::vector<std::vector<RunCurves>>& curves, int n_jets, std::size_t n_grid) {
  Layout L{n_jets};
  std::vector<std::vector<std::vector<double>>> columns(kase.variants.size());
  for (std::size_t v = 0; v < kase.variants.size(); ++v) {
    auto pick = [&](auto member) {
      std::vector<const std::vector<double>*> out;
      for (const RunCurves& c : curves[v]) out.push_back(&member(c));
      return out;
    };
    auto& cols = columns[v];
    for (int k = 0; k < n_jets; ++k) {
      Band b = band(
          pick([k](const RunCurves& c) -> const std::vector<double>& { return c.thrust[static_cast<std::size_t>(k)]; }),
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
    for (std::size_t v = 0; v < kase.variants.size(); ++v)
      d << " [" << kase.variants[v].name << " from column " << L.base(v) << "]";
    d << "\n# per variant: thrust_N_k mean, max (k = 1.." << n_jets
      << "); momentum error norm mean, max; joint error norm mean, max; rpm_meas, rpm_ref and status of the "
         "faulty jet (lowest seed); runs with data\n";
    for (std::size_t i = 0; i < n_grid; ++i) {
      d << fmt(static_cast<double>(i) * kGrid, 2);
      for (const auto& cols : columns)
        for (const auto& c : cols) d << ' ' << fmt(c[i], 5);
      d << '\n';
    }
    writeFileAtomically((fs::path(report_dir) / data_name).string(), d.str());
  }
  return data_name;
}

void writeGroupFigures(std::ostream& gp, GroupStats& g, const Case& kase, const std::string& data_name,
                       const std::vector<std::string>& jets, const std::vector<std::uint64_t>& rep_seed,
                       double duration, double t_fault) {
  const int n_jets = static_cast<int>(jets.size());
  Layout L{n_jets};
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
    for (std::size_t v = 0; v < kase.variants.size(); ++v) {
      if (v) p << ", ";
      p << dat << " using 1:" << meanCol(v) << ":" << maxCol(v) << " with filledcurves lc rgb '" << color(v)
        << "' notitle, " << dat << " using 1:" << meanCol(v) << " with lines lw 3 lc rgb '" << color(v) << "' title "
        << gnuplotQuote(kase.variants[v].title + " (mean; band up to max)");
    }
    p << "\n";
    return p.str();
  };
  const std::string base = g.group;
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
    b << common.str() << "set title " << gnuplotQuote(g.title + ": momentum error norm ||(l~, k~)||") << " noenhanced\n"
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
    for (std::size_t v = 0; v < kase.variants.size(); ++v) {
      if (v) b << ", ";
      const std::string who = kase.variants[v].title + ", seed " + std::to_string(rep_seed[v]);
      b << dat << " using 1:" << L.rpmMeas(v) << " with lines lw 2 lc rgb '" << color(v) << "' title "
        << gnuplotQuote("measured (" + who + ")") << ", " << dat << " using 1:" << L.rpmRef(v)
        << " with lines lw 2 dt 2 lc rgb '" << color(v) << "' title " << gnuplotQuote("reference (" + who + ")");
    }
    b << "\nset title 'detector status of the faulty jet (0 healthy, 1 fault, 2 off)'\nset key top left opaque\n"
      << "set xlabel 't [s]'\nset ylabel 'status'\nset yrange [-0.2:2.4]\nset ytics 0,1,2\nplot ";
    for (std::size_t v = 0; v < kase.variants.size(); ++v) {
      if (v) b << ", ";
      b << dat << " using 1:(column(" << L.status(v) << ")+" << fmt(0.04 * static_cast<double>(v), 2)
        << ") with steps lw 2 lc rgb '" << color(v) << "' title " << gnuplotQuote(kase.variants[v].title);
    }
    b << "\n";
    emitFigure(gp, base + "-detection", "1000,700", "1000,700", b.str());
    g.figures.push_back(base + "-detection");
  }
}

}  // namespace jetsim::campaign::detail
