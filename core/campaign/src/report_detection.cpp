// The report's detection section: the detector's ROC over one sweep (report.roc) and the detection latency of
// every section's first fault (docs/campaign.md "Detection").
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/rates.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "report_detail.hpp"

namespace jetsim::campaign::detail {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- shared with report_landing.cpp (report_detail.hpp) ----

std::optional<json> readSummary(const std::string& campaign_dir, const Run& run) {
  const fs::path path = fs::path(campaign_dir) / "runs" / run.name / "summary.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  try {
    std::ifstream in(path);
    json j = json::parse(in);
    if (!j.is_object()) return std::nullopt;
    return j;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

double quantile(const std::vector<double>& sorted, double q) {
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

std::string rateText(long k, long n) {
  if (n == 0) return "–";
  const Rate r = wilson(k, n);
  return std::to_string(k) + "/" + std::to_string(n) + " = " + fmt(r.p, 2) + " [" + fmt(r.lo, 2) + ", " + fmt(r.hi, 2) +
         "]";
}

std::string escapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string markdownTable(const Table& t) {
  std::ostringstream md;
  for (std::size_t i = 0; i < t.size(); ++i) {
    md << '|';
    for (const std::string& c : t[i]) md << ' ' << c << " |";
    md << '\n';
    if (i == 0) {
      md << '|';
      for (std::size_t k = 0; k < t[0].size(); ++k) md << "---|";
      md << '\n';
    }
  }
  return md.str();
}

std::string htmlTable(const Table& t) {
  std::ostringstream h;
  h << "<table>\n";
  for (std::size_t i = 0; i < t.size(); ++i) {
    h << "<tr>";
    for (const std::string& c : t[i]) h << (i == 0 ? "<th>" : "<td>") << escapeHtml(c) << (i == 0 ? "</th>" : "</td>");
    h << "</tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

namespace {

/// The summary's first detection entry (nullptr when it has none).
const json* firstDetection(const json& summary) {
  const auto it = summary.find("detection");
  if (it == summary.end() || !it->is_array() || it->empty() || !(*it)[0].is_object()) return nullptr;
  return &(*it)[0];
}

std::optional<double> numberAt(const json& obj, const char* key) {
  const auto it = obj.find(key);
  if (it == obj.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

/// The position of a sweep point on a number line: its envelope value, else the value of its single override when
/// that is a number ("faults.0.t_s=14.5" → 14.5).
std::optional<double> pointValue(const SweepPoint& p) {
  if (p.value) return p.value;
  if (p.set.size() != 1) return std::nullopt;
  const std::string text = p.set[0].substr(p.set[0].find('=') + 1);
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// " (fraction F)" when the first fault of the run's scenario is a partial loss, else "".
std::string partialFraction(const Run& run) {
  try {
    const scenario::Scenario sc = scenario::loadScenario(run.scenario, run.overrides);
    if (!sc.faults.empty() && sc.faults[0].kind == signals::FaultKind::Partial) {
      std::ostringstream s;
      s << " (fraction " << sc.faults[0].fraction << ")";
      return s.str();
    }
  } catch (const std::exception&) {
    // the report already warns about a scenario it cannot load
  }
  return "";
}

std::string optionalText(const std::optional<double>& v, int digits = 3) {
  return v ? fmt(*v, digits) : std::string("–");
}

json optionalJson(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

std::string gnuplotText(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

Table rocTable(const Report& report) {
  Table t{{"point", "value", "healthy runs with a false alarm (95 % Wilson)", "fault runs detected in time (95 % Wilson)"}};
  for (const RocPoint& p : report.roc) {
    std::ostringstream value;
    if (p.value) value << *p.value;
    t.push_back({p.label, p.value ? value.str() : "–", rateText(p.false_alarm_runs, p.healthy_runs),
                 rateText(p.detected, p.fault_runs)});
  }
  return t;
}

Table latencyTable(const Report& report) {
  Table t{{"section", "variant", "first fault", "runs", "detected", "median [s]", "p90 [s]", "max [s]", "1 fault",
           "2 off", "3 sensor", "4 degraded", "5 stuck", "capacity (mean, n)"}};
  for (const DetectionLatencyRow& r : report.detection_latency) {
    std::vector<std::string> row{r.group,
                                 r.variant,
                                 r.fault.empty() ? "–" : r.fault,
                                 std::to_string(r.runs),
                                 std::to_string(r.detected),
                                 optionalText(r.latency_median_s),
                                 optionalText(r.latency_p90_s),
                                 optionalText(r.latency_max_s)};
    for (int s : r.first_status) row.push_back(std::to_string(s));
    row.push_back(r.capacity_fraction.n ? fmt(r.capacity_fraction.mean, 3) + " (" +
                                              std::to_string(r.capacity_fraction.n) + ")"
                                        : "–");
    t.push_back(std::move(row));
  }
  return t;
}

std::string rocIntro(const Campaign& campaign) {
  const RocSettings& roc = campaign.report.roc;
  std::string healthy;
  for (const std::string& c : roc.healthy_cases) healthy += (healthy.empty() ? "" : ", ") + c;
  return "Over the points of the sweep '" + roc.sweep + "': the false-alarm rate is the share of the healthy runs (cases " +
         healthy + ") with false_alarms > 0, the detection rate the share of the other cases' runs whose first fault "
         "was flagged within " + fmt(roc.detect_within_s, 2) +
         " s of its onset. Every run counts in its denominator: a run without summary.json is a false alarm or a "
         "missed detection.";
}

const char* kLatencyIntro =
    "Per section and variant with a fault: the first fault's kind, the runs (with or without summary.json), those "
    "whose first fault was flagged (latency_s not null), the latency's median, 90th percentile (linear between order "
    "statistics) and maximum over those, the runs by the detector's first status, and the mean estimated capacity "
    "fraction of the runs that have one (a degraded jet).";

}  // namespace

void detectionStats(const std::string& campaign_dir, const Campaign& campaign, const std::vector<Run>& runs,
                    Report& report) {
  std::map<std::string, std::vector<std::size_t>> by_group;
  for (std::size_t i = 0; i < runs.size(); ++i) by_group[runs[i].group].push_back(i);
  std::vector<std::optional<json>> summaries(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) summaries[i] = readSummary(campaign_dir, runs[i]);

  // the latency table: each section and variant with a fault, in the report's order
  for (const GroupStats& g : report.groups) {
    for (const VariantStats& v : g.variants) {
      DetectionLatencyRow row;
      row.group = g.group;
      row.case_name = g.case_name;
      row.variant = v.variant;
      bool faulty = g.fault_t_s.has_value();
      std::vector<std::string> kinds;
      std::vector<double> latencies;
      const Run* partial_run = nullptr;
      for (std::size_t i : by_group[g.group]) {
        if (runs[i].variant != v.variant) continue;
        ++row.runs;
        if (!summaries[i]) continue;
        const json& s = *summaries[i];
        const auto faults = s.find("faults");
        if (faults != s.end() && faults->is_array() && !faults->empty()) {
          faulty = true;
          const json& f = (*faults)[0];
          if (f.is_object() && f.contains("kind") && f["kind"].is_string()) {
            const std::string kind = f["kind"].get<std::string>();
            if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
            if (kind == "partial" && !partial_run) partial_run = &runs[i];
          }
        }
        const json* d = firstDetection(s);
        if (!d) continue;
        if (const auto lat = numberAt(*d, "latency_s")) {
          ++row.detected;
          latencies.push_back(*lat);
        }
        if (d->contains("status") && (*d)["status"].is_number_integer()) {
          const int status = (*d)["status"].get<int>();
          if (status >= 1 && status <= 5) ++row.first_status[status - 1];
        }
        if (const auto cap = numberAt(*d, "estimated_capacity_fraction")) row.capacity_fraction.add(*cap);
      }
      if (!faulty) continue;
      for (const std::string& k : kinds) {
        row.fault += (row.fault.empty() ? "" : ", ") + k;
        if (k == "partial" && partial_run) row.fault += partialFraction(*partial_run);
      }
      if (!latencies.empty()) {
        std::sort(latencies.begin(), latencies.end());
        row.latency_median_s = quantile(latencies, 0.5);
        row.latency_p90_s = quantile(latencies, 0.9);
        row.latency_max_s = latencies.back();
      }
      row.capacity_fraction.finish();
      report.detection_latency.push_back(std::move(row));
    }
  }

  // the ROC: every point of the sweep, in sweep order
  const RocSettings& roc = campaign.report.roc;
  if (roc.sweep.empty()) return;
  const auto sweep = std::find_if(campaign.sweeps.begin(), campaign.sweeps.end(),
                                  [&](const Sweep& s) { return s.name == roc.sweep; });
  if (sweep == campaign.sweeps.end()) {
    report.warnings.push_back("report.roc: the campaign has no sweep '" + roc.sweep + "'");
    return;
  }
  for (const SweepPoint& p : sweep->points) {
    RocPoint point{p.label, pointValue(p), 0, 0, 0, 0};
    const std::string at = sweep->name + "=" + p.label;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const Run& r = runs[i];
      if (std::find(r.sweep_labels.begin(), r.sweep_labels.end(), at) == r.sweep_labels.end()) continue;
      const bool healthy =
          std::find(roc.healthy_cases.begin(), roc.healthy_cases.end(), r.case_name) != roc.healthy_cases.end();
      const std::optional<json>& s = summaries[i];
      if (healthy) {
        ++point.healthy_runs;
        const bool alarm = !s || !s->contains("false_alarms") || !(*s)["false_alarms"].is_number() ||
                           (*s)["false_alarms"].get<double>() > 0.0;
        point.false_alarm_runs += alarm;
      } else {
        ++point.fault_runs;
        const json* d = s ? firstDetection(*s) : nullptr;
        const std::optional<double> lat = d ? numberAt(*d, "latency_s") : std::nullopt;
        point.detected += lat && *lat <= roc.detect_within_s + 1e-9;
      }
    }
    report.roc.push_back(std::move(point));
  }
}

void writeRocFiles(std::ostream& gp, const Campaign& campaign, Report& report) {
  const RocSettings& roc = campaign.report.roc;
  if (roc.sweep.empty()) return;
  std::ostringstream csv, dat;
  csv << "label,value,healthy_runs,false_alarm_runs,false_alarm_rate,fa_lo,fa_hi,fault_runs,detected,detection_rate,"
         "det_lo,det_hi\n";
  dat << "# detector ROC over the sweep '" << roc.sweep << "' (points with healthy and fault runs), detection within "
      << roc.detect_within_s << " s\n# false_alarm_rate detection_rate fa_lo fa_hi det_lo det_hi label\n";
  int drawable = 0;
  for (const RocPoint& p : report.roc) {
    const Rate fa = wilson(p.false_alarm_runs, p.healthy_runs), det = wilson(p.detected, p.fault_runs);
    auto rate = [](const Rate& r, double x) { return r.n > 0 ? fmt(x, 6) : std::string(); };
    std::ostringstream value;
    if (p.value) value << *p.value;
    csv << p.label << ',' << value.str() << ',' << p.healthy_runs << ',' << p.false_alarm_runs << ','
        << rate(fa, fa.p) << ',' << rate(fa, fa.lo) << ',' << rate(fa, fa.hi) << ',' << p.fault_runs << ','
        << p.detected << ',' << rate(det, det.p) << ',' << rate(det, det.lo) << ',' << rate(det, det.hi) << '\n';
    if (fa.n == 0 || det.n == 0) continue;
    dat << fmt(fa.p, 6) << ' ' << fmt(det.p, 6) << ' ' << fmt(fa.lo, 6) << ' ' << fmt(fa.hi, 6) << ' '
        << fmt(det.lo, 6) << ' ' << fmt(det.hi, 6) << ' ' << p.label << '\n';
    ++drawable;
  }
  writeFileAtomically((fs::path(report.dir) / "roc.csv").string(), csv.str());
  writeFileAtomically((fs::path(report.dir) / "data/roc.dat").string(), dat.str());
  if (drawable == 0) return;  // gnuplot stops the whole script on a plot without points
  const std::string data = gnuplotText("data/roc.dat");
  for (const char* term : {"png", "svg"}) {
    gp << "\nreset\nset terminal "
       << (std::string(term) == "png" ? "pngcairo size 720,640 enhanced font 'Liberation Sans,10'"
                                      : "svg size 720,640 enhanced font 'Liberation Sans,10' background '#ffffff'")
       << "\nset output 'roc." << term << "'\nset grid lc rgb '#dddddd'\nset key bottom right opaque\nset size square\n"
       << "set xrange [-0.05:1.05]\nset yrange [-0.05:1.05]\n"
       << "set title " << gnuplotText("detector ROC over the sweep " + roc.sweep) << " noenhanced\n"
       << "set xlabel 'false-alarm rate (healthy runs with a false alarm)'\n"
       << "set ylabel " << gnuplotText("detection rate (fault runs flagged within " + fmt(roc.detect_within_s, 2) + " s)")
       << "\nset arrow from 0,0 to 1,1 nohead dt 2 lc rgb '#888888'\n"
       << "plot " << data << " using 1:2:3:4:5:6 with xyerrorbars lw 2 pt 7 lc rgb '" << color(0)
       << "' title 'rate with its 95 % Wilson intervals', " << data << " using 1:2 with lines lw 1 lc rgb '"
       << color(0) << "' notitle, " << data
       << " using 1:2:7 with labels noenhanced offset char 1.2, char 0.8 left notitle\nunset output\n";
  }
  report.roc_figures.push_back("roc");
}

json rocJson(const Report& report) {
  json points = json::array();
  for (const RocPoint& p : report.roc) {
    const Rate fa = wilson(p.false_alarm_runs, p.healthy_runs), det = wilson(p.detected, p.fault_runs);
    points.push_back({{"label", p.label},
                      {"value", optionalJson(p.value)},
                      {"healthy_runs", p.healthy_runs},
                      {"false_alarm_runs", p.false_alarm_runs},
                      {"false_alarm_rate", fa.n ? json(fa.p) : json(nullptr)},
                      {"false_alarm_wilson95", fa.n ? json::array({fa.lo, fa.hi}) : json(nullptr)},
                      {"fault_runs", p.fault_runs},
                      {"detected", p.detected},
                      {"detection_rate", det.n ? json(det.p) : json(nullptr)},
                      {"detection_wilson95", det.n ? json::array({det.lo, det.hi}) : json(nullptr)}});
  }
  return points;
}

json detectionLatencyJson(const Report& report) {
  json rows = json::array();
  for (const DetectionLatencyRow& r : report.detection_latency) {
    json status = json::object();
    for (int s = 1; s <= 5; ++s) status[std::to_string(s)] = r.first_status[s - 1];
    rows.push_back({{"group", r.group},
                    {"case", r.case_name},
                    {"variant", r.variant},
                    {"fault", r.fault},
                    {"runs", r.runs},
                    {"detected", r.detected},
                    {"latency_median_s", optionalJson(r.latency_median_s)},
                    {"latency_p90_s", optionalJson(r.latency_p90_s)},
                    {"latency_max_s", optionalJson(r.latency_max_s)},
                    {"first_status", status},
                    {"capacity_fraction",
                     {{"n", r.capacity_fraction.n},
                      {"mean", r.capacity_fraction.n ? json(r.capacity_fraction.mean) : json(nullptr)}}}});
  }
  return rows;
}

std::string detectionMarkdown(const Campaign& campaign, const Report& report) {
  std::ostringstream md;
  if (!campaign.report.roc.sweep.empty()) {
    md << "## Detection ROC\n\n" << rocIntro(campaign) << "\n\n" << markdownTable(rocTable(report)) << "\n";
    for (const std::string& f : report.roc_figures)
      md << "![detector ROC: detection rate against false-alarm rate](" << f << ".svg)\n\n";
  }
  if (!report.detection_latency.empty())
    md << "## Detection latency\n\n" << kLatencyIntro << "\n\n" << markdownTable(latencyTable(report)) << "\n";
  return md.str();
}

std::string detectionHtml(const Campaign& campaign, const Report& report) {
  std::ostringstream h;
  if (!campaign.report.roc.sweep.empty()) {
    h << "<h2>Detection ROC</h2>\n<p>" << escapeHtml(rocIntro(campaign)) << "</p>\n" << htmlTable(rocTable(report));
    for (const std::string& f : report.roc_figures)
      h << "<figure><img src=\"" << escapeHtml(f) << ".svg\" alt=\"detector ROC\"><figcaption>Detection rate against "
        << "false-alarm rate at each point, with their 95 % Wilson intervals (<a href=\"" << escapeHtml(f)
        << ".png\">PNG</a>)</figcaption></figure>\n";
  }
  if (!report.detection_latency.empty())
    h << "<h2>Detection latency</h2>\n<p>" << escapeHtml(kLatencyIntro) << "</p>\n"
      << htmlTable(latencyTable(report));
  return h.str();
}

}  // namespace jetsim::campaign::detail
