#include "sim_host.hpp"

#include <unistd.h>

#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "jetsim/common/error.hpp"

namespace jetsim::service {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct SimulationHost::Command {
  enum class Kind { Fault, Trajectory, Control, Load };
  Kind kind = Kind::Control;
  std::uint64_t id = 0;
  FaultRequest fault;
  TrajectoryRequest trajectory;
  SimRequest sim;
  std::shared_ptr<const scenario::Scenario> scenario;
  Done done;
  Clock::time_point received;
};

namespace {

json optionalNumber(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

std::string sanitize(const std::string& name) {
  std::string out;
  for (char c : name) out.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_');
  return out.substr(0, 60);
}

std::string stamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

}  // namespace

SimulationHost::SimulationHost(const scenario::Scenario& initial, HostSettings settings)
    : settings_(std::move(settings)), speed_(settings_.speed), paused_(settings_.start_paused) {
  buildSession(initial, "start");
}

SimulationHost::~SimulationHost() {
  stop();
}

void SimulationHost::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (started_ || stop_) return;
  started_ = true;
  thread_ = std::thread([this] { loop(); });
}

void SimulationHost::stop() {
  bool join = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    stopped_ = true;
    stop_ = true;
    join = started_;
  }
  cv_.notify_all();
  if (join) {
    thread_.join();
  } else {
    finishRun("server stopped");
  }
}

std::uint64_t SimulationHost::enqueue(Command command) {
  std::uint64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    id = ++next_id_;
    command.id = id;
    command.received = Clock::now();
    pending_.push_back(std::move(command));
  }
  cv_.notify_all();
  return id;
}

std::uint64_t SimulationHost::injectFault(const FaultRequest& request) {
  Command c;
  c.kind = Command::Kind::Fault;
  c.fault = request;
  return enqueue(std::move(c));
}

std::uint64_t SimulationHost::trajectory(const TrajectoryRequest& request) {
  Command c;
  c.kind = Command::Kind::Trajectory;
  c.trajectory = request;
  return enqueue(std::move(c));
}

std::uint64_t SimulationHost::control(const SimRequest& request, Done done) {
  Command c;
  c.kind = Command::Kind::Control;
  c.sim = request;
  c.done = std::move(done);
  return enqueue(std::move(c));
}

std::uint64_t SimulationHost::load(const scenario::Scenario& scenario, Done done) {
  Command c;
  c.kind = Command::Kind::Load;
  c.scenario = std::make_shared<const scenario::Scenario>(scenario);
  c.done = std::move(done);
  return enqueue(std::move(c));
}

std::shared_ptr<const RunInfo> SimulationHost::run() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return run_;
}

HostStatus SimulationHost::status() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return status_;
}

FaultsSnapshot SimulationHost::faults() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return {run_, faults_, detector_log_};
}

std::shared_ptr<LiveView> SimulationHost::live() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return live_;
}

json SimulationHost::eventBase(const char* kind) const {
  json e = {{"kind", kind}, {"run_id", run_ ? run_->run_id : 0}};
  if (session_) e["t_s"] = session_->time();
  return e;
}

// ---- simulation thread --------------------------------------------------------------------------------

