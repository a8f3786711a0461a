#include "jetsim/control/flight_controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"

namespace jetsim::control {
namespace {

constexpr const char* kWhere = "FlightControllerSettings";

void requirePositive(double value, const char* field) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream os;
    os << field << " = " << value << ", expected a finite value > 0";
    throwInputError(kWhere, os.str());
  }
}

void requireNonNegative(double value, const char* field) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    std::ostringstream os;
    os << field << " = " << value << ", expected a finite value >= 0";
    throwInputError(kWhere, os.str());
  }
}

void requirePositive(const Vec3& v, const char* field) {
  for (int i = 0; i < 3; ++i) requirePositive(v[i], field);
}

/// §4.7 scaling factor of a joint's nominal limits by its group.
double jointLimitScale(const std::string& name) {
  if (name.rfind("torso", 0) == 0) return 0.7;
  if (name.find("shoulder") != std::string::npos || name.find("elbow") != std::string::npos) return 0.8;
  return 0.2;
}

/// The spec's K_s = diag([30 30 30, 20×8, 30×12]/15) for the 23-joint order of §1.1; 2 otherwise.
Eigen::VectorXd defaultPosturalGain(int n_joints) {
  Eigen::VectorXd K_s = Eigen::VectorXd::Constant(n_joints, 2.0);
  if (n_joints == 23) K_s.segment(3, 8).setConstant(20.0 / 15.0);
  return K_s;
}

}  // namespace

std::vector<JointLimitDeg> specJointLimitsDeg() {
  std::vector<JointLimitDeg> limits = {
      {"torso_pitch", -14, 49},
      {"torso_roll", -21, 21},
      {"torso_yaw", -35, 35},
  };
  for (const char* side : {"l_", "r_"}) {
    const std::string p(side);
    limits.push_back({p + "shoulder_pitch", -72, 8});
    limits.push_back({p + "shoulder_roll", 0, 128});
    limits.push_back({p + "shoulder_yaw", -28, 64});
    limits.push_back({p + "elbow", 12, 84});
  }
  for (const char* side : {"l_", "r_"}) {
    const std::string p(side);
    limits.push_back({p + "hip_pitch", -7, 16});
    limits.push_back({p + "hip_roll", -3, 18});
    limits.push_back({p + "hip_yaw", -14, 14});
    limits.push_back({p + "knee", -20, 0});
    limits.push_back({p + "ankle_pitch", -6, 6});
    limits.push_back({p + "ankle_roll", -4, 4});
  }
  return limits;
}

void TaskSettings::validate() const {
  requirePositive(K_P, "K_P");
  requirePositive(K_D, "K_D");
  requirePositive(K_O, "K_O");
  requirePositive(c0, "c0");
  requirePositive(c1, "c1");
  for (Eigen::Index j = 0; j < K_s.size(); ++j) requireNonNegative(K_s[j], "K_s");
  requireNonNegative(weight_momentum, "weight_momentum");
  requireNonNegative(weight_consistency, "weight_consistency");
  requireNonNegative(weight_postural, "weight_postural");
  requireNonNegative(weight_joint_velocity, "weight_joint_velocity");
  requireNonNegative(weight_thrust_rate, "weight_thrust_rate");
  requireNonNegative(weight_joint_velocity_change, "weight_joint_velocity_change");
  requirePositive(hessian_regularization, "hessian_regularization");
}

void BoundSettings::validate() const {
  requirePositive(thrust_rate_max_Nps, "thrust_rate_max_Nps");
  requirePositive(joint_velocity_max_radps, "joint_velocity_max_radps");
  requirePositive(epsilon_T, "epsilon_T");
  requirePositive(epsilon_s, "epsilon_s");
  for (const JointLimitDeg& l : joint_limits_deg) {
    if (!(std::isfinite(l.lower_deg) && std::isfinite(l.upper_deg) && l.lower_deg <= l.upper_deg))
      throwInputError(kWhere, "joint_limits_deg[" + l.joint + "]: expected finite lower <= upper");
  }
  for (Eigen::Index k = 0; k < thrust_max_N.size(); ++k) requirePositive(thrust_max_N[k], "thrust_max_N");
}

void EstimationSettings::validate() const {
  if (!(thrust_observer_gain > 0.0 && thrust_observer_gain <= 1.0))
    throwInputError(kWhere, "thrust_observer_gain: expected a number in (0, 1]");
  if (!(wrench_observer_gain >= 0.0 && wrench_observer_gain < 100.0))  // K_o Ts < 1 at the spec's 100 Hz
    throwInputError(kWhere, "wrench_observer_gain: expected a number in [0, 100)");
}

