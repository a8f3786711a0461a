#include "jetsim/sim/plant.hpp"

#include <cmath>

#include "jetsim/common/error.hpp"

namespace jetsim::sim {

void SensorNoiseSettings::validate() const {
  const std::pair<const char*, double> fields[] = {{"base_position_m", base_position_m},
                                                   {"base_orientation_rad", base_orientation_rad},
                                                   {"base_linear_velocity_mps", base_linear_velocity_mps},
                                                   {"base_angular_velocity_radps", base_angular_velocity_radps},
                                                   {"joint_position_rad", joint_position_rad},
                                                   {"joint_velocity_radps", joint_velocity_radps},
                                                   {"thrust_N", thrust_N},
                                                   {"contact_force_N", contact_force_N}};
  for (const auto& [name, v] : fields)
    if (!std::isfinite(v) || v < 0.0)
      throwInputError("noise",
                      std::string(name) + " must be a finite standard deviation >= 0, got " + std::to_string(v));
}

void JointDriveSettings::validate() const {
  if (!(torque_limit_Nm > 0.0))
    throwInputError("joint_servo", "torque_limit_Nm must be > 0, got " + std::to_string(torque_limit_Nm));
}

void PlantSettings::validate() const {
  world.validate();
  turbine.validate();
  drive.validate();
  rpm.validate();
  noise.validate();
  if (momentum_projection && world.rk4 && world.engine == Engine::Bullet)
    throwInputError("plant",
                    "momentum_projection assumes Bullet's semi-implicit (leapfrog) integrator: turn it "
                    "off to use world.rk4");
}

namespace {
// the servo's samples get a noise stream of their own
std::uint64_t servoNoiseSeed(std::uint64_t seed) {
  return seed * 0x9E3779B97F4A7C15ull + 29;
}

PlantSettings checked(PlantSettings s) {
  s.validate();
  s.rpm.seed = s.seed * 2654435761ull + 17;  // RPM noise stream, distinct from the state-noise stream
  return s;
}
}  // namespace

Plant::Plant(const model::RobotModel& model, const PlantSettings& settings)
    : model_(model),
      settings_(checked(settings)),
      robot_(makePhysicsEngine(model, settings_.world)),
      dyn_(model, settings_.world.gravity),
      turbines_(settings_.turbine, model.jets),
      rpm_(settings_.rpm, model.jets),
      injector_(turbines_, rpm_),
      noise_(settings_.seed),
      servo_noise_(servoNoiseSeed(settings_.seed)) {
  settings_.perturbation.validate(static_cast<int>(model.jets.size()));
  const std::string* names[2] = {&settings_.left_foot_frame, &settings_.right_foot_frame};
  for (int i = 0; i < 2; ++i)
    if (auto f = model.frameIndex(*names[i])) foot_frame_[i] = *f;
  q_ = Configuration::zero(model.dofs());
  nu_ = Velocity::Zero(model.nv());
  nu_dot_ = Velocity::Zero(model.nv());
  nu_mid_ = Velocity::Zero(model.nv());
  tau_ = Eigen::VectorXd::Zero(model.dofs());
  T_ = Eigen::VectorXd::Zero(static_cast<int>(model.jets.size()));
  jet_force_W_.assign(model.jets.size(), Vec3::Zero());
  jet_point_W_.assign(model.jets.size(), Vec3::Zero());
  q_start_ = q_mid_ = q_;
  for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b)
    if (robot_->hasColliders(b)) contact_bodies_.push_back(b);
  truth_.resize(static_cast<int>(model.jets.size()));
  reset(q_, nu_, T_);
}

Plant::~Plant() = default;

void Plant::reset(const Configuration& q, const Velocity& nu, const Eigen::VectorXd& T0_N) {
  if (q.s.size() != model_.dofs() || nu.size() != model_.nv() || T0_N.size() != static_cast<int>(model_.jets.size()))
    throwInputError("plant reset", "state sizes do not match the robot (" + std::to_string(model_.dofs()) +
                                       " joints, " + std::to_string(model_.jets.size()) + " jets)");
  k_ = 0;
  have_h_ = false;
  noise_.reseed(settings_.seed);
  servo_noise_.reseed(servoNoiseSeed(settings_.seed));
  rpm_.reset();
  injector_.clearPending();
  turbines_.reset(T0_N);
  turbines_.setThrustRateCommand(Eigen::VectorXd::Zero(T0_N.size()));
  tau_.setZero();
  robot_->setJointTorques(tau_);
  robot_->resetHistory();
  robot_->setState(q, nu);
  start_pending_ = true;
}

void Plant::startIntegration() {
  if (!start_pending_) return;
  start_pending_ = false;
  if (!settings_.leapfrog_start || k_ != 0) return;
  robot_->getState(q_, nu_);
  applyJetForces();
  robot_->generalizedAcceleration(nu_dot_);
  robot_->setState(q_, nu_ - 0.5 * settings_.world.dt * nu_dot_);
}

