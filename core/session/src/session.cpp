#include "jetsim/session/session.hpp"

#include "jetsim/dynamics/static_balance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/loader.hpp"

namespace jetsim::session {

using telemetry::DetectionRecord;
using telemetry::FaultRecord;
using telemetry::Summary;
using telemetry::TelemetryFrame;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kMaxTiltDeg = 45.0;             // |roll|, |pitch| limit of survival
constexpr double kMaxComError = 1.0;             // [m]
constexpr double kMaxComDrop = 2.0;              // [m] below the initial CoM height ("touched the ground" proxy)
constexpr double kLastWindow_s = 10.0;           // mean over the last 10 s
constexpr double kMonitorThrust_N = 10.0;        // jets of a standing start are monitored above this thrust
constexpr double kTouchdownClearance_m = 0.005;  // landing: soles this close to the ground are standing
constexpr double kSettleClearance_m = 0.03;      // settling: a sole rocking up by less than this is standing

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

/// Lowest point of the robot's box, sphere and cylinder colliders at q (world z); +∞ without colliders.
double lowestColliderZ(const model::RobotModel& m, const Configuration& q) {
  dynamics::FloatingBaseDynamics kin(m);
  kin.setConfiguration(q);
  double z_min = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < m.bodies.size(); ++b)
    for (const model::Geometry& g : m.bodies[b].collisions) {
      const SE3 X = kin.bodyPose(static_cast<int>(b)) * g.X_BG;
      switch (g.type) {
        case model::Geometry::Type::Sphere:
          z_min = std::min(z_min, X.p.z() - g.radius);
          break;
        case model::Geometry::Type::Box:
          for (int c = 0; c < 8; ++c) {
            const Vec3 corner(c & 1 ? 0.5 : -0.5, c & 2 ? 0.5 : -0.5, c & 4 ? 0.5 : -0.5);
            z_min = std::min(z_min, X.act(corner.cwiseProduct(g.box_size)).z());
          }
          break;
        case model::Geometry::Type::Cylinder: {
          const Vec3 axis = X.R.col(2);
          const double rim = g.radius * std::sqrt(std::max(0.0, 1.0 - axis.z() * axis.z()));
          for (double end : {-0.5, 0.5}) z_min = std::min(z_min, (X.p + end * g.length * axis).z() - rim);
          break;
        }
        case model::Geometry::Type::Mesh:
          break;
      }
    }
  return z_min;
}

bool isActuatorOrSensorFault(signals::FaultKind kind) {
  return kind != signals::FaultKind::Clear;
}

}  // namespace

// ---- CommandQueue -------------------------------------------------------------------------------------

void CommandQueue::push(const SessionCommand& command) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(command);
  }
  cv_.notify_all();
}

void CommandQueue::drain(std::vector<SessionCommand>& out) {
  out.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending_.empty()) return;
  out.insert(out.end(), pending_.begin(), pending_.end());
  pending_.clear();
}

void CommandQueue::waitFor(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return !pending_.empty(); });
}

// ---- Session ------------------------------------------------------------------------------------------

