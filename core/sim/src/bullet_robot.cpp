#include "jetsim/sim/bullet_robot.hpp"

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string>

#include "jetsim/common/error.hpp"

namespace jetsim::sim {

namespace {

constexpr double kUnlimitedCoordinateVelocity = 1e12;  // replaces Bullet's 100 (rad/s or m/s) clamp
constexpr double kMaxCollisionMargin = 0.001;          // [m]
constexpr double kPlaceholderRadius = 0.01;            // [m] non-colliding base placeholder

btVector3 btVec(const Vec3& v) {
  return btVector3(v.x(), v.y(), v.z());
}
Vec3 fromBt(const btVector3& v) {
  return Vec3(v.x(), v.y(), v.z());
}
btMatrix3x3 btMat(const Mat3& R) {
  return btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}
Mat3 fromBt(const btMatrix3x3& M) {
  Mat3 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = M[i][j];
  return R;
}
btQuaternion quatOf(const Mat3& R) {
  btQuaternion q;
  btMat(R).getRotation(q);
  return q;
}
btTransform btPose(const SE3& X) {
  return btTransform(btMat(X.R), btVec(X.p));
}

std::string num(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

/// Principal frame of a body: I_com = R diag(d) Rᵀ with det R = +1, moments floored (see header).
void principalFrame(const Mat3& I_com, Mat3& R, Vec3& d) {
  const Mat3 I_sym = 0.5 * (I_com + I_com.transpose());
  Eigen::SelfAdjointEigenSolver<Mat3> eig(I_sym);
  R = eig.eigenvectors();
  d = eig.eigenvalues();
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);
  for (int i = 0; i < 3; ++i) d[i] = std::max(d[i], BulletRobot::kMinInertia);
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
/// BulletWorldSettings::predict_motion): Bullet predicts every multibody's positions and the colliders'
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

}  // namespace

void BulletWorldSettings::validate() const {
  const std::string where = "BulletWorldSettings";
  if (!std::isfinite(gravity) || gravity < 0.0)
    throwInputError(where + ".gravity", "must be a finite magnitude >= 0 m/s^2 (acts along -z), got " + num(gravity));
  if (!std::isfinite(dt) || dt <= 0.0 || dt > 0.1)
    throwInputError(where + ".dt", "must be a finite step in (0, 0.1] s, got " + num(dt));
  if (!std::isfinite(ground_friction) || ground_friction < 0.0)
    throwInputError(where + ".ground_friction", "must be a finite coefficient >= 0, got " + num(ground_friction));
  if (!std::isfinite(ground_restitution) || ground_restitution < 0.0 || ground_restitution > 1.0)
    throwInputError(where + ".ground_restitution", "must be in [0, 1], got " + num(ground_restitution));
  if (!std::isfinite(solver_residual_threshold) || solver_residual_threshold < 0.0)
    throwInputError(where + ".solver_residual_threshold",
                    "must be a finite squared residual >= 0, got " + num(solver_residual_threshold));
  if (solver_iterations < 1)
    throwInputError(where + ".solver_iterations", "must be >= 1, got " + std::to_string(solver_iterations));
}

struct BulletRobot::Impl {
  // Order matters for destruction: the world goes before the solver, broadphase and dispatcher.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<ReservingMultiBodySolver> solver;
  std::unique_ptr<PlantWorld> world;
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

BulletRobot::BulletRobot(const model::RobotModel& model, const BulletWorldSettings& settings)
    : model_(model), settings_(settings), impl_(std::make_unique<Impl>()) {
  settings_.validate();
  nb_ = static_cast<int>(model.bodies.size());
  nj_ = model.dofs();
  nv_ = model.nv();
  const std::string where = "BulletRobot(" + model.name + ")";
  if (nb_ < 1) throwInputError(where, "the model has no bodies");
  if (nj_ != nb_ - 1)
    throwInputError(where, "expected one controlled joint per non-base body, got " + std::to_string(nj_) +
                               " joints for " + std::to_string(nb_) + " bodies");
  for (int b = 1; b < nb_; ++b) {
    const model::Body& body = model.bodies[b];
    if (body.parent < 0 || body.parent >= b)
      throwInputError(where, "body '" + body.name + "' has parent " + std::to_string(body.parent) +
                                 "; bodies must come after their parents");
    if (body.joint < 0 || body.joint >= nj_ || model.joints[body.joint].body != b)
      throwInputError(where, "body '" + body.name + "' has no consistent joint index");
  }

  // ---- per-body Bullet frames ---------------------------------------------------------------------
  R_BL_.resize(nb_);
  c_B_.resize(nb_);
  std::vector<Vec3> moments(nb_);
  std::vector<double> masses(nb_);
  for (int b = 0; b < nb_; ++b) {
    const model::Inertia& in = model.bodies[b].inertia;
    if (!std::isfinite(in.mass) || in.mass < 0.0 || !in.com.allFinite() || !in.I_com.allFinite())
      throwInputError(where, "body '" + model.bodies[b].name + "' has invalid mass properties");
    principalFrame(in.I_com, R_BL_[b], moments[b]);
    c_B_[b] = in.com;
    masses[b] = std::max(in.mass, kMinMass);
  }

  // ---- the multibody -----------------------------------------------------------------------------
  Impl& im = *impl_;
  const int n_links = nb_ - 1;
  im.mb = std::make_unique<btMultiBody>(n_links, masses[0], btVec(moments[0]), /*fixedBase=*/false,
                                        /*canSleep=*/false);
  joint_of_link_.resize(n_links);
  for (int b = 1; b < nb_; ++b) {
    const model::Body& body = model.bodies[b];
    const int k = b - 1, p = body.parent;
    joint_of_link_[k] = body.joint;
    const Mat3& R_PL = R_BL_[p];
    const Mat3& R_BL = R_BL_[b];
    const Mat3 R_LpLb = R_PL.transpose() * body.X_PB0.R * R_BL;  // child Bullet frame in parent's, q = 0
    const btQuaternion rot_parent_to_this = quatOf(R_LpLb.transpose());
    const Vec3 axis_L = R_BL.transpose() * body.axis.normalized();
    const Vec3 e = R_PL.transpose() * (body.X_PB0.p - c_B_[p]);
    const Vec3 d = R_BL.transpose() * c_B_[b];
    im.mb->setupRevolute(k, masses[b], btVec(moments[b]), p - 1, rot_parent_to_this, btVec(axis_L), btVec(e), btVec(d),
                         /*disableParentCollision=*/true);
  }
  im.mb->finalizeMultiDof();
  im.mb->setLinearDamping(0.0);
  im.mb->setAngularDamping(0.0);
  im.mb->setMaxCoordinateVelocity(kUnlimitedCoordinateVelocity);
  im.mb->setCanSleep(false);
  im.mb->setHasSelfCollision(false);
  im.mb->setUseGyroTerm(true);
  im.mb->useRK4Integration(settings_.rk4);

  // ---- the world ---------------------------------------------------------------------------------
  im.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  im.dispatcher = std::make_unique<btCollisionDispatcher>(im.collision_config.get());
  im.broadphase = std::make_unique<btDbvtBroadphase>();
  im.solver = std::make_unique<ReservingMultiBodySolver>();
  im.world = std::make_unique<PlantWorld>(im.dispatcher.get(), im.broadphase.get(), im.solver.get(),
                                          im.collision_config.get(), settings_.predict_motion);
  im.world->setGravity(btVector3(0.0, 0.0, -settings_.gravity));
  btContactSolverInfo& info = im.world->getSolverInfo();
  info.m_numIterations = settings_.solver_iterations;
  info.m_leastSquaresResidualThreshold = settings_.solver_residual_threshold;
  info.m_solverMode |= SOLVER_USE_WARMSTARTING;  // makes the solver write impulses back to the manifold points
  im.world->addMultiBody(im.mb.get());

  // ---- colliders ---------------------------------------------------------------------------------
  has_colliders_.assign(nb_, 0);
  const int robot_group = btBroadphaseProxy::DefaultFilter;
  const int robot_mask = btBroadphaseProxy::StaticFilter;  // robot colliders only meet the ground
  std::vector<char> has_collider_object(nb_, 0);           // real collider or placeholder
  for (int b = 0; b < nb_; ++b) {
    const model::Body& body = model.bodies[b];
    const SE3 X_LB = SE3{R_BL_[b], c_B_[b]}.inverse();
    std::unique_ptr<btCompoundShape> compound;
    for (const model::Geometry& g : body.collisions) {
      std::unique_ptr<btCollisionShape> shape;
      const std::string gwhere = where + ": collision of link '" + g.link + "'";
      switch (g.type) {
        case model::Geometry::Type::Box: {
          const Vec3 half = 0.5 * g.box_size;
          if (!half.allFinite() || half.minCoeff() <= 0.0) throwInputError(gwhere, "box sizes must be > 0");
          auto box = std::make_unique<btBoxShape>(btVec(half));
          box->setMargin(std::min(kMaxCollisionMargin, 0.25 * half.minCoeff()));
          shape = std::move(box);
          break;
        }
        case model::Geometry::Type::Sphere:
          if (!(g.radius > 0.0) || !std::isfinite(g.radius)) throwInputError(gwhere, "sphere radius must be > 0");
          shape = std::make_unique<btSphereShape>(g.radius);
          break;
        case model::Geometry::Type::Cylinder: {
          if (!(g.radius > 0.0) || !(g.length > 0.0) || !std::isfinite(g.radius) || !std::isfinite(g.length))
            throwInputError(gwhere, "cylinder radius and length must be > 0");
          const Vec3 half(g.radius, g.radius, 0.5 * g.length);
          auto cyl = std::make_unique<btCylinderShapeZ>(btVec(half));
          cyl->setMargin(std::min(kMaxCollisionMargin, 0.25 * half.minCoeff()));
          shape = std::move(cyl);
          break;
        }
        case model::Geometry::Type::Mesh:
          continue;  // meshes are drawn, not collided
      }
      if (!compound) compound = std::make_unique<btCompoundShape>();
      compound->addChildShape(btPose(X_LB * g.X_BG), shape.get());
      im.shapes.push_back(std::move(shape));
    }
    btCollisionShape* collider_shape = compound.get();
    const bool placeholder = !compound;
    if (placeholder && b != 0) {
      // A limit constraint needs a collider on its link or on the link's parent (see the header): skip
      // the placeholder when the parent already has one or the joint has no limit constraint.
      const model::Joint& j = model.joints[body.joint];
      const bool limited = settings_.joint_limits && j.lower > -1e299 && j.upper < 1e299;
      if (!limited || has_collider_object[body.parent]) continue;
    }
    has_collider_object[b] = 1;
    if (placeholder) {
      // Non-colliding placeholder: gives the link's joint-limit constraint an island, see the header.
      if (!im.placeholder_shape) im.placeholder_shape = std::make_unique<btSphereShape>(kPlaceholderRadius);
      collider_shape = im.placeholder_shape.get();
    } else {
      has_colliders_[b] = 1;
      btVector3 centre;
      btScalar radius;
      compound->getBoundingSphere(centre, radius);
      im.solid_centre.push_back(centre);
      im.solid_radius.push_back(radius);
      im.shapes.push_back(std::move(compound));
    }
    auto col = std::make_unique<btMultiBodyLinkCollider>(im.mb.get(), b - 1);
    col->setCollisionShape(collider_shape);
    col->setFriction(1.0);
    col->setRestitution(1.0);
    col->setActivationState(DISABLE_DEACTIVATION);
    if (placeholder) col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
    im.world->addCollisionObject(col.get(), placeholder ? 0 : robot_group, placeholder ? 0 : robot_mask);
    if (b == 0)
      im.mb->setBaseCollider(col.get());
    else
      im.mb->getLink(b - 1).m_collider = col.get();
    if (!placeholder) im.solid_colliders.push_back(col.get());
    im.colliders.push_back(std::move(col));
  }
  if (settings_.ground) {
    im.ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0.0, 0.0, 1.0), 0.0);
    im.ground = std::make_unique<btCollisionObject>();
    im.ground->setCollisionShape(im.ground_shape.get());
    im.ground->setWorldTransform(btTransform::getIdentity());
    im.ground->setFriction(settings_.ground_friction);
    im.ground->setRestitution(settings_.ground_restitution);
    im.world->addCollisionObject(im.ground.get(), btBroadphaseProxy::StaticFilter,
                                 btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  }

