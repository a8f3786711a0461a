#include "jetsim/session/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "jetsim/common/error.hpp"
#include "jetsim/signals/jet_status.hpp"

namespace jetsim::session {

using telemetry::Summary;
using telemetry::TelemetryFrame;

namespace {

constexpr double kMonitorThrust_N = 10.0;  // jets of a standing start are monitored above this thrust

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

// ---- Session ----------------------------------------------------------------------------------------

Session::~Session() = default;

double Session::time() const {
  return plant_->time();
}

void Session::recordFault(const signals::FaultEvent& e) {
  detection_.recordFault(e.jet, signals::toString(e.kind), e.t, isActuatorOrSensorFault(e.kind));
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
      // a stop is the end of an open-ended run, and an interruption of any other
      if (scenario_.openEnded())
        finished_ = true;
      else
        fail("stopped by command at t = " + std::to_string(plant_->time()) + " s");
      break;
  }
}

bool Session::tick() {
  if (!drainCommands()) return false;
  if (paused_) return true;
  if (steps_ >= total_steps_) {
    finished_ = true;
    return false;
  }
  const double t = plant_->time();
  sense();
  monitorJets(t);
  readPilot(t);
  if (ground_on_) estimateGround(t);
  updateReferences(t);
  superviseModes();
  runController(t);
  actuate();
  recordTelemetry(t);
  judgeSurvival(t);
  wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  if (steps_ >= total_steps_) finished_ = true;
  return !finished_;
}

/// The runtime commands queued since the last tick; false when one of them ended the run.
bool Session::drainCommands() {
  if (finished_) return false;
  if (!wall_started_) {
    wall_started_ = true;
    wall_start_ = std::chrono::steady_clock::now();
  }
  queue_.drain(drained_);
  for (const SessionCommand& c : drained_) handle(c);
  return !finished_;
}

void Session::sense() {
  if (delayed_.size() > 1) {  // sensors.delay_steps: the controller sees the readings of k steps ago
    plant_->sense(delayed_[delay_next_]);
    delay_next_ = (delay_next_ + 1) % delayed_.size();
    readings_ = delayed_[delay_next_];
  } else {
    plant_->sense(readings_);
  }
  frame_.thrust_true_N = plant_->truth().thrust_N;  // truth now (with sensors.delay_steps the readings are older)
  // no physics step yet, so no contact force: the weight of a robot placed standing rests on both soles
  if (ground_on_ && steps_ == 0 && scenario_.initial.on_ground)
    for (Vec6& w : readings_.wrench_feet_W) {
      w.setZero();
      w[2] = 0.5 * controller_->dynamics().totalMass() * scenario_.plant.world.gravity;
    }
}

/// Which jets the detector watches, its update with the previous command, and the detection records.
void Session::monitorJets(double t) {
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
  // below kMonitorThrust_N the thrust-to-RPM map is so steep that thrust noise reads as thousands of RPM: a
  // jet is watched from the first time it carries more, and a healthy jet throttled below it while settling
  // leaves the watch; a flagged jet stays watched (docs/ground.md "Detection on the ground")
  for (int k = 0; k < K_; ++k) {
    char& watched = monitored_[static_cast<std::size_t>(k)];
    if (watched && modes_.settling() && status_[k] == 0 && readings_.thrust_N[k] < kMonitorThrust_N) watched = 0;
    if (!watched) {
      detector_->rearm(k, readings_.thrust_N[k]);
      if (readings_.thrust_N[k] > kMonitorThrust_N) watched = 1;
    }
  }
  const auto& health =
      detector_->update(t, readings_.rpm, readings_.thrust_N, command_.thrust_rate_Nps);  // previous command
  for (int k = 0; k < K_; ++k) {
    const fault::JetDiagnostics& d = health[static_cast<std::size_t>(k)];
    status_[k] = static_cast<int>(d.status);
    frame_.rpm_meas[k] = d.rpm_meas;
    frame_.rpm_ref[k] = d.rpm_ref;
    frame_.window_mean_rpm[k] = d.window_mean;
    frame_.capacity[k] = d.capacity;
  }
  controller_->setJetCapacity(frame_.capacity);
  detection_.observe(t, status_, frame_.capacity);
}

/// The pilot's buttons: the scenario's timeline, or the runtime maneuver (Appendix C step 5).
void Session::readPilot(double t) {
  pilot_ = {};
  if (manual_) {
    if (t < manual_end_s_) pilot_ = control::pilotInput(manual_maneuver_);
    return;
  }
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

/// The ground estimate from the readings (contact phase, soles, CoM), its frame fields and ground metrics.
void Session::estimateGround(double t) {
  const control::GroundEstimate& e = ground_estimator_->update(readings_);
  ground_ = e.input;  // its thrust headroom is set by updateReferences, before the reference generator reads it
  for (int i = 0; i < 4; ++i) frame_.com_sole_offset_m[i] = e.com_sole_offset_m[i];
  frame_.sole_tilt_deg[0] = e.sole_tilt_deg[0];
  frame_.sole_tilt_deg[1] = e.sole_tilt_deg[1];
  frame_.row_violation_meas = 0.0;
  bool loaded = false;
  for (int i = 0; i < 2; ++i)
    if (readings_.wrench_feet_W[i][2] > scenario_.controller.contact.contact_load_N) {  // the controller's loaded foot
      const double v = controller_->contactConstraints().worstViolation(e.X_sole[i].R, readings_.wrench_feet_W[i]);
      frame_.row_violation_meas = loaded ? std::max(frame_.row_violation_meas, v) : v;
      loaded = true;
    }
  ground_metrics_.record(t, static_cast<int>(e.phase), reference_generator_->landing(), e.X_sole[0].p, e.X_sole[1].p,
                         ground_.clearance_m, frame_, loaded);
  frame_.contact_phase = static_cast<int>(e.phase);
  frame_.foot_wrench = readings_.wrench_feet_W;
  frame_.sole_clearance_m = ground_.clearance_m;
}

/// The reference generator's step (Appendix C steps 6–7), with the healthy jets' smallest thrust headroom (a
/// landing posture's blend waits for it).
void Session::updateReferences(double t) {
  const Eigen::VectorXd& T_max = controller_->effectiveThrustMax();
  double h = std::numeric_limits<double>::infinity();
  for (int k = 0; k < static_cast<int>(status_.size()); ++k)
    if (signals::jetCommanded(status_[k])) {
      const double h_k = T_max[k] - readings_.thrust_N[k];
      if (std::isnan(h_k) || h_k < h) h = h_k;  // a missing reading stays NaN (the blend's slowest)
    }
  ground_.thrust_headroom_N = h;
  reference_generator_->step(t, pilot_, status_, ground_, references_);
}

/// The flight mode, and from it what the controller's contact phase is told.
void Session::superviseModes() {
  control::FlightModeInputs in;
  in.ground = ground_on_;
  if (ground_on_) in.contact = ground_estimator_->contact().phase();
  in.sole_clearance_m = ground_.clearance_m;
  in.landing = reference_generator_->landing();
  in.takeoff = pilot_.takeoff;
  modes_.update(in);
  control::ContactCommand& c = modes_.command();
  c.feet_level = reference_generator_->feetLevel();
  frame_.landing_posture_jet = reference_generator_->raw().landing_posture_jet;
  c.landing_posture = frame_.landing_posture_jet >= 0;
  c.com_sole_weights = reference_generator_->raw().landing_com_sole_weights;
  frame_.landing = reference_generator_->landing();
  frame_.takeoff = pilot_.takeoff;
}

void Session::runController(double t) {
  control_start_ = std::chrono::steady_clock::now();
  controller_->step(t, readings_, status_, references_, modes_.command(), command_, diag_);
  frame_.foot_wrench_cmd = diag_.contact_wrench;
  frame_.shared_settle = diag_.shared_settle;  // false (σ 0) whenever the contact QP did not run
  frame_.settle_sigma = diag_.settle_sigma;
  frame_.row_violation_cmd = diag_.contact_qp ? diag_.contact_row_violation : 0.0;
  if (diag_.contact_qp) ground_metrics_.recordCommand(diag_.contact_row_violation);
  control_end_ = std::chrono::steady_clock::now();
}

void Session::actuate() {
  plant_->apply(command_);
  try {
    servo_loop_->step(command_, n_physics_);
  } catch (const sim::PhysicsError& e) {  // the engine cannot go on: the run ends as failed (physics_engine.hpp)
    char at[48];
    std::snprintf(at, sizeof at, " at t = %.3f s", plant_->time());
    fail(std::string("physics engine: ") + e.what() + at);
  }
  ++steps_;
}

void Session::recordTelemetry(double t) {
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
  frame_.angular_rate_radps = readings_.omega_WB.norm();
  frame_.weight_momentum = diag_.weight_momentum;
  frame_.wrench_estimate = controller_->wrenchEstimate();
  frame_.qp_status = static_cast<int>(diag_.qp_status);
  frame_.qp_iterations = diag_.qp_iterations;
  frame_.qp_solve_time_us = diag_.qp_solve_time_us;
  frame_.controller_step_us = std::chrono::duration<double, std::micro>(control_end_ - control_start_).count();
  qp_failures_ = diag_.qp_failures;
  errors_.record(frame_, t, detection_.firstFaultTime());
}

void Session::judgeSurvival(double t) {
  if (auto reason = survival_.judge(frame_, t)) {
    fail(*reason);
  } else if (ground_on_) {
    const int b = plant_->nonFootGroundContact();
    if (b >= 0) fail(survival_.bodyTouched(model_->bodies[static_cast<std::size_t>(b)].name, t));
  }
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
  s.engine = sim::engineName(scenario_.plant.world.engine);
  s.sim_duration_s = static_cast<double>(steps_) / scenario_.rates.control_hz;
  s.wall_time_s = wall_s_;
  s.realtime_factor = wall_s_ > 0.0 ? s.sim_duration_s / wall_s_ : 0.0;
  // an open-ended run has no timeline to complete: it survived unless it failed
  const bool completed = scenario_.openEnded() || (steps_ >= total_steps_ && !stopped_);
  s.survived = completed && !failure_;
  s.failure_reason = failure_;
  if (!s.survived && !s.failure_reason) s.failure_reason = "the timeline did not complete";
  detection_.fill(s);
  errors_.fill(s);
  s.qp_solves = steps_;
  s.qp_failures = qp_failures_;
  if (ground_on_) s.ground = ground_metrics_.summary();
  s.survival = survival_.summary();
  const sim::PlantPerturbation& p = scenario_.plant.perturbation;
  s.perturbation.mass_scale = p.mass_scale;
  for (int i = 0; i < 3; ++i) s.perturbation.com_offset_m[i] = p.com_offset_m[i];
  s.perturbation.inertia_scale = p.inertia_scale;
  for (int k = 0; k < K_; ++k) {
    s.perturbation.jet_thrust_gain.push_back(p.jet_thrust_gain.size() ? p.jet_thrust_gain[k] : 1.0);
    s.perturbation.jet_axis_tilt_deg.push_back(p.jet_axis_tilt_deg.size() ? p.jet_axis_tilt_deg[k] : 0.0);
  }
  s.perturbation.sensor_delay_steps = scenario_.sensor_delay_steps;
  for (int i = 0; i < 3; ++i) s.perturbation.gyro_bias_radps[i] = scenario_.plant.gyro_bias_radps[i];
  return s;
}

}  // namespace jetsim::session