void SimulationHost::buildSession(const scenario::Scenario& sc, const std::string& reason) {
  auto session = std::make_unique<session::Session>(sc);  // throws InputError; the old run goes on then
  const model::RobotModel& robot = session->robot();
  auto info = std::make_shared<RunInfo>();
  info->run_id = ++run_counter_;
  info->scenario_name = sc.name;
  info->scenario_source = sc.source;
  info->duration_s = sc.duration_s;
  info->control_hz = sc.rates.control_hz;
  for (const model::Jet& j : robot.jets) {
    info->jet_names.push_back(j.name);
    info->jet_engines.push_back(j.engine == model::EngineClass::Arm ? "arm" : "back");
    info->jet_max_thrust_N.push_back(j.max_thrust_N);
    info->jet_max_thrust_rate_Nps.push_back(j.max_thrust_rate_Nps);
  }
  for (const model::Joint& j : robot.joints) info->joint_names.push_back(j.name);
  info->urdf_path = sc.robot.urdf;
  info->model = std::make_shared<const model::RobotModel>(robot);
  char counter[32];
  std::snprintf(counter, sizeof counter, "%d-%03llu", static_cast<int>(getpid()),
                static_cast<unsigned long long>(info->run_id));
  info->run_dir = settings_.runs_dir + "/" + stamp() + "-" + counter + "-" + sanitize(sc.name);
  info->log_path = info->run_dir + "/log.csv";
  info->summary_path = info->run_dir + "/summary.json";
  std::error_code ec;
  std::filesystem::create_directories(info->run_dir, ec);
  if (ec) throwInputError(info->run_dir, "cannot create the run directory: " + ec.message());
  // the columns of `jetsim run`, joints included, so that the run browser can redraw the run
  auto log = std::make_unique<telemetry::CsvLog>(info->log_path, robot, sc.plant.world.gravity);
  log->rotateAt(settings_.log_cap_bytes);

  if (session_) finishRun(reason == "reset" ? "reset" : "replaced");
  session_ = std::move(session);
  if (settings_.mcap) {
    session::McapRecorderOptions rec;
    rec.derive_events = false;  // the hub's events are recorded instead (afterTick)
    rec.size_limit_bytes = settings_.mcap_cap_bytes;
    recorded_events_ = hub_.eventSeq();
    recorder_ = std::make_unique<session::McapRecorder>(info->run_dir + "/run.mcap", session_->robot(),
                                                        telemetry::ChannelRun{info->run_id, sc.name},
                                                        std::vector<signals::FaultEvent>{}, rec);
  }
  scenario_ = std::make_unique<scenario::Scenario>(sc);
  log_ = std::move(log);
  run_closed_ = false;
  previous_status_ = Eigen::VectorXi::Zero(static_cast<Eigen::Index>(robot.jets.size()));
  previous_qp_status_ = 0;
  last_summary_ = Clock::now();
  wall_anchor_ = Clock::now();
  sim_anchor_ = session_->time();
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    run_ = info;
    faults_.clear();
    detector_log_.clear();
    for (const signals::FaultEvent& e : sc.faults) {
      TrackedFault r;
      r.from_scenario = true;
      r.event = e;
      r.at_s = e.t;
      faults_.push_back(r);
    }
  }
  writeSummary();
  if (settings_.render) buildRenderer(*session_, sc, reason == "reset");
  FrameMeta meta{++frame_seq_, speed_, paused_, false, unixMicros()};
  hub_.publishFrame(session_->frame(), run_, meta);
  if (live_) live_->renderer->publish(session_->frame());
  publishStatus();
  json event = eventBase("scenario_loaded");
  event["reason"] = reason;
  event["run"] = info->toJson();
  hub_.publishEvent(std::move(event));
}

void SimulationHost::buildRenderer(const session::Session& session, const scenario::Scenario& sc, bool same_robot) {
  std::vector<render::FaultMark> faults;
  for (const signals::FaultEvent& e : sc.faults) faults.push_back({e.jet, std::string(signals::toString(e.kind)), e.t});
  std::shared_ptr<LiveView> view;
  if (same_robot && live_) {
    view = live_;  // a reset: same scenario, same robot — start the renderer over
    view->renderer->reset();
  } else {
    try {
      auto fresh = std::make_shared<LiveView>();
      fresh->generation = ++live_generation_;
      fresh->model = std::make_unique<const model::RobotModel>(session.robot());
      fresh->renderer = std::make_unique<render::LiveRenderer>(*fresh->model, settings_.live);
      view = std::move(fresh);
    } catch (const std::exception& e) {
      std::cerr << "jetsim serve: rendering is off: " << e.what() << std::endl;
    }
  }
  if (view) {
    view->renderer->setScenarioName(sc.name);
    view->renderer->setFaults(faults);
  }
  std::shared_ptr<LiveView> old;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    old = std::move(live_);
    live_ = std::move(view);
  }
  // `old` (a replaced renderer) is joined here unless a stream or a frame request still holds it
}

void SimulationHost::writeSummary() {
  if (!session_ || !run_) return;
  const std::string tmp = run_->summary_path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return;
    out << telemetry::summaryJson(session_->summary());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, run_->summary_path, ec);
  last_summary_ = Clock::now();
}

