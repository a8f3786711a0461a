// Aggregation of a campaign directory into DIR/report/: per-case statistics (aggregate.json, aggregate.csv),
// the runs' logs resampled on the common 10 ms grid (data/<group>.dat), figures drawn by gnuplot (PNG and
// SVG, from the scripts written next to them), summary.md and index.html (docs/campaign.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace jetsim::campaign {

/// n values and their mean, min and max (n = 0: no value).
struct Stat {
  int n = 0;
  double mean = 0.0, min = 0.0, max = 0.0;
  void add(double v);
  void finish();  ///< turns the running sum into the mean
  double sum = 0.0;
};

struct VariantStats {
  std::string variant, title;
  int runs = 0;      ///< in the campaign
  int complete = 0;  ///< with a summary.json
  int survived = 0, errors = 0;
  std::vector<std::string> failures;              ///< "run: reason" of runs that did not survive or threw
  Stat detection_latency_s;                       ///< status 1 time − fault time
  Stat shutdown_s;                                ///< status 2 time − fault time
  int detection_within = 0, shutdown_within = 0;  ///< runs inside the paper's value ± tolerance
  int detected = 0;                               ///< runs with a status-1 time
  Stat momentum_error_mean;                       ///< per run: mean ‖(l̃, k̃)‖ over the post-fault window
  Stat momentum_error_max;                        ///< per run: summary momentum_error_max_after_fault
  Stat joint_error_mean;                          ///< per run: mean ‖s − s_d‖ over the post-fault window [rad]
  Stat joint_error_max;                           ///< per run: summary joint_error_max_after_fault [rad]
  Stat realtime_factor;
  long qp_failures = 0, qp_solves = 0, false_alarms = 0;
};

struct GroupStats {
  std::string group, case_name, title;
  std::vector<std::string> sweep_labels;
  std::optional<double> fault_t_s;
  int faulty_jet = -1;
  std::vector<VariantStats> variants;
  std::vector<std::string> figures;  ///< base names (without .png/.svg) under report/
};

/// One case × variant on one envelope axis: the survival counts at each point (docs/campaign.md "The envelope").
struct EnvelopePoint {
  std::string label;
  double value = 0.0;  ///< numeric axes
  bool nominal = false;
  long survived = 0, runs = 0;  ///< every run of the point's groups counts in runs
};

struct EnvelopeCurve {
  std::string axis, case_name, case_title, variant, variant_title;
  std::vector<EnvelopePoint> points;  ///< numeric: by value; categorical: in sweep order, nominal first
  /// Numeric: the widest interval around the nominal whose points all have a lower bound ≥ the promise
  /// (none when the nominal point itself falls short or was not run).
  std::optional<double> inside_from, inside_to;
  std::vector<std::string> inside_labels;  ///< categorical: the points whose lower bound is ≥ the promise
};

/// One point of the detector's ROC (report.roc, docs/campaign.md "Detection"): the healthy runs at the point and how
/// many raised a false alarm, the fault runs and how many had their first fault flagged within detect_within_s. A run
/// without summary.json counts as a false alarm (healthy) or as not detected (fault): a missing result never helps.
struct RocPoint {
  std::string label;
  std::optional<double> value;  ///< the point's number (its value, or its one key's value when that is a number)
  long healthy_runs = 0, false_alarm_runs = 0;
  long fault_runs = 0, detected = 0;
};

/// One report section and variant with a fault: how the detector met its first fault (docs/campaign.md "Detection").
struct DetectionLatencyRow {
  std::string group, case_name, variant;
  std::string fault;  ///< kind(s) of the first fault, a partial loss with its fraction
  int runs = 0;       ///< every run, with or without summary.json
  int detected = 0;   ///< runs whose first detection entry has a latency_s
  std::optional<double> latency_median_s, latency_p90_s, latency_max_s;  ///< over the detected runs
  int first_status[5] = {0, 0, 0, 0, 0};                                 ///< runs whose first status is 1 … 5
  Stat capacity_fraction;  ///< estimated_capacity_fraction over the runs that have one
};