Session::Session(const scenario::Scenario& sc) : scenario_(sc) {
  scenario_.validate();
  // problems inside the robot's files are FileInputErrors: the service shows their keys only (docs/server.md
  // "Security")
  const std::string& src = scenario_.source;
  const model::ControlledJoints controlled = loadFileFor(src, "robot.controlled_joints", "controlled-joints file",
                                                         [&] { return model::readControlledJoints(scenario_.robot.controlled_joints); });
  const std::vector<model::JetSpec> jets =
      loadFileFor(src, "robot.jets", "jets file", [&] { return model::readJets(scenario_.robot.jets); });
  model_ = std::make_unique<model::RobotModel>(loadFileFor(src, "robot", "robot (URDF, joints and jets files)", [&] {
    return model::loadRobotModel(scenario_.robot.urdf, controlled, jets);
  }));
  const model::RobotModel& m = *model_;
  K_ = static_cast<int>(m.jets.size());
  if (K_ == 0) throwInputError(scenario_.source + ": robot.jets", "the robot has no jets");
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i)
    if (scenario_.faults[i].jet >= K_)
      throwInputError(scenario_.source + ": faults[" + std::to_string(i) + "].jet", "jet index out of range");
  n_physics_ = scenario_.rates.physicsStepsPerControl();
  total_steps_ = std::lround(scenario_.duration_s * scenario_.rates.control_hz);

  // initial state: hover at the initial posture
  Configuration q0 = Configuration::zero(m.dofs());
  if (!scenario_.initial.posture.empty())
    q0.s = loadFileFor(src, "initial_state.posture", "posture file",
                       [&] { return model::readPosture(scenario_.initial.posture, m); });
  q0.p_WB = scenario_.initial.base_position_m;
  q0.R_WB = rotationFromRpy(scenario_.initial.base_rpy_deg * kDegToRad);
  ground_on_ = scenario_.plant.world.ground;
  Eigen::VectorXd T0 = Eigen::VectorXd::Zero(K_);
  if (scenario_.initial.on_ground) {  // standing, jets at 0 N: the lowest collider 1 mm above the ground
    q0.p_WB.z() = 0.0;
    const double z_low = lowestColliderZ(m, q0);
    if (!std::isfinite(z_low))
      throwInputError(scenario_.source + ": initial_state.on_ground",
                      "the robot has no box, sphere or cylinder collider");
    q0.p_WB.z() = -z_low;
  } else {
    T0 = dynamics::staticBalanceThrusts(m, q0, scenario_.plant.world.gravity);
    for (int k = 0; k < K_; ++k)
      if (!(T0[k] >= 0.0 && T0[k] <= m.jets[static_cast<std::size_t>(k)].max_thrust_N))
        throwInputError(scenario_.source + ": initial_state",
                        "no feasible hover at the initial state (static-balance thrust of jet " + std::to_string(k) +
                            " is " + std::to_string(T0[k]) + " N)");
  }
  {
    dynamics::FloatingBaseDynamics dyn(m);
    dyn.update(q0, T0);
    references_.p_d = dyn.com();
    z0_ = dyn.com().z();
  }
  references_.R_d = q0.R_WB;
  references_.s_d = q0.s;

  plant_ = std::make_unique<sim::Plant>(m, scenario_.plant);
  plant_->reset(q0, Velocity::Zero(m.nv()), T0);
  for (const signals::FaultEvent& e : scenario_.faults) plant_->schedule(e);
  detector_ = std::make_unique<fault::RpmFaultDetector>(m.jets, scenario_.detector);
  controller_ = std::make_unique<control::FlightController>(m, scenario_.controller);

  // references: the post-fault files are resolved by jet and joint name against this robot
  control::ReferenceGeneratorSettings reference_settings = scenario_.references;
  auto resolve = [&](const scenario::PostFaultReferenceFile& f, const std::string& key) {
    control::PostFaultReference r;
    r.source = f.path;
    for (int k = 0; k < K_; ++k)
      if (m.jets[static_cast<std::size_t>(k)].name == f.failed_jet) r.jet = k;
    if (r.jet < 0)
      throwInputError(key + ": " + f.path + ": failed_jet", "no jet named \"" + f.failed_jet + "\" on this robot");
    r.s = q0.s;  // joints the file does not name keep the initial posture
    std::vector<bool> named(static_cast<std::size_t>(m.dofs()), false);
    for (std::size_t i = 0; i < f.joint_names.size(); ++i) {
      int index = -1;
      for (int j = 0; j < m.dofs(); ++j)
        if (m.joints[static_cast<std::size_t>(j)].name == f.joint_names[i]) index = j;
      if (index < 0)
        throwInputError(key + ": " + f.path + ": joint_names[" + std::to_string(i) + "]",
                        "no controlled joint named \"" + f.joint_names[i] + "\" on this robot");
      r.s[index] = f.joint_positions_rad[i];
      named[static_cast<std::size_t>(index)] = true;
    }
    for (int j = 0; j < m.dofs(); ++j)
      if (!named[static_cast<std::size_t>(j)])
        throwInputError(key + ": " + f.path + ": joint_names",
                        "controlled joint \"" + m.joints[static_cast<std::size_t>(j)].name + "\" is missing");
    r.roll_rad = f.rpy_rad[0];
    r.pitch_rad = f.rpy_rad[1];
    r.com_sole_weights = f.landing_com_sole_weights;
    if (!f.landing_soles.empty()) {  // the weights are (left, right) for the controller
      const std::string& left = scenario_.controller.left_sole_frame;
      const std::string& right = scenario_.controller.right_sole_frame;
      if (f.landing_soles[0] == right && f.landing_soles[1] == left) {
        r.com_sole_weights = f.landing_com_sole_weights.reverse();
      } else if (f.landing_soles[0] != left || f.landing_soles[1] != right) {
        throwInputError(key + ": " + f.path + ": landing.soles",
                        "[\"" + f.landing_soles[0] + "\", \"" + f.landing_soles[1] +
                            "\"] are not the controller's soles (\"" + left + "\", \"" + right + "\")");
      }
    }
    return r;
  };
  for (const char* key : {"references.post_fault", "references.landing_after_fault"}) {
    const bool landing = std::string(key) == "references.landing_after_fault";
    const auto& files = landing ? scenario_.landing_references : scenario_.post_fault_references;
    for (std::size_t i = 0; i < files.size(); ++i) {
      control::PostFaultReference r = loadFileFor(src, std::string(key) + "[" + std::to_string(i) + "]",
                                                  "references file", [&] { return resolve(files[i], key); });
      (landing ? reference_settings.landing_after_fault : reference_settings.post_fault).push_back(std::move(r));
    }
  }
  reference_generator_ = std::make_unique<control::ReferenceGenerator>(m.dofs(), K_, reference_settings);
  reference_generator_->reset(references_.p_d, q0.R_WB, q0.s);
  waypoint_buffer_.reserve(static_cast<std::size_t>(control::ReferenceGenerator::capacity()));

  readings_.resize(m.dofs(), K_);
  command_.resize(m.dofs(), K_);
  status_ = Eigen::VectorXi::Zero(K_);
  frame_.thrust_N = Eigen::VectorXd::Zero(K_);
  frame_.thrust_rate_cmd_Nps = Eigen::VectorXd::Zero(K_);
  frame_.rpm_meas = Eigen::VectorXd::Zero(K_);
  frame_.rpm_ref = Eigen::VectorXd::Zero(K_);
  frame_.window_mean_rpm = Eigen::VectorXd::Zero(K_);
  frame_.status = Eigen::VectorXi::Zero(K_);
  frame_.rpy_ref = rpyFromRotation(references_.R_d);
  frame_.com_ref = references_.p_d;
  frame_.base_position = q0.p_WB;
  frame_.rpy = rpyFromRotation(q0.R_WB);
  frame_.com = references_.p_d;
  frame_.joint_positions = q0.s;
  frame_.joint_references = q0.s;
  frame_.thrust_true_N = T0;
  frame_.thrust_N = T0;

  plant_->sense(readings_);
  detector_->reset(readings_.thrust_N);

  if (ground_on_) {
    kinematics_ = std::make_unique<dynamics::FloatingBaseDynamics>(m);
    q_meas_ = q0;
    const std::string* soles[2] = {&scenario_.plant.left_foot_frame, &scenario_.plant.right_foot_frame};
    for (int i = 0; i < 2; ++i) {
      const auto f = m.frameIndex(*soles[i]);
      if (!f)
        throwInputError(scenario_.source + ": world.ground",
                        "the robot has no sole frame '" + *soles[i] + "' (the ground phases need both)");
      sole_frame_[i] = *f;
    }
    kinematics_->setConfiguration(q0);
    for (int i = 0; i < 2; ++i) sole_start_[i] = kinematics_->framePose(sole_frame_[i]).p;
    clearance_prev_ = std::min(sole_start_[0].z(), sole_start_[1].z());
    ground_summary_.enabled = true;
    ground_summary_.started_on_ground = scenario_.initial.on_ground;
    if (scenario_.initial.on_ground) contact_state_.startStanding();
  }

  first_onset_ = Eigen::VectorXd::Constant(K_, std::numeric_limits<double>::infinity());
  rearm_.assign(static_cast<std::size_t>(K_), 0);
  monitored_.assign(static_cast<std::size_t>(K_), scenario_.initial.on_ground ? 0 : 1);
  faults_seen_ = 0;
  faults_.reserve(scenario_.faults.size() + 64);
  detection_.reserve(scenario_.faults.size() + 64);
  for (const signals::FaultEvent& e : scenario_.faults) recordFault(e);
  qp_us_.reserve(static_cast<std::size_t>(total_steps_) + 1);
  step_us_.reserve(static_cast<std::size_t>(total_steps_) + 1);
  drained_.reserve(64);
}

