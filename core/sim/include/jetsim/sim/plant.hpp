// The plant: what the controller flies and what users break (architecture.md "One control step").
// A Bullet multibody robot (bullet_robot.hpp) with ground contact, one turbine model per jet
// (turbine.hpp, controller-spec §2.1/§2.3), the joint velocity servo (joint_servo.hpp, §4.10), RPM and
// state sensors with optional seeded noise (rpm_sensor.hpp, §2.4, §3.1) and fault injection
// (fault_injector.hpp). The plant never reads scenario files: faults arrive as signals::FaultEvent values.
//
// One physics step (dt, default 1 ms) starting at t_k = k·dt:
//   1. faults due at t_k are applied;
//   2. every turbine integrates its held thrust-rate command over dt (fault overlays inside);
//   3. every servo period (10 ms in the air, 1 ms while a body touches the ground; the first step after
//      reset always updates) the joint servo computes torques from the state at t_k, the
//      held joint velocity setpoint, the jet forces and the contact wrenches of the last step (the
//      robot's force/torque sensing); torques are held in between;
//   4. each jet's force T_k a_k acts at its frame origin (a_k = R_WJ · axis, spec §1.3);
//   5. Bullet advances the multibody one step (semi-implicit Euler);
//   6. in the air, the momentum projection (below) corrects the base twist and pose of that step.
//
// Momentum projection (settings.momentum_projection, on by default). Bullet's semi-implicit Euler in
// joint coordinates conserves neither linear nor angular momentum: with gravity off and the joints moving
// the centroidal momentum drifts by ~3e-4 (linear) and ~3e-3 (angular) of itself over 5 s at dt = 1 ms,
// first order in dt (tests/sim). Newton-Euler gives the momentum about the fixed world origin O exactly:
// h_O = (P, L_O), dP/dt = sum of external forces, dL_O/dt = sum of their moments about O. Joint torques,
// joint damping and joint-limit impulses are internal and drop out. So after each step without contact,
// with h_O measured leapfrog-consistently (Bullet's half-step velocities ν_{n+1/2} expressed at the
// midpoint configuration q_{n+1/2}, and the centroidal momentum matrix there), the plant imposes
//     h_O(n+1/2) = h_O(n-1/2) + dt · W_O(q_n),  W_O = (Σ f_k − m g e3,  Σ p_k × f_k + p_G × (−m g e3))
// (jet forces f_k at their frame origins p_k and the weight at the CoM p_G, all at the step's start
// q_n, as Bullet applied them) by changing only the base twist: Δν_b = B⁻¹ (h_target − h_O) with B the
// 6×6 base block of the momentum matrix about O (the locked composite inertia, invertible), and moves
// the base pose of q_{n+1} by dt·Δν_b to match. The joints' motion is Bullet's. One step's correction
// is second order in dt; the test compares the corrected trajectory with a fine-step reference. Steps
// with contact are left as Bullet made them (the contact impulses are the solver's, and momentum is not
// conserved there anyway); the momentum record restarts after the last contact. Forces added directly
// through bullet() between steps are not in W_O and would be undone: use the plant's inputs.
// Bullet's RK4 option is refused with the projection on (it assumes the leapfrog half-step velocities).
//
// Integration start (leapfrog): Bullet's semi-implicit Euler is the leapfrog scheme when its velocities
// are read as half-step values. reset() therefore stores ν0 − ½·ν̇0·dt (ν̇0 from Bullet's forward dynamics
// with the initial inputs), so positions are second-order accurate from the first step (a free fall
// follows ½gt² to round-off instead of being off by g·t·dt/2). Reported velocities are the half-step ones.
//
// Ground truth (true thrusts, active faults, exact state) is kept apart from readings; readings come
// only from sense().
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/signals/actuator_command.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/signals/plant_truth.hpp"
#include "jetsim/signals/sensor_readings.hpp"
#include "jetsim/sim/bullet_robot.hpp"
#include "jetsim/sim/fault_injector.hpp"
#include "jetsim/sim/joint_servo.hpp"
#include "jetsim/sim/rpm_sensor.hpp"
#include "jetsim/sim/turbine.hpp"