void FaultScheduleSettings::validate() const {
  requirePositive(schedule.alpha, "schedule.alpha");
  requirePositive(schedule.ramp_s, "schedule.ramp_s");
  requireNonNegative(schedule.hold_s, "schedule.hold_s");
  requireNonNegative(thrust_bound_decay_rate, "thrust_bound_decay_rate");
  if (!(K_P_after_fault_scale > 0.0 && K_P_after_fault_scale <= 1.0))
    throwInputError(kWhere, "K_P_after_fault_scale: expected a number in (0, 1]");
}

void ContactPhaseSettings::validate() const {
  requireNonNegative(weight_feet_velocity, "weight_feet_velocity");
  requireNonNegative(weight_contact_rate, "weight_contact_rate");
  requirePositive(contact_rate_max, "contact_rate_max");
  requireNonNegative(takeoff_epsilon_step, "takeoff_epsilon_step");
  requireNonNegative(takeoff_force_threshold_N, "takeoff_force_threshold_N");
  requireNonNegative(contact_rate_deadzone, "contact_rate_deadzone");
  rows.validate();
  requireNonNegative(weight_contact_jet_moment, "weight_contact_jet_moment");
  requireNonNegative(contact_jet_moment_gain, "contact_jet_moment_gain");
  requireNonNegative(contact_load_N, "contact_load_N");
}

void SettleSettings::validate() const {
  requireNonNegative(settle_epsilon_step, "settle_epsilon_step");
  requireNonNegative(settle_idle_thrust_N, "settle_idle_thrust_N");
  requireNonNegative(settle_rate_max, "settle_rate_max");
  requireNonNegative(settle_thrust_decay_rate, "settle_thrust_decay_rate");
  requireNonNegative(settle_thrust_decay_floor_Nps, "settle_thrust_decay_floor_Nps");
  requireNonNegative(settle_momentum_fade_power, "settle_momentum_fade_power");
  requireNonNegative(settle_linear_weight_scale, "settle_linear_weight_scale");
  requireNonNegative(weight_settle_cop, "weight_settle_cop");
  requireNonNegative(settle_cop_gain, "settle_cop_gain");
  requireNonNegative(weight_settle_decay, "weight_settle_decay");
  requireNonNegative(settle_cop_ratio_lo, "settle_cop_ratio_lo");
  requireNonNegative(settle_shared_decay_rate, "settle_shared_decay_rate");
  if (!(settle_cop_ratio_hi > settle_cop_ratio_lo))
    throwInputError(kWhere, "settle_cop_ratio_hi must exceed settle_cop_ratio_lo");
}

void LandingSettings::validate() const {
  requireNonNegative(weight_feet_level, "weight_feet_level");
  requireNonNegative(feet_level_gain, "feet_level_gain");
  requireNonNegative(weight_feet_centring, "weight_feet_centring");
  requireNonNegative(weight_feet_centring_landing_posture, "weight_feet_centring_landing_posture");
  requireNonNegative(weight_feet_centring_one_sole_posture, "weight_feet_centring_one_sole_posture");
  if (!(feet_centring_one_sole_shift >= 0.0 && feet_centring_one_sole_shift <= 0.5))
    throwInputError(kWhere, "feet_centring_one_sole_shift: expected a weight shift in [0, 0.5]");
  requireNonNegative(landing_posture_limit_margin_deg, "landing_posture_limit_margin_deg");
  requireNonNegative(feet_centring_gain, "feet_centring_gain");
  if (!(landing_leg_limit_scale > 0.0 && landing_leg_limit_scale <= 1.0))
    throwInputError(kWhere, "landing_leg_limit_scale: expected a fraction in (0, 1]");
}

void FlightControllerSettings::validate() const {
  tasks.validate();
  bounds.validate();
  estimation.validate();
  fault.validate();
  contact.validate();
  settle.validate();
  landing.validate();
  requirePositive(Ts, "Ts");
  requirePositive(gravity, "gravity");
  qp.validate();
}

// ---- construction ---------------------------------------------------------------------------------