Session::~Session() = default;

double Session::time() const {
  return plant_->time();
}

void Session::recordFault(const signals::FaultEvent& e) {
  faults_.push_back({e.jet, std::string(signals::toString(e.kind)), e.t});
  if (!isActuatorOrSensorFault(e.kind)) return;
  detection_.push_back({{}, e.jet, e.t});
  first_onset_[e.jet] = std::min(first_onset_[e.jet], e.t);
  if (first_fault_t_ < 0.0 || e.t < first_fault_t_) first_fault_t_ = e.t;
}

void Session::fail(const std::string& reason) {
  if (!failure_) failure_ = reason;
  finished_ = true;
}

std::string Session::check(const SessionCommand& c) const {
  switch (c.kind) {
    case SessionCommand::Kind::InjectFault:
      try {
        c.fault.validate(K_);
      } catch (const InputError& e) {
        return e.what();
      }
      return {};
    case SessionCommand::Kind::Maneuver:
      if (c.maneuver != control::Maneuver::Hover && !(std::isfinite(c.duration_s) && c.duration_s > 0.0))
        return "duration_s must be a finite number > 0";
      return {};
    case SessionCommand::Kind::Waypoints: {
      if (c.waypoints.empty()) return "at least one waypoint is needed";
      if (static_cast<int>(c.waypoints.size()) > control::ReferenceGenerator::capacity())
        return "at most " + std::to_string(control::ReferenceGenerator::capacity()) + " waypoints";
      double t_prev = 0.0;
      for (std::size_t i = 0; i < c.waypoints.size(); ++i) {
        const control::Waypoint& w = c.waypoints[i];
        const std::string where = "waypoints[" + std::to_string(i) + "]";
        if (!(std::isfinite(w.t_s) && w.t_s > t_prev))
          return where + ".t_s must be > 0 and later than the previous waypoint";
        if (!w.com_m.allFinite() || !std::isfinite(w.yaw_rad)) return where + ": non-finite com_m or yaw";
        t_prev = w.t_s;
      }
      return {};
    }
    default:
      return {};
  }
}