/// One report section and variant whose runs touched down (docs/campaign.md "Landing"): issue 30's landing
/// measurements from the summaries' `ground` blocks.
struct LandingRow {
  std::string group, case_name, variant;
  int runs = 0;        ///< every run, with or without summary.json: the landed rate's denominator
  int touchdowns = 0;  ///< runs whose ground block has a touchdown_t_s
  int landed = 0;      ///< runs whose ground block has landed true
  /// The median and the worst value over the runs with a touchdown that report the key (n of them).
  struct Spread {
    int n = 0;
    std::optional<double> median, worst;
  };
  Spread sole_load;      ///< final_sole_load_fraction, worst: the lowest
  Spread jet_thrust;     ///< final_jet_thrust_fraction_max, worst: the highest
  Spread com_speed_mps;  ///< final_com_speed_mps, worst: the highest
  Spread airborne_s;     ///< airborne_after_touchdown_s, worst: the highest
};

/// One report section and variant beside the physics engine its runs flew (docs/campaign.md "Sim-to-sim").
struct EngineRow {
  std::string group, case_name, variant, title;
  std::vector<std::string> engines;  ///< summary.json `engine` of its runs, in first-seen order (none: no summary says)
  int runs = 0;                      ///< every run, with or without summary.json: each rate's denominator
  int survived = 0;
  bool faulty = false;       ///< the section has a detection latency row (a fault)
  int detected = 0;          ///< runs whose first detection entry has a latency_s
  int detection_within = 0;  ///< runs detected within the paper's value ± tolerance
  std::optional<double> latency_median_s, latency_max_s;
  Stat momentum_error_mean;  ///< per run: mean ‖(l̃, k̃)‖ over the post-fault window
  bool landing = false;      ///< some variant of the section touched down: `landed` counts
  int landed = 0;            ///< runs whose ground block has landed true
};

/// How fast the runs went, from DIR/throughput.json (docs/campaign.md "Throughput").
struct Throughput {
  int invocations = 0, max_jobs = 0;
  long executed = 0;
  double wall_s = 0.0;      ///< Σ invocation wall time
  double core_s = 0.0;      ///< Σ jobs × invocation wall time
  double run_wall_s = 0.0;  ///< Σ run wall time
  double run_cpu_s = 0.0;   ///< Σ run CPU time (the worker thread's)
  double runsPerCoreMinute() const { return core_s > 0.0 ? 60.0 * static_cast<double>(executed) / core_s : 0.0; }
  /// Σ run CPU ÷ (jobs × wall): the --jobs scaling efficiency against a serial run taking its CPU time.
  double scalingEfficiency() const { return core_s > 0.0 ? run_cpu_s / core_s : 0.0; }
};

struct ReportOptions {
  bool figures = true;  ///< run gnuplot
  std::string gnuplot;  ///< program; empty: $JETSIM_GNUPLOT or "gnuplot"
};

struct Report {
  std::string dir;  ///< DIR/report
  std::vector<GroupStats> groups;
  std::vector<EnvelopeCurve> envelope;
  std::vector<std::string> envelope_figures;  ///< base names under report/, one per axis
  std::vector<RocPoint> roc;                  ///< report.roc's sweep points, in sweep order (empty without report.roc)
  std::vector<std::string> roc_figures;       ///< "roc" when the ROC has a point to draw
  std::vector<DetectionLatencyRow> detection_latency;
  std::vector<LandingRow> landing;  ///< sections and variants with a touchdown, in the report's order
  std::vector<EngineRow> engines;   ///< every section and variant, when some run flew another engine than Bullet
  std::optional<Throughput> throughput;
  bool figures_drawn = false;
  std::vector<std::string> warnings;
};

/// Reads DIR/campaign.json and the runs and writes DIR/report/. Throws InputError when DIR is not a
/// campaign directory; a missing or unreadable run is counted, never fatal.
Report writeReport(const std::string& dir, const ReportOptions& options = {});

}  // namespace jetsim::campaign