  // ---- joint limits ------------------------------------------------------------------------------
  if (settings_.joint_limits) {
    for (int k = 0; k < n_links; ++k) {
      const model::Joint& j = model.joints[joint_of_link_[k]];
      if (!(j.lower > -1e299 && j.upper < 1e299)) continue;  // continuous joint
      if (!(j.lower <= j.upper)) throwInputError(where, "joint '" + j.name + "' has lower limit above upper limit");
      im.limits.push_back(std::make_unique<btMultiBodyJointLimitConstraint>(im.mb.get(), k, j.lower, j.upper));
      im.limit_link.push_back(k);
      im.limit_lower.push_back(j.lower);
      im.limit_upper.push_back(j.upper);
      im.limit_in_world.push_back(0);
      im.limit_rate_before.push_back(0.0);
    }
  }

  // ---- buffers -----------------------------------------------------------------------------------
  int child_shapes = 0;
  for (const auto& c : im.colliders)
    if (c->getCollisionShape()->isCompound())
      child_shapes += static_cast<const btCompoundShape*>(c->getCollisionShape())->getNumChildShapes();
  im.solver->reserve(4 * child_shapes /* 4 points per manifold */, 2 * static_cast<int>(im.limits.size()), nv_,
                     n_links);
  tau_ = Eigen::VectorXd::Zero(nj_);
  pending_force_W_.assign(nb_, Vec3::Zero());
  pending_torque_W_.assign(nb_, Vec3::Zero());
  has_pending_.assign(nb_, 0);
  contacts_.assign(nb_, BodyContact{});
  origin_W_.assign(nb_, Vec3::Zero());
  X_WB_.assign(nb_, SE3{});
  u_dot_ = Eigen::VectorXd::Zero(nv_);
  im.world_to_local.resize(nb_, btQuaternion::getIdentity());
  im.local_origin.resize(nb_, btVector3(0.0, 0.0, 0.0));
  im.scratch_r.resize(2 * nj_ + 7, 0.0);
  im.scratch_v.resize(8 * n_links + 6, btVector3(0.0, 0.0, 0.0));
  im.scratch_m.resize(4 * n_links + 4, btMatrix3x3::getIdentity());
  im.scratch_r_delta.resize(nj_, 0.0);
  im.scratch_v_delta.resize(4 * n_links + 4, btVector3(0.0, 0.0, 0.0));