FlightController::FlightController(const model::RobotModel& model, const FlightControllerSettings& settings)
    : model_(model),
      settings_(settings),
      K_(static_cast<int>(model.jets.size())),
      nj_(model.dofs()),
      n_(K_ + nj_),
      dyn_(model, settings.gravity),
      solver_(settings.qp),
      contact_rows_(settings.contact.rows),
      solver_c_(settings.qp) {
  settings_.validate();
  if (K_ == 0) throwInputError("FlightController", "model '" + model.name + "' has no jets");
  m_ = dyn_.totalMass();
  settings_.fault.schedule.nominal = settings_.tasks.weight_momentum;

  K_s_ = settings_.tasks.K_s.size() == 0 ? defaultPosturalGain(nj_) : settings_.tasks.K_s;
  if (K_s_.size() != nj_) throwInputError(kWhere, "K_s has the wrong size (expected one gain per joint)");
  if (settings_.bounds.thrust_max_N.size() == 0) {
    T_max_.resize(K_);
    for (int k = 0; k < K_; ++k) T_max_[k] = model.jets[static_cast<std::size_t>(k)].max_thrust_N;
  } else {
    T_max_ = settings_.bounds.thrust_max_N;
  }
  if (T_max_.size() != K_ || !(T_max_.array() > 0.0).all())
    throwInputError(kWhere, "thrust_max_N: expected one positive T_max per jet");
  T_max_eff_ = T_max_;
  capacity_ = Eigen::VectorXd::Ones(K_);
  status_ = Eigen::VectorXi::Zero(K_);
  for (const model::Jet& jet : model.jets)
    engine_.push_back(jet.engine == model::EngineClass::Back ? signals::EngineCoefficients::keroseneBack()
                                                             : signals::EngineCoefficients::keroseneArm());
  initJointLimits();

  problem_.resize(n_, 0);
  problem_.addSlice("T_dot", 0, K_);
  problem_.addSlice("s_dot", K_, nj_);
  solver_.resize(n_, 0);

  q_ = Configuration::zero(nj_);
  nu_ = Velocity::Zero(6 + nj_);
  T_ = Eigen::VectorXd::Zero(K_);
  task_B_ = Eigen::MatrixXd::Zero(6, n_);
  bJ_H_ = Eigen::MatrixXd::Zero(3, nj_);
  u_ = Eigen::VectorXd::Zero(n_);
  T_dot_cmd_ = Eigen::VectorXd::Zero(K_);
  s_dot_cmd_ = Eigen::VectorXd::Zero(nj_);

  // contact phase: u = (Ṫ, ḟ_c (left 6, right 6), ṡ), friction/CoP rows on both feet
  if (auto l = model.frameIndex(settings_.contact.left_sole_frame)) sole_frame_[0] = *l;
  if (auto r = model.frameIndex(settings_.contact.right_sole_frame)) sole_frame_[1] = *r;
  nc_ = K_ + 12 + nj_;
  const int rows = 2 * contact_rows_.rows();
  problem_c_.resize(nc_, rows);
  problem_c_.addSlice("T_dot", 0, K_);
  problem_c_.addSlice("f_c_dot", K_, 12);
  problem_c_.addSlice("s_dot", K_ + 12, nj_);
  layout_ = DecisionLayout::of(problem_);
  layout_c_ = DecisionLayout::of(problem_c_);
  solver_c_.resize(nc_, rows);
  u_c_ = Eigen::VectorXd::Zero(nc_);
  task_Bc_ = Eigen::MatrixXd::Zero(6, nc_);
  task_Bw_ = Eigen::MatrixXd::Zero(6, nc_);
  for (int i = 0; i < 2; ++i) {
    J_F_[i] = dynamics::Jacobian::Zero(6, 6 + nj_);
    C_W_[i] = Eigen::MatrixXd::Zero(contact_rows_.rows(), 6);
  }
  Lambda_c_ = dynamics::Jacobian::Zero(6, 6 + nj_);
  arm_rate_ = dynamics::Jacobian3::Zero(3, 6 + nj_);
  centring_J_.setZero(2, 6 + nj_);
  level_dz_.setZero(nj_);
  jet_moment_c_.setZero(3, K_);
  jet_moment_c_rate_ = dynamics::Jacobian3::Zero(3, 6 + nj_);
  projection_.resize(6, contact_rows_.rows());
  projection_solver_.resize(6, contact_rows_.rows());
  holds_sole_ = Eigen::VectorXi::Zero(nj_);
  if (hasFeet()) {  // the joints between the base and a sole: their Jacobian columns are not zero
    dyn_.setConfiguration(Configuration::zero(nj_));
    for (int i = 0; i < 2; ++i) {
      dyn_.frameJacobian(sole_frame_[i], J_F_[i]);
      for (int j = 0; j < nj_; ++j)
        if (J_F_[i].col(6 + j).norm() > 0.0) holds_sole_[j] = 1;
    }
  }
  s_min_land_ = s_min_;
  s_max_land_ = s_max_;
  s_lo_ = s_min_;
  s_hi_ = s_max_;
  for (int j = 0; j < nj_; ++j) {
    const model::Joint& joint = model_.joints[static_cast<std::size_t>(j)];
    if (!holds_sole_[j] || !(joint.lower > -1e100 && joint.upper < 1e100)) continue;
    const double mid = 0.5 * (joint.lower + joint.upper), half = 0.5 * (joint.upper - joint.lower);
    s_min_land_[j] = std::min(s_min_[j], mid - settings_.landing.landing_leg_limit_scale * half);
    s_max_land_[j] = std::max(s_max_[j], mid + settings_.landing.landing_leg_limit_scale * half);
  }
}

