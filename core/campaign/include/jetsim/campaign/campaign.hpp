// Campaigns: many runs of scenario variants × seeds × parameter sweeps, executed in parallel, each written
// to its own run directory as `jetsim run` writes one (docs/campaign.md).
//
// File form (format "jetsim-campaign/1"; unknown keys are errors naming the file and key path):
//   {
//     "format": "jetsim-campaign/1",          (required)
//     "name": "icra2023",                     text (default: the file name without extension)
//     "description": "...",                   text, ignored
//     "cases": [                              (required, ≥ 1) one report section each
//       {"name": "right-arm",                 (required) [A-Za-z0-9_-]+, unique
//        "title": "Right arm jet fault",      text for the report (default: name)
//        "variants": [                        (required, ≥ 1) compared in the report's figures
//          {"name": "without-references",     (required) [A-Za-z0-9_-]+, unique in the case
//           "title": "without references",    text (default: name)
//           "scenario": "scenarios/paper-right-arm-fault.json",   (required) relative to the project
//                                             root (nearest ancestor of the campaign file holding it)
//           "set": ["key.path=value", ...]}]}],   overrides of this variant only
//     "seeds": [1, 2, 3] | {"from": 1, "to": 10},   (required) integers ≥ 0
//     "set": ["duration_s=20", ...],          overrides of every run (before the variant's)
//     "sweeps": [                             cartesian product, in order; each point is one more override set
//       {"name": "fault_t", "key": "faults.0.t_s", "values": [14, 15]},      one key, JSON values
//       {"name": "kind", "points": [{"label": "partial50",
//                                    "set": {"faults.0.kind": "partial", "faults.0.fraction": 0.5}}]}],
//                                             a point may sit on an envelope axis: "axis": "mass_scale",
//                                             "value": 1.05 (numeric axes) or just "axis" (categorical ones);
//                                             "nominal": true puts it on every axis at the axis's nominal
//     "report": {"post_fault_window_s": 20,   window after the fault for the error statistics (default 20)
//                "group_figures": true,       each group's curves (false: tables and envelope only)
//                "envelope": {"promise": 0.9, the robustness envelope (docs/campaign.md "The envelope")
//                             "axes": [{"name": "mass_scale", "title": "mass scale", "unit": "x",
//                                       "nominal": 1.0} | {"name": "fault_time", "categorical": true}]},
//                "roc": {"sweep": "threshold",   the detector's ROC over one sweep (docs/campaign.md "Detection")
//                        "healthy_cases": ["hover"], cases without a fault: their runs give the false alarms
//                        "detect_within_s": 1.0},    a fault run is a detection when latency_s ≤ this (default 1)
//                "paper": {"detection_s": 0.3, "shutdown_s": 0.8, "survival_rate": 1.0},
//                "detection_tolerance_s": 0.06, "shutdown_tolerance_s": 0.10}
//   }
// Expansion (deterministic): for each case, each sweep point (cartesian, first sweep slowest), each
// variant, each seed → one Run named "<case>[--<sweep>=<label>...]--<variant>--seed<NN>". Overrides of a run,
// in order: campaign "set", sweep points, variant "set", "seed=N". Every run is checked by loading its
// scenario when the campaign is loaded, so a bad key fails before anything runs.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace jetsim::campaign {

struct Variant {
  std::string name, title;
  std::string scenario;  ///< resolved path
  std::vector<std::string> set;
};

struct Case {
  std::string name, title;
  std::vector<Variant> variants;
};

struct SweepPoint {
  std::string label;
  std::vector<std::string> set;  ///< "key=value" overrides
  std::string axis;              ///< the envelope axis it samples ("" : none)
  std::optional<double> value;   ///< its position on a numeric axis
  bool nominal = false;          ///< the unperturbed point, on every axis at the axis's nominal value
};

struct Sweep {
  std::string name;
  std::vector<SweepPoint> points;
};

/// One perturbation the envelope sweeps: numeric (value, nominal) or categorical (labels).
struct EnvelopeAxis {
  std::string name, title, unit;
  bool categorical = false;
  double nominal = 0.0;
};

struct EnvelopeSettings {
  double promise = 0.9;            ///< a point is inside the envelope when its survival rate's lower bound is ≥ this
  std::vector<EnvelopeAxis> axes;  ///< empty: no envelope in the report
};

/// report.roc: false-alarm and detection rates at each point of one sweep (docs/campaign.md "Detection").
struct RocSettings {
  std::string sweep;                       ///< a sweep of the campaign ("": no ROC in the report)
  std::vector<std::string> healthy_cases;  ///< runs of these cases count false alarms, the others detections
  double detect_within_s = 1.0;            ///< a fault run is detected when its first latency_s ≤ this
};

