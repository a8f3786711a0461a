// The report's pieces shared by report.cpp and its report_*.cpp (docs/campaign.md "The report").
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "jetsim/campaign/campaign.hpp"
#include "jetsim/campaign/report.hpp"

namespace jetsim::campaign::detail {

inline constexpr double kGrid = 0.01;  // common resampling grid [s]
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The columns of one run's log.csv that the report needs, on the 10 ms grid (NaN after the run ended).
struct RunCurves {
  std::vector<std::vector<double>> thrust;        // per jet
  std::vector<double> momentum, joint;            // ‖(l̃, k̃)‖, ‖s − s_d‖
  std::vector<double> rpm_meas, rpm_ref, status;  // of the faulty jet
};

/// v with `digits` decimals ("NaN" when not finite).
std::string fmt(double v, int digits = 3);
/// The colour of variant v in the figures and the tables.
const char* color(std::size_t v);

// report_figures.cpp
/// Runs `program script` in `dir` with its output in log; true on exit status 0.
bool runGnuplot(const std::string& program, const std::string& dir, const std::string& script, const std::string& log,
                std::string& error);
/// Writes the group's runs, resampled, as report_dir/data/<group>.dat; returns that name relative to report_dir.
std::string writeGroupData(const std::string& report_dir, const std::string& group, const Case& kase,
                           const std::vector<std::vector<RunCurves>>& curves, int n_jets, std::size_t n_grid);
/// Appends the group's figures (thrust, momentum, joint, detection) to the script gp, drawn from data_name, and
/// their names to g.figures. rep_seed: the lowest seed of each variant.
void writeGroupFigures(std::ostream& gp, GroupStats& g, const Case& kase, const std::string& data_name,
                       const std::vector<std::string>& jets, const std::vector<std::uint64_t>& rep_seed,
                       double duration, double t_fault);

// report_envelope.cpp
/// The survival counts of every case × variant on each envelope axis, judged against the promise.
std::vector<EnvelopeCurve> envelopeCurves(const Campaign& campaign, const std::vector<GroupStats>& groups);
/// DIR/throughput.json summed over invocations (nullopt when absent; a warning when unreadable).
std::optional<Throughput> readThroughput(const std::string& campaign_dir, std::vector<std::string>& warnings);
/// One figure per axis (rate with its interval against the perturbation) appended to gp; data/envelope-*.dat.
void writeEnvelopeFigures(std::ostream& gp, const Campaign& campaign, Report& report);
nlohmann::json envelopeJson(const Campaign& campaign, const Report& report);
nlohmann::json throughputJson(const Throughput& t);
/// summary.md's sections (empty when there is nothing to say).
std::string envelopeMarkdown(const Campaign& campaign, const Report& report);
std::string throughputMarkdown(const Throughput& t);

// report_detection.cpp
/// A table as rows of cells: the first row is the header.
using Table = std::vector<std::vector<std::string>>;
std::string markdownTable(const Table& t);
std::string htmlTable(const Table& t);
std::string escapeHtml(const std::string& s);
/// "k/n = p [lo, hi]" with the 95 % Wilson interval ("–" when n = 0).
std::string rateText(long k, long n);
/// The run's summary.json, or nullopt when it is missing or unreadable (a missing result is never a success).
std::optional<nlohmann::json> readSummary(const std::string& campaign_dir, const Run& run);
/// The q-quantile of sorted values, linear between order statistics (position (n − 1) q).
double quantile(const std::vector<double>& sorted, double q);
/// report.roc (report.roc) and the detection latency rows (report.detection_latency) from the runs' summaries;
/// report.groups must be filled.
void detectionStats(const std::string& campaign_dir, const Campaign& campaign, const std::vector<Run>& runs,
                    Report& report);
/// report/roc.csv, data/roc.dat and the ROC figure appended to gp (its name in report.roc_figures).
void writeRocFiles(std::ostream& gp, const Campaign& campaign, Report& report);
nlohmann::json rocJson(const Report& report);
nlohmann::json detectionLatencyJson(const Report& report);
/// summary.md's and index.html's detection sections: the ROC (with report.roc) and the latency table.
std::string detectionMarkdown(const Campaign& campaign, const Report& report);
std::string detectionHtml(const Campaign& campaign, const Report& report);

// report_landing.cpp
/// The landing rows (report.landing) from the runs' summaries; report.groups must be filled.
void landingStats(const std::string& campaign_dir, const std::vector<Run>& runs, Report& report);
nlohmann::json landingJson(const Report& report);
/// summary.md's and index.html's landing section (empty without a row).
std::string landingMarkdown(const Report& report);
std::string landingHtml(const Report& report);

// report_engines.cpp
/// The engine rows (report.engines), only when some run's summary names an engine other than Bullet; report.groups,
/// report.detection_latency and report.landing must be filled.
void engineStats(const std::string& campaign_dir, const std::vector<Run>& runs, Report& report);
nlohmann::json engineJson(const Report& report);
/// summary.md's and index.html's engine section (empty without a row).
std::string engineMarkdown(const Campaign& campaign, const Report& report);
std::string engineHtml(const Campaign& campaign, const Report& report);

// report_tables.cpp
/// report.dir/aggregate.json and aggregate.csv.
void writeAggregate(const Campaign& campaign, const Report& report);
/// report.dir/summary.md and index.html: one table per group, the paper's values next to each variant.
void writeSummary(const Campaign& campaign, const Report& report);

}  // namespace jetsim::campaign::detail
