// RPM residual fault detector (controller-spec §3; paper §IV-A). Per jet k, every control step:
//   T̂_k(t)       = clamp(T̂_k(t − Ts) + Ts·Ṫ*_k(t − Ts), 0, T_max,k),  T̂_k(0) = T_meas,k(0)
//                  (the QP's command, integrated and saturated like the turbine it mirrors, spec §2.1. The
//                  spec's integrator has no clamp; without it, a healthy jet running at T_max is declared
//                  faulty: docs/decisions/005-detector-deviations.md)
//   RPM_ref,k(t) = 1000·ω_k(T̂_k(t))                                       (static map, not quantized)
//   e_k          = |RPM_meas,k − RPM_ref,k|                                (RPM_meas quantized by the sensor)
//   ē_k          = mean of the window of the 25 PREVIOUS errors (zeros at start)
//   status_k     = 0, or 1 ("fault") once ē_k > 3750 RPM has held for more than 0.1 s (strict), or 2
//                  ("off") when, in addition, RPM_meas,k ≤ 0; recomputed from scratch every step, except
//                  that a jet that was off stays off while its RPM still reads ≤ 0 (below).
// Second deviation from the spec, a consequence of the first: a jet declared off keeps status 2 while its
// measured RPM stays at 0. With the clamp, T̂ of the dead jet reaches 0, its RPM error vanishes, and a status
// recomputed from scratch would flap between 2 and 0 (docs/decisions/005-detector-deviations.md). A turbine
// reading 0 RPM is off whatever its reference says; once its RPM rises again the spec's rule applies again. A
// jet that is off gets no thrust from the controller, so its RPM cannot rise by itself: rearm(k) is the operator
// re-arming the monitoring of a restarted turbine (the session calls it when a `clear` fault event is applied to
// that jet: the operator's action, not the detector looking at the injected fault).
// Two extensions, both settings (docs/architecture.md "Engine-aware detection and control"):
//  * model = engine: T̂ is the identified engine model of spec §2.3 driven through its thrust-rate tracker by the
//    same commands, integrated at the physics step, so that a healthy engine's lag is not a residual; ē is then
//    |mean of the signed residuals| and the threshold engine_rpm_threshold (noise averages out);
//  * isolation: from the measured thrust, a failed RPM sensor (status 3), a partial loss with its capacity
//    (status 4) and a stuck turbine (status 5) are told apart from a loss (statuses 1, 2). The paper's residual
//    test stays the trigger, so a shutdown is declared at the same step as without isolation.
// The detector sees only readings and the controller's own commands, never the injected faults.
// Nothing allocates after construction.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/signals/engine_model.hpp"
#include "jetsim/signals/jet_status.hpp"
#include "jetsim/signals/rpm_map.hpp"

namespace jetsim::fault {

/// What T̂ follows: the paper's integrator of the commanded rate, or the identified engine under its tracker.
enum class ThrustPrediction { Ideal, Engine };

struct DetectorSettings {
  double rpm_threshold = 3750.0;     // [RPM] on the window mean (the spec's config comment says N; it is RPM)
  double confirmation_time_s = 0.1;  // [s] the mean must stay above the threshold longer than this
  int window = 25;                   // samples in the moving mean (0.25 s at 100 Hz)
  double Ts = 0.01;                  // [s] control period, the integration step of T̂
  double alpha_air = signals::kAlphaAir;

  ThrustPrediction model = ThrustPrediction::Ideal;  // the spec's detector
  double engine_rpm_threshold = 500.0;               // [RPM] replaces rpm_threshold with the engine model
  int engine_substeps = 10;                          // engine: integration steps per control step (the plant's)
  signals::ThrustRateTracker tracker;                // engine: the turbines' thrust-rate tracker

