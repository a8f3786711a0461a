// The plant: what the controller flies and what users break (architecture.md "One control step").
// A multibody robot in a physics engine (physics_engine.hpp: Bullet by default, or MuJoCo) with ground contact, one
// turbine model per jet (turbine.hpp, controller-spec §2.1/§2.3), joint drives that apply the controller's joint
// torques, RPM and state sensors with optional seeded noise (rpm_sensor.hpp, §2.4, §3.1) and fault injection
// (fault_injector.hpp). The plant never reads scenario files: faults arrive as signals::FaultEvent values.
//
// One physics step (dt, default 1 ms) starting at t_k = k·dt:
//   1. faults due at t_k are applied;
//   2. every turbine integrates its held thrust-rate command over dt (fault overlays inside);
//   3. the joint drives hold the last torque the controller's joint servo sent (applyJointTorque, clamped to
//      the drives' limit; control/joint_servo.hpp computes it from readings only: architecture.md "Joint
//      control");
//   4. each jet's force T_k a_k acts at its frame origin (a_k = R_WJ · axis, spec §1.3);
//   5. the engine advances the multibody one step (semi-implicit Euler on both engines);
//   6. in the air, the momentum projection (below) corrects the base twist and pose of that step.
//
// Momentum projection (settings.momentum_projection, on by default; the same on both engines). Bullet's
// semi-implicit Euler in joint coordinates conserves neither linear nor angular momentum: with gravity off and the
// joints moving the centroidal momentum drifts by ~3e-4 (linear) and ~3e-3 (angular) of itself over 5 s at dt = 1 ms,
// first order in dt (tests/sim). Newton-Euler gives the momentum about the fixed world origin O exactly:
// h_O = (P, L_O), dP/dt = sum of external forces, dL_O/dt = sum of their moments about O. Joint torques,
// joint damping and joint-limit impulses are internal and drop out. So after each step without contact,
// with h_O measured leapfrog-consistently (the engine's half-step velocities ν_{n+1/2} expressed at the
// midpoint configuration q_{n+1/2}, and the centroidal momentum matrix there), the plant imposes
//     h_O(n+1/2) = h_O(n-1/2) + dt · W_O(q_n),  W_O = (Σ f_k − m g e3,  Σ p_k × f_k + p_G × (−m g e3))
// (jet forces f_k at their frame origins p_k and the weight at the CoM p_G, all at the step's start
// q_n, as the engine applied them) by changing only the base twist: Δν_b = B⁻¹ (h_target − h_O) with B the
// 6×6 base block of the momentum matrix about O (the locked composite inertia, invertible), and moves
// the base pose of q_{n+1} by dt·Δν_b to match. The joints' motion is the engine's. One step's correction
// is second order in dt; the test compares the corrected trajectory with a fine-step reference. Steps
// with contact are left as the engine made them (the contact impulses are the solver's, and momentum is not
// conserved there anyway); the momentum record restarts after the last contact. Forces added directly
// through engine() between steps are not in W_O and would be undone: use the plant's inputs.
// Bullet's RK4 option is refused with the projection on (it assumes the leapfrog half-step velocities).
//
// Integration start (leapfrog): the engines' semi-implicit Euler is the leapfrog scheme when its velocities
// are read as half-step values. startIntegration() (called by the first step() if nobody did) therefore stores
// ν0 − ½·ν̇0·dt (ν̇0 from the engine's forward dynamics with the initial inputs: thrusts and the joint torques
// applied since reset), so positions are second-order accurate from the first step (a free fall
// follows ½gt² to round-off instead of being off by g·t·dt/2). Reported velocities are the half-step ones.
//
// Ground truth (true thrusts, active faults, exact state) is kept apart from readings; readings come
// only from sense().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/signals/actuator_command.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/signals/plant_truth.hpp"
#include "jetsim/signals/sensor_readings.hpp"
#include "jetsim/sim/fault_injector.hpp"
#include "jetsim/sim/physics_engine.hpp"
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
  double mass_scale = 1.0;            ///< every body's mass (and rotational inertia)
  Vec3 com_offset_m = Vec3::Zero();   ///< [m] the base body's CoM moved, base frame (a shifted payload)
  double inertia_scale = 1.0;         ///< every body's rotational inertia about its CoM, on top of mass_scale
  Eigen::VectorXd jet_thrust_gain;    ///< per jet (empty: 1): force = gain · T, the sensor reads T
  Eigen::VectorXd jet_axis_tilt_deg;  ///< [deg] per jet (empty: 0): thrust axis turned about the jet frame's x
  PlantPerturbation() : jet_thrust_gain(0), jet_axis_tilt_deg(0) {}  // sized 0 (GCC 12 warns on the implicit init)
  bool changesModel() const;
  void validate(int jets) const;  ///< sizes are per jet (or empty), values in range
};

/// The robot model the plant flies: `model` with the perturbation's mass, CoM, inertia and nozzle terms.
model::RobotModel perturbedModel(const model::RobotModel& model, const PlantPerturbation& perturbation);

/// The joint drives: they apply the commanded torque within their limit (the spec's τ_max, §4.10).
struct JointDriveSettings {
  double torque_limit_Nm = 50.0;  // [N m]
  void validate() const;
};