void Session::handle(const SessionCommand& c) {
  if (!check(c).empty()) {
    ++rejected_commands_;
    return;
  }
  const double now = plant_->time();
  switch (c.kind) {
    case SessionCommand::Kind::Maneuver:
      manual_ = true;
      manual_maneuver_ = c.maneuver;
      manual_end_s_ = c.maneuver == control::Maneuver::Hover ? now : now + c.duration_s;
      reference_generator_->clearWaypoints();
      break;
    case SessionCommand::Kind::Waypoints:
      manual_ = true;
      manual_maneuver_ = control::Maneuver::Hover;
      waypoint_buffer_.clear();
      for (const control::Waypoint& w : c.waypoints) waypoint_buffer_.push_back({now + w.t_s, w.com_m, w.yaw_rad});
      reference_generator_->setWaypoints(now, waypoint_buffer_);
      break;
    case SessionCommand::Kind::InjectFault: {
      signals::FaultEvent e = c.fault;
      e.t = plant_->time();
      e.validate(K_);
      plant_->applyNow(e);
      recordFault(e);
      if (e.kind == signals::FaultKind::Clear) rearm_[static_cast<std::size_t>(e.jet)] = 1;
      break;
    }
    case SessionCommand::Kind::Pause:
      paused_ = true;
      break;
    case SessionCommand::Kind::Resume:
      paused_ = false;
      break;
    case SessionCommand::Kind::Stop:
      stopped_ = true;
      fail("stopped by command at t = " + std::to_string(plant_->time()) + " s");
      break;
  }
}

