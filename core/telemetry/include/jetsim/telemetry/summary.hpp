// The result of a run (summary.json, the `jetsim run` contract) and the records it is made of.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace jetsim::telemetry {

struct FaultRecord {
  int jet = 0;
  std::string kind;
  double t_s = 0.0;
};

/// When a jet's detector first flagged it (any status other than 0: the paper's 1, or 3–5 of fault isolation;
/// signals/jet_status.hpp) and first reported 2 (off), the first and the latest status, and a degraded jet's
/// capacity estimate; the session and the service latch their detection latencies with it.
struct DetectionLatch {
  std::optional<double> status1_t_s, status2_t_s;
  int first_status = 0, final_status = 0;
  std::optional<double> estimated_capacity_fraction;  ///< the latest estimate while the jet was degraded (status 4)
  void observe(double t, int status, double capacity = 1.0) {
    if (status != 0 && !status1_t_s) {
      status1_t_s = t;
      first_status = status;
    }
    if (status == 2 && !status2_t_s) status2_t_s = t;
    final_status = status;
    if (status == 4) estimated_capacity_fraction = capacity;
  }
};

/// A fault's detection: the latch from the fault's onset on.
struct DetectionRecord : DetectionLatch {
  int jet = 0;
  double onset_s = 0.0;
};

/// The survival limits of a run (scenario keys survival.*; docs/campaign.md "Survival" for the defaults).
struct SurvivalLimits {
  double attitude_error_deg = 60.0;  ///< angle of R_dᵀ R_B, yaw included
  double angular_rate_radps = 3.0;   ///< ‖ω_B‖
  double com_error_m = 0.5;          ///< ‖p_G − p_d‖
  double tilt_deg = 45.0;            ///< |roll|, |pitch|
  double com_drop_m = 2.0;           ///< below the initial CoM height
};

/// Result of a run (the runner writes it as summary.json).
struct Summary {
  std::string scenario;
  std::uint64_t seed = 0;
  std::string engine = "bullet";  ///< the physics engine behind the plant (world.engine)
  double sim_duration_s = 0.0;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;
  bool survived = false;
  std::optional<std::string> failure_reason;
  /// Each survival criterion's limit and worst value over the run, and which one failed when (summary.json
  /// `survival`).
  struct Survival {
    SurvivalLimits limits;
    double attitude_error_deg = 0.0, angular_rate_radps = 0.0, com_error_m = 0.0, tilt_deg = 0.0, com_drop_m = 0.0;
    std::optional<std::string> failed_criterion;  ///< a limit's name, "finite_state" or "body_contact"
    std::optional<double> failed_at_s;
    std::optional<std::string> body_contact;  ///< the body other than the feet that touched the ground
  } survival;
  /// How the plant and sensors differed from the controller's model (summary.json `perturbation`).
  struct Perturbation {
    double mass_scale = 1.0, inertia_scale = 1.0;
    double com_offset_m[3] = {0.0, 0.0, 0.0};
    std::vector<double> jet_thrust_gain, jet_axis_tilt_deg;
    int sensor_delay_steps = 0;
    double gyro_bias_radps[3] = {0.0, 0.0, 0.0};
  } perturbation;
  std::vector<FaultRecord> faults;
  std::vector<DetectionRecord> detection;
  long false_alarms = 0;
  double momentum_error_max_after_fault = 0.0, momentum_error_mean_last_10s = 0.0;  ///< ‖(l̃, k̃)‖
  double joint_error_max_after_fault = 0.0, joint_error_mean_last_10s = 0.0;
  double com_error_max_m = 0.0;
  double attitude_error_max_deg = 0.0;
  long qp_solves = 0, qp_failures = 0;
  double qp_median_us = 0.0, qp_p99_us = 0.0;
  double controller_step_median_us = 0.0;
  /// Ground phases (only for scenarios with world.ground).
  struct Ground {
    bool enabled = false;
    bool started_on_ground = false;
    std::optional<double> liftoff_t_s;        ///< first flight step after standing
    double feet_slip_before_liftoff_m = 0.0;  ///< max horizontal sole displacement before lift-off
    std::optional<double> touchdown_t_s;      ///< first contact of a landing (after a flight)
    double touchdown_speed_mps = 0.0;         ///< downward speed of the lowest sole at touchdown
    double touchdown_sole_tilt_deg[2] = {0.0, 0.0};
    /// horizontal distance of the CoM from the mid-point of the soles' CoP-rectangle centres at touchdown
    double touchdown_com_offset_m = 0.0;
    /// horizontal distance of the CoM from each sole's CoP-rectangle centre (left, right) at touchdown: a
    /// one-sole landing posture puts the CoM over one of them
    double touchdown_com_sole_distance_m[2] = {0.0, 0.0};
    double max_row_violation_cmd = 0.0;   ///< max (C f̂_c − d) over contact steps (≤ 0: every row held)
    double max_row_violation_meas = 0.0;  ///< the same rows on the measured wrenches of feet in contact
    /// control steps from the landing's touchdown on, in seconds, by contact phase (flight, one foot, both
    /// feet): a robot standing after its landing spends them on both feet, one hovering on its soles does not
    double after_touchdown_phase_s[3] = {0.0, 0.0, 0.0};
    // the landing measurements (docs/ground.md "Landing measurements"); "final": over the run's last second
    double final_sole_load_fraction = 0.0;                ///< mean (F_z,L + F_z,R) / (m g), measured feet wrenches
    double sole_load_split[2] = {0.0, 0.0};               ///< mean F_z / (m g) of each sole (left, right)
    std::optional<double> final_jet_thrust_fraction_max;  ///< max healthy jet thrust / T_max (none: no healthy jet)
    double final_com_speed_mps = 0.0;                     ///< norm of the CoM's least-squares velocity over the second
    bool landed = false;                                  ///< issue 30's definition, on landed_window_s
    double landed_window_s[2] = {0.0, 0.0};               ///< [touchdown + 4 s, touchdown + 5 s] (with a touchdown)
  } ground;
};

/// The summary as JSON text (keys of the `jetsim run` contract).
std::string summaryJson(const Summary& summary);

}  // namespace jetsim::telemetry
