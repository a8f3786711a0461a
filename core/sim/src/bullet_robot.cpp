// BulletRobot built from the RobotModel: multibody, colliders, ground, limits (bullet_robot.hpp "How the model maps").
#include "jetsim/sim/bullet_robot.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "bullet_robot_impl.hpp"
#include "jetsim/common/error.hpp"

namespace jetsim::sim {

using detail::btPose;
using detail::btVec;
using detail::PlantWorld;
using detail::quatOf;
using detail::ReservingMultiBodySolver;

namespace {

constexpr double kUnlimitedCoordinateVelocity = 1e12;  // replaces Bullet's 100 (rad/s or m/s) clamp
constexpr double kMaxCollisionMargin = 0.001;          // [m]
constexpr double kPlaceholderRadius = 0.01;            // [m] non-colliding base placeholder

/// Principal frame of a body: I_com = R diag(d) Rᵀ with det R = +1, moments floored (see header).
void principalFrame(const Mat3& I_com, Mat3& R, Vec3& d) {
  const Mat3 I_sym = 0.5 * (I_com + I_com.transpose());
  Eigen::SelfAdjointEigenSolver<Mat3> eig(I_sym);
  R = eig.eigenvectors();
  d = eig.eigenvalues();
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);
  for (int i = 0; i < 3; ++i) d[i] = std::max(d[i], BulletRobot::kMinInertia);
}

}  // namespace

BulletRobot::BulletRobot(const model::RobotModel& model, const WorldSettings& settings)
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

}  // namespace jetsim::sim