bool Session::tick() {
  if (finished_) return false;
  if (!wall_started_) {
    wall_started_ = true;
    wall_start_ = std::chrono::steady_clock::now();
  }
  queue_.drain(drained_);
  for (const SessionCommand& c : drained_) handle(c);
  if (finished_) return false;
  if (paused_) return true;
  if (steps_ >= total_steps_) {
    finished_ = true;
    return false;
  }

  const double t = plant_->time();
  plant_->sense(readings_);
  frame_.thrust_true_N = plant_->truth().thrust_N;  // truth at the time of the readings
  // a `clear` stands for the operator restarting that turbine and re-arming its monitoring
  const auto& timeline = plant_->faults().timeline();
  for (; faults_seen_ < plant_->faults().applied(); ++faults_seen_)
    if (timeline[faults_seen_].kind == signals::FaultKind::Clear)
      rearm_[static_cast<std::size_t>(timeline[faults_seen_].jet)] = 1;
  for (int k = 0; k < K_; ++k)
    if (rearm_[static_cast<std::size_t>(k)]) {
      detector_->rearm(k, readings_.thrust_N[k]);
      rearm_[static_cast<std::size_t>(k)] = 0;
    }
  // a robot that starts standing has its jets off: below kMonitorThrust_N the thrust-to-RPM map is so steep
  // that 0.1 N of thrust noise reads as thousands of RPM, so each jet is monitored from the first time it
  // carries more than that (a fault while it is still spooling up from 0 N goes unseen). Settling after a
  // landing, a healthy jet throttled below it leaves the watch the same way (at idle on the ground the same
  // noise flagged healthy jets); a jet already flagged stays watched
  for (int k = 0; k < K_; ++k) {
    char& watched = monitored_[static_cast<std::size_t>(k)];
    if (watched && settling_ && status_[k] == 0 && readings_.thrust_N[k] < kMonitorThrust_N) watched = 0;
    if (!watched) {
      detector_->rearm(k, readings_.thrust_N[k]);
      if (readings_.thrust_N[k] > kMonitorThrust_N) watched = 1;
    }
  }
  const auto& health = detector_->update(t, readings_.rpm, command_.thrust_rate_Nps);  // previous command
  for (int k = 0; k < K_; ++k) {
    const fault::JetDiagnostics& d = health[static_cast<std::size_t>(k)];
    status_[k] = static_cast<int>(d.status);
    frame_.rpm_meas[k] = d.rpm_meas;
    frame_.rpm_ref[k] = d.rpm_ref;
    frame_.window_mean_rpm[k] = d.window_mean;
    if (status_[k] != 0 && t < first_onset_[k] - 1e-12) ++false_alarms_;
  }
  for (DetectionRecord& r : detection_)
    if (t >= r.onset_s - 1e-12) r.observe(t, status_[r.jet]);

  // pilot (the scenario's timeline, or the runtime maneuver) and references (Appendix C steps 5–7)
  pilot_ = {};
  if (manual_) {
    if (t < manual_end_s_) pilot_ = control::pilotInput(manual_maneuver_);
  } else {
    for (const control::ManeuverInterval& m : scenario_.maneuvers)
      if (m.start_s < t && t < m.end_s) {
        const control::PilotInput p = control::pilotInput(m.maneuver);
        pilot_.forward += p.forward;
        pilot_.lateral += p.lateral;
        pilot_.up += p.up;
        pilot_.roll += p.roll;
        pilot_.pitch += p.pitch;
        pilot_.yaw += p.yaw;
        pilot_.takeoff = pilot_.takeoff || p.takeoff;
        pilot_.land = pilot_.land || p.land;
      }
    for (int* b : {&pilot_.forward, &pilot_.lateral, &pilot_.up, &pilot_.roll, &pilot_.pitch, &pilot_.yaw})
      *b = std::clamp(*b, -1, 1);
  }
  if (ground_on_) {  // contact state from the measured feet forces, sole clearance from the measured joints
    if (steps_ == 0 && scenario_.initial.on_ground)  // no physics step yet, so no contact force: the weight
      for (Vec6& w : readings_.wrench_feet_W) {      // of a robot placed standing rests on both soles
        w.setZero();
        w[2] = 0.5 * controller_->dynamics().totalMass() * scenario_.plant.world.gravity;
      }
    q_meas_.p_WB = readings_.p_WB;
    q_meas_.R_WB = readings_.R_WB;
    q_meas_.s = readings_.s;
    kinematics_->setConfiguration(q_meas_);
    const SE3 X_L = kinematics_->framePose(sole_frame_[0]), X_R = kinematics_->framePose(sole_frame_[1]);
    contact_state_.update(readings_.wrench_feet_W[signals::kLeftFoot][2],
                          readings_.wrench_feet_W[signals::kRightFoot][2]);
    ground_.in_contact = contact_state_.oneFootOrMore();
    ground_.com = kinematics_->com();
    ground_.clearance_m = std::min(X_L.p.z(), X_R.p.z());
    ground_.rpy = rpyFromRotation(readings_.R_WB);
    {  // the base attitude with level soles: R_WB turned by the rotation taking the mean sole normal to e_z
      const Vec3 n = (X_L.R.col(2) + X_R.R.col(2)).normalized();
      const Mat3 R_level = Eigen::Quaterniond::FromTwoVectors(n, Vec3::UnitZ()).toRotationMatrix() * readings_.R_WB;
      const Vec3 rpy_level = rpyFromRotation(R_level);
      ground_.level_roll = rpy_level[0];
      ground_.level_pitch = rpy_level[1];
    }
    {
      const Vec3 c_S = controller_->contactConstraints().settings().copCentre();
      for (int i = 0; i < 2; ++i) {
        const SE3& X = i == 0 ? X_L : X_R;
        const Vec3 c = X.p + X.R * c_S;
        frame_.com_sole_offset_m[2 * i] = ground_.com.x() - c.x();
        frame_.com_sole_offset_m[2 * i + 1] = ground_.com.y() - c.y();
      }
    }
    frame_.sole_tilt_deg[0] = std::acos(std::clamp(X_L.R(2, 2), -1.0, 1.0)) * kRadToDeg;
    frame_.sole_tilt_deg[1] = std::acos(std::clamp(X_R.R(2, 2), -1.0, 1.0)) * kRadToDeg;
    Summary::Ground& g = ground_summary_;
    const bool flying = contact_state_.phase() == control::ContactPhase::Flight;
    if (g.started_on_ground && !g.liftoff_t_s) {
      if (flying) {
        g.liftoff_t_s = t;
      } else {
        for (int i = 0; i < 2; ++i) {
          const Vec3 p = i == 0 ? X_L.p : X_R.p;
          g.feet_slip_before_liftoff_m = std::max(g.feet_slip_before_liftoff_m, (p - sole_start_[i]).head<2>().norm());
        }
      }
    }
    // downward sole speed of the last steps (the touchdown step itself is already slowed by the contact)
    descent_mps_[descent_next_] = (clearance_prev_ - ground_.clearance_m) * scenario_.rates.control_hz;
    descent_next_ = (descent_next_ + 1) % descent_mps_.size();
    if (was_flying_ && !flying && reference_generator_->landing() && !g.touchdown_t_s) {  // the landing's touchdown
      g.touchdown_t_s = t;
      g.touchdown_speed_mps = *std::max_element(descent_mps_.begin(), descent_mps_.end());
      g.touchdown_sole_tilt_deg[0] = frame_.sole_tilt_deg[0];
      g.touchdown_sole_tilt_deg[1] = frame_.sole_tilt_deg[1];
      const double* d = frame_.com_sole_offset_m;  // (p_G − c_L)_xy, (p_G − c_R)_xy
      g.touchdown_com_offset_m = std::hypot(0.5 * (d[0] + d[2]), 0.5 * (d[1] + d[3]));
      g.touchdown_com_sole_distance_m[0] = std::hypot(d[0], d[1]);
      g.touchdown_com_sole_distance_m[1] = std::hypot(d[2], d[3]);
    }
    if (g.touchdown_t_s)
      g.after_touchdown_phase_s[static_cast<int>(contact_state_.phase())] += 1.0 / scenario_.rates.control_hz;
    frame_.row_violation_meas = 0.0;
    bool loaded = false;
    for (int i = 0; i < 2; ++i)
      if (readings_.wrench_feet_W[i][2] > scenario_.controller.contact_load_N) {  // the controller's loaded foot
        const double v =
            controller_->contactConstraints().worstViolation((i == 0 ? X_L : X_R).R, readings_.wrench_feet_W[i]);
        frame_.row_violation_meas = loaded ? std::max(frame_.row_violation_meas, v) : v;
        loaded = true;
      }
    if (loaded) g.max_row_violation_meas = std::max(g.max_row_violation_meas, frame_.row_violation_meas);
    was_flying_ = flying;
    clearance_prev_ = ground_.clearance_m;
    frame_.contact_phase = static_cast<int>(contact_state_.phase());
    frame_.foot_wrench = readings_.wrench_feet_W;
    frame_.sole_clearance_m = ground_.clearance_m;
  }
  {  // the healthy jets' smallest thrust headroom (a landing posture's blend waits for it)
    const Eigen::VectorXd& T_max = controller_->effectiveThrustMax();
    double h = std::numeric_limits<double>::infinity();
    for (int k = 0; k < static_cast<int>(status_.size()); ++k)
      if (status_[k] == 0) {
        const double h_k = T_max[k] - readings_.thrust_N[k];
        if (std::isnan(h_k) || h_k < h) h = h_k;  // a missing reading stays NaN (the blend's slowest)
      }
    ground_.thrust_headroom_N = h;
  }
  reference_generator_->step(t, pilot_, status_, ground_, references_);
  // landing: soles within kTouchdownClearance of the ground count as standing, so the contact QP can move
  // the weight onto them (hovering on the ground, the jets carry nearly all of it and the measured forces
  // flicker around the contact threshold)
  // once settling, a landing stays on the contact QP while the soles are near the ground: the robot rocks
  // from foot to foot as the weight comes onto the legs, and the flight QP would spool the jets back up
  const bool landing = ground_on_ && reference_generator_->landing();
  if (!landing) settling_ = false;
  contact_cmd_.both_feet = contact_state_.bothFeet() || (landing && ground_.clearance_m < kTouchdownClearance_m) ||
                           (settling_ && ground_.clearance_m < kSettleClearance_m);
  contact_cmd_.takeoff = pilot_.takeoff;
  contact_cmd_.settle = landing && contact_cmd_.both_feet && (contact_state_.oneFootOrMore() || settling_);
  if (contact_cmd_.settle) settling_ = true;
  contact_cmd_.feet_level = reference_generator_->feetLevel();
  contact_cmd_.landing = reference_generator_->landing();
  frame_.landing_posture_jet = reference_generator_->raw().landing_posture_jet;
  contact_cmd_.landing_posture = frame_.landing_posture_jet >= 0;
  contact_cmd_.com_sole_weights = reference_generator_->raw().landing_com_sole_weights;
  frame_.landing = reference_generator_->landing();
  frame_.takeoff = pilot_.takeoff;

  const auto t_start = std::chrono::steady_clock::now();
  controller_->step(t, readings_, status_, references_, contact_cmd_, command_, diag_);
  frame_.foot_wrench_cmd = diag_.contact_wrench;
  frame_.shared_settle = diag_.shared_settle;  // false (σ 0) whenever the contact QP did not run
  frame_.settle_sigma = diag_.settle_sigma;
  frame_.row_violation_cmd = diag_.contact_qp ? diag_.contact_row_violation : 0.0;
  if (diag_.contact_qp)
    ground_summary_.max_row_violation_cmd =
        std::max(ground_summary_.max_row_violation_cmd, diag_.contact_row_violation);
  const auto t_end = std::chrono::steady_clock::now();
  plant_->apply(command_);
  plant_->step(n_physics_);
  ++steps_;

  // telemetry
  frame_.t = t;
  frame_.thrust_N = readings_.thrust_N;
  frame_.thrust_rate_cmd_Nps = command_.thrust_rate_Nps;
  frame_.status = status_;
  frame_.linear_momentum_error = diag_.linear_momentum_error;
  frame_.angular_momentum_error = diag_.angular_momentum_error;
  frame_.joint_error = (readings_.s - references_.s_d).norm();
  frame_.com = controller_->dynamics().com();
  frame_.com_error = diag_.com_error;
  frame_.rpy = rpyFromRotation(readings_.R_WB);
  frame_.rpy_ref = rpyFromRotation(references_.R_d);
  frame_.com_ref = references_.p_d;
  frame_.base_position = readings_.p_WB;
  frame_.joint_positions = readings_.s;
  frame_.joint_references = references_.s_d;
  frame_.attitude_error_rad = logSO3(references_.R_d.transpose() * readings_.R_WB).norm();
  frame_.weight_momentum = diag_.weight_momentum;
  frame_.qp_status = static_cast<int>(diag_.qp_status);
  frame_.qp_iterations = diag_.qp_iterations;
  frame_.qp_solve_time_us = diag_.qp_solve_time_us;
  frame_.controller_step_us = std::chrono::duration<double, std::micro>(t_end - t_start).count();

  // metrics
  qp_us_.push_back(frame_.qp_solve_time_us);
  step_us_.push_back(frame_.controller_step_us);
  qp_failures_ = diag_.qp_failures;
  const double mom = std::hypot(frame_.linear_momentum_error, frame_.angular_momentum_error);
  if (first_fault_t_ < 0.0 || t >= first_fault_t_) {
    mom_max_after_ = std::max(mom_max_after_, mom);
    joint_max_after_ = std::max(joint_max_after_, frame_.joint_error);
  }
  if (t >= scenario_.duration_s - kLastWindow_s - 1e-9) {
    mom_sum_last_ += mom;
    joint_sum_last_ += frame_.joint_error;
    ++n_last_;
  }
  com_err_max_ = std::max(com_err_max_, frame_.com_error);
  att_err_max_ = std::max(att_err_max_, frame_.attitude_error_rad);

  // survival
  if (!std::isfinite(frame_.com_error) || !frame_.rpy.allFinite())
    fail("state became non-finite at t = " + std::to_string(t) + " s");
  else if (std::abs(frame_.rpy[0]) * kRadToDeg >= kMaxTiltDeg || std::abs(frame_.rpy[1]) * kRadToDeg >= kMaxTiltDeg)
    fail("|roll| or |pitch| reached 45 deg at t = " + std::to_string(t) + " s (roll " +
         std::to_string(frame_.rpy[0] * kRadToDeg) + ", pitch " + std::to_string(frame_.rpy[1] * kRadToDeg) + ")");
  else if (frame_.com_error >= kMaxComError)
    fail("CoM error reached 1 m at t = " + std::to_string(t) + " s");
  else if (frame_.com.z() < z0_ - kMaxComDrop)
    fail("CoM fell more than 2 m below its initial height at t = " + std::to_string(t) + " s");
  else if (ground_on_) {
    const int b = plant_->nonFootGroundContact();
    if (b >= 0)
      fail("body '" + model_->bodies[static_cast<std::size_t>(b)].name +
           "' touched the ground at t = " + std::to_string(t) + " s");
  }

  wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  if (steps_ >= total_steps_) finished_ = true;
  return !finished_;
}