  bool isolation = false;                  // off: the paper's statuses 0–2 only
  double sensor_threshold_rpm = 3750.0;    // [RPM] window mean of |RPM_meas − RPM(T_meas)| for a sensor fault
  double freeze_threshold_rpm = 1000.0;    // [RPM] RPM(T_meas) moved this far while the reading stayed constant
  double capacity_min = 0.2;               // a capacity below this is a loss (status 1), not a degraded jet
  double capacity_healthy = 0.95;          // a capacity above this is no turbine fault
  double capacity_fall_rate_per_s = 0.2;   // [1/s] a capacity falling faster is a loss in progress
  double stuck_thrust_tolerance_N = 1.0;   // [N] the measured thrust (mean of 5) stayed within this ...
  double stuck_command_change_N = 3.0;     // [N] ... while T̂ moved more than this: stuck
  double capacity_filter_time_s = 0.5;     // [s] a degraded jet's capacity follows T_meas/T̂ at this time constant
  void validate() const;  // throws InputError naming the field
};

using signals::JetStatus;

/// Internals of one jet's detector, for the log and the dashboard.
struct JetDiagnostics {
  double T_hat_N = 0.0;      // the healthy turbine's expected thrust from the commands (ideal or engine model)
  double rpm_meas = 0.0;     // measured (quantized) RPM
  double rpm_ref = 0.0;      // reference RPM from T̂
  double error = 0.0;        // e = |meas − ref|
  double window_mean = 0.0;  // ē (of the previous window)
  bool possible = false;     // ē above the threshold, confirmation running
  double t_start_s = 0.0;    // when the confirmation started
  JetStatus status = JetStatus::Healthy;
  // isolation only
  double thrust_meas = 0.0;        // [N] measured thrust
  double consistency_error = 0.0;  // |RPM_meas − RPM(T_meas)| [RPM]
  double capacity = 1.0;           // estimated share of T̂ the jet delivers (1 healthy; status 4: its estimate)
  bool sensor_possible = false;    // the consistency mean above sensor_threshold_rpm, confirmation running
  double sensor_t_start_s = 0.0;
};

class RpmFaultDetector {
 public:
  RpmFaultDetector(const std::vector<model::Jet>& jets, const DetectorSettings& settings = {});

  /// Start of a run: T̂ = measured thrusts at t = 0, empty windows, all healthy.
  void reset(const Eigen::VectorXd& T_meas0_N);
  /// One control step at time t with the measured RPMs and the thrust-rate command the QP output at the
  /// previous step (before fault injection). At the first step after reset the command is not integrated.
  /// Isolation needs the measured thrusts: without them (this overload) it is skipped.
  const std::vector<JetDiagnostics>& update(double t, const Eigen::VectorXd& rpm_meas,
                                            const Eigen::VectorXd& T_dot_cmd_prev_Nps);
  /// The same with the measured thrusts, which isolation reads.
  const std::vector<JetDiagnostics>& update(double t, const Eigen::VectorXd& rpm_meas, const Eigen::VectorXd& thrust_meas,
                                            const Eigen::VectorXd& T_dot_cmd_prev_Nps);

  /// Re-arms jet k: healthy, no confirmation running, T̂ = the measured thrust T_meas_N (the engine model's Ṫ
  /// = the last command inside the engine's rate envelope), its windows emptied (zeros, as at the start).
  void rearm(int k, double T_meas_N);

  const std::vector<JetDiagnostics>& diagnostics() const { return jets_; }
  JetStatus status(int k) const { return jets_[static_cast<std::size_t>(k)].status; }
  bool anyFault() const;
  const DetectorSettings& settings() const { return settings_; }

 private:
  static constexpr int kHistory = 32;  // samples of measured and expected thrust kept for isolation

  const std::vector<JetDiagnostics>& step(double t, const Eigen::VectorXd& rpm_meas, const Eigen::VectorXd* thrust_meas,
                                          const Eigen::VectorXd& T_dot_cmd_prev_Nps);
  bool held(bool above, double t, bool& running, double& t_start) const;
  void predict(std::size_t k, double T_dot_cmd);
  void isolate(std::size_t k, double t, JetStatus paper, bool confirmed, double rpm_thrust);
  JetStatus classifyTurbineFault(std::size_t k) const;
  double historyMean(const Eigen::MatrixXd& h, int k, int count) const;

  DetectorSettings settings_;
  std::vector<signals::RpmMapCoefficients> map_;
  std::vector<signals::EngineCoefficients> engine_;
  std::vector<double> T_max_;
  std::vector<JetDiagnostics> jets_;
  std::vector<signals::EngineState> engine_state_;
  std::vector<double> last_cmd_;
  Eigen::MatrixXd window_;         // window × jets, ring buffer of the previous errors
  Eigen::MatrixXd sensor_window_;  // window × jets, the previous consistency errors (isolation)
  Eigen::MatrixXd T_meas_hist_, T_hat_hist_;  // kHistory × jets, the measured and expected thrusts (isolation)
  std::vector<char> sensor_failed_;              // latched until re-armed
  std::vector<double> frozen_rpm_, frozen_ref_;  // the reading held and RPM(T_meas) when it began (freeze test)
  std::vector<int> frozen_count_;
  std::vector<int> filled_;  // history samples per jet since its reset or re-arm
  std::vector<int> since_onset_;  // samples since the residual test's mean first exceeded the threshold
  std::vector<double> stuck_T_meas_, stuck_T_hat_;  // the filtered thrust and T̂ when the thrust last moved
  int head_ = 0;
  int hist_head_ = 0;
  bool first_ = true;
};

}  // namespace jetsim::fault
