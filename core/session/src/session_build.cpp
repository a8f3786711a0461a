// Building a Session from its Scenario (session.hpp; the order below is the order of the original
// construction, which the golden check holds to).
#include "jetsim/session/session.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/dynamics/static_balance.hpp"
#include "jetsim/model/loader.hpp"

namespace jetsim::session {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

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

}  // namespace

Session::Session(const scenario::Scenario& sc) : scenario_(sc) {
  scenario_.validate();
  loadRobot();
  n_physics_ = scenario_.rates.physicsStepsPerControl();
  // an open-ended scenario has no last step (Scenario::openEnded)
  total_steps_ = scenario_.openEnded() ? std::numeric_limits<long>::max()
                                       : std::lround(scenario_.duration_s * scenario_.rates.control_hz);
  Eigen::VectorXd T0;
  const Configuration q0 = initialConfiguration(T0);
  double z0 = 0.0;
  {
    dynamics::FloatingBaseDynamics dyn(*model_);
    dyn.update(q0, T0);
    references_.p_d = dyn.com();
    z0 = dyn.com().z();
  }
  references_.R_d = q0.R_WB;
  references_.s_d = q0.s;

  const sim::PlantPerturbation& perturbation = scenario_.plant.perturbation;
  try {  // the plant's own check, named with the scenario file
    perturbation.validate(K_);
  } catch (const InputError& e) {
    throwInputError(scenario_.source, e.what());
  }
  if (perturbation.changesModel())
    plant_model_ = std::make_unique<model::RobotModel>(sim::perturbedModel(*model_, perturbation));
  plant_ = std::make_unique<sim::Plant>(plant_model_ ? *plant_model_ : *model_, scenario_.plant);
  plant_->reset(q0, Velocity::Zero(model_->nv()), T0);
  servo_loop_ =
      std::make_unique<JointServoLoop>(*plant_, *model_, scenario_.joint_servo, scenario_.plant.world.gravity);
  servo_loop_->reset();
  for (const signals::FaultEvent& e : scenario_.faults) plant_->schedule(e);
  detector_ = std::make_unique<fault::RpmFaultDetector>(model_->jets, scenario_.detector);
  controller_ = std::make_unique<control::FlightController>(*model_, scenario_.controller);
  reference_generator_ = std::make_unique<control::ReferenceGenerator>(model_->dofs(), K_, resolveReferences(q0));
  reference_generator_->reset(references_.p_d, q0.R_WB, q0.s);
  waypoint_buffer_.reserve(static_cast<std::size_t>(control::ReferenceGenerator::capacity()));

  readings_.resize(model_->dofs(), K_);
  command_.resize(model_->dofs(), K_);
  status_ = Eigen::VectorXi::Zero(K_);
  startFrame(q0, T0);
  plant_->sense(readings_);
  delayed_.assign(static_cast<std::size_t>(scenario_.sensor_delay_steps) + 1, readings_);  // the start, held
  detector_->reset(readings_.thrust_N);
  ground_on_ = scenario_.plant.world.ground;
  if (ground_on_) startGround(q0);

  rearm_.assign(static_cast<std::size_t>(K_), 0);
  monitored_.assign(static_cast<std::size_t>(K_), scenario_.initial.on_ground ? 0 : 1);
  faults_seen_ = 0;
  detection_ = telemetry::DetectionTracker(K_, scenario_.faults.size() + 64);
  for (const signals::FaultEvent& e : scenario_.faults) recordFault(e);
  errors_ = telemetry::ErrorStatistics(scenario_.duration_s, total_steps_, scenario_.rates.control_hz);
  survival_ = telemetry::SurvivalJudge(z0, scenario_.survival);
  drained_.reserve(64);
}