void FlightController::initJointLimits() {
  s_min_.resize(nj_);
  s_max_.resize(nj_);
  for (int j = 0; j < nj_; ++j) {
    const model::Joint& joint = model_.joints[static_cast<std::size_t>(j)];
    bool found = false;
    for (const JointLimitDeg& l : settings_.bounds.joint_limits_deg) {
      if (l.joint != joint.name) continue;
      s_min_[j] = l.lower_deg * kDegToRad;
      s_max_[j] = l.upper_deg * kDegToRad;
      found = true;
    }
    if (!found) {
      const double scale = jointLimitScale(joint.name);
      s_min_[j] = scale * joint.lower;
      s_max_[j] = scale * joint.upper;
    }
    if (!(s_min_[j] <= s_max_[j])) throwInputError(kWhere, "joint limits of '" + joint.name + "': lower > upper");
  }
}

void FlightController::reset(const signals::SensorReadings& readings) {
  have_T_estimate_ = false;  // the thrust estimate starts from the reading
  have_wrench_state_ = false;
  wrench_hat_.setZero();
  readState(readings);
  if (!have_I0_) {
    const Mat3& R_B = q_.R_WB;
    I0_ = R_B.transpose() * dyn_.lockedCentroidalInertia() * R_B;  // ᵇI_c at the first call
    I0_inv_ = I0_.inverse();
    have_I0_ = true;
  }
  tau_f_ = 0.0;
  u_.setZero();
  T_dot_cmd_.setZero();
  s_dot_cmd_.setZero();
  T_max_eff_ = T_max_;
  warm_ = false;
  solver_.clearWarmStart();
  u_c_.setZero();
  f_c_.setZero();
  warm_c_ = was_in_contact_ = contact_ = false;
  solver_c_.clearWarmStart();
  eps_to_ = eps_land_ = row_violation_ = settle_ratio_ = 0.0;
  fault_at_contact_ = shared_settle_ = false;
  initialized_ = true;
}

// ---- one step -------------------------------------------------------------------------------------

void FlightController::step(double t, const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
                            const FlightReferences& references, signals::ActuatorCommand& out,
                            FlightDiagnostics& diag) {
  step(t, readings, jet_status, references, ContactCommand{}, out, diag);
}

void FlightController::step(double t, const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
                            const FlightReferences& references, const ContactCommand& contact,
                            signals::ActuatorCommand& out, FlightDiagnostics& diag) {
  checkInputs(readings, jet_status, references, contact);
  if (!initialized_) reset(readings);
  status_ = jet_status;
  readState(readings);  // q, ν, T → dynamics (A, Λ, J_CMM, I_c)
  updateJointRanges(references, contact);
  updateContact(readings, jet_status, contact);
  if (hasFeet()) updateFeet(contact_ || contact.feet_level > 0.0);  // sole poses, Jacobians, A_c, Λ_c
  estimateWrench(contact);
  buildLinearMomentumTask(references);                   // §4.2, rows 0–2
  buildAttitudeTask(references);                         // §4.4, rows 3–5
  const double W_mom = updateFaultSchedule(jet_status);  // §4.8: τ_f, W_mom, T_max^eff
  if (contact_)
    solveContactPhase(references, W_mom, contact);  // §4.11
  else
    solveFlight(references, W_mom, contact);  // §4.5–§4.9
  writeCommand(contact, out);
  T_dot_cmd_ = out.thrust_rate_Nps;
  s_dot_cmd_ = out.joint_velocity;
  was_in_contact_ = contact_;
  writeDiagnostics(t, references, W_mom, diag);
}

