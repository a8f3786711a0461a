// BulletRobot's per-step path: state, inputs, step, limit rows, contacts (bullet_robot.hpp "Inputs and integration").
#include <algorithm>
#include <cmath>
#include <string>

#include "bullet_robot_impl.hpp"
#include "jetsim/common/error.hpp"

namespace jetsim::sim {

using detail::btPose;
using detail::btVec;
using detail::fromBt;
using detail::PlantWorld;
using detail::quatOf;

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

}  // namespace jetsim::sim
