// The report's tables: aggregate.json and aggregate.csv, summary.md and index.html (docs/campaign.md "The report").
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jetsim/campaign/rates.hpp"
#include "report_detail.hpp"

namespace jetsim::campaign::detail {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string statText(const Stat& s, int digits = 3, const char* unit = "") {
  if (s.n == 0) return "–";
  return fmt(s.mean, digits) + unit + " (" + fmt(s.min, digits) + " – " + fmt(s.max, digits) + ")";
}

json statJson(const Stat& s) {
  if (s.n == 0) return {{"n", 0}};
  return {{"n", s.n}, {"mean", s.mean}, {"min", s.min}, {"max", s.max}};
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

}  // namespace

void writeAggregate(const Campaign& campaign, const Report& report) {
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
  csv << "group,variant,runs,complete,survived,errors,survival_rate,survival_wilson95_lo,survival_wilson95_hi,"
         "detection_mean_s,detection_min_s,detection_max_s,"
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
      // every run counts in the denominator: one that threw or did not finish did not survive
      const Rate survival = wilson(v.survived, v.runs);
      const double rate = v.runs > 0 ? survival.p : kNaN;
      jg["variants"].push_back(
          {{"variant", v.variant},
           {"title", v.title},
           {"runs", v.runs},
           {"complete", v.complete},
           {"survived", v.survived},
           {"errors", v.errors},
           {"survival_rate", std::isfinite(rate) ? json(rate) : json(nullptr)},
           {"survival_wilson95", v.runs > 0 ? json::array({survival.lo, survival.hi}) : json(nullptr)},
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
          << ',' << fmt(rate, 4) << ',' << (v.runs ? fmt(survival.lo, 4) : "") << ','
          << (v.runs ? fmt(survival.hi, 4) : "") << ',' << s3(v.detection_latency_s) << ',' << v.detection_within << ','
          << s3(v.shutdown_s) << ',' << v.shutdown_within << ',' << s3(v.momentum_error_mean) << ','
          << (v.momentum_error_max.n ? fmt(v.momentum_error_max.max, 6) : "") << ','
          << (v.joint_error_mean.n ? fmt(v.joint_error_mean.mean, 6) : "") << ','
          << (v.joint_error_max.n ? fmt(v.joint_error_max.max, 6) : "") << ',' << v.false_alarms << ',' << v.qp_failures
          << ',' << v.qp_solves << ',' << s3(v.realtime_factor) << '\n';
    }
    agg["groups"].push_back(jg);
  }
  if (!report.envelope.empty()) agg["envelope"] = envelopeJson(campaign, report);
  if (!campaign.report.roc.sweep.empty()) {
    agg["roc_settings"] = {
        {"sweep", rs.roc.sweep}, {"healthy_cases", rs.roc.healthy_cases}, {"detect_within_s", rs.roc.detect_within_s}};
    agg["roc"] = rocJson(report);
  }
  agg["detection_latency"] = detectionLatencyJson(report);
  agg["landing"] = landingJson(report);
  if (!report.engines.empty()) agg["engines"] = engineJson(report);
  if (report.throughput) agg["throughput"] = throughputJson(*report.throughput);
  agg["figures_drawn"] = report.figures_drawn;
  agg["warnings"] = report.warnings;
  writeFileAtomically((fs::path(report.dir) / "aggregate.json").string(), agg.dump(2) + "\n");
  writeFileAtomically((fs::path(report.dir) / "aggregate.csv").string(), csv.str());
}

void writeSummary(const Campaign& campaign, const Report& report) {
  const ReportSettings& rs = campaign.report;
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
  md << engineMarkdown(campaign, report);
  html << engineHtml(campaign, report);
  md << envelopeMarkdown(campaign, report);
  md << detectionMarkdown(campaign, report);
  html << detectionHtml(campaign, report);
  md << landingMarkdown(report);
  html << landingHtml(report);
  if (report.throughput) md << throughputMarkdown(*report.throughput);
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
    row("survival rate (95 % Wilson interval)", "all flights completed", [](const VariantStats& v) {
      if (!v.runs) return std::string("–");
      const Rate r = wilson(v.survived, v.runs);
      return std::to_string(r.k) + "/" + std::to_string(r.n) + " = " + fmt(100.0 * r.p, 0) + " % [" +
             fmt(100.0 * r.lo, 0) + ", " + fmt(100.0 * r.hi, 0) + "] %";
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
}

}  // namespace jetsim::campaign::detail
