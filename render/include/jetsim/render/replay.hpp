// Replaying a recorded run (`jetsim run --out DIR`): DIR/log.csv read by its header names (any column
// order) into TelemetryFrames, DIR/summary.json for the scenario name and the injected faults.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/render/scene.hpp"
#include "jetsim/telemetry/frame.hpp"

namespace jetsim::render {

struct RunLog {
  std::string scenario_name;                    ///< from summary.json (empty when absent)
  std::vector<FaultMark> faults;                ///< summary.json `faults`
  std::vector<telemetry::TelemetryFrame> frames;  ///< one per log row, in file order
  bool has_true_thrust = false;                 ///< the log carries thrust_true_N_k
};

/// Reads DIR/log.csv for `model`. Needed columns (the redraw set): t_s; base_x_m, base_y_m, base_z_m;
/// roll_deg, pitch_deg, yaw_deg; one position column per controlled joint (s_<joint>_rad, <joint>_rad,
/// q_<joint>, … or by 1-based index s_<k>_rad, joint_<k>_rad; _deg variants are converted); per jet k
/// (1-based) thrust_N_k and status_k. Optional: thrust_true_N_k, com_{x,y,z}_m, com_ref_{x,y,z}_m.
/// Throws InputError naming the directory/file and the missing columns.
RunLog readRunLog(const std::string& dir, const model::RobotModel& model);

/// Injected faults from a summary.json (empty when the file has none). Throws InputError on bad JSON.
std::vector<FaultMark> readSummaryFaults(const std::string& summary_path, std::string* scenario_name = nullptr);

/// The scenario file a run directory came from: DIR/scenario.json, or summary.json's scenario path/name
/// looked up as scenarios/<name>.json in the working directory, the run directory's ancestors and the
/// running program's ancestors.
std::optional<std::string> findRunScenario(const std::string& dir);

}  // namespace jetsim::render