void FlightController::setJetCapacity(const Eigen::VectorXd& fraction) {
  if (fraction.size() != K_)
    throwInputError("FlightController::setJetCapacity",
                    "expected " + std::to_string(K_) + " fractions, got " + std::to_string(fraction.size()));
  for (int k = 0; k < K_; ++k) capacity_[k] = std::isfinite(fraction[k]) ? std::clamp(fraction[k], 0.05, 1.0) : 1.0;
}

void FlightController::checkInputs(const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
                                   const FlightReferences& references, const ContactCommand& contact) const {
  if (readings.nJoints() != nj_ || readings.nJets() != K_ || readings.s_dot.size() != nj_ || jet_status.size() != K_ ||
      references.s_d.size() != nj_)
    throwInputError("FlightController::step", "readings, jet_status or references have the wrong size");
  if ((contact.both_feet || contact.feet_level > 0.0) && !hasFeet())
    throwInputError("FlightController::step", "the model has no sole frames '" + settings_.contact.left_sole_frame +
                                                  "' and '" + settings_.contact.right_sole_frame +
                                                  "' for the contact phase");
  if (!convexWeights(contact.com_sole_weights))  // (the check alone: no message built in the loop)
    requireConvexWeights("FlightController::step: ContactCommand", "com_sole_weights", contact.com_sole_weights);
}

/// This step's joint ranges: the flight limits, the legs' wider landing limits, a landing posture's margin.
void FlightController::updateJointRanges(const FlightReferences& references, const ContactCommand& contact) {
  landing_ = contact.landing;
  landing_posture_ = contact.landing_posture;
  com_sole_weights_ = contact.com_sole_weights;
  const double posture_margin = settings_.landing.landing_posture_limit_margin_deg * kDegToRad;
  for (int j = 0; j < nj_; ++j) {
    s_lo_[j] = landing_ ? s_min_land_[j] : s_min_[j];
    s_hi_[j] = landing_ ? s_max_land_[j] : s_max_[j];
    if (contact.landing_posture) {  // only ever wider, and widened no further than the model's range
      const model::Joint& joint = model_.joints[static_cast<std::size_t>(j)];
      s_lo_[j] = std::min(s_lo_[j], std::max(joint.lower, references.s_d[j] - posture_margin));
      s_hi_[j] = std::max(s_hi_[j], std::min(joint.upper, references.s_d[j] + posture_margin));
    }
  }
}

/// Contact begins or ends; f̂_c and the measured feet wrenches of this step.
void FlightController::updateContact(const signals::SensorReadings& readings, const Eigen::VectorXi& jet_status,
                                     const ContactCommand& contact) {
  contact_ = contact.both_feet;
  if (contact_ && !was_in_contact_) {  // contact begins: f̂_c from the measured vertical forces (§4.11)
    f_c_.setZero();
    f_c_[2] = std::max(readings.wrench_feet_W[signals::kLeftFoot][2], settings_.contact.rows.fz_min_N);
    f_c_[8] = std::max(readings.wrench_feet_W[signals::kRightFoot][2], settings_.contact.rows.fz_min_N);
    warm_c_ = false;
    eps_to_ = eps_land_ = 0.0;
    // the shared settle is for a jet lost before this contact, not for an alarm raised later on the ground
    // (at idle thrust the detector's RPM test can flag a healthy jet)
    fault_at_contact_ = false;
    for (int k = 0; k < K_; ++k) fault_at_contact_ = fault_at_contact_ || signals::jetImpaired(jet_status[k]);
  }
  if (!contact_) {
    eps_to_ = eps_land_ = settle_ratio_ = 0.0;
    shared_settle_ = false;
  }
  if (contact_ && settings_.contact.contact_wrench_from_measurement) {
    f_c_.head<6>() = readings.wrench_feet_W[signals::kLeftFoot];
    f_c_.tail<6>() = readings.wrench_feet_W[signals::kRightFoot];
  }
  f_meas_.head<6>() = readings.wrench_feet_W[signals::kLeftFoot];
  f_meas_.tail<6>() = readings.wrench_feet_W[signals::kRightFoot];
  for (int i = 0; i < 2; ++i) foot_loaded_[i] = f_meas_[6 * i + 2] > settings_.contact.contact_load_N;
}