/// The robot's files; problems inside them are FileInputErrors: the service shows their keys only
/// (docs/server.md "Security").
void Session::loadRobot() {
  const std::string& src = scenario_.source;
  const model::ControlledJoints controlled = loadFileFor(src, "robot.controlled_joints", "controlled-joints file", [&] {
    return model::readControlledJoints(scenario_.robot.controlled_joints);
  });
  const std::vector<model::JetSpec> jets =
      loadFileFor(src, "robot.jets", "jets file", [&] { return model::readJets(scenario_.robot.jets); });
  model_ = std::make_unique<model::RobotModel>(loadFileFor(src, "robot", "robot (URDF, joints and jets files)", [&] {
    return model::loadRobotModel(scenario_.robot.urdf, controlled, jets);
  }));
  K_ = static_cast<int>(model_->jets.size());
  if (K_ == 0) throwInputError(scenario_.source + ": robot.jets", "the robot has no jets");
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i)
    if (scenario_.faults[i].jet >= K_)
      throwInputError(scenario_.source + ": faults[" + std::to_string(i) + "].jet", "jet index out of range");
}

/// The initial state: hovering at the initial posture (T0 the static-balance thrusts), or standing with the
/// jets at 0 N and the lowest collider 1 mm above the ground.
Configuration Session::initialConfiguration(Eigen::VectorXd& T0) {
  const model::RobotModel& m = *model_;
  Configuration q0 = Configuration::zero(m.dofs());
  if (!scenario_.initial.posture.empty())
    q0.s = loadFileFor(scenario_.source, "initial_state.posture", "posture file",
                       [&] { return model::readPosture(scenario_.initial.posture, m); });
  q0.p_WB = scenario_.initial.base_position_m;
  q0.R_WB = rotationFromRpy(scenario_.initial.base_rpy_deg * kDegToRad);
  T0 = Eigen::VectorXd::Zero(K_);
  if (scenario_.initial.on_ground) {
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
  return q0;
}

/// The reference generator's settings with the post-fault files resolved by jet and joint name against this
/// robot.
control::ReferenceGeneratorSettings Session::resolveReferences(const Configuration& q0) const {
  const model::RobotModel& m = *model_;
  const std::string& src = scenario_.source;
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
      const std::string& left = scenario_.controller.contact.left_sole_frame;
      const std::string& right = scenario_.controller.contact.right_sole_frame;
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
  return reference_settings;
}

/// The ground estimate and its metrics start from the initial configuration.
void Session::startGround(const Configuration& q0) {
  const model::RobotModel& m = *model_;
  int sole_frame[2] = {-1, -1};
  const std::string* soles[2] = {&scenario_.plant.left_foot_frame, &scenario_.plant.right_foot_frame};
  for (int i = 0; i < 2; ++i) {
    const auto f = m.frameIndex(*soles[i]);
    if (!f)
      throwInputError(scenario_.source + ": world.ground",
                      "the robot has no sole frame '" + *soles[i] + "' (the ground phases need both)");
    sole_frame[i] = *f;
  }
  ground_estimator_ = std::make_unique<control::GroundEstimator>(
      m, sole_frame, controller_->contactConstraints().settings().copCentre());
  ground_estimator_->reset(q0, scenario_.initial.on_ground);
  const Vec3 start[2] = {ground_estimator_->soleStart(0), ground_estimator_->soleStart(1)};
  Eigen::VectorXd thrust_max(K_);
  for (int k = 0; k < K_; ++k) thrust_max[k] = m.jets[static_cast<std::size_t>(k)].max_thrust_N;
  ground_metrics_.start(scenario_.initial.on_ground, start, std::min(start[0].z(), start[1].z()),
                        scenario_.rates.control_hz, m.totalMass() * scenario_.plant.world.gravity, thrust_max);
}

void Session::startFrame(const Configuration& q0, const Eigen::VectorXd& T0) {
  frame_.thrust_N = Eigen::VectorXd::Zero(K_);
  frame_.thrust_rate_cmd_Nps = Eigen::VectorXd::Zero(K_);
  frame_.rpm_meas = Eigen::VectorXd::Zero(K_);
  frame_.rpm_ref = Eigen::VectorXd::Zero(K_);
  frame_.window_mean_rpm = Eigen::VectorXd::Zero(K_);
  frame_.capacity = Eigen::VectorXd::Ones(K_);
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
}

}  // namespace jetsim::session
