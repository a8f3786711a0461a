// Scenarios: what to fly, described in a JSON file (scenarios/*.json). A Scenario is a plain value built by
// loadScenario(); the session module (core/session) turns it into a running simulation.
//
// File form (every key optional unless marked; unknown keys are errors naming the file and key path):
//   {
//     "name": "hover",                       text (default: the file name without extension)
//     "description": "...",                  text, ignored
//     "duration_s": 20,                      > 0, ≤ 86400 (required)
//     "seed": 1,                             integer ≥ 0: one seed drives every noise source
//     "robot": {                             (required) paths relative to the project root, or absolute
//       "urdf": "scenarios/robots/jet-humanoid/model.urdf",            (required)
//       "jets": "scenarios/robots/jet-humanoid/jets.json",             (required)
//       "controlled_joints": "scenarios/robots/jet-humanoid/joints.json" (required)
//     },
//     "turbine": {"model": "ideal"|"engine", "K_P", "K_I", "u_min", "u_max", "shutdown_rate_Nps",
//                 "engine_flameout_thrust_N"},
//     "initial_state": {
//       "posture": "path/to/posture.json",   joint posture file (model::readPosture); default all zero
//       "base_position_m": [0, 0, 5],        base-link origin in the world
//       "base_rpy_deg": [0, 0, 0]            roll, pitch, yaw of the base (|roll|,|pitch| < 90)
//     },                                      the robot starts airborne in hover: ν = 0 and the thrusts of
//                                             the least-squares static balance at this configuration
//     "faults": [ {"t_s": 15, "jet": 1, "kind": "shutdown"|"partial"|"stuck"|"rpm_sensor"|"clear",
//                  "fraction": 0.5 (partial only), "rpm_mode": "freeze"|"zero" (rpm_sensor only)} ],
//                                             jet is the 0-BASED index (the paper's "jet 2" is 1); t_s in
//                                             [0, duration_s]
//     "sensor_noise": {"base_position_m", "base_orientation_rad", "base_linear_velocity_mps",
//                      "base_angular_velocity_radps", "joint_position_rad", "joint_velocity_radps",
//                      "thrust_N", "contact_force_N", "rpm"}   standard deviations, ≥ 0 (default 0)
//     "rates": {"control_hz": 100, "physics_hz": 1000}       physics_hz a whole multiple of control_hz
//     "world": {"ground": false, "gravity_mps2": 9.81}       (ground contact is off by default: flight)
//     "detector": {"rpm_threshold", "confirmation_time_s", "window"}
//     "controller": {"weight_momentum", "weight_consistency", "weight_postural", "weight_joint_velocity",
//                    "weight_thrust_rate", "hessian_regularization", "thrust_rate_max_Nps",
//                    "joint_velocity_max_radps", "epsilon_T", "epsilon_s", "thrust_bound_decay_rate",
//                    "K_P": [3], "K_D": [3], "K_O", "c0": [3], "c1": [3],
//                    "schedule": {"alpha", "ramp_s", "hold_s"}}
//   }
// Overrides ("path.to.key=value", as `jetsim run --set`) are applied to the JSON document before it is
// read, so they are checked exactly like the file; array elements are addressed as faults.0.t_s or
// faults[0].t_s, and the value is JSON (1.5, true, "engine", [0,0,3]) or else taken as a string.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "jetsim/common/spatial.hpp"
#include "jetsim/control/flight_controller.hpp"
#include "jetsim/fault/rpm_fault_detector.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/sim/plant.hpp"

namespace jetsim::scenario {

struct RobotFiles {
  std::string urdf;               ///< absolute (resolved) path
  std::string jets;               ///< absolute (resolved) path
  std::string controlled_joints;  ///< absolute (resolved) path
};

struct InitialState {
  std::string posture;  ///< resolved posture file; empty = all joints at 0
  Vec3 base_position_m = Vec3(0.0, 0.0, 5.0);
  Vec3 base_rpy_deg = Vec3::Zero();
};

struct Rates {
  double control_hz = 100.0;   ///< controller and detector rate
  double physics_hz = 1000.0;  ///< physics steps per second (a whole multiple of control_hz)
  int physicsStepsPerControl() const;
  void validate() const;  ///< both finite and > 0, ratio a whole number ≥ 1; throws InputError
};

struct Scenario {
  std::string source;  ///< file it came from (as given), for messages
  std::string name;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  RobotFiles robot;
  InitialState initial;
  std::vector<signals::FaultEvent> faults;  ///< sorted by time (stable)
  Rates rates;
  sim::PlantSettings plant;                      ///< world, turbine, noise, seed (control-rate-consistent)
  fault::DetectorSettings detector;              ///< Ts = 1 / control_hz
  control::FlightControllerSettings controller;  ///< Ts = 1 / control_hz, gravity = world gravity

  /// Re-checks every setting (the loader already did); throws InputError naming the source.
  void validate() const;
};

/// Reads, overrides and checks a scenario file. Relative robot/posture paths are resolved against the
/// project root: the nearest ancestor of the scenario file's directory in which the path exists, else the
/// working directory. Throws jetsim::InputError "FILE: key.path: what" on any problem.
Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides = {});

/// Same from JSON text; `source` names it in messages and `base_dir` is where path resolution starts.
Scenario parseScenario(const std::string& json_text, const std::string& source, const std::string& base_dir,
                       const std::vector<std::string>& overrides = {});

}  // namespace jetsim::scenario