/// The flight QP: its tasks, the rate bounds, the solve (§4.5–§4.9).
void FlightController::solveFlight(const FlightReferences& ref, double W_mom, const ContactCommand& contact) {
  const TaskInputs in{ref, W_mom, contact, task_B_, task_b_, false};
  addTasks(kFlightTasks, problem_, layout_, in);
  addRateBounds(problem_, layout_, false, false);
  solveKeepingLast(solver_, problem_, warm_, u_);
}

void FlightController::writeCommand(const ContactCommand& contact, signals::ActuatorCommand& out) const {
  if (out.nJets() != K_ || out.nJoints() != nj_) out.resize(nj_, K_);
  const Eigen::VectorXd& u = contact_ ? u_c_ : u_;
  const DecisionLayout& L = contact_ ? layout_c_ : layout_;
  out.thrust_rate_Nps = u.segment(L.T_dot, K_);
  for (int k = 0; k < K_; ++k) out.thrust_rate_Nps[k] /= deliveredShare(k);  // planned delivered, commanded its own
  out.joint_velocity = u.segment(L.s_dot, nj_);
  // standing after a landing, the joint servo's integral leaks (control/joint_servo.hpp)
  out.joint_integral_leak = contact_ && contact.settle && settings_.settle.settle_joint_integral_leak;
  // the feet wrenches planned for this step (f̂_c + Ts ḟ_c*), for the balancing joint servo
  out.contact_wrench_planned = contact_;
  if (contact_) out.contact_wrench_W = f_c_;
  // ... and may balance the feet wrenches itself while standing: not during the take-off (the ground forces
  // go to zero and the soles scuff the ground after the lift-off) and not while sharing the load after a failure
  out.joint_balancing =
      contact_ && !contact.takeoff && !(fault_at_contact_ && settings_.settle.settle_share_after_fault);
  out.joint_feet_split_planned = contact_ && contact.takeoff;
}

// docs/architecture.md "The thrust estimate": predicted through the last commanded rate, corrected by the reading.
void FlightController::estimateThrust(const Eigen::VectorXd& measured) {
  const double kappa = settings_.estimation.thrust_observer_gain;
  if (!have_T_estimate_ || kappa >= 1.0) {
    T_ = measured;
    have_T_estimate_ = true;
    return;
  }
  const double gate = settings_.estimation.thrust_observer_gate_N;
  for (int k = 0; k < K_; ++k) {
    const double c = deliveredShare(k);  // the command of a degraded jet moves c times its thrust
    const double predicted = std::min(std::max(T_[k] + settings_.Ts * c * T_dot_cmd_[k], 0.0), c * T_max_[k]);
    const double innovation = measured[k] - predicted;
    // a jet that departs from its command (a fault, a saturated turbine) is followed at once, a stuck one always
    const bool follow = std::abs(innovation) > gate || stuck(k);
    T_[k] = predicted + (follow ? 1.0 : kappa) * innovation;
  }
}

// docs/architecture.md "The wrench estimate": d̂_k = K_o (L_k − z_k), z_{k+1} = z_k + Ts (A T − m g e_z + d̂_k), so
// d̂ follows the wrench the model misses at the rate K_o. Held through a take-off, a landing and while a foot carries
// load (the ground's wrench is not a model error), and nothing is estimated while K_o = 0.
void FlightController::estimateWrench(const ContactCommand& contact) {
  const double K_o = settings_.estimation.wrench_observer_gain;
  if (K_o == 0.0) return;
  const Vec6 L = dyn_.centroidalMomentumMatrix() * nu_;
  const bool ground = contact_ || contact.takeoff || contact.landing || foot_loaded_[0] || foot_loaded_[1];
  if (ground || !have_wrench_state_) {
    wrench_z_ = L - wrench_hat_ / K_o;  // d̂ held
    have_wrench_state_ = true;
  } else {
    wrench_hat_ = K_o * (L - wrench_z_);
  }
  Vec6 L_dot_model = jet_wrench_;
  L_dot_model[2] -= m_ * settings_.gravity;
  wrench_z_ += settings_.Ts * (L_dot_model + wrench_hat_);
}

void FlightController::readState(const signals::SensorReadings& readings) {
  readings.state(q_, nu_);
  estimateThrust(readings.thrust_N);
  dyn_.update(q_, T_);
  jet_wrench_.noalias() = dyn_.jetMap() * T_;
  omega_body_ = q_.R_WB.transpose() * readings.omega_WB;
}

