#include "fields.hpp"

#include <algorithm>
#include <limits>

namespace jetsim::scenario::detail {

using nlohmann::json;

double Reader::nonNegative(const json& j, const std::string& path) const {
  return number(j, path, 0.0, std::numeric_limits<double>::max());
}
double Reader::positive(const json& j, const std::string& path) const {
  return number(j, path, 0.0, std::numeric_limits<double>::max(), true);
}
Vec3 Reader::vec3(const json& j, const std::string& path) const {
  if (!j.is_array() || j.size() != 3) fail(path, "expected an array of 3 numbers, got " + brief(j));
  Vec3 v;
  for (int i = 0; i < 3; ++i) v[i] = number(j[static_cast<std::size_t>(i)], element(path, static_cast<std::size_t>(i)));
  return v;
}
Vec3 Reader::positiveVec3(const json& j, const std::string& path) const {
  const Vec3 v = vec3(j, path);
  for (int i = 0; i < 3; ++i)
    if (!(v[i] > 0.0)) fail(element(path, static_cast<std::size_t>(i)), "value out of range (expected > 0)");
  return v;
}
Vec3 Reader::nonNegativeVec3(const json& j, const std::string& path) const {
  const Vec3 v = vec3(j, path);
  for (int i = 0; i < 3; ++i)
    if (v[i] < 0.0) fail(element(path, static_cast<std::size_t>(i)), "value out of range (expected ≥ 0)");
  return v;
}

namespace {

bool chooseTurbineModel(Scenario& s, const std::string& name) {
  if (name == "ideal") {
    s.plant.turbine.model = sim::TurbineModel::Ideal;
  } else if (name == "engine") {
    s.plant.turbine.model = sim::TurbineModel::Engine;
  } else {
    return false;
  }
  return true;
}

std::string turbineModelName(const Scenario& s) {
  return s.plant.turbine.model == sim::TurbineModel::Engine ? "engine" : "ideal";
}

bool choosePhysicsEngine(Scenario& s, const std::string& name) {
  if (name == "bullet") {
    s.plant.world.engine = sim::Engine::Bullet;
  } else if (name == "mujoco") {
    s.plant.world.engine = sim::Engine::Mujoco;
  } else {
    return false;
  }
  return true;
}

std::string physicsEngineName(const Scenario& s) {
  return sim::engineName(s.plant.world.engine);
}

bool chooseAutoOnOff(std::string& out, const std::string& name, const char* on, const char* off) {
  if (name != "auto" && name != on && name != off) return false;
  out = name;
  return true;
}

std::string parentOf(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(0, dot);
}

std::string leafOf(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

double readNumber(const Reader& r, const Field& f, const json& j, const std::string& path) {
  switch (f.bound) {
    case Bound::NonNegative:
      return r.nonNegative(j, path);
    case Bound::Positive:
      return r.positive(j, path);
    case Bound::Interval:
      return r.number(j, path, f.lo, f.hi, f.lo_open);
    case Bound::Any:
      break;
  }
  return r.number(j, path);
}

void readValue(const Reader& r, const Field& f, const json& j, const std::string& path, Scenario& sc) {
  switch (f.type) {
    case Type::Number:
      f.number(sc) = readNumber(r, f, j, path);
      break;
    case Type::Integer:
      f.integer(sc) = static_cast<int>(r.integer(j, path, static_cast<long long>(f.lo), static_cast<long long>(f.hi)));
      break;
    case Type::Boolean:
      f.boolean(sc) = r.boolean(j, path);
      break;
    case Type::Text:
      f.text(sc) = r.text(j, path);
      break;
    case Type::Choice: {
      const std::string name = r.text(j, path);
      if (!f.choose(sc, name))
        r.fail(path, "unknown " + std::string(f.noun) + " \"" + name + "\" (expected " + f.choices + ")");
      break;
    }
    case Type::Vec3:
      f.vec3(sc) = f.bound == Bound::Positive      ? r.positiveVec3(j, path)
                   : f.bound == Bound::NonNegative ? r.nonNegativeVec3(j, path)
                                                   : r.vec3(j, path);
      break;
    case Type::Vector: {
      const json& a = r.array(j, path, false);
      Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
      for (std::size_t i = 0; i < a.size(); ++i)
        v[static_cast<Eigen::Index>(i)] = readNumber(r, f, a[i], Reader::element(path, i));
      f.vector(sc) = v;
      break;
    }
    case Type::Object:
      readSection(r, j, path, sc);
      break;
    case Type::Custom:
      break;  // read by scenario.cpp
  }
}

}  // namespace

// clang-format off
const std::vector<Field>& fields() {
  static const std::vector<Field> table = {
    {.path = "name", .type = Type::Custom, .unit = "", .doc = "the scenario's name in logs and summaries", .choices = "text", .noun = "string", .default_text = "the file name without extension"},
    {.path = "description", .type = Type::Custom, .unit = "", .doc = "free text, ignored", .choices = "text", .noun = "string", .default_text = "—"},
    {.path = "duration_s", .type = Type::Custom, .unit = "s", .doc = "simulated time of the run; absent or null: open-ended, flown by the service until stopped (jetsim run and campaigns need a number)", .choices = "> 0, ≤ 86400, or null", .noun = "number", .default_text = "null"},
    {.path = "seed", .type = Type::Custom, .unit = "", .doc = "one seed for every noise source", .choices = "integer ≥ 0", .noun = "integer", .default_text = "1"},
    {.path = "robot", .type = Type::Object, .doc = "the robot's files, relative to the project root or absolute (required)"},
    {.path = "robot.urdf", .type = Type::Custom, .unit = "", .doc = "the URDF (required)", .choices = "file", .noun = "file path", .default_text = "required"},
    {.path = "robot.jets", .type = Type::Custom, .unit = "", .doc = "the jets file (required)", .choices = "file", .noun = "file path", .default_text = "required"},
    {.path = "robot.controlled_joints", .type = Type::Custom, .unit = "", .doc = "the controlled-joints file (required)", .choices = "file", .noun = "file path", .default_text = "required"},
    {.path = "turbine", .type = Type::Object, .doc = "the turbine model (plant only; controller-spec §2)"},
    {.path = "turbine.model", .type = Type::Choice, .doc = "ideal: the paper's saturated integrator of the commanded rate; engine: the identified nonlinear turbine with its throttle controller", .choose = chooseTurbineModel, .chosen = turbineModelName,
     .choices = "ideal, engine", .noun = "turbine model"},
    {.path = "turbine.K_P", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "engine: proportional gain of the thrust-rate tracker",
     .number = [](Scenario& s) -> double& { return s.plant.turbine.tracker.K_P; }},
    {.path = "turbine.K_I", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s²", .doc = "engine: integral gain of the thrust-rate tracker",
     .number = [](Scenario& s) -> double& { return s.plant.turbine.tracker.K_I; }},
    {.path = "turbine.u_min", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "engine: lowest throttle",
     .number = [](Scenario& s) -> double& { return s.plant.turbine.tracker.u_min; }},
    {.path = "turbine.u_max", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "engine: highest throttle",
     .number = [](Scenario& s) -> double& { return s.plant.turbine.tracker.u_max; }},
    {.path = "turbine.shutdown_rate_Nps", .type = Type::Number, .bound = Bound::Interval, .lo = -1000000.0, .hi = 0.0, .unit = "N/s", .doc = "ideal: thrust rate of a shut-down jet",
     .number = [](Scenario& s) -> double& { return s.plant.turbine.shutdown_rate_Nps; }},
    {.path = "turbine.engine_flameout_thrust_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "engine: a shut-down engine flames out below this thrust",
     .number = [](Scenario& s) -> double& { return s.plant.turbine.engine_flameout_thrust_N; }},
    {.path = "initial_state", .type = Type::Object, .doc = "where the run starts: airborne in hover (ν = 0, static-balance thrusts) unless on_ground"},
    {.path = "initial_state.posture", .type = Type::Custom, .unit = "", .doc = "joint posture file", .choices = "file", .noun = "file path", .default_text = "all joints at 0"},
    {.path = "initial_state.base_position_m", .type = Type::Vec3, .unit = "m", .doc = "base-link origin in the world (z ignored on the ground)", .vec3 = [](Scenario& s) -> Vec3& { return s.initial.base_position_m; }},
    {.path = "initial_state.base_rpy_deg", .type = Type::Custom, .unit = "deg", .doc = "roll, pitch, yaw of the base", .choices = "[3 numbers], |roll|, |pitch| < 90", .noun = "[3 numbers]", .default_text = "[0, 0, 0]"},
    {.path = "initial_state.on_ground", .type = Type::Boolean, .doc = "standing at t = 0, jets at 0 N (needs world.ground)", .boolean = [](Scenario& s) -> bool& { return s.initial.on_ground; }},
    {.path = "faults", .type = Type::Custom, .unit = "", .doc = "the fault timeline: an array of the objects below", .choices = "array", .noun = "array", .default_text = "[]"},
    {.path = "faults[].t_s", .type = Type::Custom, .unit = "s", .doc = "when (required)", .choices = "[0, duration_s]", .noun = "number", .default_text = "required"},
    {.path = "faults[].jet", .type = Type::Custom, .unit = "", .doc = "0-based jet index (required; the paper's jet 2 is 1)", .choices = "integer in [0, jets)", .noun = "integer", .default_text = "required"},
    {.path = "faults[].kind", .type = Type::Custom, .unit = "", .doc = "shutdown, partial, stuck, rpm_sensor or clear (required)", .choices = "one of the kinds", .noun = "string", .default_text = "required"},
    {.path = "faults[].fraction", .type = Type::Custom, .unit = "-", .doc = "partial only: the thrust fraction left", .choices = "(0, 1)", .noun = "number", .default_text = "required for partial"},
    {.path = "faults[].rpm_mode", .type = Type::Custom, .unit = "", .doc = "rpm_sensor only: freeze or zero", .choices = "freeze, zero", .noun = "string", .default_text = "freeze"},
    {.path = "sensor_noise", .type = Type::Object, .doc = "standard deviations of the readings' Gaussian noise"},
    {.path = "sensor_noise.base_position_m", .type = Type::Number, .bound = Bound::NonNegative, .unit = "m", .doc = "noise of the base position reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.base_position_m; }},
    {.path = "sensor_noise.base_orientation_rad", .type = Type::Number, .bound = Bound::NonNegative, .unit = "rad", .doc = "noise of the base orientation reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.base_orientation_rad; }},
    {.path = "sensor_noise.base_linear_velocity_mps", .type = Type::Number, .bound = Bound::NonNegative, .unit = "m/s", .doc = "noise of the base linear velocity reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.base_linear_velocity_mps; }},
    {.path = "sensor_noise.base_angular_velocity_radps", .type = Type::Number, .bound = Bound::NonNegative, .unit = "rad/s", .doc = "noise of the base angular velocity reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.base_angular_velocity_radps; }},
    {.path = "sensor_noise.joint_position_rad", .type = Type::Number, .bound = Bound::NonNegative, .unit = "rad", .doc = "noise of the joint position reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.joint_position_rad; }},
    {.path = "sensor_noise.joint_velocity_radps", .type = Type::Number, .bound = Bound::NonNegative, .unit = "rad/s", .doc = "noise of the joint velocity reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.joint_velocity_radps; }},
    {.path = "sensor_noise.thrust_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "noise of the thrust reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.thrust_N; }},
    {.path = "sensor_noise.contact_force_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "noise of the contact force reading",
     .number = [](Scenario& s) -> double& { return s.plant.noise.contact_force_N; }},
    {.path = "sensor_noise.rpm", .type = Type::Number, .bound = Bound::NonNegative, .unit = "RPM", .doc = "noise of the turbine-speed reading (before the 100-RPM quantization)",
     .number = [](Scenario& s) -> double& { return s.plant.rpm.noise_std_rpm; }},
    {.path = "rates", .type = Type::Object, .doc = "loop rates"},
    {.path = "rates.control_hz", .type = Type::Number, .bound = Bound::Interval, .lo = 1.0, .hi = 10000.0, .unit = "Hz", .doc = "controller and detector rate",
     .number = [](Scenario& s) -> double& { return s.rates.control_hz; }},
    {.path = "rates.physics_hz", .type = Type::Number, .bound = Bound::Interval, .lo = 1.0, .hi = 1000000.0, .unit = "Hz", .doc = "physics steps per second (a whole multiple of control_hz)",
     .number = [](Scenario& s) -> double& { return s.rates.physics_hz; }},
    {.path = "plant", .type = Type::Object, .doc = "the plant's departures from the model the controller knows (docs/campaign.md \"Robustness\")"},
    {.path = "plant.mass_scale", .type = Type::Number, .bound = Bound::Interval, .lo = 0.1, .hi = 10.0, .unit = "-", .doc = "every body's mass and rotational inertia",
     .number = [](Scenario& s) -> double& { return s.plant.perturbation.mass_scale; }},
    {.path = "plant.com_offset_m", .type = Type::Vec3, .bound = Bound::Any, .unit = "m", .doc = "the base body's CoM moved, base frame (a shifted payload)",
     .vec3 = [](Scenario& s) -> Vec3& { return s.plant.perturbation.com_offset_m; }},
    {.path = "plant.inertia_scale", .type = Type::Number, .bound = Bound::Interval, .lo = 0.1, .hi = 10.0, .unit = "-", .doc = "every body's rotational inertia about its CoM, on top of mass_scale",
     .number = [](Scenario& s) -> double& { return s.plant.perturbation.inertia_scale; }},
    {.path = "plant.jet_thrust_gain", .type = Type::Vector, .bound = Bound::Interval, .lo = 0.0, .hi = 2.0, .unit = "-", .doc = "per jet: the force is gain · T while the thrust sensor reads T",
     .vector = [](Scenario& s) -> Eigen::VectorXd& { return s.plant.perturbation.jet_thrust_gain; }, .default_text = "[] (1 for every jet)"},
    {.path = "plant.jet_axis_tilt_deg", .type = Type::Vector, .bound = Bound::Interval, .lo = -45.0, .hi = 45.0, .unit = "deg", .doc = "per jet: the thrust axis turned about the jet frame's x axis (a misaligned nozzle)",
     .vector = [](Scenario& s) -> Eigen::VectorXd& { return s.plant.perturbation.jet_axis_tilt_deg; }, .default_text = "[] (0 for every jet)"},
    {.path = "sensors", .type = Type::Object, .doc = "sensor imperfections other than noise"},
    {.path = "sensors.delay_steps", .type = Type::Integer, .bound = Bound::Interval, .lo = 0, .hi = 100, .unit = "steps", .doc = "the controller and detector see readings this many control steps old",
     .integer = [](Scenario& s) -> int& { return s.sensor_delay_steps; }},
    {.path = "sensors.gyro_bias_radps", .type = Type::Vec3, .bound = Bound::Any, .unit = "rad/s", .doc = "added to the base angular-velocity reading (world axes)",
     .vec3 = [](Scenario& s) -> Vec3& { return s.plant.gyro_bias_radps; }},
    {.path = "survival", .type = Type::Object, .doc = "the limits a surviving run stays under (docs/campaign.md \"Survival\")"},
    {.path = "survival.attitude_error_deg", .type = Type::Number, .bound = Bound::Positive, .unit = "deg", .doc = "angle between the base attitude and its reference, yaw included",
     .number = [](Scenario& s) -> double& { return s.survival.attitude_error_deg; }},
    {.path = "survival.angular_rate_radps", .type = Type::Number, .bound = Bound::Positive, .unit = "rad/s", .doc = "norm of the base angular velocity",
     .number = [](Scenario& s) -> double& { return s.survival.angular_rate_radps; }},
    {.path = "survival.com_error_m", .type = Type::Number, .bound = Bound::Positive, .unit = "m", .doc = "distance of the CoM from its reference",
     .number = [](Scenario& s) -> double& { return s.survival.com_error_m; }},
    {.path = "survival.tilt_deg", .type = Type::Number, .bound = Bound::Interval, .lo = 0.0, .hi = 90.0, .unit = "deg", .doc = "|roll| and |pitch| of the base",
     .number = [](Scenario& s) -> double& { return s.survival.tilt_deg; }},
    {.path = "survival.com_drop_m", .type = Type::Number, .bound = Bound::Positive, .unit = "m", .doc = "fall of the CoM below its initial height",
     .number = [](Scenario& s) -> double& { return s.survival.com_drop_m; }},
    {.path = "world", .type = Type::Object, .doc = "the physics world and the joint servo (sim::PlantSettings)"},
    {.path = "world.engine", .type = Type::Choice, .doc = "the physics engine behind the plant: bullet (Featherstone multibody, impulse contacts) or mujoco (MuJoCo 2.2, soft contacts); docs/architecture.md \"Physics engines\"", .choose = choosePhysicsEngine, .chosen = physicsEngineName,
     .choices = "bullet, mujoco", .noun = "physics engine"},
    {.path = "world.ground", .type = Type::Boolean, .doc = "ground contact (off: flight)", .boolean = [](Scenario& s) -> bool& { return s.plant.world.ground; }},
    {.path = "world.gravity_mps2", .type = Type::Number, .bound = Bound::Interval, .lo = 0.0, .hi = 100.0, .unit = "m/s²", .doc = "gravity",
     .number = [](Scenario& s) -> double& { return s.plant.world.gravity; }},
    {.path = "world.momentum_projection", .type = Type::Boolean, .doc = "in the air, correct Bullet's base motion to the Newton–Euler momentum (plant.hpp)", .boolean = [](Scenario& s) -> bool& { return s.plant.momentum_projection; }},
    {.path = "world.servo_period_s", .type = Type::Number, .bound = Bound::Interval, .lo = 1e-06, .hi = 1.0, .unit = "s", .doc = "joint servo period in the air (a whole multiple of the physics step)",
     .number = [](Scenario& s) -> double& { return s.joint_servo.period_s; }},
    {.path = "world.servo_contact_period_s", .type = Type::Number, .bound = Bound::Interval, .lo = 1e-06, .hi = 1.0, .unit = "s", .doc = "joint servo period while a body touches the ground",
     .number = [](Scenario& s) -> double& { return s.joint_servo.contact_period_s; }},
    {.path = "world.servo_balancing", .type = Type::Boolean, .doc = "standing on both feet, the servo's balancing QP picks torques and feet wrenches (spec §4.10)", .boolean = [](Scenario& s) -> bool& { return s.joint_servo.balancing; }},
    {.path = "world.servo_balancing_feet_weight", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "balancing QP: weight of the feet's acceleration",
     .number = [](Scenario& s) -> double& { return s.joint_servo.balancing_feet_weight; }},
    {.path = "world.servo_balancing_wrench_weight", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "balancing QP: weight of the wrench's distance to the planned one",
     .number = [](Scenario& s) -> double& { return s.joint_servo.balancing_wrench_weight; }},
    {.path = "world.servo_contact_load_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "the joint servo counts a foot in contact while its force sensor reads more than this normal force (docs/architecture.md \"Joint control\")",
     .number = [](Scenario& s) -> double& { return s.joint_servo.contact_load_N; }},
    {.path = "detector", .type = Type::Object, .doc = "the RPM fault detector (spec §3)"},
    {.path = "detector.rpm_threshold", .type = Type::Number, .bound = Bound::Positive, .unit = "RPM", .doc = "threshold on the window mean of |RPM residual|",
     .number = [](Scenario& s) -> double& { return s.detector.rpm_threshold; }},
    {.path = "detector.confirmation_time_s", .type = Type::Number, .bound = Bound::NonNegative, .unit = "s", .doc = "the mean must stay above the threshold this long",
     .number = [](Scenario& s) -> double& { return s.detector.confirmation_time_s; }},
    {.path = "detector.window", .type = Type::Integer, .bound = Bound::Interval, .lo = 1, .hi = 100000, .unit = "samples", .doc = "samples in the moving mean",
     .integer = [](Scenario& s) -> int& { return s.detector.window; }},
    {.path = "detector.model", .type = Type::Choice, .doc = "what the expected thrust T̂ follows: ideal, the paper's integrator of the command; engine, the identified engine under its tracker; auto, the turbine.model",
     .choose = [](Scenario& s, const std::string& n) { return chooseAutoOnOff(s.detector_model, n, "ideal", "engine"); },
     .chosen = [](const Scenario& s) { return s.detector_model; }, .choices = "auto, ideal, engine", .noun = "detector model"},
    {.path = "detector.engine_rpm_threshold", .type = Type::Number, .bound = Bound::Positive, .unit = "RPM", .doc = "the threshold on the window mean with the engine model (its expected RPM has no lag to forgive)",
     .number = [](Scenario& s) -> double& { return s.detector.engine_rpm_threshold; }},
    {.path = "detector.isolation", .type = Type::Boolean, .doc = "tell a failed RPM sensor (status 3), a partial loss with its capacity (4) and a stuck turbine (5) from a loss, from the measured thrust (off: the paper's statuses 0–2)",
     .boolean = [](Scenario& s) -> bool& { return s.detector.isolation; }},
    {.path = "detector.sensor_threshold_rpm", .type = Type::Number, .bound = Bound::Positive, .unit = "RPM", .doc = "isolation: window mean of |RPM_meas − RPM(T_meas)| above which the RPM sensor has failed",
     .number = [](Scenario& s) -> double& { return s.detector.sensor_threshold_rpm; }},
    {.path = "detector.capacity_min", .type = Type::Number, .bound = Bound::Interval, .lo = 0.0, .hi = 1.0, .lo_open = true, .unit = "-", .doc = "isolation: a jet delivering less than this share of its expected thrust is lost (status 1), not degraded (4)",
     .number = [](Scenario& s) -> double& { return s.detector.capacity_min; }},
    {.path = "controller", .type = Type::Object, .doc = "the momentum-based flight controller (spec §4) and its contact phase (docs/ground.md)"},
    {.path = "controller.weight_momentum", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "W_mom, the momentum task's weight (scheduled after a fault)",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.weight_momentum; }},
    {.path = "controller.weight_consistency", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "angular-momentum consistency weight",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.weight_consistency; }},
    {.path = "controller.weight_postural", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "postural task weight",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.weight_postural; }},
    {.path = "controller.weight_joint_velocity", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "joint-velocity regularization weight",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.weight_joint_velocity; }},
    {.path = "controller.weight_thrust_rate", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "thrust-rate regularization weight (every jet)",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.weight_thrust_rate; }},
    {.path = "controller.weight_joint_velocity_change", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "flight: ½‖ṡ − ṡ*_prev‖², damps a step-to-step alternation of the joint command (0: the spec)",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.weight_joint_velocity_change; }},
    {.path = "controller.hessian_regularization", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "added to the QP's Hessian diagonal",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.hessian_regularization; }},
    {.path = "controller.thrust_rate_max_Nps", .type = Type::Number, .bound = Bound::Positive, .unit = "N/s", .doc = "Ṫ_max, the thrust-rate bound (§4.7)",
     .number = [](Scenario& s) -> double& { return s.controller.bounds.thrust_rate_max_Nps; }},
    {.path = "controller.engine_rate_envelope", .type = Type::Choice, .doc = "on: Ṫ* also inside the identified engine's steady rate envelope at the estimated thrust; off: the spec's bounds alone; auto: on with turbine.model engine (docs/architecture.md, Engine-aware detection and control)",
     .choose = [](Scenario& s, const std::string& n) { return chooseAutoOnOff(s.engine_rate_envelope, n, "on", "off"); },
     .chosen = [](const Scenario& s) { return s.engine_rate_envelope; }, .choices = "auto, on, off", .noun = "rate envelope"},
    {.path = "controller.joint_velocity_max_radps", .type = Type::Number, .bound = Bound::Positive, .unit = "rad/s", .doc = "ṡ_max, the joint-velocity bound (§4.7)",
     .number = [](Scenario& s) -> double& { return s.controller.bounds.joint_velocity_max_radps; }},
    {.path = "controller.epsilon_T", .type = Type::Number, .bound = Bound::Positive, .unit = "1/N", .doc = "steepness of the tanh thrust bounds (§4.7)",
     .number = [](Scenario& s) -> double& { return s.controller.bounds.epsilon_T; }},
    {.path = "controller.epsilon_s", .type = Type::Number, .bound = Bound::Positive, .unit = "1/rad", .doc = "steepness of the tanh joint bounds (§4.7)",
     .number = [](Scenario& s) -> double& { return s.controller.bounds.epsilon_s; }},
    {.path = "controller.thrust_bound_decay_rate", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "faulty jet: T_max,k·exp(−rate·τ_f) (§4.8)",
     .number = [](Scenario& s) -> double& { return s.controller.fault.thrust_bound_decay_rate; }},
    {.path = "controller.K_P_after_fault_scale", .type = Type::Number, .bound = Bound::Interval, .lo = 0.0, .hi = 1.0, .lo_open = true, .unit = "-", .doc = "once a fault is declared K_P → K_P·scale (1: the spec; docs/architecture.md, After a fault: the softer CoM loop)",
     .number = [](Scenario& s) -> double& { return s.controller.fault.K_P_after_fault_scale; }},
    {.path = "controller.K_P", .type = Type::Vec3, .bound = Bound::Positive, .unit = "1/s", .doc = "linear momentum task: gain on m(p_G − p_d), per axis (§4.2)",
     .vec3 = [](Scenario& s) -> Vec3& { return s.controller.tasks.K_P; }},
    {.path = "controller.K_D", .type = Type::Vec3, .bound = Bound::Positive, .unit = "-", .doc = "linear momentum task: derivative gain, per axis",
     .vec3 = [](Scenario& s) -> Vec3& { return s.controller.tasks.K_D; }},
    {.path = "controller.K_O", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "auxiliary-state gain; K̃ = K_P + 1/K_O + K_D",
     .number = [](Scenario& s) -> double& { return s.controller.tasks.K_O; }},
    {.path = "controller.thrust_observer_gain", .type = Type::Number, .bound = Bound::Interval, .lo = 0.0, .hi = 1.0, .lo_open = true, .unit = "-", .doc = "κ of the thrust estimate: 1 uses the measured thrust (spec); smaller filters it through the commanded rate (docs/architecture.md, The thrust estimate)",
     .number = [](Scenario& s) -> double& { return s.controller.estimation.thrust_observer_gain; }},
    {.path = "controller.thrust_observer_gate_N", .type = Type::Number, .bound = Bound::Positive, .unit = "N", .doc = "an innovation above this takes the thrust reading as it is (a fault)",
     .number = [](Scenario& s) -> double& { return s.controller.estimation.thrust_observer_gate_N; }},
    {.path = "controller.wrench_observer_gain", .type = Type::Number, .bound = Bound::Interval, .lo = 0.0, .hi = 99.0, .unit = "1/s", .doc = "bandwidth of the estimate of the wrench the model misses, added to the momentum rates in flight (0: off, the spec; docs/architecture.md, The wrench estimate)",
     .number = [](Scenario& s) -> double& { return s.controller.estimation.wrench_observer_gain; }},
    {.path = "controller.c0", .type = Type::Vec3, .bound = Bound::Positive, .unit = "-", .doc = "attitude-error gain (§4.4)",
     .vec3 = [](Scenario& s) -> Vec3& { return s.controller.tasks.c0; }},
    {.path = "controller.c1", .type = Type::Vec3, .bound = Bound::Positive, .unit = "-", .doc = "angular-momentum-error gain (§4.4)",
     .vec3 = [](Scenario& s) -> Vec3& { return s.controller.tasks.c1; }},
    {.path = "controller.schedule", .type = Type::Object, .doc = "the momentum weight after a fault: W_mom → W_mom/α over ramp_s, held to hold_s, back (§4.8)"},
    {.path = "controller.schedule.alpha", .type = Type::Number, .bound = Bound::Interval, .lo = 1.0, .hi = 1000000.0, .unit = "-", .doc = "α",
     .number = [](Scenario& s) -> double& { return s.controller.fault.schedule.alpha; }},
    {.path = "controller.schedule.ramp_s", .type = Type::Number, .bound = Bound::NonNegative, .unit = "s", .doc = "ramp time",
     .number = [](Scenario& s) -> double& { return s.controller.fault.schedule.ramp_s; }},
    {.path = "controller.schedule.hold_s", .type = Type::Number, .bound = Bound::NonNegative, .unit = "s", .doc = "hold time",
     .number = [](Scenario& s) -> double& { return s.controller.fault.schedule.hold_s; }},
    {.path = "controller.weight_feet_velocity", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "standing: ‖J_F ν‖² of both soles",
     .number = [](Scenario& s) -> double& { return s.controller.contact.weight_feet_velocity; }},
    {.path = "controller.weight_contact_rate", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "standing: ½‖ḟ_c‖²",
     .number = [](Scenario& s) -> double& { return s.controller.contact.weight_contact_rate; }},
    {.path = "controller.contact_rate_max", .type = Type::Number, .bound = Bound::Positive, .unit = "N/s", .doc = "standing: bound of every ground-wrench rate component",
     .number = [](Scenario& s) -> double& { return s.controller.contact.contact_rate_max; }},
    {.path = "controller.takeoff_epsilon_step", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "take-off: ε_to increment per step",
     .number = [](Scenario& s) -> double& { return s.controller.contact.takeoff_epsilon_step; }},
    {.path = "controller.takeoff_force_threshold_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "take-off: drive f̂_z down while both feet carry more",
     .number = [](Scenario& s) -> double& { return s.controller.contact.takeoff_force_threshold_N; }},
    {.path = "controller.contact_wrench_from_measurement", .type = Type::Boolean, .doc = "f̂_c is the measured feet wrench (false: the spec's integral of ḟ_c)", .boolean = [](Scenario& s) -> bool& { return s.controller.contact.contact_wrench_from_measurement; }},
    {.path = "controller.contact_wrench_projection", .type = Type::Boolean, .doc = "a loaded foot's measured wrench is projected onto the sole's rows first", .boolean = [](Scenario& s) -> bool& { return s.controller.contact.contact_wrench_projection; }},
    {.path = "controller.contact_load_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "a foot with more measured f_z is loaded (spec §5.3)",
     .number = [](Scenario& s) -> double& { return s.controller.contact.contact_load_N; }},
    {.path = "controller.hold_legs_in_contact", .type = Type::Boolean, .doc = "standing: the joints between base and soles are held", .boolean = [](Scenario& s) -> bool& { return s.controller.contact.hold_legs_in_contact; }},
    {.path = "controller.weight_contact_jet_moment", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "standing: the jets' moment about the CoM decays (weight)",
     .number = [](Scenario& s) -> double& { return s.controller.contact.weight_contact_jet_moment; }},
    {.path = "controller.contact_jet_moment_gain", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "standing: that moment's decay rate",
     .number = [](Scenario& s) -> double& { return s.controller.contact.contact_jet_moment_gain; }},
    {.path = "controller.settle_thrust_decay_rate", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "settling: Ṫ_k = −rate·T_k (0: the ground-force ramp instead)",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_thrust_decay_rate; }},
    {.path = "controller.settle_thrust_decay_floor_Nps", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N/s", .doc = "settling: the decay asks at least this much",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_thrust_decay_floor_Nps; }},
    {.path = "controller.settle_momentum_fade_power", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "settling: angular momentum rows weighted by (jets' share)^power",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_momentum_fade_power; }},
    {.path = "controller.settle_linear_weight_scale", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "settling: linear rows' weight relative to the angular ones",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_linear_weight_scale; }},
    {.path = "controller.settle_rate_max", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N/s", .doc = "settling: vertical ground-force rate per foot (ramp mode)",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_rate_max; }},
    {.path = "controller.settle_idle_thrust_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "settling ends when every jet is at or below this",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_idle_thrust_N; }},
    {.path = "controller.settle_share_after_fault", .type = Type::Boolean, .doc = "after a jet loss the jets carry what the soles cannot balance (docs/ground.md)", .boolean = [](Scenario& s) -> bool& { return s.controller.settle.settle_share_after_fault; }},
    {.path = "controller.weight_settle_cop", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "shared settle: jets' moment about the soles' centre (w_c)",
     .number = [](Scenario& s) -> double& { return s.controller.settle.weight_settle_cop; }},
    {.path = "controller.settle_cop_gain", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "shared settle: its rate k",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_cop_gain; }},
    {.path = "controller.weight_settle_decay", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "shared settle: vertical-force decay weight (w_d)",
     .number = [](Scenario& s) -> double& { return s.controller.settle.weight_settle_decay; }},
    {.path = "controller.settle_cop_ratio_lo", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "shared settle: full throttle-down while the CoP is within this share of the sole",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_cop_ratio_lo; }},
    {.path = "controller.settle_cop_ratio_hi", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "shared settle: none beyond this share (> ratio_lo)",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_cop_ratio_hi; }},
    {.path = "controller.settle_moment_follows_jet_share", .type = Type::Boolean, .doc = "shared settle: the jets' moment about the soles' mid-point follows their share of the weight's moment (false: all of it; docs/ground.md)", .boolean = [](Scenario& s) -> bool& { return s.controller.settle.settle_moment_follows_jet_share; }},
    {.path = "controller.settle_shared_decay_rate", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "shared settle: the rate at which the jets' vertical force decays",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_shared_decay_rate; }},
    {.path = "controller.settle_shared_holds_posture", .type = Type::Boolean, .doc = "shared settle: every joint held", .boolean = [](Scenario& s) -> bool& { return s.controller.settle.settle_shared_holds_posture; }},
    {.path = "controller.settle_joint_integral_leak", .type = Type::Boolean, .doc = "settling: the joint servo's velocity-error integral leaks", .boolean = [](Scenario& s) -> bool& { return s.controller.settle.settle_joint_integral_leak; }},
    {.path = "controller.landing_posture_limit_margin_deg", .type = Type::Number, .bound = Bound::NonNegative, .unit = "deg", .doc = "landing posture: joint limits contain the reference ± this",
     .number = [](Scenario& s) -> double& { return s.controller.landing.landing_posture_limit_margin_deg; }},
    {.path = "controller.weight_feet_level", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "before a touchdown: sole-tilt task weight",
     .number = [](Scenario& s) -> double& { return s.controller.landing.weight_feet_level; }},
    {.path = "controller.feet_level_gain", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "before a touchdown: sole tilt decays at this rate",
     .number = [](Scenario& s) -> double& { return s.controller.landing.feet_level_gain; }},
    {.path = "controller.weight_feet_centring", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "before a touchdown: feet under the CoM (weight)",
     .number = [](Scenario& s) -> double& { return s.controller.landing.weight_feet_centring; }},
    {.path = "controller.weight_feet_centring_landing_posture", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "the same while the posture is a landing posture",
     .number = [](Scenario& s) -> double& { return s.controller.landing.weight_feet_centring_landing_posture; }},
    {.path = "controller.weight_feet_centring_one_sole_posture", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "the same for a one-sole landing posture",
     .number = [](Scenario& s) -> double& { return s.controller.landing.weight_feet_centring_one_sole_posture; }},
    {.path = "controller.feet_centring_one_sole_shift", .type = Type::Number, .bound = Bound::Interval, .lo = 0.0, .hi = 0.5, .unit = "-", .doc = "one-sole landing posture: the centring's sole weights move this much toward the mid-point",
     .number = [](Scenario& s) -> double& { return s.controller.landing.feet_centring_one_sole_shift; }},
    {.path = "controller.feet_centring_gain", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "feet-centring rate",
     .number = [](Scenario& s) -> double& { return s.controller.landing.feet_centring_gain; }},
    {.path = "controller.contact_rate_deadzone", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N/s", .doc = "standing: |ḟ_c,i*| below this is not integrated",
     .number = [](Scenario& s) -> double& { return s.controller.contact.contact_rate_deadzone; }},
    {.path = "controller.settle_epsilon_step", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "settling: ε_land increment per step (ramp mode)",
     .number = [](Scenario& s) -> double& { return s.controller.settle.settle_epsilon_step; }},
    {.path = "controller.landing_leg_limit_scale", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "landing: the legs get this fraction of the model's limits",
     .number = [](Scenario& s) -> double& { return s.controller.landing.landing_leg_limit_scale; }},
    {.path = "controller.left_sole_frame", .type = Type::Text, .doc = "the left sole's frame", .text = [](Scenario& s) -> std::string& { return s.controller.contact.left_sole_frame; }},
    {.path = "controller.right_sole_frame", .type = Type::Text, .doc = "the right sole's frame", .text = [](Scenario& s) -> std::string& { return s.controller.contact.right_sole_frame; }},
    {.path = "controller.K_s", .type = Type::Vector, .bound = Bound::Positive, .unit = "1/s", .doc = "postural gains per joint (§4.6)",
     .vector = [](Scenario& s) -> Eigen::VectorXd& { return s.controller.tasks.K_s; }, .default_text = "[] (the spec's diag(2,2,2, 1.3333×8, 2×12), 2 for another joint count)"},
    {.path = "controller.thrust_max_N", .type = Type::Vector, .bound = Bound::Positive, .unit = "N", .doc = "T_max per jet as the controller knows it",
     .vector = [](Scenario& s) -> Eigen::VectorXd& { return s.controller.bounds.thrust_max_N; }, .default_text = "[] (the model's jets)"},
    {.path = "controller.joint_limits_deg", .type = Type::Custom, .unit = "deg", .doc = "controller joint limits: [{joint, lower_deg, upper_deg}]; joints not listed get the model's scaled by §4.7", .choices = "array", .noun = "array", .default_text = "the spec's"},
    {.path = "controller.contact", .type = Type::Object, .doc = "the sole's contact rows (friction cone, torsion, CoP), shared with the balancing joint servo"},
    {.path = "controller.contact.mu", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "Coulomb friction coefficient",
     .number = [](Scenario& s) -> double& { return s.controller.contact.rows.mu; }},
    {.path = "controller.contact.mu_torsional", .type = Type::Number, .bound = Bound::NonNegative, .unit = "m", .doc = "|τ_z| ≤ μ_t f_z",
     .number = [](Scenario& s) -> double& { return s.controller.contact.rows.mu_torsional; }},
    {.path = "controller.contact.fz_min_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "minimum normal force",
     .number = [](Scenario& s) -> double& { return s.controller.contact.rows.fz_min_N; }},
    {.path = "controller.contact.sides", .type = Type::Integer, .bound = Bound::Interval, .lo = 3, .hi = 64, .unit = "-", .doc = "sides of the friction polygon",
     .integer = [](Scenario& s) -> int& { return s.controller.contact.rows.sides; }},
    {.path = "controller.contact.cop_x_min_m", .type = Type::Number, .bound = Bound::Any, .unit = "m", .doc = "CoP rectangle, sole frame: x min",
     .number = [](Scenario& s) -> double& { return s.controller.contact.rows.cop_x_min_m; }},
    {.path = "controller.contact.cop_x_max_m", .type = Type::Number, .bound = Bound::Any, .unit = "m", .doc = "x max",
     .number = [](Scenario& s) -> double& { return s.controller.contact.rows.cop_x_max_m; }},
    {.path = "controller.contact.cop_y_min_m", .type = Type::Number, .bound = Bound::Any, .unit = "m", .doc = "y min",
     .number = [](Scenario& s) -> double& { return s.controller.contact.rows.cop_y_min_m; }},
    {.path = "controller.contact.cop_y_max_m", .type = Type::Number, .bound = Bound::Any, .unit = "m", .doc = "y max",
     .number = [](Scenario& s) -> double& { return s.controller.contact.rows.cop_y_max_m; }},
    {.path = "controller.qp", .type = Type::Object, .doc = "the active-set QP solver"},
    {.path = "controller.qp.max_iterations", .type = Type::Integer, .bound = Bound::Interval, .lo = 1, .hi = 1000000, .unit = "-", .doc = "working-set changes per solve",
     .integer = [](Scenario& s) -> int& { return s.controller.qp.max_iterations; }},
    {.path = "controller.qp.feasibility_tolerance", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "a constraint counts as violated beyond this",
     .number = [](Scenario& s) -> double& { return s.controller.qp.feasibility_tolerance; }},
    {.path = "controller.qp.linear_dependence_tolerance", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "linear-dependence test of a new constraint",
     .number = [](Scenario& s) -> double& { return s.controller.qp.linear_dependence_tolerance; }},
    {.path = "controller.qp.pivot_tolerance", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "smallest pivot",
     .number = [](Scenario& s) -> double& { return s.controller.qp.pivot_tolerance; }},
    {.path = "controller.qp.refinement_steps", .type = Type::Integer, .bound = Bound::Interval, .lo = 0, .hi = 100, .unit = "-", .doc = "iterative refinement steps",
     .integer = [](Scenario& s) -> int& { return s.controller.qp.refinement_steps; }},
    {.path = "controller.qp.acceptance_tolerance", .type = Type::Number, .bound = Bound::Positive, .unit = "-", .doc = "a solution is accepted within this",
     .number = [](Scenario& s) -> double& { return s.controller.qp.acceptance_tolerance; }},
    {.path = "maneuvers", .type = Type::Custom, .unit = "", .doc = "the pilot's timeline (spec §5.3): an array of the objects below", .choices = "array", .noun = "array", .default_text = "[]"},
    {.path = "maneuvers[].start_s", .type = Type::Custom, .unit = "s", .doc = "buttons held from (required)", .choices = "[0, 86400]", .noun = "number", .default_text = "required"},
    {.path = "maneuvers[].end_s", .type = Type::Custom, .unit = "s", .doc = "until (required)", .choices = "> start_s, ≤ 86400", .noun = "number", .default_text = "required"},
    {.path = "maneuvers[].maneuver", .type = Type::Custom, .unit = "", .doc = "up, down, forward, backward, left, right, yaw_left, yaw_right, hover, takeoff, land (required)", .choices = "one of the maneuvers", .noun = "string", .default_text = "required"},
    {.path = "references", .type = Type::Object, .doc = "the reference generator (spec §5.1–§5.2)"},
    {.path = "references.post_fault", .type = Type::Custom, .unit = "", .doc = "offline-optimizer files (jetsim refgen): posture and roll/pitch after their jet's fault", .choices = "array of files", .noun = "array", .default_text = "[]"},
    {.path = "references.landing_after_fault", .type = Type::Custom, .unit = "", .doc = "landing postures (jetsim refgen --landing) taken before landing after their jet's fault", .choices = "array of files", .noun = "array", .default_text = "[]"},
    {.path = "references.landing_posture_blend_s", .type = Type::Number, .bound = Bound::NonNegative, .unit = "s", .doc = "blend time into a landing posture",
     .number = [](Scenario& s) -> double& { return s.references.landing_posture_blend_s; }},
    {.path = "references.landing_posture_settle_s", .type = Type::Number, .bound = Bound::NonNegative, .unit = "s", .doc = "the descent waits this long after the blend",
     .number = [](Scenario& s) -> double& { return s.references.landing_posture_settle_s; }},
    {.path = "references.landing_posture_blend_headroom_N", .type = Type::Number, .bound = Bound::NonNegative, .unit = "N", .doc = "the blend slows while the healthy jets have less thrust headroom (0: no wait)",
     .number = [](Scenario& s) -> double& { return s.references.landing_posture_blend_headroom_N; }},
    {.path = "references.landing_posture_blend_max_s", .type = Type::Number, .bound = Bound::NonNegative, .unit = "s", .doc = "the slowest blend (≥ landing_posture_blend_s)",
     .number = [](Scenario& s) -> double& { return s.references.landing_posture_blend_max_s; }},
    {.path = "references.step_m", .type = Type::Vec3, .bound = Bound::NonNegative, .unit = "m", .doc = "pilot step per control step (x, y, z of the yaw frame)",
     .vec3 = [](Scenario& s) -> Vec3& { return s.references.step_m; }},
    {.path = "references.step_rpy_deg", .type = Type::Vec3, .bound = Bound::NonNegative, .unit = "deg", .doc = "pilot attitude step per control step",
     .vec3 = [](Scenario& s) -> Vec3& { return s.references.step_rpy_deg; }},
    {.path = "references.fault_slowdown_rate", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "after a fault: Δp ← Δp e^(−rate τ)",
     .number = [](Scenario& s) -> double& { return s.references.fault_slowdown_rate; }},
    {.path = "references.fault_slowdown_s", .type = Type::Number, .bound = Bound::NonNegative, .unit = "s", .doc = "how long translations are slowed",
     .number = [](Scenario& s) -> double& { return s.references.fault_slowdown_s; }},
    {.path = "references.roll_limit_deg", .type = Type::Number, .bound = Bound::Interval, .lo = 0, .hi = 90, .unit = "deg", .doc = "|roll reference| ≤ this",
     .number = [](Scenario& s) -> double& { return s.references.roll_limit_deg; }},
    {.path = "references.pitch_min_deg", .type = Type::Number, .bound = Bound::Interval, .lo = -90, .hi = 90, .unit = "deg", .doc = "pitch reference ≥ this (≤ pitch_max_deg)",
     .number = [](Scenario& s) -> double& { return s.references.pitch_min_deg; }},
    {.path = "references.pitch_max_deg", .type = Type::Number, .bound = Bound::Interval, .lo = -90, .hi = 90, .unit = "deg", .doc = "pitch reference ≤ this",
     .number = [](Scenario& s) -> double& { return s.references.pitch_max_deg; }},
    {.path = "references.com_settling_s", .type = Type::Number, .bound = Bound::Positive, .unit = "s", .doc = "minimum-jerk time of the CoM reference",
     .number = [](Scenario& s) -> double& { return s.references.com_settling_s; }},
    {.path = "references.jerk_settling_s", .type = Type::Number, .bound = Bound::Positive, .unit = "s", .doc = "minimum-jerk time giving the jerk",
     .number = [](Scenario& s) -> double& { return s.references.jerk_settling_s; }},
    {.path = "references.joint_settling_s", .type = Type::Number, .bound = Bound::Positive, .unit = "s", .doc = "minimum-jerk time of the joint references",
     .number = [](Scenario& s) -> double& { return s.references.joint_settling_s; }},
    {.path = "references.omega_settling_s", .type = Type::Number, .bound = Bound::Positive, .unit = "s", .doc = "minimum-jerk time of ω_d",
     .number = [](Scenario& s) -> double& { return s.references.omega_settling_s; }},
    {.path = "references.rotation_gain", .type = Type::Number, .bound = Bound::NonNegative, .unit = "-", .doc = "k_R of the SO(3) smoother",
     .number = [](Scenario& s) -> double& { return s.references.rotation_gain; }},
    {.path = "references.landing_gain", .type = Type::Number, .bound = Bound::NonNegative, .unit = "1/s", .doc = "landing: descent speed = gain · clearance, clamped",
     .number = [](Scenario& s) -> double& { return s.references.landing_gain; }},
    {.path = "references.landing_speed_min", .type = Type::Number, .bound = Bound::Positive, .unit = "m/s", .doc = "landing: slowest descent",
     .number = [](Scenario& s) -> double& { return s.references.landing_speed_min; }},
    {.path = "references.landing_speed_max", .type = Type::Number, .bound = Bound::Positive, .unit = "m/s", .doc = "landing: fastest descent",
     .number = [](Scenario& s) -> double& { return s.references.landing_speed_max; }},
    {.path = "references.feet_level_start_m", .type = Type::Number, .bound = Bound::NonNegative, .unit = "m", .doc = "landing: feet levelling starts at this clearance",
     .number = [](Scenario& s) -> double& { return s.references.feet_level_start_m; }},
    {.path = "references.feet_level_full_m", .type = Type::Number, .bound = Bound::NonNegative, .unit = "m", .doc = "landing: and is full at this one",
     .number = [](Scenario& s) -> double& { return s.references.feet_level_full_m; }},
    {.path = "references.feet_level_start_after_fault_m", .type = Type::Number, .bound = Bound::NonNegative, .unit = "m", .doc = "the same after a jet loss",
     .number = [](Scenario& s) -> double& { return s.references.feet_level_start_after_fault_m; }},
    {.path = "references.feet_level_full_after_fault_m", .type = Type::Number, .bound = Bound::NonNegative, .unit = "m", .doc = "the same after a jet loss",
     .number = [](Scenario& s) -> double& { return s.references.feet_level_full_after_fault_m; }},
    {.path = "references.stand_on_level_soles", .type = Type::Boolean, .doc = "after a touchdown the attitude reference keeps the soles level", .boolean = [](Scenario& s) -> bool& { return s.references.stand_on_level_soles; }},
    {.path = "references.ground_box_min_m", .type = Type::Vec3, .bound = Bound::Any, .unit = "m", .doc = "standing: the CoM reference stays in this box around the landing point (min)",
     .vec3 = [](Scenario& s) -> Vec3& { return s.references.ground_box_min_m; }},
    {.path = "references.ground_box_max_m", .type = Type::Vec3, .bound = Bound::Any, .unit = "m", .doc = "and max",
     .vec3 = [](Scenario& s) -> Vec3& { return s.references.ground_box_max_m; }},
  };
  return table;
}
// clang-format on

std::vector<std::string> childrenOf(const std::string& path) {
  std::vector<std::string> out;
  for (const Field& f : fields())
    if (parentOf(f.path) == path) out.push_back(leafOf(f.path));
  return out;
}

void readSection(const Reader& r, const json& j, const std::string& path, Scenario& sc) {
  r.object(j, path, childrenOf(path));
  for (const Field& f : fields()) {
    if (f.type == Type::Custom || parentOf(f.path) != path) continue;
    const std::string key = leafOf(f.path);
    if (j.contains(key)) readValue(r, f, j[key], f.path, sc);
  }
}

Scenario defaultScenario() {
  Scenario sc;
  sc.plant.world.ground = false;
  sc.plant.turbine.model = sim::TurbineModel::Ideal;
  return sc;
}

}  // namespace jetsim::scenario::detail