struct PlantSettings {
  WorldSettings world;      // dt, gravity, ground, joint limits, damping
  TurbineSettings turbine;  // ideal | engine
  JointDriveSettings drive;
  RpmSensorSettings rpm;  // map, quantization, RPM noise (its seed is derived from `seed`)
  SensorNoiseSettings noise;
  Vec3 gyro_bias_radps = Vec3::Zero();  ///< [rad/s] added to the base angular-velocity reading
  PlantPerturbation perturbation;
  std::uint64_t seed = 1;  // one seed drives every noise source; same seed → bit-identical run
  bool leapfrog_start = true;
  bool momentum_projection = true;  // Newton-Euler momentum update in the air (see the header comment)
  std::string left_foot_frame = "l_sole", right_foot_frame = "r_sole";  // frames of the feet wrenches
  void validate() const;                                                // sub-settings
};

class Plant {
 public:
  Plant(const model::RobotModel& model, const PlantSettings& settings);
  ~Plant();

  /// Puts the robot at (q, ν) with thrusts T0, healthy jets, zero commands and torques, time 0, noise re-seeded.
  void reset(const Configuration& q, const Velocity& nu, const Eigen::VectorXd& T0_N);
  /// The leapfrog start (header comment) with the inputs applied since reset; once, before the first step (which
  /// calls it if nobody did).
  void startIntegration();

  /// The thrust-rate commands (before fault injection), held until the next call. The command's joint part is the
  /// joint servo's (control/joint_servo.hpp), which sends torques through applyJointTorque.
  void apply(const signals::ActuatorCommand& command);
  /// Joint torques (RobotModel::joints order) held by the drives until the next call, clamped to their limit.
  void applyJointTorque(const Eigen::VectorXd& tau);
  void schedule(const signals::FaultEvent& event) { injector_.schedule(event); }
  void applyNow(const signals::FaultEvent& event) { injector_.applyNow(event); }

  void step();  // one physics step
  void step(int n) {
    for (int i = 0; i < n; ++i) step();
  }

  /// Readings at the current time (noisy if configured). Allocation-free when `out` is sized.
  void sense(signals::SensorReadings& out);
  /// The same sensors sampled for the joint servo, between control steps: noise from a stream of their own (the
  /// controller's readings stay those of sense()), and no RPM (out.rpm is left as it was).
  void senseForServo(signals::SensorReadings& out);
  /// Only the feet's force/torque sensors, from the servo's stream (the servo's contact check at every step).
  void senseFeetForServo(std::array<Vec6, 2>& wrench_W);
  /// Ground truth of the jets at the current time.
  const signals::PlantTruth& truth();
  /// Exact state (half-step velocity, see the header comment).
  void state(Configuration& q, Velocity& nu) const { robot_->getState(q, nu); }

  double time() const { return static_cast<double>(k_) * settings_.world.dt; }
  long stepCount() const { return k_; }
  const PlantSettings& settings() const { return settings_; }
  const model::RobotModel& model() const { return model_; }
  /// The physics engine (settings.world.engine). Forces added through it between steps are not in the momentum
  /// projection's W_O and would be undone: use the plant's inputs.
  PhysicsEngine& engine() { return *robot_; }
  const PhysicsEngine& engine() const { return *robot_; }
  const FaultInjector& faults() const { return injector_; }
  /// The torques the drives apply (the last command, clamped).
  const Eigen::VectorXd& jointTorques() const { return tau_; }
  /// A body other than the two feet (the bodies of the foot frames) touching the ground after the last
  /// step, or −1.
  int nonFootGroundContact() const;

 private:
  void applyJetForces();
  void sense(signals::SensorReadings& out, GaussianNoise& noise, bool with_rpm);
  Vec6 noisyFootWrench(int foot, GaussianNoise& noise) const;
  bool touchingGround() const;      // any collider has contact points after the last step
  bool isFootBody(int body) const;  // the body of a foot frame
  void beginMomentumStep();         // records q_n and the external wrench about O of the coming step
  void projectMomentum();           // after the step: the base correction of the header comment
  Vec6 footWrench(int frame) const;

  const model::RobotModel& model_;
  PlantSettings settings_;
  std::unique_ptr<PhysicsEngine> robot_;
  dynamics::FloatingBaseDynamics dyn_;
  TurbineBank turbines_;
  RpmSensor rpm_;
  FaultInjector injector_;
  GaussianNoise noise_;
  GaussianNoise servo_noise_;  // the servo's samples (senseForServo)
  long k_ = 0;
  bool start_pending_ = true;  // startIntegration not yet run since reset
  int foot_frame_[2] = {-1, -1};
  Configuration q_;
  Velocity nu_, nu_dot_;
  Eigen::VectorXd tau_, T_;
  std::vector<Vec3> jet_force_W_;
  std::vector<Vec3> jet_point_W_;  // jet frame origins where jet_force_W_ act (world)
  // momentum projection
  Configuration q_start_, q_mid_;
  Velocity nu_mid_;               // ν at the half step in the mixed representation of q_mid_
  Vec6 wrench_O_ = Vec6::Zero();  // (force, moment about O) of the step being taken
  Vec6 h_O_ = Vec6::Zero();       // momentum about O at the last half step
  bool have_h_ = false;
  std::vector<int> contact_bodies_;
  signals::PlantTruth truth_;
};

}  // namespace jetsim::sim
