// BulletRobot::Impl and the Bullet types behind it, private to core/sim (docs/architecture.md "The plant", step 5).
#pragma once

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <memory>
#include <vector>

#include "jetsim/sim/bullet_robot.hpp"

namespace jetsim::sim::detail {

inline btVector3 btVec(const Vec3& v) {
  return btVector3(v.x(), v.y(), v.z());
}
inline Vec3 fromBt(const btVector3& v) {
  return Vec3(v.x(), v.y(), v.z());
}
inline btMatrix3x3 btMat(const Mat3& R) {
  return btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}
inline Mat3 fromBt(const btMatrix3x3& M) {
  Mat3 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = M[i][j];
  return R;
}
inline btQuaternion quatOf(const Mat3& R) {
  btQuaternion q;
  btMat(R).getRotation(q);
  return q;
}
inline btTransform btPose(const SE3& X) {
  return btTransform(btMat(X.R), btVec(X.p));
}

/// The multibody solver with its per-step arrays reserved up front. Bullet grows these arrays (never
/// shrinks them) the first time a step has more contact points or active limit rows than any step
/// before; reserving the worst case keeps step() free of allocations after construction.
class ReservingMultiBodySolver : public btMultiBodyConstraintSolver {
 public:
  /// max_points: simultaneous contact points; max_limit_rows: joint-limit rows; nu: 6 + dofs.
  void reserve(int max_points, int max_limit_rows, int nu, int n_links) {
    const int rows = 3 * max_points + max_limit_rows;  // normal + 2 friction rows per point
    m_multiBodyNormalContactConstraints.reserve(max_points);
    m_multiBodyFrictionContactConstraints.reserve(2 * max_points);
    m_multiBodyTorsionalFrictionContactConstraints.reserve(3 * max_points);
    m_multiBodySpinningFrictionContactConstraints.reserve(max_points);
    m_multiBodyNonContactConstraints.reserve(max_limit_rows);
    m_data.m_jacobians.reserve(2 * rows * nu);  // a row may hold a Jacobian for both of its bodies
    m_data.m_deltaVelocitiesUnitImpulse.reserve(2 * rows * nu);
    m_data.m_deltaVelocities.reserve(4 * nu);
    m_data.scratch_r.reserve(2 * nu + 7);  // btMultiBody::calcAccelerationDeltasMultiDof scratch
    m_data.scratch_v.reserve(8 * n_links + 8);
    m_data.scratch_m.reserve(4 * n_links + 4);
    m_orderTmpConstraintPool.reserve(rows);
    m_orderNonContactConstraintPool.reserve(rows);
    m_orderFrictionConstraintPool.reserve(rows);
    m_tmpSolverBodyPool.reserve(8);
  }
};

/// The multibody world, optionally without its unconstrained-motion prediction (see
/// WorldSettings::predict_motion): Bullet predicts every multibody's positions and the colliders'
/// interpolation transforms each step for continuous collision detection of rigid bodies, which this
/// world has none of; discrete collision detection and the multibody integration do not read them.
class PlantWorld : public btMultiBodyDynamicsWorld {
 public:
  PlantWorld(btDispatcher* dispatcher, btBroadphaseInterface* broadphase, btMultiBodyConstraintSolver* solver,
             btCollisionConfiguration* config, bool predict_motion)
      : btMultiBodyDynamicsWorld(dispatcher, broadphase, solver, config), predict_motion_(predict_motion) {}

  /// Whether the next step runs collision detection (see BulletRobot::step).
  void setCollisionDetection(bool on) { collision_detection_ = on; }
  void performDiscreteCollisionDetection() override {
    if (collision_detection_) btMultiBodyDynamicsWorld::performDiscreteCollisionDetection();
  }

  /// The link frames of the multibody's end-of-step state: integrateMultiBodyTransforms fills these with
  /// the forward-kinematics pass it places the colliders with (rotation world → link, link origin).
  const btAlignedObjectArray<btQuaternion>& stepWorldToLocal() const { return m_scratch_world_to_local; }
  const btAlignedObjectArray<btVector3>& stepLocalOrigin() const { return m_scratch_local_origin; }

 protected:
  void predictUnconstraintMotion(btScalar timeStep) override {
    if (predict_motion_)
      btMultiBodyDynamicsWorld::predictUnconstraintMotion(timeStep);
    else
      btDiscreteDynamicsWorld::predictUnconstraintMotion(timeStep);  // rigid bodies only (there are none)
  }

 private:
  bool predict_motion_;
  bool collision_detection_ = true;
};

}  // namespace jetsim::sim::detail

namespace jetsim::sim {

struct BulletRobot::Impl {
  // Order matters for destruction: the world goes before the solver, broadphase and dispatcher.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<detail::ReservingMultiBodySolver> solver;
  std::unique_ptr<detail::PlantWorld> world;
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::unique_ptr<btSphereShape> placeholder_shape;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::vector<int> limit_link;  // Bullet link of limits[i]
  std::vector<double> limit_lower, limit_upper;
  std::vector<double> limit_rate_before;  // joint rate at the previous step (acceleration estimate)
  std::vector<char> limit_in_world;       // limits[i] is in the world (see BulletRobot::updateLimitRows)
  // colliders with a shape (not placeholders) and their bounding spheres in the collider frame
  std::vector<const btCollisionObject*> solid_colliders;
  std::vector<btVector3> solid_centre;
  std::vector<double> solid_radius;
  std::unique_ptr<btStaticPlaneShape> ground_shape;
  std::unique_ptr<btCollisionObject> ground;

  // scratch for Bullet's articulated-body routines and forward kinematics (sized once, then reused)
  btAlignedObjectArray<btScalar> scratch_r, scratch_r_delta;
  btAlignedObjectArray<btVector3> scratch_v, scratch_v_delta;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;

  ~Impl() {
    if (world) {
      for (std::size_t i = 0; i < limits.size(); ++i)
        if (limit_in_world[i]) world->removeMultiBodyConstraint(limits[i].get());
      for (auto& c : colliders) world->removeCollisionObject(c.get());
      if (ground) world->removeCollisionObject(ground.get());
      if (mb) world->removeMultiBody(mb.get());
    }
    limits.clear();
    colliders.clear();
    ground.reset();
    mb.reset();
    world.reset();
  }

  /// Colliders to the multibody's current state. Bullet's update fills world_to_local and local_origin
  /// with the same forward-kinematics pass, so the pose cache can be read from them afterwards.
  void updateCollisionTransforms() { mb->updateCollisionObjectWorldTransforms(world_to_local, local_origin); }
};

}  // namespace jetsim::sim