namespace jetsim::sim {

/// Standard deviations of zero-mean Gaussian noise added to each reading (0 = exact).
struct SensorNoiseSettings {
  double base_position_m = 0.0;
  double base_orientation_rad = 0.0;  // rotation-vector noise, world axes
  double base_linear_velocity_mps = 0.0;
  double base_angular_velocity_radps = 0.0;
  double joint_position_rad = 0.0;
  double joint_velocity_radps = 0.0;
  double thrust_N = 0.0;
  double contact_force_N = 0.0;  // on every wrench component (torques get the same std in N·m)
  void validate() const;         // all finite and ≥ 0
};

/// The plant differs from the model the controller knows (docs/campaign.md "Robustness"): the defaults change
/// nothing. perturbedModel() applies the mass, CoM and inertia terms and the nozzle tilts; the plant scales each
/// jet's force by its thrust gain (the thrust sensor still reports the turbine's thrust).
struct PlantPerturbation {
  double mass_scale = 1.0;               ///< every body's mass (and rotational inertia)
  Vec3 com_offset_m = Vec3::Zero();      ///< [m] the base body's CoM moved, base frame (a shifted payload)
  double inertia_scale = 1.0;            ///< every body's rotational inertia about its CoM, on top of mass_scale
  Eigen::VectorXd jet_thrust_gain;       ///< per jet (empty: 1): force = gain · T, the sensor reads T
  Eigen::VectorXd jet_axis_tilt_deg;     ///< [deg] per jet (empty: 0): thrust axis turned about the jet frame's x
  PlantPerturbation() : jet_thrust_gain(0), jet_axis_tilt_deg(0) {}  // sized 0 (GCC 12 warns on the implicit init)
  bool changesModel() const;
  void validate(int jets) const;  ///< sizes are per jet (or empty), values in range
};

/// The robot model the plant flies: `model` with the perturbation's mass, CoM, inertia and nozzle terms.
model::RobotModel perturbedModel(const model::RobotModel& model, const PlantPerturbation& perturbation);

struct PlantSettings {
  BulletWorldSettings world;  // dt, gravity, ground, joint limits, damping
  TurbineSettings turbine;    // ideal | engine
  JointServoSettings servo;
  RpmSensorSettings rpm;  // map, quantization, RPM noise (its seed is derived from `seed`)
  SensorNoiseSettings noise;
  Vec3 gyro_bias_radps = Vec3::Zero();  ///< [rad/s] added to the base angular-velocity reading
  PlantPerturbation perturbation;
  std::uint64_t seed = 1;  // one seed drives every noise source; same seed → bit-identical run
  bool leapfrog_start = true;
  bool momentum_projection = true;  // Newton-Euler momentum update in the air (see the header comment)
  std::string left_foot_frame = "l_sole", right_foot_frame = "r_sole";  // frames of the feet wrenches
  void validate() const;  // sub-settings, and servo period a whole multiple of dt
};

class Plant {
 public:
  Plant(const model::RobotModel& model, const PlantSettings& settings);
  ~Plant();

  /// Puts the robot at (q, ν) with thrusts T0, healthy jets, zero commands, time 0, noise re-seeded.
  void reset(const Configuration& q, const Velocity& nu, const Eigen::VectorXd& T0_N);

  /// Commands held until the next call: thrust rates (before fault injection) and joint velocities.
  void apply(const signals::ActuatorCommand& command);
  void schedule(const signals::FaultEvent& event) { injector_.schedule(event); }
  void applyNow(const signals::FaultEvent& event) { injector_.applyNow(event); }

  void step();  // one physics step
  void step(int n) {
    for (int i = 0; i < n; ++i) step();
  }

  /// Readings at the current time (noisy if configured). Allocation-free when `out` is sized.
  void sense(signals::SensorReadings& out);
  /// Ground truth of the jets at the current time.
  const signals::PlantTruth& truth();
  /// Exact state (half-step velocity, see the header comment).
  void state(Configuration& q, Velocity& nu) const { robot_.getState(q, nu); }

  double time() const { return static_cast<double>(k_) * settings_.world.dt; }
  long stepCount() const { return k_; }
  const PlantSettings& settings() const { return settings_; }
  const model::RobotModel& model() const { return model_; }
  BulletRobot& bullet() { return robot_; }
  const FaultInjector& faults() const { return injector_; }
  const Eigen::VectorXd& jointTorques() const { return servo_.torque(); }
  const JointServo& servo() const { return servo_; }
  /// A body other than the two feet (the bodies of the foot frames) touching the ground after the last
  /// step, or −1.
  int nonFootGroundContact() const;

 private:
  void applyJetForces();
  void updateServo();
  bool touchingGround() const;      // any collider has contact points after the last step
  bool isFootBody(int body) const;  // the body of a foot frame
  bool servoDue() const;            // whether step k_ updates the servo (see the header comment)
  void beginMomentumStep();         // records q_n and the external wrench about O of the coming step
  void projectMomentum();           // after the step: the base correction of the header comment
  Vec6 footWrench(int frame) const;

  const model::RobotModel& model_;
  PlantSettings settings_;
  BulletRobot robot_;
  dynamics::FloatingBaseDynamics dyn_;
  JointServo servo_;
  TurbineBank turbines_;
  RpmSensor rpm_;
  FaultInjector injector_;
  GaussianNoise noise_;
  long k_ = 0;
  int servo_ratio_ = 10;         // physics steps per servo update in the air
  int servo_contact_ratio_ = 1;  // ... while a body touches the ground
  long k_servo_ = -1;            // step of the last servo update (-1: none since reset)
  int foot_frame_[2] = {-1, -1};
  Configuration q_;
  Velocity nu_, nu_dot_;
  Eigen::VectorXd s_dot_ref_, T_;
  bool integral_leak_ = false;           // the last command's joint_integral_leak
  bool contact_wrench_planned_ = false;  // ... its planned feet wrenches
  bool joint_balancing_ = false;         // ... and whether the servo may balance
  Eigen::Matrix<double, 12, 1> contact_wrench_W_ = Eigen::Matrix<double, 12, 1>::Zero();
  ServoFeet feet_;  // the feet touching the ground at the last servo update
  std::vector<Vec3> jet_force_W_;
  std::vector<Vec3> jet_point_W_;  // jet frame origins where jet_force_W_ act (world)
  // momentum projection
  Configuration q_start_, q_mid_;
  Velocity nu_mid_;               // ν at the half step in the mixed representation of q_mid_
  Vec6 wrench_O_ = Vec6::Zero();  // (force, moment about O) of the step being taken
  Vec6 h_O_ = Vec6::Zero();       // momentum about O at the last half step
  bool have_h_ = false;
  Eigen::VectorXd Q_ext_;  // generalized external force seen by the servo (jets + measured contacts)
  dynamics::Jacobian J_;
  std::vector<int> contact_bodies_;
  signals::PlantTruth truth_;
};

}  // namespace jetsim::sim