// §4.2: Ã_l Ṫ + B̃_l ṡ + δ̃_l = 0 with the auxiliary-state reformulation.
void FlightController::buildLinearMomentumTask(const FlightReferences& ref) {
  const auto& A = dyn_.jetMap();
  const auto& Lambda = dyn_.jetMapDerivative();
  const auto& J_CMM = dyn_.centroidalMomentumMatrix();
  // From the step after a fault is declared (τ_f > 0) the gain is K_P·scale.
  const Vec3 K_P =
      tau_f_ > 0.0 ? Vec3(settings_.tasks.K_P * settings_.fault.K_P_after_fault_scale) : settings_.tasks.K_P;
  const Vec3& K_D = settings_.tasks.K_D;
  const Vec3 K_tilde = K_P + K_D + Vec3::Constant(1.0 / settings_.tasks.K_O);

  const Vec3 l_d = m_ * ref.p_d_dot;
  const Vec3 l_d_dot = m_ * ref.p_d_ddot;
  const Vec3 l_d_ddot = m_ * ref.p_d_dddot;
  Vec3 l_dot_est = jet_wrench_.head<3>();
  if (contact_)
    l_dot_est += wrench_c_.head<3>();  // + A_c f̂_c (§4.11; Λ_c has no linear rows)
  else
    l_dot_est += wrench_hat_.head<3>();  // the wrench estimate, in flight only
  l_dot_est.z() -= m_ * settings_.gravity;

  task_B_.block(0, 0, 3, K_) = A.topRows<3>();
  task_B_.block(0, K_, 3, nj_) = Lambda.block(0, 6, 3, nj_) + K_tilde.asDiagonal() * J_CMM.block(0, 6, 3, nj_);

  const Vec3 base_terms =
      Lambda.block(0, 0, 3, 6) * nu_.head<6>() + K_tilde.asDiagonal() * (J_CMM.block(0, 0, 3, 6) * nu_.head<6>());
  task_b_.head<3>() = base_terms - K_tilde.cwiseProduct(l_d) - l_d_ddot +
                      (K_D + Vec3::Ones()).cwiseProduct(l_dot_est - l_d_dot) +
                      K_P.cwiseProduct(m_ * (dyn_.com() - ref.p_d));
}

// §4.4: body-frame angular momentum acceleration task ᵇL̈(u) = ᵇL̈* and the consistency Jacobian ᵇJ_H.
void FlightController::buildAttitudeTask(const FlightReferences& ref) {
  const auto& A = dyn_.jetMap();
  const auto& Lambda = dyn_.jetMapDerivative();
  const auto& J_CMM = dyn_.centroidalMomentumMatrix();
  const Mat3& R_B = q_.R_WB;
  const Mat3 bR_w = R_B.transpose();
  const Vec3& w = omega_body_;

  const Vec3 bL = I0_ * w;
  Vec3 torque = jet_wrench_.tail<3>();
  if (contact_)
    torque += wrench_c_.tail<3>();  // + A_c f̂_c (§4.11)
  else
    torque += wrench_hat_.tail<3>();  // the wrench estimate, in flight only
  const Vec3 bL_dot = bR_w * torque - w.cross(bL);
  const Vec3 bL_d = I0_ * ref.omega_d;  // ᵇL̇_d = ᵇL̈_d = 0 (spec §4.4)
  const Mat3 E = ref.R_d.transpose() * R_B;
  const Vec3 psi = skv(E);
  const Vec3 psi_dot = skv(E * skew(w) - skew(ref.omega_d) * E);
  const Mat3 c0_I0inv = settings_.tasks.c0.asDiagonal() * I0_inv_;
  const Mat3 c1_I0inv = settings_.tasks.c1.asDiagonal() * I0_inv_;
  bL_ddot_star_ = -psi_dot - (Mat3::Identity() + c0_I0inv) * bL_dot - c0_I0inv * psi - c1_I0inv * (bL - bL_d);

  const Vec3 w_dot = I0_inv_ * bL_dot;
  const Vec3 sigma = R_B * (w.cross(w.cross(bL)) + 2.0 * w.cross(bL_dot) + w_dot.cross(bL));

  task_B_.block(3, 0, 3, K_).noalias() = bR_w * A.bottomRows<3>();
  if (contact_) {  // Λ + Λ_c
    task_B_.block(3, K_, 3, nj_).noalias() = bR_w * Lambda.block(3, 6, 3, nj_);
    task_B_.block(3, K_, 3, nj_).noalias() += bR_w * Lambda_c_.block(3, 6, 3, nj_);
    const Vec3 base_rate = Lambda.block<3, 6>(3, 0) * nu_.head<6>() + Lambda_c_.block<3, 6>(3, 0) * nu_.head<6>();
    task_b_.tail<3>() = bR_w * (base_rate - sigma) - bL_ddot_star_;
  } else {
    task_B_.block(3, K_, 3, nj_).noalias() = bR_w * Lambda.block(3, 6, 3, nj_);
    task_b_.tail<3>() = bR_w * (Lambda.block(3, 0, 3, 6) * nu_.head<6>() - sigma) - bL_ddot_star_;
  }

  bJ_H_.noalias() = bR_w * J_CMM.block(3, 6, 3, nj_);
}

