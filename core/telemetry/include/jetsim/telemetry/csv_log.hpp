// The 100 Hz telemetry log (log.csv) of a run.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/telemetry/frame.hpp"

namespace jetsim::telemetry {

/// Writes TelemetryFrames as CSV rows. Columns: t_s; per jet k (1-based in the names) thrust_N_k,
/// thrust_rate_cmd_Nps_k, rpm_meas_k, rpm_ref_k, window_mean_rpm_k, status_k; linear_momentum_error,
/// angular_momentum_error, joint_error_rad, com_{x,y,z}_m, com_ref_{x,y,z}_m, roll/pitch/yaw_deg and
/// their _ref, weight_momentum, qp_status, qp_iterations, qp_solve_us, controller_step_us; then what a
/// replay needs to redraw the robot: base_{x,y,z}_m, thrust_true_N_k per jet, and per controlled joint
/// (when names are given) q_<name>_rad and q_ref_<name>_rad; then the ground's columns (docs/ground.md, "Logs")
/// the controller's wrench estimate, wrench_est_{fx,fy,fz}_N and wrench_est_{tx,ty,tz}_Nm, each jet's capacity
/// estimate capacity_k (docs/architecture.md "Jet statuses"), and last the soles' measured F_z / (m g),
/// sole_load_fraction_left and sole_load_fraction_right (docs/ground.md "Logs").
/// write() formats with fprintf into the stream's buffer (no allocation).
class CsvLog {
 public:
  /// Opens (truncates) the file and writes the header. Throws InputError when it cannot be opened. `weight_N`: m g,
  /// the soles' load share's denominator (≤ 0: those columns read 0).
  CsvLog(const std::string& path, int n_jets, double weight_N, const std::vector<std::string>& joint_names = {});
  /// Same with the robot's jets, controlled joints and weight (its mass times `gravity`).
  CsvLog(const std::string& path, const model::RobotModel& robot, double gravity);
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;
  void write(const TelemetryFrame& frame);
  void close();
  /// Bounds the log for a run without an end (docs/server.md "Open-ended runs"): once the file holds
  /// `max_bytes` (checked every 16 rows), it is renamed to `<name>.1.csv` (replacing the part before) and a new file
  /// with the header begins, so the log never takes more than about 2 × max_bytes. 0 (the default): unbounded.
  void rotateAt(std::size_t max_bytes);
  /// How many times the log was rotated.
  int rotations() const { return rotations_; }

 private:
  void writeHeader();
  void rotate();
  std::FILE* file_ = nullptr;
  std::string path_, rotated_path_;
  std::vector<std::string> joint_names_;
  std::size_t max_bytes_ = 0;
  static constexpr long kRowsPerSizeCheck = 16;
  long rows_ = 0;
  int rotations_ = 0;
  int n_jets_ = 0;
  int n_joints_ = 0;
  double weight_N_ = 0.0;
};

}  // namespace jetsim::telemetry
