// The Bullet side of the plant: one floating-base btMultiBody (Featherstone, Bullet 3.24, double precision)
// in a btMultiBodyDynamicsWorld, built from an immutable RobotModel, with the state in the project's
// mixed representation (controller-spec §1.2) and an independent mass matrix for checking ours
// (controller-spec §1.3, M(q)). Bullet pitfalls handled here are those of stack-notes §2.
//
// How the model maps onto Bullet
//   * Body 0 is the floating base; body b ≥ 1 becomes Bullet link b−1 (setupRevolute), parent link
//     = model parent − 1, so the model's topological order is Bullet's link order.
//   * Bullet wants every link frame L at the link's centre of mass with principal axes (diagonal
//     inertia). For each body, I_com = R_BL diag(I_1, I_2, I_3) R_BLᵀ (R_BL from a symmetric eigen
//     decomposition, made a proper rotation); the Bullet frame is X_BL = (R_BL, c_B). The revolute axis
//     passes through the body-frame origin (the model's joint frame), so setupRevolute gets
//       axis_L = R_BLᵀ axis_B,  parent-CoM→pivot e = R_PLᵀ (p_PB0 − c_P) in the parent's L frame,
//       pivot→CoM d = R_BLᵀ c_B,  rotParentToThis = (R_PLᵀ R_PB0 R_BL)ᵀ.
//     Bullet's joint angle rotates the child by +q about the axis, as the model's s does.
//   * Massless bodies: Bullet's articulated-body pass divides by link masses and inertias, so a mass
//     below kMinMass [kg] is raised to kMinMass and every principal moment below kMinInertia [kg m²]
//     to kMinInertia. The floors are far below any real link (the lightest body of the default robot
//     has 0.115 kg) and below the 1e-6 relative agreement of the mass matrices; a model whose bodies
//     all have mass never sees them.
//
// Bullet's velocity convention and how we convert
//   Bullet's generalized velocity is u = (ω_W, v_C, ṡ_L): the base angular velocity in WORLD axes, the
//   WORLD velocity of the base CENTRE OF MASS C (its base frame sits at the CoM), then one rate per
//   link in link order. Its base pose is (p_WC, quaternion of R_LW = "world to base"). Ours is
//   ν = (v_B, ω_B, ṡ) with v_B the world velocity of the base-link ORIGIN and ṡ in the model's joint
//   order. With r = R_WB c_0 (base CoM offset in world axes):
//       ω = ω_B,   v_C = v_B + ω_B × r,   ṡ_L[k] = ṡ[joint of link k],   i.e.  u = T(q) ν,
//       T = [[0, I, 0], [I, −S(r), 0], [0, 0, P]],   P the joint permutation.
//   Generalized forces transform with Tᵀ, so M_mixed = Tᵀ M_bullet T (kinetic energy is invariant).
//   Bullet's generalized-force layout (calcAccelerationDeltasMultiDof, also its Jacobian rows) is
//   (torque about C in world axes (3), force in world axes (3), one joint torque per link), and its
//   output is (ω̇_W (3), v̇_C (3), s̈_L) — the same order as u.
//
// Inputs and integration
//   * setJointTorques(τ) is held until changed; addForceAtFrame(...) accumulates world forces until the
//     next step() and is cleared after it. Both are handed to Bullet just before each stepSimulation
//     (Bullet clears its own accumulators after every step, stack-notes §2).
//   * Joint viscous damping −d·ṡ (model.joints[i].damping) is added to the joint torque at the start of
//     each step (explicit in ṡ). Bullet's btMultibodyLink::m_jointDamping / m_jointFriction are NOT
//     used by the 3.24 solver (btMultiBodyLink.h: "todo: implement this internally. It is unused for
//     now"), so damping has to be applied as a torque.
//   * One stepSimulation(dt, 0) per step(): a single step of exactly dt, semi-implicit Euler
//     (velocity first, then positions with the new velocity) unless settings.rk4. Bullet's defaults
//     that would bias the physics are switched off: linear/angular damping 0 (default 0.04),
//     maxCoordinateVelocity effectively unlimited (default 100, which clamps every coordinate rate,
//     base linear velocity included), canSleep = false, self-collision off.
//   * settings.rk4 turns on btMultiBody::useRK4Integration. Note from Bullet 3.24's source: its RK4
//     stages move the joint angles but evaluate every stage at the initial base pose, and it allocates
//     scratch memory on every step; it is provided for comparison only (see the test report).
//
// Joint limits
//   Each finite model limit is one btMultiBodyJointLimitConstraint (a lower and an upper row), but it is
//   in the world only while its joint is near a limit: every step, before stepSimulation, a limit whose
//   gap min(s - lower, upper - s) is below the margin
//       kLimitRowMargin + kLimitRowAcceleration*dt^2 + kLimitRowStepsAhead*(|s_dot| + |Δs_dot|)*dt
//   (Δs_dot: the rate's change over the last step, an acceleration estimate) is added, and removed again
//   once the gap exceeds twice that (hysteresis). A row of a joint that is far from its limit carries no
//   impulse (its separation allows any velocity the step can reach), yet Bullet builds both rows and an
//   articulated-body pass for each of them every step: the rows of the 23 limits of the default robot took
//   about half of a step in the air. Semi-implicit Euler moves a joint at rest by a*dt^2 in one step, so
//   to cross a limit from outside the margin it would need an acceleration above margin/dt^2: 5e4 rad/s^2
//   at dt = 1 ms (the margin is 0.05 rad there), still 1e4 rad/s^2 at any larger dt; a moving joint is
//   covered by the rate terms. Tests check that no joint ends a step beyond a limit whose rows were not in
//   the world, and that a run with limits being hit matches the same run with every limit always present.
//   resetLimitRows() empties the set (a fresh robot's state, for bit-identical reruns after a reset).
//
// Contact
//   The ground is a static btStaticPlaneShape (z = 0, normal +z). Bodies with Box/Sphere/Cylinder
//   collision geometry get a btMultiBodyLinkCollider with a compound shape (meshes are skipped). Box and
//   cylinder margins are reduced to ≤ 1/4 of their smallest half-extent (the default 4 cm margin would
//   swallow a 1 mm sole plate). Bodies without such geometry get a non-colliding placeholder collider
//   (a small sphere with collision filter group and mask 0 and CF_NO_CONTACT_RESPONSE) only where one is
//   needed: Bullet 3.24 files a btMultiBodyJointLimitConstraint under the simulation island of the
//   link's (or its parent's) collider and silently drops it when neither has one (without
//   placeholders 18 of the 23 joints of the default robot ran through their limits under 10 N m). So the
//   base always gets one, and a link gets one iff its joint has a limit constraint and its parent has
//   no collider (real or placeholder); bodies are visited parent first. This covers every limit with
//   about half the placeholders (the broadphase updates and self-overlap tests scale with them): 10
//   instead of 22 for the default robot, whose only real colliders are the two soles.
//   Robot colliders are filtered to meet static objects only (the ground); self-collision is off.
//   Far from the ground a step skips Bullet's collision detection (settings.skip_far_collision): once the
//   first detection has made the robot–ground pairs (the plane's bounding box spans the world, so the pair
//   set never changes afterwards), a detection finds nothing and changes nothing while no manifold holds a
//   contact point and every collider's bounding sphere is more than kFarCollisionClearance (10 cm, well
//   above Bullet's contact thresholds of a few mm) above z = 0. Runs are bit-identical with and without
//   the skip (tests/sim); without a ground, every detection after the first is skipped.
//   Contact output per body: force and torque (about the body-frame origin) summed over the contact
//   points of the last step, from the solver's impulses (normal + two friction directions) / dt.
#pragma once