void SimulationHost::finishRun(const char* why) {
  if (!session_ || run_closed_) return;
  run_closed_ = true;
  if (log_) log_->close();

  writeSummary();
  const telemetry::Summary summary = session_->summary();
  json event = eventBase(summary.survived || !session_->finished() ? "run_finished" : "crash");
  event["why"] = why;
  event["survived"] = summary.survived;
  event["failure_reason"] = summary.failure_reason ? json(*summary.failure_reason) : json(nullptr);
  event["summary_path"] = run_->summary_path;
  hub_.publishEvent(std::move(event));
  if (recorder_) {  // with the run's last events, the end among them
    for (const auto& e : hub_.eventsSince(recorded_events_)) recorder_->event(*e, session_->time());
    recorder_.reset();
  }
  publishStatus();
}

void SimulationHost::publishStatus() {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  status_.sim_time_s = session_ ? session_->time() : 0.0;
  status_.speed = speed_;
  status_.paused = paused_;
  status_.finished = !session_ || session_->finished() || run_closed_;
  status_.run_id = run_ ? run_->run_id : 0;
  status_.steps = session_ ? session_->steps() : 0;
  if (session_ && status_.finished) {
    const telemetry::Summary s = session_->summary();
    status_.failure = s.failure_reason;
    status_.survived = s.survived;
  } else {
    status_.failure.reset();
    status_.survived = false;
  }
}

void SimulationHost::pushFault(TrackedFault& r) {
  try {
    r.event.validate(static_cast<int>(previous_status_.size()));
  } catch (const std::exception& e) {
    r.state = TrackedFault::State::Dropped;
    r.note = e.what();
    return;
  }
  session::SessionCommand c;
  c.kind = session::SessionCommand::Kind::InjectFault;
  c.fault = r.event;
  session_->commands().push(c);
  r.state = TrackedFault::State::Pending;
}

void SimulationHost::apply(Command& c) {
  const bool over = !session_ || session_->finished() || run_closed_;
  switch (c.kind) {
    case Command::Kind::Fault: {
      TrackedFault r;
      r.id = c.id;
      r.received = c.received;
      r.event.jet = c.fault.jet;
      r.event.kind = c.fault.kind;
      r.event.fraction = c.fault.fraction;
      r.event.rpm_mode = c.fault.rpm_mode;
      r.at_s = c.fault.at_s;
      r.event.t = c.fault.at_s.value_or(session_->time());
      std::lock_guard<std::mutex> lock(snapshot_mutex_);
      if (over) {
        r.state = TrackedFault::State::Dropped;
        r.note = "the run is over (reset or load a scenario)";
      } else if (r.at_s && *r.at_s > session_->time() + 1e-9) {
        r.state = TrackedFault::State::Scheduled;
        json event = eventBase("fault_scheduled");
        event["command_id"] = c.id;
        event["jet"] = r.event.jet;
        event["fault"] = signals::toString(r.event.kind);
        event["at_s"] = *r.at_s;
        hub_.publishEvent(std::move(event));
      } else {
        pushFault(r);
      }
      if (r.state == TrackedFault::State::Dropped) {
        json event = eventBase("command_dropped");
        event["command_id"] = c.id;
        event["message"] = r.note;
        hub_.publishEvent(std::move(event));
      }
      faults_.push_back(std::move(r));
      break;
    }
    case Command::Kind::Trajectory: {
      json event = eventBase("trajectory");
      event["command_id"] = c.id;
      if (over) {
        event["kind"] = "command_dropped";
        event["message"] = "the run is over (reset or load a scenario)";
        hub_.publishEvent(std::move(event));
        break;
      }
      session::SessionCommand sc;
      if (c.trajectory.waypoints_given) {
        sc.kind = session::SessionCommand::Kind::Waypoints;
        sc.waypoints = c.trajectory.waypoints;
        event["waypoints"] = c.trajectory.waypoints.size();
      } else {
        sc.kind = session::SessionCommand::Kind::Maneuver;
        sc.maneuver = c.trajectory.maneuver;
        sc.duration_s = c.trajectory.duration_s;
        event["maneuver"] = control::maneuverName(c.trajectory.maneuver);
        event["duration_s"] = c.trajectory.duration_s;
      }
      session_->commands().push(sc);
      hub_.publishEvent(std::move(event));
      break;
    }
    case Command::Kind::Control: {
      const SimRequest& s = c.sim;
      if (s.speed) {
        speed_ = *s.speed;
        wall_anchor_ = Clock::now();
        sim_anchor_ = session_->time();
        json event = eventBase("speed_changed");
        event["speed"] = speedJson(speed_);
        hub_.publishEvent(std::move(event));
      }
      std::optional<HostError> error;
      switch (s.action) {
        case SimRequest::Action::None:
          break;
        case SimRequest::Action::Pause:
          paused_ = true;
          hub_.publishEvent(eventBase("paused"));
          writeSummary();
          break;
        case SimRequest::Action::Resume:
          paused_ = false;
          wall_anchor_ = Clock::now();
          sim_anchor_ = session_->time();
          hub_.publishEvent(eventBase("resumed"));
          break;
        case SimRequest::Action::Step:
          if (over) {
            error = HostError{HostError::Kind::Conflict, "run_finished",
                              "the run is over; reset or load a scenario first", "action"};
            break;
          }
          if (step_done_) step_done_(CommandResult{step_id_, true, {}, nullptr}, std::nullopt);
          paused_ = true;
          step_budget_ = s.steps;
          step_done_ = std::move(c.done);
          step_id_ = c.id;
          publishStatus();
          return;  // answered when the steps are done
        case SimRequest::Action::Reset:
          try {
            const scenario::Scenario copy = *scenario_;
            buildSession(copy, "reset");
          } catch (const std::exception& e) {
            error = HostError{HostError::Kind::Invalid, "invalid_scenario", publicMessage(e), "action"};
          }
          break;
      }
      publishStatus();
      if (c.done) {
        if (error) {
          c.done(CommandResult{c.id, false, {}, nullptr}, error);
        } else {
          c.done(CommandResult{c.id, false, status(), nullptr}, std::nullopt);
        }
      }
      break;
    }
    case Command::Kind::Load: {
      try {
        buildSession(*c.scenario, "load");
      } catch (const std::exception& e) {
        if (c.done)
          c.done(CommandResult{c.id, false, {}, nullptr},
                 HostError{HostError::Kind::Invalid, "invalid_scenario", publicMessage(e), "scenario"});
        break;
      }
      if (c.done) c.done(CommandResult{c.id, false, status(), run()}, std::nullopt);
      break;
    }
  }
}

