// The report's engine section: every section and variant with the physics engine its runs flew, when some run
// flew another engine than Bullet (docs/campaign.md "Sim-to-sim").
#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "jetsim/campaign/rates.hpp"
#include "report_detail.hpp"

namespace jetsim::campaign::detail {

namespace {

using nlohmann::json;

std::string enginesText(const std::vector<std::string>& engines) {
  std::string out;
  for (const std::string& e : engines) out += (out.empty() ? "" : ", ") + e;
  return out.empty() ? "–" : out;
}

std::string momentumText(const Stat& s) {
  if (s.n == 0) return "–";
  return fmt(s.mean, 3) + " (" + fmt(s.min, 3) + " – " + fmt(s.max, 3) + ")";
}

std::string latencyText(const EngineRow& r) {
  if (!r.faulty) return "–";
  if (!r.latency_median_s) return "none detected";
  return fmt(*r.latency_median_s, 3) + " (" + fmt(*r.latency_max_s, 3) + ")";
}

Table engineTable(const Campaign& campaign, const Report& report) {
  const ReportSettings& rs = campaign.report;
  Table t{{"section", "variant", "engine", "survived (95 % Wilson)", "detection latency [s], median (max)",
           "detected within " + fmt(rs.paper_detection_s, 2) + " ± " + fmt(rs.detection_tolerance_s, 2) + " s",
           "momentum error ‖(l̃, k̃)‖ after the fault, mean (min – max)", "landed (95 % Wilson)"}};
  for (const EngineRow& r : report.engines)
    t.push_back({r.group, r.title, enginesText(r.engines), rateText(r.survived, r.runs), latencyText(r),
                 r.faulty ? std::to_string(r.detection_within) + "/" + std::to_string(r.runs) : "–",
                 momentumText(r.momentum_error_mean), r.landing ? rateText(r.landed, r.runs) : "–"});
  return t;
}

std::string engineIntro(const Campaign& campaign) {
  return "Every section and variant with the physics engine its runs flew (summary.json engine), the rows of a "
         "section next to each other. Survived, detected and landed count over every run of the row: a run without "
         "summary.json counts against each. Detection is the first fault's latency over the detected runs; the "
         "momentum error is each run's mean over [t_fault, t_fault + " +
         fmt(campaign.report.post_fault_window_s, 1) +
         " s), then over runs; landed (issue 30's definition, as in the Landing table) is given for every variant of "
         "a section in which some run touched down.";
}

}  // namespace

void engineStats(const std::string& campaign_dir, const std::vector<Run>& runs, Report& report) {
  std::map<std::pair<std::string, std::string>, std::vector<std::string>> named;  // (group, variant) → engines
  bool other = false;
  for (const Run& r : runs) {
    const std::optional<json> s = readSummary(campaign_dir, r);
    if (!s) continue;
    const auto it = s->find("engine");
    if (it == s->end() || !it->is_string()) continue;
    const std::string engine = it->get<std::string>();
    std::vector<std::string>& list = named[{r.group, r.variant}];
    if (std::find(list.begin(), list.end(), engine) == list.end()) list.push_back(engine);
    other = other || engine != "bullet";
  }
  if (!other) return;  // campaigns on the default engine keep their report as it was
  for (const GroupStats& g : report.groups) {
    const bool landing_section = std::any_of(report.landing.begin(), report.landing.end(),
                                             [&](const LandingRow& l) { return l.group == g.group; });
    for (const VariantStats& v : g.variants) {
      EngineRow row;
      row.group = g.group;
      row.case_name = g.case_name;
      row.variant = v.variant;
      row.title = v.title;
      row.engines = named[{g.group, v.variant}];
      row.runs = v.runs;
      row.survived = v.survived;
      row.detection_within = v.detection_within;
      row.momentum_error_mean = v.momentum_error_mean;
      for (const DetectionLatencyRow& d : report.detection_latency)
        if (d.group == g.group && d.variant == v.variant) {
          row.faulty = true;
          row.detected = d.detected;
          row.latency_median_s = d.latency_median_s;
          row.latency_max_s = d.latency_max_s;
        }
      row.landing = landing_section;
      for (const LandingRow& l : report.landing)
        if (l.group == g.group && l.variant == v.variant) row.landed = l.landed;
      report.engines.push_back(std::move(row));
    }
  }
}

json engineJson(const Report& report) {
  json rows = json::array();
  for (const EngineRow& r : report.engines) {
    const Rate survival = wilson(r.survived, r.runs), landed = wilson(r.landed, r.runs);
    const bool n = r.runs > 0;
    const Stat& m = r.momentum_error_mean;
    rows.push_back({{"group", r.group},
                    {"case", r.case_name},
                    {"variant", r.variant},
                    {"engines", r.engines},
                    {"runs", r.runs},
                    {"survived", r.survived},
                    {"survival_rate", n ? json(survival.p) : json(nullptr)},
                    {"survival_wilson95", n ? json::array({survival.lo, survival.hi}) : json(nullptr)},
                    {"faulty", r.faulty},
                    {"detected", r.detected},
                    {"detection_within_tolerance", r.detection_within},
                    {"latency_median_s", r.latency_median_s ? json(*r.latency_median_s) : json(nullptr)},
                    {"latency_max_s", r.latency_max_s ? json(*r.latency_max_s) : json(nullptr)},
                    {"momentum_error_mean_after_fault",
                     m.n ? json{{"n", m.n}, {"mean", m.mean}, {"min", m.min}, {"max", m.max}} : json{{"n", 0}}},
                    {"landing", r.landing},
                    {"landed", r.landing ? json(r.landed) : json(nullptr)},
                    {"landed_wilson95", r.landing && n ? json::array({landed.lo, landed.hi}) : json(nullptr)}});
  }
  return rows;
}

std::string engineMarkdown(const Campaign& campaign, const Report& report) {
  if (report.engines.empty()) return "";
  return "## Physics engines side by side\n\n" + engineIntro(campaign) + "\n\n" +
         markdownTable(engineTable(campaign, report)) + "\n";
}

std::string engineHtml(const Campaign& campaign, const Report& report) {
  if (report.engines.empty()) return "";
  return "<h2>Physics engines side by side</h2>\n<p>" + escapeHtml(engineIntro(campaign)) + "</p>\n" +
         htmlTable(engineTable(campaign, report));
}

}  // namespace jetsim::campaign::detail