// §4.8: the fault timer is used, then incremented; the faulty jets' bounds use the incremented timer.
double FlightController::updateFaultSchedule(const Eigen::VectorXi& jet_status) {
  bool any_fault = false;  // a jet lost, degraded or stuck: the schedule softens the answer to all three (not to a
                           // failed RPM sensor, which is no fault of the jet)
  for (int k = 0; k < K_; ++k) any_fault = any_fault || signals::jetImpaired(jet_status[k]);
  double W_mom = settings_.tasks.weight_momentum;
  if (any_fault) {
    W_mom = settings_.fault.schedule.weight(true, tau_f_);
    tau_f_ += settings_.Ts;
  }
  for (int k = 0; k < K_; ++k) {
    if (signals::jetLost(jet_status[k]))
      T_max_eff_[k] = decayedThrustBound(T_max_[k], tau_f_, settings_.fault.thrust_bound_decay_rate);
    else if (jet_status[k] == static_cast<int>(signals::JetStatus::Degraded))
      T_max_eff_[k] = capacity_[k] * T_max_[k];
    else
      T_max_eff_[k] = T_max_[k];
  }
  return W_mom;
}

// §4.9: warm-started solve; on failure the previous u is kept and the failure counted. Shared by the
// flight and the contact QP (each with its own solver, warm flag and solution).
void FlightController::solveKeepingLast(qp::ActiveSetSolver& solver, const qp::Problem& problem, bool& warm,
                                        Eigen::VectorXd& u) {
  const qp::Result& result = solver.solve(problem, warm);
  last_status_ = result.status;
  last_iterations_ = result.iterations;
  last_time_us_ = result.solve_time_us;
  if (result.solved() && result.x.allFinite()) {
    u = result.x;
    warm = true;
  } else {
    ++failures_;
  }
}

void FlightController::writeDiagnostics(double t, const FlightReferences& ref, double W_mom,
                                        FlightDiagnostics& diag) const {
  const auto& J_CMM = dyn_.centroidalMomentumMatrix();
  const Vec3 l = J_CMM.topRows<3>() * nu_;
  const Vec3 k_G = J_CMM.bottomRows<3>() * nu_;
  diag.t = t;
  diag.linear_momentum_error = (l - m_ * ref.p_d_dot).norm();
  diag.angular_momentum_error = (k_G - ref.R_d * (I0_ * ref.omega_d)).norm();
  diag.com_error = (dyn_.com() - ref.p_d).norm();
  diag.attitude_error = skv(ref.R_d.transpose() * q_.R_WB).norm();
  Vec6 residual = task_b_;
  residual.noalias() += task_B_ * u_;
  diag.task_residual = residual.norm();
  diag.contact_qp = contact_;
  diag.contact_wrench = f_c_;
  diag.contact_row_violation = row_violation_;
  diag.shared_settle = shared_settle_;
  diag.settle_sigma = shared_settle_ ? settle_sigma_ : 0.0;
  for (int i = 0; i < 2; ++i)
    diag.sole_tilt_rad[i] = hasFeet() ? std::acos(std::clamp(X_F_[i].R(2, 2), -1.0, 1.0)) : 0.0;
  if (contact_) {
    Vec6 residual_c = task_b_;
    residual_c.noalias() += task_Bc_ * u_c_;
    diag.task_residual = residual_c.norm();
  }
  diag.qp_status = last_status_;
  diag.qp_iterations = last_iterations_;
  diag.qp_solve_time_us = last_time_us_;
  diag.weight_momentum = W_mom;
  diag.tau_f = tau_f_;
  diag.qp_failures = failures_;
}

}  // namespace jetsim::control
