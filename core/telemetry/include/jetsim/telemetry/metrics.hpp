// The run's metrics as small units, each fed once per control step and each filling its part of the Summary
// (docs/architecture.md "Telemetry"): fault and detection tracking, error statistics, the ground phases, and
// the survival judgement. Each preallocates in its constructor; recording allocates nothing.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"
#include "jetsim/telemetry/frame.hpp"
#include "jetsim/telemetry/summary.hpp"

namespace jetsim::telemetry {

/// Every fault event of the run, and each detectable one's detection latencies and the false alarms (a
/// status ≠ 0 before the jet's first fault).
class DetectionTracker {
 public:
  DetectionTracker() : DetectionTracker(0, 0) {}
  DetectionTracker(int jets, std::size_t capacity);
  /// `detectable`: the event is a fault the detector should flag (not a `clear`).
  void recordFault(int jet, std::string_view kind, double t, bool detectable);
  /// The detector's status per jet at time t, and its capacity estimates (empty: none).
  void observe(double t, const Eigen::VectorXi& status, const Eigen::VectorXd& capacity = {});
  /// Onset of the earliest detectable fault; < 0 before any.
  double firstFaultTime() const { return first_fault_t_; }
  void fill(Summary& summary) const;

 private:
  std::vector<FaultRecord> faults_;
  std::vector<DetectionRecord> detection_;
  Eigen::VectorXd first_onset_;  // per jet, +inf until its first fault
  double first_fault_t_ = -1.0;
  long false_alarms_ = 0;
};

/// Momentum, joint, CoM and attitude error statistics and the controller's timing.
class ErrorStatistics {
 public:
  ErrorStatistics() : ErrorStatistics(0.0, 0, 100.0) {}
  /// `duration_s`: the timeline's length (the last-10-s means end there); `steps`: the run's control steps;
  /// `control_hz`: their rate. An open-ended run (duration +inf) keeps the last 10 s of errors in a ring and
  /// the timing percentiles over its last kTimingSamples steps, so that its memory is bounded.
  ErrorStatistics(double duration_s, long steps, double control_hz);
  void record(const TelemetryFrame& frame, double t, double first_fault_t);
  void fill(Summary& summary) const;

 private:
  static constexpr long kTimingSamples = 360000;  ///< an hour at 100 Hz
  double duration_s_;
  std::vector<double> qp_us_, step_us_;
  std::size_t timing_next_ = 0;                       ///< ring position once qp_us_ is full (open-ended)
  std::vector<std::pair<double, double>> last_ring_;  ///< (momentum, joint) errors of the last 10 s (open-ended)
  std::size_t last_next_ = 0, last_count_ = 0;
  double mom_max_after_ = 0.0, joint_max_after_ = 0.0;
  double mom_sum_last_ = 0.0, joint_sum_last_ = 0.0;
  long n_last_ = 0;
  double com_err_max_ = 0.0, att_err_max_ = 0.0;
};

/// Issue 30's definition of a landing (docs/ground.md "Landing measurements"): judged on the window
/// [touchdown + kWindowStart_s, touchdown + kWindowStart_s + kWindow_s); kWindow_s is also the "last second".
namespace landed {
inline constexpr double kWindowStart_s = 4.0;         ///< after the touchdown
inline constexpr double kWindow_s = 1.0;              ///< the window's length, and the run's "last second"
inline constexpr double kSoleLoadMin = 0.8;           ///< mean (F_z,L + F_z,R) / (m g), at least
inline constexpr double kEachSoleLoadMin = 0.2;       ///< mean F_z / (m g) of each sole, at least
inline constexpr double kJetThrustFractionMax = 0.1;  ///< every healthy jet's thrust / T_max, at most
inline constexpr double kComSpeedMax_mps = 0.02;      ///< CoM speed, at most
}  // namespace landed

/// The ground phases of a run with a ground (Summary::Ground): lift-off, feet slip while standing, the landing's
/// touchdown, time per contact phase after it, the worst contact-row violations, and the landing measurements
/// (the soles' load share, the healthy jets' thrust share, the CoM speed and `landed`).
class GroundMetrics {
 public:
  /// `sole_start`: the soles' positions at t = 0; `clearance0`: the lowest sole's height then; `weight_N`: m g of
  /// the controller's model; `thrust_max_N`: each jet's T_max.
  void start(bool started_on_ground, const Vec3 sole_start[2], double clearance0, double control_hz, double weight_N,
             const Eigen::VectorXd& thrust_max_N);
  /// One control step: contact phase (0 flight, 1 one foot, 2 both feet), whether a landing runs, the soles'
  /// positions and the lowest one's height, and the frame's sole tilt, CoM-sole offsets and measured row
  /// violation (`loaded`: a foot carried more than the contact load). The frame's feet wrenches, CoM, thrusts and
  /// statuses are taken as this step's (the session's are one control step older: docs/ground.md).
  void record(double t, int phase, bool landing, const Vec3& p_L, const Vec3& p_R, double clearance_m,
              const TelemetryFrame& frame, bool loaded);
  /// The contact QP's planned row violation of this step.
  void recordCommand(double row_violation);
  /// The ground block, with the last second's measurements of the steps recorded so far.
  Summary::Ground summary() const;

 private:
  struct Sample {
    double t = 0.0;
    double sole_load[2] = {0.0, 0.0};    // F_z / (m g), left and right
    std::optional<double> jet_fraction;  // largest healthy jet's thrust / T_max (none: no healthy jet)
    Vec3 com = Vec3::Zero();
    int phase = 0;
  };
  struct WindowStats {
    int n = 0;
    double sole_load[2] = {0.0, 0.0};
    std::optional<double> jet_fraction_max;
    double com_speed_mps = 0.0;
    bool both_feet = true;  // every sample in phase 2
  };
  /// The samples of the ring with t in [from, to).
  WindowStats window(double from, double to) const;

  Summary::Ground g_;
  double weight_N_ = 0.0;
  Eigen::VectorXd thrust_max_N_;
  std::vector<Sample> ring_;  // the last kWindow_s of samples (and one more), oldest at ring_next_ once full
  std::size_t ring_next_ = 0, ring_size_ = 0;
  bool landed_judged_ = false;
  Vec3 sole_start_[2] = {Vec3::Zero(), Vec3::Zero()};
  double control_hz_ = 100.0;
  double clearance_prev_ = 0.0;
  double descent_mps_[5] = {0.0, 0.0, 0.0, 0.0, 0.0};  // downward sole speed of the last 5 control steps
  int descent_next_ = 0;
  bool was_flying_ = false;
};

/// Why a frame breaks a survival limit (the first criterion that fails, with the time), or nothing; it keeps each
/// criterion's worst value for the summary (docs/campaign.md "Survival").
class SurvivalJudge {
 public:
  explicit SurvivalJudge(double z0, const SurvivalLimits& limits = {}) : z0_(z0) { survival_.limits = limits; }
  std::optional<std::string> judge(const TelemetryFrame& frame, double t);
  /// The reason when a body other than the feet touched the ground (recorded as the failed criterion).
  std::string bodyTouched(const std::string& body, double t);
  const Summary::Survival& summary() const { return survival_; }

 private:
  std::string fail(const char* criterion, double t, const std::string& what);
  double z0_;
  Summary::Survival survival_;
};

}  // namespace jetsim::telemetry
