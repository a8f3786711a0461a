// The report's robustness envelope and throughput (docs/campaign.md "The envelope", "Throughput").
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/rates.hpp"
#include "report_detail.hpp"

namespace jetsim::campaign::detail {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const SweepPoint* findPoint(const Campaign& campaign, const std::string& sweep_label) {
  const auto eq = sweep_label.find('=');
  if (eq == std::string::npos) return nullptr;
  const std::string name = sweep_label.substr(0, eq), label = sweep_label.substr(eq + 1);
  for (const Sweep& s : campaign.sweeps)
    if (s.name == name)
      for (const SweepPoint& p : s.points)
        if (p.label == label) return &p;
  return nullptr;
}

bool inside(const EnvelopePoint& p, double promise) {
  return p.runs > 0 && wilson(p.survived, p.runs).lo >= promise - 1e-12;
}

/// The inside range (numeric) or labels (categorical) of a curve.
void judge(EnvelopeCurve& c, const EnvelopeAxis& axis, double promise) {
  if (axis.categorical) {
    for (const EnvelopePoint& p : c.points)
      if (inside(p, promise)) c.inside_labels.push_back(p.label);
    return;
  }
  const auto nominal = std::find_if(c.points.begin(), c.points.end(), [](const EnvelopePoint& p) { return p.nominal; });
  if (nominal == c.points.end() || !inside(*nominal, promise)) return;
  const std::size_t n = static_cast<std::size_t>(nominal - c.points.begin());
  std::size_t lo = n, hi = n;
  while (lo > 0 && inside(c.points[lo - 1], promise)) --lo;
  while (hi + 1 < c.points.size() && inside(c.points[hi + 1], promise)) ++hi;
  c.inside_from = c.points[lo].value;
  c.inside_to = c.points[hi].value;
}

/// The labels of the axis's points over every curve, in first-seen order.
std::vector<std::string> pointLabels(const std::vector<EnvelopeCurve>& curves, const std::string& axis) {
  std::vector<std::string> labels;
  for (const EnvelopeCurve& c : curves)
    if (c.axis == axis)
      for (const EnvelopePoint& p : c.points)
        if (std::find(labels.begin(), labels.end(), p.label) == labels.end()) labels.push_back(p.label);
  return labels;
}

/// v as the table prints it (the unit is in the axis column).
std::string valueText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::vector<EnvelopeCurve> envelopeCurves(const Campaign& campaign, const std::vector<GroupStats>& groups) {
  std::vector<EnvelopeCurve> curves;
  const EnvelopeSettings& env = campaign.report.envelope;
  for (const EnvelopeAxis& axis : env.axes) {
    for (const Case& kase : campaign.cases)
      for (const Variant& variant : kase.variants) {
        EnvelopeCurve c{axis.name, kase.name, kase.title, variant.name, variant.title, {}, {}, {}, {}};
        for (const GroupStats& g : groups) {
          if (g.case_name != kase.name) continue;
          const SweepPoint* on = nullptr;
          for (const std::string& l : g.sweep_labels) {
            const SweepPoint* p = findPoint(campaign, l);
            if (p && (p->nominal || p->axis == axis.name)) on = p;
          }
          if (!on) continue;
          for (const VariantStats& v : g.variants) {
            if (v.variant != variant.name) continue;
            const double value = on->nominal ? axis.nominal : on->value.value_or(0.0);  // categorical: unused
            auto it = std::find_if(c.points.begin(), c.points.end(),
                                   [&](const EnvelopePoint& p) { return p.label == on->label; });
            if (it == c.points.end()) {
              c.points.push_back({on->label, value, on->nominal, 0, 0});
              it = c.points.end() - 1;
            }
            it->survived += v.survived;
            it->runs += v.runs;
          }
        }
        if (c.points.empty()) continue;
        if (axis.categorical)
          std::stable_partition(c.points.begin(), c.points.end(), [](const EnvelopePoint& p) { return p.nominal; });
        else
          std::stable_sort(c.points.begin(), c.points.end(),
                           [](const EnvelopePoint& a, const EnvelopePoint& b) { return a.value < b.value; });
        judge(c, axis, env.promise);
        curves.push_back(std::move(c));
      }
  }
  return curves;
}

std::optional<Throughput> readThroughput(const std::string& campaign_dir, std::vector<std::string>& warnings) {
  const fs::path path = fs::path(campaign_dir) / "throughput.json";
  if (!fs::exists(path)) return std::nullopt;
  try {
    std::ifstream in(path);
    const json doc = json::parse(in);
    Throughput t;
    for (const json& i : doc.at("invocations")) {
      const int jobs = i.at("jobs").get<int>();
      const double wall = i.at("wall_time_s").get<double>();
      ++t.invocations;
      t.max_jobs = std::max(t.max_jobs, jobs);
      t.executed += i.at("executed").get<long>();
      t.wall_s += wall;
      t.core_s += jobs * wall;
      t.run_wall_s += i.at("run_wall_time_s").get<double>();
      t.run_cpu_s += i.at("run_cpu_time_s").get<double>();
    }
    return t;
  } catch (const std::exception& e) {
    warnings.push_back(path.string() + ": unreadable, throughput not reported (" + e.what() + ")");
    return std::nullopt;
  }
}

void writeEnvelopeFigures(std::ostream& gp, const Campaign& campaign, Report& report) {
  const EnvelopeSettings& env = campaign.report.envelope;
  for (const EnvelopeAxis& axis : env.axes) {
    std::vector<const EnvelopeCurve*> curves;
    for (const EnvelopeCurve& c : report.envelope)
      if (c.axis == axis.name) curves.push_back(&c);
    if (curves.empty()) continue;
    const std::string base = "envelope-" + axis.name;
    const std::string data = "data/" + base + ".dat";
    std::ostringstream dat;
    dat << "# survival rate against " << axis.title << ": one block per case and variant\n"
        << "# x rate wilson95_lo wilson95_hi survived runs label\n";
    const std::vector<std::string> labels = pointLabels(report.envelope, axis.name);  // categorical: x positions
    const double dx = curves.size() > 1 ? 0.25 / static_cast<double>(curves.size() - 1) : 0.0;
    for (std::size_t k = 0; k < curves.size(); ++k) {
      dat << "# " << curves[k]->case_name << " " << curves[k]->variant << "\n";
      for (const EnvelopePoint& p : curves[k]->points) {
        const Rate r = wilson(p.survived, p.runs);
        const double x = axis.categorical
                             ? static_cast<double>(std::find(labels.begin(), labels.end(), p.label) - labels.begin()) -
                                   0.125 + dx * static_cast<double>(k)
                             : p.value;
        dat << x << ' ' << r.p << ' ' << r.lo << ' ' << r.hi << ' ' << p.survived << ' ' << p.runs << ' ' << p.label
            << "\n";
      }
      dat << "\n\n";
    }
    writeFileAtomically((fs::path(report.dir) / data).string(), dat.str());
    for (const char* term : {"png", "svg"}) {
      gp << "\nset terminal " << (std::string(term) == "png" ? "pngcairo size 900,480" : "svg size 900,480")
         << "\nset output '" << base << "." << term << "'\nreset\nset grid\nset key below\n"
         << "set yrange [-0.05:1.05]\nset ylabel 'survival rate (95 % Wilson interval)'\n"
         << "set xlabel " << quoted(axis.title + (axis.unit.empty() ? "" : " [" + axis.unit + "]")) << "\n"
         << "set arrow from graph 0, first " << env.promise << " to graph 1, first " << env.promise
         << " nohead dt 2 lc rgb '#888888'\n";
      if (axis.categorical) {
        gp << "set xrange [-0.5:" << static_cast<double>(labels.size()) - 0.5 << "]\nset xtics (";
        for (std::size_t i = 0; i < labels.size(); ++i) gp << (i ? ", " : "") << quoted(labels[i]) << ' ' << i;
        gp << ") rotate by -30\n";
      } else {
        gp << "set offsets graph 0.05, graph 0.05, 0, 0\n";
      }
      gp << "plot ";
      for (std::size_t k = 0; k < curves.size(); ++k)
        gp << (k ? ", " : "") << "'" << data << "' index " << k << " using 1:2:3:4 with " << (axis.categorical ? "yerrorbars" : "yerrorlines")
           << " lw 2 pt 7 lc rgb '"
           << color(k) << "' title " << quoted(curves[k]->case_title + ", " + curves[k]->variant_title);
      gp << "\nunset output\n";
    }
    report.envelope_figures.push_back(base);
  }
}

json envelopeJson(const Campaign& campaign, const Report& report) {
  const EnvelopeSettings& env = campaign.report.envelope;
  json axes = json::array();
  for (const EnvelopeAxis& axis : env.axes) {
    json curves = json::array();
    for (const EnvelopeCurve& c : report.envelope) {
      if (c.axis != axis.name) continue;
      json points = json::array();
      for (const EnvelopePoint& p : c.points) {
        const Rate r = wilson(p.survived, p.runs);
        json jp = {{"label", p.label}, {"nominal", p.nominal}, {"survived", p.survived}, {"runs", p.runs},
                   {"survival_rate", p.runs ? json(r.p) : json(nullptr)},
                   {"survival_wilson95", p.runs ? json::array({r.lo, r.hi}) : json(nullptr)}};
        if (!axis.categorical) jp["value"] = p.value;
        points.push_back(std::move(jp));
      }
      json jc = {{"case", c.case_name}, {"variant", c.variant}, {"points", points}};
      if (axis.categorical)
        jc["inside"] = c.inside_labels;
      else
        jc["inside"] = c.inside_from ? json{{"from", *c.inside_from}, {"to", *c.inside_to}} : json(nullptr);
      curves.push_back(std::move(jc));
    }
    axes.push_back({{"axis", axis.name},
                    {"title", axis.title},
                    {"unit", axis.unit},
                    {"categorical", axis.categorical},
                    {"nominal", axis.categorical ? json(nullptr) : json(axis.nominal)},
                    {"curves", curves}});
  }
  return {{"promise", env.promise}, {"axes", axes}};
}

json throughputJson(const Throughput& t) {
  return {{"invocations", t.invocations},
          {"max_jobs", t.max_jobs},
          {"executed", t.executed},
          {"wall_time_s", t.wall_s},
          {"core_time_s", t.core_s},
          {"run_wall_time_s", t.run_wall_s},
          {"run_cpu_time_s", t.run_cpu_s},
          {"runs_per_core_minute", t.runsPerCoreMinute()},
          {"scaling_efficiency", t.scalingEfficiency()}};
}

std::string envelopeMarkdown(const Campaign& campaign, const Report& report) {
  const EnvelopeSettings& env = campaign.report.envelope;
  if (report.envelope.empty()) return "";
  std::vector<std::pair<std::string, std::string>> columns;  // case/variant, title
  for (const EnvelopeCurve& c : report.envelope) {
    const std::pair<std::string, std::string> key{c.case_name + "/" + c.variant,
                                                  c.case_title + (c.variant_title.empty() ? "" : ", " + c.variant_title)};
    if (std::find(columns.begin(), columns.end(), key) == columns.end()) columns.push_back(key);
  }
  std::ostringstream md;
  md << "## The envelope\n\nThe largest perturbation, on each axis and each side of the nominal, at which every point "
        "from the nominal outward keeps the survival rate's lower 95 % Wilson bound ≥ "
     << fmt(100.0 * env.promise, 0)
     << " % (categorical axes: the points that keep it).\n\n| axis |";
  for (const auto& col : columns) md << ' ' << col.second << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < columns.size(); ++i) md << "---|";
  md << "\n";
  for (const EnvelopeAxis& axis : env.axes) {
    md << "| " << axis.title << (axis.unit.empty() || axis.categorical ? "" : " [" + axis.unit + "]") << " |";
    for (const auto& col : columns) {
      const auto it = std::find_if(report.envelope.begin(), report.envelope.end(), [&](const EnvelopeCurve& c) {
        return c.axis == axis.name && c.case_name + "/" + c.variant == col.first;
      });
      std::string cell = "–";
      if (it != report.envelope.end()) {
        if (axis.categorical) {
          cell.clear();
          for (const std::string& l : it->inside_labels) cell += (cell.empty() ? "" : ", ") + l;
          if (cell.empty()) cell = "no point";
        } else if (it->inside_from) {
          cell = *it->inside_from == *it->inside_to ? "nominal only"
                                                    : valueText(*it->inside_from) + " … " + valueText(*it->inside_to);
        } else {
          cell = "nominal falls short";
        }
      }
      md << ' ' << cell << " |";
    }
    md << "\n";
  }
  md << "\nSurvived k/n [95 % Wilson interval] at each point:\n\n| axis | point |";
  for (const auto& col : columns) md << ' ' << col.second << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < columns.size(); ++i) md << "---|";
  md << "\n";
  for (const EnvelopeAxis& axis : env.axes) {
    for (const std::string& label : pointLabels(report.envelope, axis.name)) {
      md << "| " << axis.title << " | " << label << " |";
      for (const auto& col : columns) {
        std::string cell = "–";
        for (const EnvelopeCurve& c : report.envelope)
          if (c.axis == axis.name && c.case_name + "/" + c.variant == col.first)
            for (const EnvelopePoint& p : c.points)
              if (p.label == label && p.runs > 0) {
                const Rate r = wilson(p.survived, p.runs);
                cell = std::to_string(p.survived) + "/" + std::to_string(p.runs) + " [" + fmt(r.lo, 2) + ", " +
                       fmt(r.hi, 2) + "]";
              }
        md << ' ' << cell << " |";
      }
      md << "\n";
    }
  }
  md << "\n";
  for (const std::string& f : report.envelope_figures)
    md << "![survival rate against " << f.substr(9) << "](" << f << ".svg)\n\n";
  return md.str();
}

std::string throughputMarkdown(const Throughput& t) {
  std::ostringstream md;
  md << "## Throughput\n\n" << t.executed << " runs in " << fmt(t.wall_s / 60.0, 1) << " min of wall time over "
     << t.invocations << " invocation(s), up to " << t.max_jobs << " jobs: " << fmt(t.runsPerCoreMinute(), 1)
     << " runs per core-minute; the runs used " << fmt(t.run_cpu_s / 60.0, 1) << " CPU-minutes, a --jobs scaling "
     << "efficiency of " << fmt(100.0 * t.scalingEfficiency(), 0)
     << " % (Σ run CPU time ÷ (jobs × wall time): what a serial run of the same runs would need, over what the "
        "cores spent).\n\n";
  return md.str();
}

}  // namespace jetsim::campaign::detail