#include <memory>
#include <vector>

#include "jetsim/common/configuration.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/sim/physics_engine.hpp"

class btMultiBody;
class btMultiBodyDynamicsWorld;

namespace jetsim::sim {

class BulletRobot final : public PhysicsEngine {
 public:
  static constexpr double kMinMass = 1e-6;               // [kg]    floor for link masses handed to Bullet
  static constexpr double kMinInertia = 1e-10;           // [kg m²] floor for principal moments handed to Bullet
  static constexpr double kLimitRowMargin = 0.04;        // [rad] gap below which a joint's limit rows are built
  static constexpr double kLimitRowAcceleration = 1e4;   // [rad/s²] times dt² added to that margin
  static constexpr double kLimitRowStepsAhead = 4.0;     // [steps] of the joint's rate added to that margin
  static constexpr double kFarCollisionClearance = 0.1;  // [m] lowest collider bound above which detection is skipped

  /// Builds the world and the multibody; the robot starts at q = (0, I, 0), ν = 0. `model` must outlive
  /// this object. Throws InputError for invalid settings or a model Bullet cannot represent.
  explicit BulletRobot(const model::RobotModel& model, const WorldSettings& settings = {});
  ~BulletRobot() override;
  BulletRobot(const BulletRobot&) = delete;
  BulletRobot& operator=(const BulletRobot&) = delete;

  Engine kind() const override { return Engine::Bullet; }
  const model::RobotModel& model() const override { return model_; }
  const WorldSettings& settings() const override { return settings_; }
  double time() const { return time_; }  // [s], advanced by dt per step()

  // ---- State (mixed representation, controller-spec §1.2); allocation-free -----------------------
  /// q = (p_WB, R_WB, s) of the base-link frame and ν = (v_B, ω_B, ṡ). R_WB must be a rotation.
  /// Discards pending addForceAtFrame forces (their lever arms belong to the old state); the held joint
  /// torques stay. Throws InputError on wrong sizes or non-finite values.
  void setState(const Configuration& q, const Velocity& nu) override;
  /// Moves the whole robot rigidly: every body pose X becomes X_delta · X (joint positions unchanged), and
  /// sets the base twist (v_B, ω_B) (joint rates unchanged). Equivalent to setState with the moved base pose
  /// and that twist, without a forward-kinematics pass: the cached body poses and the colliders are moved
  /// by X_delta instead. Same pending-force rule as setState.
  void moveBase(const SE3& X_delta, const Vec3& v_B, const Vec3& omega_B) override;
  /// Reads the state back. q.s and ν are resized only if their sizes are wrong (then they allocate).
  void getState(Configuration& q, Velocity& nu) const override;

