// The MuJoCo side of the plant (MuJoCo 2.2.2, Debian's libmujoco-dev): the same RobotModel as BulletRobot,
// written as MJCF in memory and loaded through MuJoCo's virtual file system (docs/architecture.md "Physics
// engines"; the cross-engine agreement is in docs/decisions/028-second-engine.md).
//
// How the model maps onto MuJoCo
//   * Body b becomes MuJoCo body b+1 (body 0 is MuJoCo's world), nested as the model's tree, at X_PB0 in its
//     parent's frame. The base carries a free joint; every other body one hinge at its frame origin about
//     `axis`, with the model's limits (when settings.joint_limits) and viscous damping (settings.joint_damping;
//     MuJoCo's Euler integrator treats damping implicitly, Bullet's path applies it explicitly).
//   * Mass properties are given explicitly (<inertial>, full inertia about the lumped CoM), never from
//     geometry. A body lighter than BulletRobot::kMinMass gets that mass, and every principal moment is raised
//     by one amount so the smallest is at least BulletRobot::kMinInertia (Bullet floors each moment on its own;
//     one shift for all keeps A + B >= C).
//   * Box, sphere and cylinder collision geometry becomes geoms that meet only the ground plane (robot
//     contype 1 / conaffinity 0, ground 0 / 1), condim 3 with the ground's Coulomb μ on both (MuJoCo takes the
//     larger of the pair). Meshes and visuals are left out. MuJoCo's contacts are soft (default solref 0.02 s,
//     solimp 0.9–0.95): a sole sinks about a millimetre under the robot's weight, where Bullet's impulses
//     leave almost none; restitution does not apply.
//   * Joint torques go to qfrc_applied, frame forces to xfrc_applied of their body (force, and its moment about
//     the body's CoM, in world axes).
//
// MuJoCo's coordinates and how we convert
//   qpos = (p_WB, quaternion of R_WB (w, x, y, z), hinge angles in body order) of the base-link frame; the free
//   joint's qvel = (v_B in world axes, ω in BASE axes, hinge rates). So ν_mj = T ν with T = diag(I, R_WBᵀ, P),
//   P the joint permutation, ω̇_W = R_WB ω̇_B (ω × ω = 0), and M_mixed = Tᵀ M_mj T.
//
// Integration: MuJoCo's Euler is semi-implicit like Bullet's (velocity first, positions with the new velocity),
// so the plant's leapfrog start and momentum projection (plant.hpp) apply unchanged. A step in which MuJoCo
// finds a non-finite position, velocity or acceleration (it then resets its whole state) or runs out of contact
// or constraint slots is undone and throws PhysicsError; so does an error MuJoCo raises inside the step.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "jetsim/sim/physics_engine.hpp"

struct mjModel_;
struct mjData_;

namespace jetsim::sim {

/// The MJCF text MujocoRobot loads for `model` under `settings` (for inspection and tests).
std::string mujocoXml(const model::RobotModel& model, const WorldSettings& settings);

class MujocoRobot final : public PhysicsEngine {
 public:
  /// `model` must outlive this object. Throws InputError for invalid settings or a model MuJoCo refuses (with
  /// MuJoCo's message).
  explicit MujocoRobot(const model::RobotModel& model, const WorldSettings& settings = {});
  ~MujocoRobot() override;
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;

  Engine kind() const override { return Engine::Mujoco; }
  const model::RobotModel& model() const override { return model_; }
  const WorldSettings& settings() const override { return settings_; }

  void setState(const Configuration& q, const Velocity& nu) override;
  void moveBase(const SE3& X_delta, const Vec3& v_B, const Vec3& omega_B) override;
  void getState(Configuration& q, Velocity& nu) const override;
  void resetHistory() override {}  // MuJoCo keeps no state beyond qpos and qvel here (warm starts are off)

  void setJointTorques(const Eigen::VectorXd& tau) override;
  void addForceAtFrame(int frame, const Vec3& force_W) override;
  void step() override;

  Vec3 integratedBasePoint() const override { return Vec3::Zero(); }
  const SE3& bodyPose(int body) const override;
  bool hasColliders(int body) const override;
  const BodyContact& contact(int body) const override;
  void generalizedAcceleration(Velocity& nu_dot_mixed) override;
  Eigen::MatrixXd massMatrixMixed() override;

  /// Contacts MuJoCo found in the last step, and the total of its solver iterations since construction.
  int contactCount() const;
  long solverIterations() const { return solver_iterations_; }

 private:
  void writeInputs();          // held torques and pending forces into qfrc_applied / xfrc_applied
  void updatePoses();          // X_WB_ from MuJoCo's xpos / xmat (after mj_kinematics)
  void collectContacts();      // contacts_ from the last step's contact list and forces
  void undoStep(double time);  // back to the state saved before the step

  struct ModelDeleter {
    void operator()(mjModel_* m) const;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const;
  };

  const model::RobotModel& model_;
  WorldSettings settings_;
  int nb_ = 0, nj_ = 0;
  std::unique_ptr<mjModel_, ModelDeleter> model_mj_;
  std::unique_ptr<mjData_, DataDeleter> data_;
  mjModel_* m_ = nullptr;  // model_mj_.get(), data_.get()
  mjData_* d_ = nullptr;
  std::vector<double> qpos_saved_, qvel_saved_;
  std::vector<int> qpos_of_joint_, dof_of_joint_;  // model joint → MuJoCo qpos / dof address
  std::vector<char> has_colliders_;
  Eigen::VectorXd tau_;
  std::vector<Vec3> force_W_, moment_W_;  // pending, per body: force and moment about the body's CoM
  std::vector<SE3> X_WB_;
  std::vector<Vec3> origin_W_;  // body origins at the start of the last step (contact torques)
  std::vector<BodyContact> contacts_;
  long solver_iterations_ = 0;
};

}  // namespace jetsim::sim