void SimulationHost::tickOnce() {
  const Clock::time_point start = Clock::now();
  const std::int64_t start_unix = unixMicros();
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    const double t = session_->time();
    for (TrackedFault& r : faults_)
      if (!r.from_scenario && r.state == TrackedFault::State::Scheduled && r.at_s && t >= *r.at_s - 1e-9) pushFault(r);
  }
  try {
    session_->tick();
  } catch (const std::exception& e) {
    // a command the session rejected: report it, the run goes on (the queue was drained)
    json event = eventBase("error");
    event["message"] = e.what();
    hub_.publishEvent(std::move(event));
  }
  afterTick(start, start_unix);
}

void SimulationHost::afterTick(Clock::time_point tick_start, std::int64_t tick_start_unix_us) {
  const telemetry::TelemetryFrame& f = session_->frame();
  if (log_) log_->write(f);
  if (recorder_) {
    recorder_->write(f);
    if (hub_.eventSeq() != recorded_events_)
      for (const auto& e : hub_.eventsSince(recorded_events_)) recorder_->event(*e, f.t);
  }
  const double dt = 1.0 / scenario_->rates.control_hz;
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    for (TrackedFault& r : faults_) {
      const bool due_scenario =
          r.from_scenario && r.state == TrackedFault::State::Scheduled && r.at_s && f.t + dt > *r.at_s + 1e-9;
      if (r.state == TrackedFault::State::Pending || due_scenario) {
        r.state = TrackedFault::State::Applied;
        r.applied_t_s = due_scenario ? *r.at_s : f.t;
        if (!r.from_scenario && !r.at_s)
          r.apply_latency_ms = std::chrono::duration<double, std::milli>(tick_start - r.received).count();
        json event = eventBase("fault_injected");
        event["command_id"] = r.id;
        event["source"] = r.from_scenario ? "scenario" : "api";
        event["jet"] = r.event.jet;
        event["jet_name"] = run_->jet_names[static_cast<std::size_t>(r.event.jet)];
        event["fault"] = signals::toString(r.event.kind);
        event["applied_t_s"] = *r.applied_t_s;
        event["apply_latency_ms"] = optionalNumber(r.apply_latency_ms);
        event["applied_unix_us"] = tick_start_unix_us;  // the tick that applied it started then
        hub_.publishEvent(std::move(event));
        if (live_ && !r.from_scenario)
          live_->renderer->addFault({r.event.jet, std::string(signals::toString(r.event.kind)), *r.applied_t_s});
      }
      if (r.state == TrackedFault::State::Applied && r.event.kind != signals::FaultKind::Clear &&
          f.t >= *r.applied_t_s - 1e-9 && r.event.jet < f.status.size()) {
        r.detection.observe(f.t, f.status[r.event.jet]);
      }
    }
    for (Eigen::Index k = 0; k < f.status.size() && k < previous_status_.size(); ++k) {
      if (f.status[k] == previous_status_[k]) continue;
      const DetectorChange change{f.t, k, run_->jet_names[static_cast<std::size_t>(k)], f.status[k],
                                  previous_status_[k]};
      json event = eventBase("detector_status");
      event["t_s"] = change.t_s;
      event["jet"] = change.jet;
      event["jet_name"] = change.jet_name;
      event["status"] = change.status;
      event["previous"] = change.previous;
      hub_.publishEvent(std::move(event));
      if (detector_log_.size() < FaultsSnapshot::kMaxDetectorLog) detector_log_.push_back(change);
      previous_status_[k] = f.status[k];
    }
  }
  if (f.qp_status != 0 && previous_qp_status_ == 0) {
    json event = eventBase("qp_failure");
    event["qp_status"] = f.qp_status;
    event["t_s"] = f.t;
    hub_.publishEvent(std::move(event));
  }
  previous_qp_status_ = f.qp_status;

  FrameMeta meta{++frame_seq_, speed_, paused_, session_->finished(), unixMicros()};
  hub_.publishFrame(f, run_, meta);
  if (live_) live_->renderer->publish(f);  // never blocks (a frame colliding with the renderer's copy is skipped)
  publishStatus();
  if (session_->finished()) {
    finishRun(session_->summary().survived ? "timeline complete" : "failure");
  } else if (std::chrono::duration<double>(Clock::now() - last_summary_).count() >= settings_.summary_period_s) {
    writeSummary();
  }
}

