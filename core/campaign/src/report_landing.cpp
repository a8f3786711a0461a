// The report's landing section: issue 30's landing measurements of every section and variant whose runs touched
// down (docs/campaign.md "Landing").
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/rates.hpp"
#include "report_detail.hpp"

namespace jetsim::campaign::detail {

namespace {

using nlohmann::json;

/// The median and the worst (lowest when `low_is_worse`) of the values.
LandingRow::Spread spread(std::vector<double> v, bool low_is_worse) {
  LandingRow::Spread s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = quantile(v, 0.5);
  s.worst = low_is_worse ? v.front() : v.back();
  return s;
}

std::string spreadText(const LandingRow::Spread& s, int digits) {
  return s.median ? fmt(*s.median, digits) + " (" + fmt(*s.worst, digits) + ")" : std::string("–");
}

json spreadJson(const LandingRow::Spread& s) {
  return {{"n", s.n},
          {"median", s.median ? json(*s.median) : json(nullptr)},
          {"worst", s.worst ? json(*s.worst) : json(nullptr)}};
}

Table landingTable(const Report& report) {
  Table t{{"section", "variant", "runs", "touchdowns", "landed (95 % Wilson)", "sole load / m g, median (lowest)",
           "healthy jet thrust / T_max, median (highest)", "CoM speed [m/s], median (highest)",
           "airborne after touchdown [s], median (longest)"}};
  for (const LandingRow& r : report.landing)
    t.push_back({r.group, r.variant, std::to_string(r.runs), std::to_string(r.touchdowns), rateText(r.landed, r.runs),
                 spreadText(r.sole_load, 3), spreadText(r.jet_thrust, 3), spreadText(r.com_speed_mps, 4),
                 spreadText(r.airborne_s, 2)});
  return t;
}

const char* kLandingIntro =
    "Per section and variant whose runs touched down (summary.json ground.touchdown_t_s): landed is issue 30's "
    "definition, judged 4-5 s after the touchdown (soles ≥ 80 % of m g, each ≥ 20 %, every healthy jet ≤ 10 % of "
    "T_max, CoM speed ≤ 2 cm/s, both feet down throughout), over every run of the row: a run without summary.json "
    "or without a touchdown has not landed. The other columns are over the runs with a touchdown: the last second's "
    "sole load share, largest healthy-jet thrust share and CoM speed, and the time in the air after the touchdown.";

}  // namespace

void landingStats(const std::string& campaign_dir, const std::vector<Run>& runs, Report& report) {
  std::map<std::string, std::vector<std::size_t>> by_group;
  for (std::size_t i = 0; i < runs.size(); ++i) by_group[runs[i].group].push_back(i);
  for (const GroupStats& g : report.groups) {
    for (const VariantStats& v : g.variants) {
      LandingRow row;
      row.group = g.group;
      row.case_name = g.case_name;
      row.variant = v.variant;
      std::vector<double> load, jet, speed, airborne;
      for (std::size_t i : by_group[g.group]) {
        if (runs[i].variant != v.variant) continue;
        ++row.runs;
        const std::optional<json> s = readSummary(campaign_dir, runs[i]);
        if (!s || !s->contains("ground") || !(*s)["ground"].is_object()) continue;
        const json& gr = (*s)["ground"];
        if (!gr.contains("touchdown_t_s") || !gr["touchdown_t_s"].is_number()) continue;
        ++row.touchdowns;
        row.landed += gr.contains("landed") && gr["landed"].is_boolean() && gr["landed"].get<bool>();
        auto add = [&](const char* key, std::vector<double>& to) {
          if (gr.contains(key) && gr[key].is_number() && std::isfinite(gr[key].get<double>()))
            to.push_back(gr[key].get<double>());
        };
        add("final_sole_load_fraction", load);
        add("final_jet_thrust_fraction_max", jet);
        add("final_com_speed_mps", speed);
        add("airborne_after_touchdown_s", airborne);
      }
      if (row.touchdowns == 0) continue;
      row.sole_load = spread(load, true);
      row.jet_thrust = spread(jet, false);
      row.com_speed_mps = spread(speed, false);
      row.airborne_s = spread(airborne, false);
      report.landing.push_back(std::move(row));
    }
  }
}

json landingJson(const Report& report) {
  json rows = json::array();
  for (const LandingRow& r : report.landing) {
    const Rate landed = wilson(r.landed, r.runs);
    rows.push_back({{"group", r.group},
                    {"case", r.case_name},
                    {"variant", r.variant},
                    {"runs", r.runs},
                    {"touchdowns", r.touchdowns},
                    {"landed", r.landed},
                    {"landed_rate", landed.p},
                    {"landed_wilson95", json::array({landed.lo, landed.hi})},
                    {"final_sole_load_fraction", spreadJson(r.sole_load)},
                    {"final_jet_thrust_fraction_max", spreadJson(r.jet_thrust)},
                    {"final_com_speed_mps", spreadJson(r.com_speed_mps)},
                    {"airborne_after_touchdown_s", spreadJson(r.airborne_s)}});
  }
  return rows;
}

std::string landingMarkdown(const Report& report) {
  if (report.landing.empty()) return "";
  return "## Landing\n\n" + std::string(kLandingIntro) + "\n\n" + markdownTable(landingTable(report)) + "\n";
}

std::string landingHtml(const Report& report) {
  if (report.landing.empty()) return "";
  return "<h2>Landing</h2>\n<p>" + escapeHtml(kLandingIntro) + "</p>\n" + htmlTable(landingTable(report));
}

}  // namespace jetsim::campaign::detail