struct ReportSettings {
  EnvelopeSettings envelope;
  RocSettings roc;
  bool group_figures = true;  ///< thrust, momentum, joint and detection figures of every group
  double post_fault_window_s = 20.0;
  double paper_detection_s = 0.3, paper_shutdown_s = 0.8, paper_survival_rate = 1.0;
  double detection_tolerance_s = 0.06, shutdown_tolerance_s = 0.10;
};

struct Campaign {
  std::string source;  ///< file it came from
  std::string name;
  std::vector<Case> cases;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> set;
  std::vector<Sweep> sweeps;
  ReportSettings report;
};

/// One run of the expanded campaign.
struct Run {
  int index = 0;      ///< position in the expansion
  std::string name;   ///< directory name under DIR/runs/
  std::string group;  ///< report section: "<case>[--<sweep>=<label>...]"
  std::string case_name, variant;
  std::vector<std::string> sweep_labels;  ///< "<sweep>=<label>" per sweep
  std::uint64_t seed = 0;
  std::string scenario;  ///< resolved scenario path
  std::vector<std::string> overrides;
};

/// Reads and checks a campaign file (and every run's scenario with its overrides). Throws InputError
/// "FILE: key.path: what". `extra_set` are appended to the campaign's "set" (command-line --set).
Campaign loadCampaign(const std::string& path, const std::vector<std::string>& extra_set = {});
/// Same from JSON text; `base_dir` is where scenario path resolution starts.
Campaign parseCampaign(const std::string& json_text, const std::string& source, const std::string& base_dir,
                       const std::vector<std::string>& extra_set = {}, bool check_scenarios = true);

/// Every run, in expansion order.
std::vector<Run> expand(const Campaign& campaign);

struct Shard {
  int index = 0, count = 1;  ///< 0 ≤ index < count
};
/// "I/N" → Shard; throws InputError naming `where` on bad text.
Shard parseShard(const std::string& text, const std::string& where = "--shard");
/// The runs of one shard: those whose expansion index ≡ shard.index (mod shard.count).
std::vector<Run> shardRuns(const std::vector<Run>& runs, Shard shard);

/// Outcome of one run as recorded in DIR/campaign.json.
enum class RunStatus { Pending, Survived, Failed, Error };
const char* toString(RunStatus status);

struct RunOutcome {
  RunStatus status = RunStatus::Pending;
  std::string message;  ///< failure reason or exception text
  double wall_time_s = 0.0;
  double cpu_time_s = 0.0;  ///< of the worker thread while it ran this run (throughput.json)
  bool skipped = false;     ///< complete before this invocation (resume)
};

struct RunnerOptions {
  int jobs = 0;  ///< worker threads; ≤ 0: the machine's cores
  Shard shard;
  bool progress = true;  ///< progress bar (a line per run when stderr is not a terminal)
  bool mcap = true;      ///< each run also writes run.mcap (docs/mcap.md "Recordings")
  /// Test hook: called by a worker before it runs `run`; an exception thrown here is recorded as that
  /// run's error.
  std::function<void(const Run&)> before_run;
  /// Stop starting new runs once this many runs were executed in this invocation (< 0: no limit).
  int max_runs = -1;
};

struct CampaignResult {
  std::vector<Run> runs;  ///< of this shard
  std::vector<RunOutcome> outcomes;
  int executed = 0, skipped = 0, survived = 0, failed = 0, errors = 0;
  double wall_time_s = 0.0;
};

/// Runs (or resumes) the campaign's shard into `out_dir`: DIR/runs/<name>/{run.json, log.csv, run.mcap, summary.json}
/// (summary.json written last, atomically: its presence marks the run complete; complete runs are skipped),
/// DIR/runs/<name>/error.txt for a run that threw, DIR/campaign.json with every run's status (rewritten
/// atomically after each run), DIR/throughput.json with one entry appended per invocation (jobs, runs executed,
/// wall time, the runs' wall and CPU time: docs/campaign.md "Throughput"). Throws InputError when DIR holds a
/// different campaign or shard.
CampaignResult runCampaign(const Campaign& campaign, const std::string& out_dir, const RunnerOptions& options);

/// Copies the runs of shard directories into `out_dir` (checking they are shards of the same campaign)
/// and writes its campaign.json. Returns the campaign definition read from the shards.
struct MergeResult {
  int runs = 0, complete = 0, missing = 0;
};
MergeResult mergeShards(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

/// Writes `text` to `path` through a temporary file in the same directory and a rename.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace jetsim::campaign
