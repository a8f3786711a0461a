// Scenarios: what to fly, described in a JSON file (scenarios/*.json). A Scenario is a plain value built by
// loadScenario(); the session module (core/session) turns it into a running simulation.
//
// Every key, with its type, range, unit, default and meaning, is declared once in the settings schema
// (core/scenario/src/fields.cpp) and listed by `jetsim keys` and docs/scenario-keys.md; unknown keys and bad
// values are errors naming the file and key path. Jets are 0-BASED indices in the files (the paper's "jet 2"
// is 1); relative robot, posture and references paths are taken from the project root.
// Overrides ("path.to.key=value", as `jetsim run --set`) are applied to the JSON document before it is
// read, so they are checked exactly like the file; array elements are addressed as faults.0.t_s or
// faults[0].t_s, and the value is JSON (1.5, true, "engine", [0,0,3]) or else taken as a string.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "jetsim/common/spatial.hpp"
#include "jetsim/control/flight_controller.hpp"
#include "jetsim/control/joint_servo.hpp"
#include "jetsim/control/reference_generator.hpp"
#include "jetsim/fault/rpm_fault_detector.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/sim/plant.hpp"
#include "jetsim/telemetry/summary.hpp"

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
  /// Standing: the base height is chosen so the lowest collider touches the ground (base_position_m z
  /// is ignored), the jets start at 0 N; needs world.ground. Otherwise the robot hovers at t = 0.
  bool on_ground = false;
};

struct Rates {
  double control_hz = 100.0;   ///< controller and detector rate
  double physics_hz = 1000.0;  ///< physics steps per second (a whole multiple of control_hz)
  int physicsStepsPerControl() const;
  void validate() const;  ///< both finite and > 0, ratio a whole number ≥ 1; throws InputError
};

/// Post-fault references read from an offline-optimizer file (jetsim-references/1); names are resolved
/// against the robot by the session.
struct PostFaultReferenceFile {
  std::string path;        ///< resolved path
  std::string failed_jet;  ///< jet name
  std::vector<std::string> joint_names;
  std::vector<double> joint_positions_rad;  ///< same order as joint_names
  Vec3 rpy_rad = Vec3::Zero();              ///< roll, pitch, yaw of the base
  bool landing = false;                     ///< a landing posture (the file has refgen --landing's "landing")
  /// a landing posture's landing.soles and landing.com_sole_weights: the CoM is over Σ w_i c_i of the soles'
  /// centres (default the mid-point; refgen --landing-com-over-sole [--landing-com-sole-weight W] puts it over or
  /// near one sole)
  std::vector<std::string> landing_soles;
  Eigen::Vector2d landing_com_sole_weights = Eigen::Vector2d(0.5, 0.5);
};

/// The controller settings a scenario starts from: the spec's, but for the thrust estimate's gain (0.1), the
/// wrench estimate (1/s), the softer CoM gain after a fault (K_P × 0.25) and the joint-velocity change weight (150)
/// (docs/architecture.md, "The thrust estimate", "The wrench estimate", "After a fault: the softer CoM loop").
inline control::FlightControllerSettings scenarioControllerDefaults() {
  control::FlightControllerSettings s;
  s.estimation.thrust_observer_gain = 0.1;
  s.estimation.wrench_observer_gain = 1.0;
  s.fault.K_P_after_fault_scale = 0.25;
  s.tasks.weight_joint_velocity_change = 150.0;
  return s;
}

/// The detector settings a scenario starts from: the spec's, with fault isolation on (docs/architecture.md
/// "Fault isolation"); its thrust prediction follows turbine.model unless detector.model says otherwise.
inline fault::DetectorSettings scenarioDetectorDefaults() {
  fault::DetectorSettings s;
  s.isolation = true;
  return s;
}

/// Reads the references the controller needs from a jetsim-references/1 file; throws InputError
/// "FILE: key: what" when the file is missing, malformed or lacks failed_jet, joint_names,
/// joint_positions_rad (same length) or rpy_rad.
PostFaultReferenceFile readPostFaultReferenceFile(const std::string& path);

struct Scenario {
  /// No end of its own (`duration_s` absent or null in the file): the service flies it until stopped.
  bool openEnded() const { return std::isinf(duration_s); }
  std::string source;  ///< file it came from (as given), for messages
  std::string name;
  double duration_s = 0.0;  ///< [s]; +inf: open-ended (flown until stopped; only the service runs it)
  std::uint64_t seed = 1;
  RobotFiles robot;
  InitialState initial;
  std::vector<signals::FaultEvent> faults;  ///< sorted by time (stable)
  Rates rates;
  sim::PlantSettings plant;                 ///< world, turbine, noise, seed (control-rate-consistent)
  control::JointServoSettings joint_servo;  ///< world.servo_*: the controller's joint servo
  fault::DetectorSettings detector = scenarioDetectorDefaults();  ///< Ts = 1 / control_hz
  std::string detector_model = "auto";        ///< detector.model: auto (the turbine model), ideal, engine
  std::string engine_rate_envelope = "auto";  ///< controller.engine_rate_envelope: auto (with engine turbines), on, off
  telemetry::SurvivalLimits survival;         ///< survival.*
  int sensor_delay_steps = 0;                 ///< sensors.delay_steps: readings this many control steps old
  /// Ts = 1 / control_hz, gravity = world gravity; the thrust estimate filters the reading (κ 0.1) where the
  /// controller's own default is the spec's measured thrust (docs/architecture.md "The thrust estimate")
  control::FlightControllerSettings controller = scenarioControllerDefaults();
  std::vector<control::ManeuverInterval> maneuvers;  ///< the pilot's timeline, sorted by start
  control::ReferenceGeneratorSettings references;    ///< Ts = 1 / control_hz; post_fault filled by the session
  std::vector<PostFaultReferenceFile> post_fault_references;
  std::vector<PostFaultReferenceFile> landing_references;  ///< references.landing_after_fault (refgen --landing)

  /// Re-checks every setting (the loader already did); throws InputError naming the source.
  void validate() const;
};

/// Which files a scenario may name, for a scenario read through the service (docs/server.md "Security"). With
/// roots, every file must resolve (symlinks and ".." followed) under one of them, else PathNotAllowedError for
/// its key; problems inside those files become FileInputErrors whose public message shows no byte of them.
struct FileAccess {
  std::vector<std::string> roots;  ///< empty: any file the process can read (the command line)
  bool redact_values = false;      ///< the scenario text itself came from a file: errors show no values
  bool confined() const { return !roots.empty(); }
};

/// Reads, overrides and checks a scenario file. Relative robot/posture paths are resolved against the
/// project root: the nearest ancestor of the scenario file's directory in which the path exists, else the
/// working directory. Throws jetsim::InputError "FILE: key.path: what" on any problem.
Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides = {},
                      const FileAccess& access = {});

/// Same from JSON text; `source` names it in messages and `base_dir` is where path resolution starts.
Scenario parseScenario(const std::string& json_text, const std::string& source, const std::string& base_dir,
                       const std::vector<std::string>& overrides = {}, const FileAccess& access = {});

}  // namespace jetsim::scenario