  // ---- Inputs for the next step -----------------------------------------------------------------
  /// Joint torques [N m] in the model's joint order; held until set again.
  void setJointTorques(const Eigen::VectorXd& tau) override;
  /// A world force [N] at the origin of model frame `frame`; the lever arm is taken at the current
  /// state. Accumulates until the next step() and is cleared by it (or by setState).
  void addForceAtFrame(int frame, const Vec3& force_W) override;
  /// One physics step of settings().dt.
  void step() override;

  // ---- Contact of the last step -----------------------------------------------------------------
  bool hasColliders(int body) const override;
  bool inContact(int body) const { return contact(body).points > 0; }
  const BodyContact& contact(int body) const override;
  /// Joint-limit constraints in the world during the last step (see "Joint limits" above).
  int activeLimitConstraints() const { return active_limits_; }
  /// Steps since construction whose collision detection was skipped (settings.skip_far_collision).
  long collisionDetectionsSkipped() const { return detections_skipped_; }
  /// Whether joint `joint`'s limit rows were in the world during the last step (false without a limit).
  bool limitRowsInWorld(int joint) const;
  /// Takes every limit out of the world and forgets the rate history (see "Joint limits").
  void resetLimitRows();
  void resetHistory() override { resetLimitRows(); }

  // ---- Reference quantities computed by Bullet ---------------------------------------------------
  /// Pose of a body frame as Bullet has it (for checking the model mapping). Cached: after setState()
  /// from the collider update's forward-kinematics pass, after step() from the link frames the step
  /// placed the colliders with (no extra pass), so this is a lookup.
  Vec3 integratedBasePoint() const override { return model_.bodies[0].inertia.com; }
  const SE3& bodyPose(int body) const override;
  /// M(q) in the mixed representation from Bullet's own articulated-body pass: columns of M⁻¹ from
  /// calcAccelerationDeltasMultiDof with unit generalized forces, inverted, then Tᵀ M_bullet T.
  /// A reference for tests and diagnostics: it allocates its result and costs ~nv articulated passes.
  Eigen::MatrixXd massMatrixMixed() override;
  /// ν̇ (mixed) of the unconstrained forward dynamics at the current state with gravity, the held
  /// torques, joint damping and the pending frame forces (contacts and limits excluded), without
  /// stepping. v̇_B = v̇_C − ω̇ × r − ω × (ω × r). Allocation-free.
  void generalizedAcceleration(Velocity& nu_dot_mixed) override;

  /// Escape hatches for rendering or debugging; do not change the structure through them.
  btMultiBody* multiBody();
  btMultiBodyDynamicsWorld* world();

 private:
  struct Impl;
  void applyInputsToBullet(bool with_gravity);
  void collectContacts();
  void updateLimitRows();  // adds the limits of joints near a limit to the world, removes the others
  // X_WB_ from Bullet's current state: one forward-kinematics pass, or none when the link frames were just
  // computed (kinematics_done: Impl::world_to_local and local_origin are current)
  void updatePoseCache(bool kinematics_done = false);
  // X_WB_ after a step, from the link frames the step placed the colliders with (no extra pass)
  void updatePoseCacheAfterStep();
  template <typename Rotations, typename Origins>
  void posesFromLinkFrames(const Rotations& world_to_local, const Origins& local_origin);
  bool collisionDetectionNeeded() const;  // see WorldSettings::skip_far_collision

  const model::RobotModel& model_;
  WorldSettings settings_;
  int nb_ = 0, nj_ = 0, nv_ = 0;
  double time_ = 0.0;
  int active_limits_ = 0;
  bool detected_once_ = false;  // a step has run collision detection (it creates the ground pairs)
  long detections_skipped_ = 0;
  std::unique_ptr<Impl> impl_;

  // model ↔ Bullet maps and the per-body Bullet frame X_BL = (R_BL_, c_B_)
  std::vector<int> joint_of_link_;  // model joint index of Bullet link k
  std::vector<Mat3> R_BL_;
  std::vector<Vec3> c_B_;

  // inputs
  Eigen::VectorXd tau_;
  std::vector<Vec3> pending_force_W_, pending_torque_W_;  // about each body's CoM (Bullet's point)
  std::vector<char> has_pending_;

  // outputs and scratch
  std::vector<BodyContact> contacts_;
  std::vector<char> has_colliders_;
  std::vector<SE3> X_WB_;       // body poses at the current state (see bodyPose)
  std::vector<Vec3> origin_W_;  // body-frame origins at the start of the last step (contact torques)
  Eigen::VectorXd u_dot_;       // Bullet-ordered acceleration scratch
};

}  // namespace jetsim::sim
