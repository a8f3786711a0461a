// The physics engine behind the plant (docs/architecture.md "Physics engines"): one interface, two engines.
// BulletRobot (bullet_robot.hpp, Featherstone multibody, sequential-impulse contacts) is the default;
// MujocoRobot (mujoco_robot.hpp, MuJoCo's generalized-coordinate Euler with soft contacts) is the second. Both
// build their world from the same immutable RobotModel and speak the project's mixed representation
// (controller-spec §1.2): q = (p_WB, R_WB, s), ν = (v_B, ω_B, ṡ) with v_B and ω_B in world axes, s in the model's
// joint order. The plant (plant.hpp) only uses this interface, so nothing above it knows which engine runs.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "jetsim/common/configuration.hpp"
#include "jetsim/model/robot_model.hpp"

namespace jetsim::sim {

enum class Engine { Bullet, Mujoco };
const char* engineName(Engine engine);  // "bullet", "mujoco"

/// The engine could not take a step (its state diverged, or it ran out of contact slots): the run cannot go on.
/// The engine's state is left as it was before the step. The session ends the run as failed (session.cpp).
struct PhysicsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Settings of the physics world. Units in brackets. The first group means the same on both engines; the rest
/// tune one engine and are ignored by the other.
struct WorldSettings {
  Engine engine = Engine::Bullet;
  double gravity = 9.81;            // g [m/s²], finite, ≥ 0; gravity acts along −z of the world
  double dt = 0.001;                // physics step [s], in (0, 0.1]
  bool ground = true;               // static ground plane z = 0
  double ground_friction = 1.0;     // Coulomb coefficient μ [-], ≥ 0
  double ground_restitution = 0.0;  // restitution [-], in [0, 1] (Bullet only: MuJoCo's contacts are soft)
  bool joint_limits = true;         // finite model limits as constraints
  bool joint_damping = true;        // joint viscous damping d = model.joints[i].damping [N m s/rad]

  // Bullet only (bullet_robot.hpp)
  bool joint_limit_gating = true;  // limit rows only near a limit (see "Joint limits"); false = always
  bool rk4 = false;                // btMultiBody::useRK4Integration instead of semi-implicit Euler (see top)
  int solver_iterations = 50;      // sequential-impulse iterations for contacts and limits [-], ≥ 1
  // The solver stops early once an iteration changes no row by more than √threshold (Bullet's squared
  // residual, in the rows' velocity units: 1e-16 → 1e-8 m/s or rad/s); 0 = always solver_iterations.
  double solver_residual_threshold = 1e-16;
  // Bullet's per-step prediction of the multibody's positions and collider interpolation transforms, which
  // only continuous collision detection of rigid bodies reads; this world has none, so it is skipped
  // (true restores it; runs are bit-identical either way, tests/sim/test_bullet_robot.cpp).
  bool predict_motion = false;
  // Skip a step's collision detection while no contact point persists and every collider is more than
  // BulletRobot::kFarCollisionClearance above the ground (see "Contact"); false detects every step.
  bool skip_far_collision = true;

  /// Throws InputError naming the bad field and its value.
  void validate() const;
};

/// Contact of one body during the last step (world axes).
struct BodyContact {
  Vec3 force_W = Vec3::Zero();   // total contact force on the body [N]
  Vec3 torque_W = Vec3::Zero();  // total contact torque about the body-frame origin [N m]
  int points = 0;                // contact points that carried a positive normal force
};

/// What the plant needs from an engine. Every call is allocation-free unless its comment says otherwise.
class PhysicsEngine {
 public:
  virtual ~PhysicsEngine() = default;

  virtual Engine kind() const = 0;
  virtual const model::RobotModel& model() const = 0;
  virtual const WorldSettings& settings() const = 0;

  /// Sets q = (p_WB, R_WB, s) and ν = (v_B, ω_B, ṡ). Discards pending frame forces (their lever arms belong to
  /// the old state); the held joint torques stay. Throws InputError on wrong sizes or non-finite values.
  virtual void setState(const Configuration& q, const Velocity& nu) = 0;
  /// Moves the whole robot rigidly (every body pose X becomes X_delta · X, joints unchanged) and sets the base
  /// twist (v_B, ω_B); the same pending-force rule as setState.
  virtual void moveBase(const SE3& X_delta, const Vec3& v_B, const Vec3& omega_B) = 0;
  /// Reads the state back; q.s and ν are resized only if their sizes are wrong.
  virtual void getState(Configuration& q, Velocity& nu) const = 0;
  /// Forgets engine state that depends on the history (Bullet's gated limit rows): a fresh robot's, so that
  /// a reset run is bit-identical to a new one.
  virtual void resetHistory() = 0;

  /// Joint torques [N m] in the model's joint order; held until set again.
  virtual void setJointTorques(const Eigen::VectorXd& tau) = 0;
  /// A world force [N] at the origin of model frame `frame`, lever arm at the current state; accumulates until
  /// the next step() and is cleared by it (or by setState).
  virtual void addForceAtFrame(int frame, const Vec3& force_W) = 0;
  /// One physics step of settings().dt. Throws PhysicsError when the engine cannot take it.
  virtual void step() = 0;

  /// The base-frame point whose world velocity the engine's integrator moves the base with (Bullet: the base
  /// CoM; MuJoCo's free joint: the base-link origin). The plant's momentum projection reads the half-step base
  /// velocity at this point (plant.hpp).
  virtual Vec3 integratedBasePoint() const = 0;
  /// Body-frame pose at the current state.
  virtual const SE3& bodyPose(int body) const = 0;
  /// Whether the body has collision geometry the engine uses (boxes, spheres, cylinders).
  virtual bool hasColliders(int body) const = 0;
  /// Contact of the last step.
  virtual const BodyContact& contact(int body) const = 0;
  /// ν̇ (mixed) of the unconstrained forward dynamics at the current state with gravity, the held torques,
  /// joint damping and the pending frame forces (contacts and limits excluded), without stepping.
  virtual void generalizedAcceleration(Velocity& nu_dot_mixed) = 0;
  /// M(q) in the mixed representation from the engine's own algorithm (a reference for tests; allocates).
  virtual Eigen::MatrixXd massMatrixMixed() = 0;
};

/// The engine settings.engine names, built from `model` (which must outlive it). Throws InputError for invalid
/// settings or a model the engine cannot represent.
std::unique_ptr<PhysicsEngine> makePhysicsEngine(const model::RobotModel& model, const WorldSettings& settings);

}  // namespace jetsim::sim