void SimulationHost::loop() {
  std::vector<Command> commands;
  bool reanchor = true;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) break;
      commands.swap(pending_);
    }
    // commands never move the pacing anchor by themselves (a flood of them must not speed the run up);
    // resume, speed, reset and load set it where they apply
    for (Command& c : commands) apply(c);
    commands.clear();
    const bool can_tick = session_ && !session_->finished() && !run_closed_;

    if (step_budget_ > 0) {  // single steps run flat out, then answer
      if (can_tick) tickOnce();
      if (--step_budget_ == 0 || !session_ || session_->finished() || run_closed_) {
        step_budget_ = 0;
        publishStatus();
        writeSummary();  // before the answer: a client reading summary.json next sees this step's state
        if (step_done_) step_done_(CommandResult{step_id_, false, status(), nullptr}, std::nullopt);
        step_done_ = nullptr;
      }
      continue;
    }
    if (!can_tick || paused_) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return stop_ || !pending_.empty(); });
      reanchor = true;
      continue;
    }
    const Clock::time_point now = Clock::now();
    if (reanchor) {
      wall_anchor_ = now;
      sim_anchor_ = session_->time();
      reanchor = false;
    }
    if (!std::isinf(speed_)) {
      const auto due = wall_anchor_ + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>((session_->time() - sim_anchor_) / speed_));
      if (now < due) {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait_until(lock, due, [&] { return stop_ || !pending_.empty(); });
        continue;
      }
      if (now - due > std::chrono::seconds(1)) reanchor = true;  // far behind: do not burst to catch up
    }
    tickOnce();
  }
  const HostError stopping{HostError::Kind::Unavailable, "shutting_down", "the server is stopping", ""};
  if (step_done_) step_done_(CommandResult{step_id_, false, {}, nullptr}, stopping);
  step_done_ = nullptr;
  // answer whatever is still queued so no client waits forever
  {
    std::lock_guard<std::mutex> lock(mutex_);
    commands.swap(pending_);
  }
  for (Command& c : commands)
    if (c.done) c.done(CommandResult{c.id, false, {}, nullptr}, stopping);
  finishRun("server stopped");
}

}  // namespace jetsim::service