  // Pre-size Bullet's per-step constraint arrays (the world's constraint list and its sorted copy, the
  // island callback's list), which grow the first time a step has more limits in the world than any
  // step before: one step with every limit in the world, far above the ground, then back to the start.
  if (!im.limits.empty()) {
    Configuration q_far = Configuration::zero(nj_);
    q_far.p_WB.z() = 1e3;
    setState(q_far, Velocity::Zero(nv_));
    for (auto& c : im.limits) im.world->addMultiBodyConstraint(c.get());
    im.world->stepSimulation(settings_.dt, 0, settings_.dt);
    im.mb->clearForcesAndTorques();
    for (auto& c : im.limits) im.world->removeMultiBodyConstraint(c.get());
  }
  setState(Configuration::zero(nj_), Velocity::Zero(nv_));
}

BulletRobot::~BulletRobot() = default;

btMultiBody* BulletRobot::multiBody() {
  return impl_->mb.get();
}
btMultiBodyDynamicsWorld* BulletRobot::world() {
  return impl_->world.get();
}

// ---- state ------------------------------------------------------------------------------------------

void BulletRobot::setState(const Configuration& q, const Velocity& nu) {
  if (q.s.size() != nj_ || nu.size() != nv_)
    throwInputError("BulletRobot::setState", "expected " + std::to_string(nj_) + " joint positions and " +
                                                 std::to_string(nv_) + " velocities, got " +
                                                 std::to_string(q.s.size()) + " and " + std::to_string(nu.size()));
  if (!q.p_WB.allFinite() || !q.R_WB.allFinite() || !q.s.allFinite() || !nu.allFinite())
    throwInputError("BulletRobot::setState", "non-finite state");
  btMultiBody& mb = *impl_->mb;
  const Mat3 R_WL = q.R_WB * R_BL_[0];
  const Vec3 r = q.R_WB * c_B_[0];  // base CoM offset, world axes
  mb.setBasePos(btVec(q.p_WB + r));
  mb.setWorldToBaseRot(quatOf(R_WL).inverse());
  const Vec3 v_B = nu.segment<3>(0), w_B = nu.segment<3>(3);
  mb.setBaseOmega(btVec(w_B));
  mb.setBaseVel(btVec(v_B + w_B.cross(r)));
  for (int k = 0; k < nb_ - 1; ++k) {
    const int j = joint_of_link_[k];
    mb.setJointPos(k, q.s[j]);
    mb.setJointVel(k, nu[6 + j]);
  }
  impl_->updateCollisionTransforms();
  updatePoseCache(/*kinematics_done=*/true);
  // pending frame forces carry lever arms of the old state
  for (int b = 0; b < nb_; ++b) {
    pending_force_W_[b].setZero();
    pending_torque_W_[b].setZero();
    has_pending_[b] = 0;
  }
}

void BulletRobot::moveBase(const SE3& X_delta, const Vec3& v_B, const Vec3& omega_B) {
  if (!X_delta.R.allFinite() || !X_delta.p.allFinite() || !v_B.allFinite() || !omega_B.allFinite())
    throwInputError("BulletRobot::moveBase", "non-finite motion");
  btMultiBody& mb = *impl_->mb;
  for (SE3& X : X_WB_) X = X_delta * X;
  const SE3& X_WB = X_WB_[0];
  const Vec3 r = X_WB.R * c_B_[0];  // base CoM offset, world axes
  mb.setBasePos(btVec(X_WB.p + r));
  mb.setWorldToBaseRot(quatOf(X_WB.R * R_BL_[0]).inverse());
  mb.setBaseOmega(btVec(omega_B));
  mb.setBaseVel(btVec(v_B + omega_B.cross(r)));
  const btTransform T_delta = btPose(X_delta);
  for (auto& col : impl_->colliders) col->setWorldTransform(T_delta * col->getWorldTransform());
  for (int b = 0; b < nb_; ++b) {
    pending_force_W_[b].setZero();
    pending_torque_W_[b].setZero();
    has_pending_[b] = 0;
  }
}

void BulletRobot::getState(Configuration& q, Velocity& nu) const {
  if (q.s.size() != nj_) q.s.resize(nj_);
  if (nu.size() != nv_) nu.resize(nv_);
  const btMultiBody& mb = *impl_->mb;
  const Mat3 R_WL = fromBt(btMatrix3x3(mb.getWorldToBaseRot().inverse()));
  q.R_WB = R_WL * R_BL_[0].transpose();
  const Vec3 r = q.R_WB * c_B_[0];
  q.p_WB = fromBt(mb.getBasePos()) - r;
  const Vec3 w_B = fromBt(mb.getBaseOmega());
  nu.segment<3>(0) = fromBt(mb.getBaseVel()) - w_B.cross(r);
  nu.segment<3>(3) = w_B;
  for (int k = 0; k < nb_ - 1; ++k) {
    const int j = joint_of_link_[k];
    q.s[j] = mb.getJointPos(k);
    nu[6 + j] = mb.getJointVel(k);
  }
}

const SE3& BulletRobot::bodyPose(int body) const {
  if (body < 0 || body >= nb_) throwInputError("BulletRobot::bodyPose", "no body " + std::to_string(body));
  return X_WB_[body];
}

void BulletRobot::updatePoseCache(bool kinematics_done) {
  // One forward-kinematics pass gives every Bullet link frame L (index b = link + 1, 0 = base):
  // world_to_local[b] is the rotation world → L, local_origin[b] the position of L (the CoM).
  // Then X_WB = X_WL X_LB with X_LB = (R_BLᵀ, −R_BLᵀ c_B): R_WB = R_WL R_BLᵀ, p_WB = p_WL − R_WB c_B.
  Impl& im = *impl_;
  if (!kinematics_done) im.mb->forwardKinematics(im.world_to_local, im.local_origin);
  posesFromLinkFrames(im.world_to_local, im.local_origin);
}

void BulletRobot::updatePoseCacheAfterStep() {
  const PlantWorld& w = *impl_->world;
  if (w.stepWorldToLocal().size() != nb_ || w.stepLocalOrigin().size() != nb_) {
    updatePoseCache();
    return;
  }
  posesFromLinkFrames(w.stepWorldToLocal(), w.stepLocalOrigin());
}

template <typename Rotations, typename Origins>
void BulletRobot::posesFromLinkFrames(const Rotations& world_to_local, const Origins& local_origin) {
  for (int b = 0; b < nb_; ++b) {
    const Mat3 R_WL = fromBt(btMatrix3x3(world_to_local[b].inverse()));
    SE3& X = X_WB_[b];
    X.R = R_WL * R_BL_[b].transpose();
    X.p = fromBt(local_origin[b]) - X.R * c_B_[b];
  }
}

// ---- inputs -----------------------------------------------------------------------------------------

void BulletRobot::setJointTorques(const Eigen::VectorXd& tau) {
  if (tau.size() != nj_)
    throwInputError("BulletRobot::setJointTorques",
                    "expected " + std::to_string(nj_) + " torques, got " + std::to_string(tau.size()));
  if (!tau.allFinite()) throwInputError("BulletRobot::setJointTorques", "non-finite torque");
  tau_ = tau;
}

void BulletRobot::addForceAtFrame(int frame, const Vec3& force_W) {
  if (frame < 0 || frame >= static_cast<int>(model_.frames.size()))
    throwInputError("BulletRobot::addForceAtFrame",
                    "no frame " + std::to_string(frame) + " in model '" + model_.name + "'");
  if (!force_W.allFinite()) throwInputError("BulletRobot::addForceAtFrame", "non-finite force");
  const model::Frame& f = model_.frames[frame];
  const int b = f.body;
  // lever arm from the body's CoM (Bullet's point of application) to the frame origin, world axes
  const Vec3 lever_W = X_WB_[b].R * (f.X_BF.p - c_B_[b]);
  pending_force_W_[b] += force_W;
  pending_torque_W_[b] += lever_W.cross(force_W);
  has_pending_[b] = 1;
}

void BulletRobot::applyInputsToBullet(bool with_gravity) {
  btMultiBody& mb = *impl_->mb;
  for (int k = 0; k < nb_ - 1; ++k) {
    const int j = joint_of_link_[k];
    double t = tau_[j];
    if (settings_.joint_damping) t -= model_.joints[j].damping * mb.getJointVel(k);
    mb.addJointTorque(k, t);
  }
  for (int b = 0; b < nb_; ++b) {
    if (!has_pending_[b]) continue;
    if (b == 0) {
      mb.addBaseForce(btVec(pending_force_W_[b]));
      mb.addBaseTorque(btVec(pending_torque_W_[b]));
    } else {
      mb.addLinkForce(b - 1, btVec(pending_force_W_[b]));
      mb.addLinkTorque(b - 1, btVec(pending_torque_W_[b]));
    }
  }
  if (with_gravity) {  // what btMultiBodyDynamicsWorld adds inside a step
    const btVector3 g(0.0, 0.0, -settings_.gravity);
    mb.addBaseForce(g * mb.getBaseMass());
    for (int k = 0; k < nb_ - 1; ++k) mb.addLinkForce(k, g * mb.getLinkMass(k));
  }
}

void BulletRobot::step() {
  for (int b = 0; b < nb_; ++b)
    if (has_colliders_[b]) origin_W_[b] = X_WB_[b].p;
  applyInputsToBullet(false);
  updateLimitRows();
  Impl& im = *impl_;
  const bool detect = collisionDetectionNeeded();
  im.world->setCollisionDetection(detect);
  detections_skipped_ += detect ? 0 : 1;
  detected_once_ = detected_once_ || detect;
  im.world->stepSimulation(settings_.dt, 0, settings_.dt);
  im.mb->clearForcesAndTorques();
  updatePoseCacheAfterStep();
  for (int b = 0; b < nb_; ++b) {
    pending_force_W_[b].setZero();
    pending_torque_W_[b].setZero();
    has_pending_[b] = 0;
  }
  collectContacts();
  time_ += settings_.dt;
}

bool BulletRobot::collisionDetectionNeeded() const {
  // The first detection creates the robot–ground pairs (the plane's bounding box spans the world, so
  // they never change afterwards); skipping a later one changes nothing while no contact point
  // persists and no collider can be within contact distance of the ground.
  if (!settings_.skip_far_collision || !detected_once_) return true;
  const Impl& im = *impl_;
  if (!im.ground) return false;  // robot colliders meet the ground only (self-collision is off)
  btDispatcher* dispatcher = im.world->getDispatcher();
  for (int i = 0; i < dispatcher->getNumManifolds(); ++i)
    if (dispatcher->getManifoldByIndexInternal(i)->getNumContacts() > 0) return true;
  for (std::size_t i = 0; i < im.solid_colliders.size(); ++i) {
    const btTransform& X = im.solid_colliders[i]->getWorldTransform();
    if ((X * im.solid_centre[i]).z() - im.solid_radius[i] < kFarCollisionClearance) return true;
  }
  return false;
}

bool BulletRobot::limitRowsInWorld(int joint) const {
  const Impl& im = *impl_;
  for (std::size_t i = 0; i < im.limits.size(); ++i)
    if (joint_of_link_[static_cast<std::size_t>(im.limit_link[i])] == joint) return im.limit_in_world[i] != 0;
  return false;
}

void BulletRobot::resetLimitRows() {
  Impl& im = *impl_;
  for (std::size_t i = 0; i < im.limits.size(); ++i) {
    if (im.limit_in_world[i]) im.world->removeMultiBodyConstraint(im.limits[i].get());
    im.limit_in_world[i] = 0;
    im.limit_rate_before[i] = 0.0;
  }
  active_limits_ = 0;
}

void BulletRobot::updateLimitRows() {
  Impl& im = *impl_;
  const double dt = settings_.dt;
  active_limits_ = 0;
  for (std::size_t i = 0; i < im.limits.size(); ++i) {
    const int k = im.limit_link[i];
    const double s = im.mb->getJointPos(k), s_dot = im.mb->getJointVel(k);
    const double s_ddot_dt = s_dot - im.limit_rate_before[i];  // last step's change of the rate
    im.limit_rate_before[i] = s_dot;
    const double gap = std::min(s - im.limit_lower[i], im.limit_upper[i] - s);
    const double margin = kLimitRowMargin + kLimitRowAcceleration * dt * dt +
                          kLimitRowStepsAhead * (std::abs(s_dot) + std::abs(s_ddot_dt)) * dt;
    const bool want = !settings_.joint_limit_gating || gap < (im.limit_in_world[i] ? 2.0 * margin : margin);
    if (want && !im.limit_in_world[i]) im.world->addMultiBodyConstraint(im.limits[i].get());
    if (!want && im.limit_in_world[i]) im.world->removeMultiBodyConstraint(im.limits[i].get());
    im.limit_in_world[i] = want;
    active_limits_ += want ? 1 : 0;
  }
}

// ---- contacts ---------------------------------------------------------------------------------------

void BulletRobot::collectContacts() {
  for (BodyContact& c : contacts_) c = BodyContact{};
  const btMultiBody* mb = impl_->mb.get();
  auto robotBody = [mb](const btCollisionObject* o) {
    const btMultiBodyLinkCollider* col = btMultiBodyLinkCollider::upcast(o);
    return (col && col->m_multiBody == mb) ? col->m_link + 1 : -1;
  };
  btDispatcher* dispatcher = impl_->world->getDispatcher();
  const double inv_dt = 1.0 / settings_.dt;
  for (int i = 0; i < dispatcher->getNumManifolds(); ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    const int b0 = robotBody(m->getBody0()), b1 = robotBody(m->getBody1());
    if (b0 < 0 && b1 < 0) continue;
    for (int j = 0; j < m->getNumContacts(); ++j) {
      const btManifoldPoint& pt = m->getContactPoint(j);
      if (pt.getDistance() > m->getContactProcessingThreshold() || pt.m_appliedImpulse <= 0.0) continue;
      // Impulses act on body 0 along +normal (normal on B points towards A) and +friction directions.
      const Vec3 f0 = inv_dt * fromBt(pt.m_normalWorldOnB * pt.m_appliedImpulse +
                                      pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                      pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2);
      if (b0 >= 0) {
        BodyContact& c = contacts_[b0];
        c.force_W += f0;
        c.torque_W += (fromBt(pt.getPositionWorldOnA()) - origin_W_[b0]).cross(f0);
        ++c.points;
      }
      if (b1 >= 0) {
        BodyContact& c = contacts_[b1];
        c.force_W -= f0;
        c.torque_W -= (fromBt(pt.getPositionWorldOnB()) - origin_W_[b1]).cross(f0);
        ++c.points;
      }
    }
  }
}

bool BulletRobot::hasColliders(int body) const {
  if (body < 0 || body >= nb_) throwInputError("BulletRobot::hasColliders", "no body " + std::to_string(body));
  return has_colliders_[body] != 0;
}

const BodyContact& BulletRobot::contact(int body) const {
  if (body < 0 || body >= nb_) throwInputError("BulletRobot::contact", "no body " + std::to_string(body));
  return contacts_[body];
}

// ---- reference dynamics -----------------------------------------------------------------------------

Eigen::MatrixXd BulletRobot::massMatrixMixed() {
  Impl& im = *impl_;
  btMultiBody& mb = *im.mb;
  mb.clearForcesAndTorques();
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, im.scratch_r, im.scratch_v, im.scratch_m, false, false,
                                                          false);
  mb.clearForcesAndTorques();
  Eigen::VectorXd force = Eigen::VectorXd::Zero(nv_), out(nv_);
  Eigen::MatrixXd Minv_u(nv_, nv_);
  for (int c = 0; c < nv_; ++c) {
    force.setZero();
    force[c] = 1.0;
    mb.calcAccelerationDeltasMultiDof(force.data(), out.data(), im.scratch_r_delta, im.scratch_v_delta);
    Minv_u.col(c) = out;
  }
  const Eigen::MatrixXd Minv_sym = 0.5 * (Minv_u + Minv_u.transpose());
  const Eigen::MatrixXd M_u = Minv_sym.ldlt().solve(Eigen::MatrixXd::Identity(nv_, nv_));
  // u = T ν with u = (ω, v_C, ṡ_L), ν = (v_B, ω_B, ṡ)
  Configuration q = Configuration::zero(nj_);
  Velocity nu(nv_);
  getState(q, nu);
  const Vec3 r = q.R_WB * c_B_[0];
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(nv_, nv_);
  T.block<3, 3>(0, 3).setIdentity();
  T.block<3, 3>(3, 0).setIdentity();
  T.block<3, 3>(3, 3) = -skew(r);
  for (int k = 0; k < nb_ - 1; ++k) T(6 + k, 6 + joint_of_link_[k]) = 1.0;
  Eigen::MatrixXd M = T.transpose() * M_u * T;
  return 0.5 * (M + M.transpose());
}

void BulletRobot::generalizedAcceleration(Velocity& nu_dot_mixed) {
  if (nu_dot_mixed.size() != nv_) nu_dot_mixed.resize(nv_);
  Impl& im = *impl_;
  btMultiBody& mb = *im.mb;
  mb.clearForcesAndTorques();
  applyInputsToBullet(true);
  // dt = 0: no velocity update. The accelerations are left in scratch_r[ndof …], the layout
  // btMultiBodyDynamicsWorld's own RK4 integrator reads them from.
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, im.scratch_r, im.scratch_v, im.scratch_m, false, false,
                                                          false);
  mb.clearForcesAndTorques();
  const int ndof = mb.getNumDofs();
  const btScalar* acc = &im.scratch_r[ndof];
  for (int i = 0; i < nv_; ++i) u_dot_[i] = acc[i];
  const Vec3 r = fromBt(mb.getBasePos()) - bodyPose(0).p;  // R_WB c_0
  const Vec3 w = fromBt(mb.getBaseOmega());
  const Vec3 w_dot = u_dot_.segment<3>(0);
  const Vec3 v_C_dot = u_dot_.segment<3>(3);
  nu_dot_mixed.segment<3>(0) = v_C_dot - w_dot.cross(r) - w.cross(w.cross(r));
  nu_dot_mixed.segment<3>(3) = w_dot;
  for (int k = 0; k < nb_ - 1; ++k) nu_dot_mixed[6 + joint_of_link_[k]] = u_dot_[6 + k];
}

}  // namespace jetsim::sim