void Plant::apply(const signals::ActuatorCommand& command) {
  turbines_.setThrustRateCommand(command.thrust_rate_Nps);
}

void Plant::applyJointTorque(const Eigen::VectorXd& tau) {
  if (tau.size() != model_.dofs())
    throwInputError("plant",
                    "expected " + std::to_string(model_.dofs()) + " joint torques, got " + std::to_string(tau.size()));
  const double tau_max = settings_.drive.torque_limit_Nm;  // the drives' own limit (spec §4.10)
  tau_ = tau.cwiseMax(-tau_max).cwiseMin(tau_max);
  robot_->setJointTorques(tau_);
}

void Plant::applyJetForces() {
  turbines_.trueThrust(T_);
  for (std::size_t k = 0; k < model_.jets.size(); ++k) {
    const model::Jet& jet = model_.jets[k];
    const model::Frame& f = model_.frames[jet.frame];
    const SE3& X_WB = robot_->bodyPose(f.body);
    const Mat3 R_WJ = X_WB.R * f.X_BF.R;
    jet_force_W_[k] = T_[static_cast<int>(k)] * (R_WJ * jet.axis_F);
    if (settings_.perturbation.jet_thrust_gain.size() != 0)  // a jet that pushes less than it reports
      jet_force_W_[k] *= settings_.perturbation.jet_thrust_gain[static_cast<Eigen::Index>(k)];
    jet_point_W_[k] = X_WB.act(f.X_BF.p);
    robot_->addForceAtFrame(jet.frame, jet_force_W_[k]);
  }
}

bool Plant::touchingGround() const {
  for (int b : contact_bodies_)
    if (robot_->contact(b).points > 0) return true;
  return false;
}

void Plant::step() {
  injector_.applyDue(time());
  if (start_pending_) startIntegration();
  turbines_.step(settings_.world.dt);
  applyJetForces();
  if (settings_.momentum_projection) beginMomentumStep();
  robot_->step();
  ++k_;
  if (settings_.momentum_projection) projectMomentum();
}

void Plant::beginMomentumStep() {
  robot_->getState(q_start_, nu_);
  const double m = dyn_.totalMass();
  Vec3 c = Vec3::Zero();  // CoM at q_n from the engine's body poses
  for (int b = 0; b < static_cast<int>(model_.bodies.size()); ++b) {
    const model::Inertia& I = model_.bodies[b].inertia;
    c += I.mass * robot_->bodyPose(b).act(I.com);
  }
  c /= m;
  const Vec3 weight(0.0, 0.0, -m * settings_.world.gravity);
  Vec3 F = weight, M = c.cross(weight);
  for (std::size_t k = 0; k < model_.jets.size(); ++k) {
    F += jet_force_W_[k];
    M += jet_point_W_[k].cross(jet_force_W_[k]);
  }
  wrench_O_ << F, M;
}

void Plant::projectMomentum() {
  if (touchingGround()) {
    have_h_ = false;
    return;
  }
  robot_->getState(q_, nu_);
  // q_{n+1/2}: the configuration the half-step velocities belong to
  q_mid_.p_WB = 0.5 * (q_start_.p_WB + q_.p_WB);
  q_mid_.R_WB = expSO3(0.5 * logSO3(q_.R_WB * q_start_.R_WB.transpose())) * q_start_.R_WB;
  q_mid_.s = 0.5 * (q_start_.s + q_.s);
  dyn_.setConfiguration(q_mid_);
  dyn_.computeCentroidal();
  const dynamics::Jacobian& A = dyn_.centroidalMomentumMatrix();  // rows: linear, angular about p_G
  const Vec3 c = dyn_.com();
  // the engine moves the base with the velocity of its integrated point C (Bullet: the base CoM): ν reads
  // v_B = v_C − ω × R_WB c_0 with the step's END orientation; at the half step it is v_C − ω × R_mid c_0
  const Vec3 c0 = robot_->integratedBasePoint();
  nu_mid_ = nu_;
  nu_mid_.segment<3>(0) += nu_.segment<3>(3).cross((q_.R_WB - q_mid_.R_WB) * c0);
  const Vec6 h_G = A * nu_mid_;
  Vec6 h_O;
  h_O << h_G.head<3>(), h_G.tail<3>() + c.cross(h_G.head<3>());
  if (!have_h_) {
    h_O_ = h_O;
    have_h_ = true;
    return;
  }
  const double dt = settings_.world.dt;
  const Vec6 h_target = h_O_ + dt * wrench_O_;
  Mat6 B;
  B.topRows<3>() = A.leftCols<6>().topRows<3>();
  B.bottomRows<3>() = A.leftCols<6>().bottomRows<3>() + skew(c) * A.leftCols<6>().topRows<3>();
  const Vec6 d_nu = B.partialPivLu().solve(h_target - h_O);
  nu_.head<6>() += d_nu;
  // the base pose moves by dt·Δν_b (rotation about the base origin), and the whole robot with it
  SE3 X_delta{expSO3(dt * d_nu.tail<3>()), Vec3::Zero()};
  X_delta.p = q_.p_WB + dt * d_nu.head<3>() - X_delta.R * q_.p_WB;
  robot_->moveBase(X_delta, nu_.segment<3>(0), nu_.segment<3>(3));
  h_O_ = h_target;
}