void Session::run(const std::function<void(const TelemetryFrame&)>& on_frame) {
  while (!finished_) {
    const long before = steps_;
    const bool more = tick();
    if (steps_ != before && on_frame) on_frame(frame_);
    if (!more) break;
    if (paused_) queue_.waitFor(std::chrono::milliseconds(50));
  }
}

Summary Session::summary() const {
  Summary s;
  s.scenario = scenario_.name;
  s.seed = scenario_.seed;
  s.sim_duration_s = static_cast<double>(steps_) / scenario_.rates.control_hz;
  s.wall_time_s = wall_s_;
  s.realtime_factor = wall_s_ > 0.0 ? s.sim_duration_s / wall_s_ : 0.0;
  const bool completed = steps_ >= total_steps_ && !stopped_;
  s.survived = completed && !failure_;
  s.failure_reason = failure_;
  if (!s.survived && !s.failure_reason) s.failure_reason = "the timeline did not complete";
  s.faults = faults_;
  s.detection = detection_;
  s.false_alarms = false_alarms_;
  s.momentum_error_max_after_fault = mom_max_after_;
  s.joint_error_max_after_fault = joint_max_after_;
  s.momentum_error_mean_last_10s = n_last_ > 0 ? mom_sum_last_ / static_cast<double>(n_last_) : 0.0;
  s.joint_error_mean_last_10s = n_last_ > 0 ? joint_sum_last_ / static_cast<double>(n_last_) : 0.0;
  s.com_error_max_m = com_err_max_;
  s.attitude_error_max_deg = att_err_max_ * kRadToDeg;
  s.qp_solves = steps_;
  s.qp_failures = qp_failures_;
  s.qp_median_us = percentile(qp_us_, 0.5);
  s.qp_p99_us = percentile(qp_us_, 0.99);
  s.controller_step_median_us = percentile(step_us_, 0.5);
  s.ground = ground_summary_;
  return s;
}

}  // namespace jetsim::session
