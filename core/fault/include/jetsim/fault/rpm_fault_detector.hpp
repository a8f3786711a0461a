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
// The detector sees only readings and the controller's own commands, never the injected faults.
// Nothing allocates after construction.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/signals/rpm_map.hpp"

namespace jetsim::fault {

struct DetectorSettings {
  double rpm_threshold = 3750.0;     // [RPM] on the window mean (the spec's config comment says N; it is RPM)
  double confirmation_time_s = 0.1;  // [s] the mean must stay above the threshold longer than this
  int window = 25;                   // samples in the moving mean (0.25 s at 100 Hz)
  double Ts = 0.01;                  // [s] control period, the integration step of T̂
  double alpha_air = signals::kAlphaAir;
  void validate() const;  // throws InputError naming the field
};

enum class JetStatus : int { Healthy = 0, Fault = 1, Off = 2 };

/// Internals of one jet's detector, for the log and the dashboard.
struct JetDiagnostics {
  double T_hat_N = 0.0;      // integrated command
  double rpm_meas = 0.0;     // measured (quantized) RPM
  double rpm_ref = 0.0;      // reference RPM from T̂
  double error = 0.0;        // e = |meas − ref|
  double window_mean = 0.0;  // ē (of the previous window)
  bool possible = false;     // ē above the threshold, confirmation running
  double t_start_s = 0.0;    // when the confirmation started
  JetStatus status = JetStatus::Healthy;
};

class RpmFaultDetector {
 public:
  RpmFaultDetector(const std::vector<model::Jet>& jets, const DetectorSettings& settings = {});

  /// Start of a run: T̂ = measured thrusts at t = 0, empty windows, all healthy.
  void reset(const Eigen::VectorXd& T_meas0_N);
  /// One control step at time t with the measured RPMs and the thrust-rate command the QP output at the
  /// previous step (before fault injection). At the first step after reset the command is not integrated.
  const std::vector<JetDiagnostics>& update(double t, const Eigen::VectorXd& rpm_meas,
                                            const Eigen::VectorXd& T_dot_cmd_prev_Nps);

  /// Re-arms jet k: healthy, no confirmation running, T̂ = the measured thrust T_meas_N, its window
  /// emptied (zeros, as at the start).
  void rearm(int k, double T_meas_N);

  const std::vector<JetDiagnostics>& diagnostics() const { return jets_; }
  JetStatus status(int k) const { return jets_[static_cast<std::size_t>(k)].status; }
  bool anyFault() const;
  const DetectorSettings& settings() const { return settings_; }

 private:
  DetectorSettings settings_;
  std::vector<signals::RpmMapCoefficients> map_;
  std::vector<double> T_max_;
  std::vector<JetDiagnostics> jets_;
  Eigen::MatrixXd window_;  // window × jets, ring buffer of the previous errors
  int head_ = 0;
  bool first_ = true;
};

}  // namespace jetsim::fault