bool Plant::isFootBody(int body) const {
  for (int f : foot_frame_)
    if (f >= 0 && model_.frames[static_cast<std::size_t>(f)].body == body) return true;
  return false;
}

int Plant::nonFootGroundContact() const {
  for (int b : contact_bodies_)
    if (robot_->contact(b).points > 0 && !isFootBody(b)) return b;
  return -1;
}

Vec6 Plant::footWrench(int frame) const {
  Vec6 w = Vec6::Zero();
  if (frame < 0) return w;
  const model::Frame& f = model_.frames[frame];
  const BodyContact& c = robot_->contact(f.body);
  if (c.points == 0) return w;
  const SE3 X_WB = robot_->bodyPose(f.body);
  const Vec3 p_sole = X_WB.act(f.X_BF.p);
  w.head<3>() = c.force_W;
  w.tail<3>() = c.torque_W - (p_sole - X_WB.p).cross(c.force_W);
  return w;
}

void Plant::sense(signals::SensorReadings& out) {
  sense(out, noise_, true);
}

void Plant::senseForServo(signals::SensorReadings& out) {
  sense(out, servo_noise_, false);
}

void Plant::senseFeetForServo(std::array<Vec6, 2>& wrench_W) {
  for (int foot = 0; foot < 2; ++foot) wrench_W[foot] = noisyFootWrench(foot, servo_noise_);
}

Vec6 Plant::noisyFootWrench(int foot, GaussianNoise& noise) const {
  Vec6 w = footWrench(foot_frame_[foot]);
  const double sd = settings_.noise.contact_force_N;
  if (sd > 0.0 && w.squaredNorm() > 0.0)
    for (int i = 0; i < 6; ++i) w[i] += sd * noise.next();
  return w;
}

void Plant::sense(signals::SensorReadings& out, GaussianNoise& noise, bool with_rpm) {
  const SensorNoiseSettings& n = settings_.noise;
  if (out.nJoints() != model_.dofs() || out.nJets() != static_cast<int>(model_.jets.size()))
    out.resize(model_.dofs(), static_cast<int>(model_.jets.size()));
  robot_->getState(q_, nu_);
  out.t = time();
  auto noisy3 = [&](const Vec3& v, double sd) {
    return sd > 0.0 ? Vec3(v + sd * Vec3(noise.next(), noise.next(), noise.next())) : v;
  };
  out.p_WB = noisy3(q_.p_WB, n.base_position_m);
  out.R_WB =
      n.base_orientation_rad > 0.0 ? Mat3(expSO3(noisy3(Vec3::Zero(), n.base_orientation_rad)) * q_.R_WB) : q_.R_WB;
  out.v_WB = noisy3(nu_.segment<3>(0), n.base_linear_velocity_mps);
  out.omega_WB = noisy3(nu_.segment<3>(3), n.base_angular_velocity_radps);
  if (!settings_.gyro_bias_radps.isZero(0.0)) out.omega_WB += settings_.gyro_bias_radps;
  out.s = q_.s;
  out.s_dot = nu_.tail(model_.dofs());
  for (int i = 0; i < model_.dofs(); ++i) {
    if (n.joint_position_rad > 0.0) out.s[i] += n.joint_position_rad * noise.next();
    if (n.joint_velocity_radps > 0.0) out.s_dot[i] += n.joint_velocity_radps * noise.next();
  }
  for (int foot = 0; foot < 2; ++foot) out.wrench_feet_W[foot] = noisyFootWrench(foot, noise);
  turbines_.measureThrust(out.thrust_N);
  if (n.thrust_N > 0.0)
    for (int k = 0; k < out.thrust_N.size(); ++k)
      out.thrust_N[k] = std::max(0.0, out.thrust_N[k] + n.thrust_N * noise.next());
  if (!with_rpm) return;  // the RPM sensors' noise stream belongs to the detector's readings
  turbines_.trueThrust(T_);
  rpm_.read(T_, out.rpm);
}

const signals::PlantTruth& Plant::truth() {
  fillPlantTruth(turbines_, rpm_, truth_);
  truth_.t = time();
  return truth_;
}

}  // namespace jetsim::sim
