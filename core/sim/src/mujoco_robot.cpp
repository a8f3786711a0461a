// MujocoRobot: the RobotModel as in-memory MJCF, stepped by MuJoCo (mujoco_robot.hpp "How the model maps").
#include "jetsim/sim/mujoco_robot.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "jetsim/common/error.hpp"
#include "jetsim/sim/bullet_robot.hpp"

namespace jetsim::sim {

namespace {

constexpr const char* kXmlName = "jetsim_robot.xml";

// MuJoCo's default error handler exits the process and its warning handler writes MUJOCO_LOG.TXT into the
// working directory: errors become exceptions, warnings are read from mjData's counters instead.
void throwMujocoError(const char* message) {
  throw std::runtime_error(std::string("MuJoCo: ") + message);
}
void ignoreMujocoWarning(const char*) {}
void installHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throwMujocoError;
    mju_user_warning = ignoreMujocoWarning;
  });
}

std::string num(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back to x
  return std::string(buf, r.ptr);
}
std::string vec(const Vec3& v) {
  return num(v.x()) + ' ' + num(v.y()) + ' ' + num(v.z());
}
std::string quat(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  return num(q.w()) + ' ' + num(q.x()) + ' ' + num(q.y()) + ' ' + num(q.z());
}
std::string pose(const SE3& X) {
  return "pos=\"" + vec(X.p) + "\" quat=\"" + quat(X.R) + "\"";
}

// Mass properties with the floors of BulletRobot (mujoco_robot.hpp): mass ≥ kMinMass, smallest principal
// moment ≥ kMinInertia (adding the same amount to every moment keeps the triangle inequality).
std::string inertial(const model::Inertia& I) {
  const double mass = std::max(I.mass, BulletRobot::kMinMass);
  Mat3 J = 0.5 * (I.I_com + I.I_com.transpose());
  const double smallest = Eigen::SelfAdjointEigenSolver<Mat3>(J).eigenvalues().minCoeff();
  if (smallest < BulletRobot::kMinInertia) J += (BulletRobot::kMinInertia - smallest) * Mat3::Identity();
  return "<inertial pos=\"" + vec(I.com) + "\" mass=\"" + num(mass) + "\" fullinertia=\"" + num(J(0, 0)) + ' ' +
         num(J(1, 1)) + ' ' + num(J(2, 2)) + ' ' + num(J(0, 1)) + ' ' + num(J(0, 2)) + ' ' + num(J(1, 2)) + "\"/>";
}

bool collides(const model::Geometry& g) {
  return g.type != model::Geometry::Type::Mesh;
}

std::string collisionGeom(const model::Geometry& g, double mu) {
  std::string type, size;
  switch (g.type) {
    case model::Geometry::Type::Box:
      type = "box";
      size = vec(0.5 * g.box_size);
      break;
    case model::Geometry::Type::Sphere:
      type = "sphere";
      size = num(g.radius);
      break;
    case model::Geometry::Type::Cylinder:
      type = "cylinder";
      size = num(g.radius) + ' ' + num(0.5 * g.length);
      break;
    case model::Geometry::Type::Mesh:
      return {};
  }
  return "<geom type=\"" + type + "\" size=\"" + size + "\" " + pose(g.X_BG) +
         " contype=\"1\" conaffinity=\"0\" condim=\"" + (mu > 0.0 ? "3" : "1") + "\" friction=\"" + num(mu) +
         " 0 0\"/>";  // frictionless: normal force only
}

Mat3 rotation(const mjtNum* xmat) {  // MuJoCo's row-major 3×3
  Mat3 R;
  R << xmat[0], xmat[1], xmat[2], xmat[3], xmat[4], xmat[5], xmat[6], xmat[7], xmat[8];
  return R;
}

}  // namespace

std::string mujocoXml(const model::RobotModel& model, const WorldSettings& settings) {
  settings.validate();
  const int nb = static_cast<int>(model.bodies.size());
  std::vector<std::vector<int>> children(static_cast<std::size_t>(nb));
  for (int b = 1; b < nb; ++b) children[static_cast<std::size_t>(model.bodies[b].parent)].push_back(b);
  std::string x;
  x += "<mujoco model=\"jetsim\">\n";
  // balanceinertia: MuJoCo refuses principal moments that break A + B >= C even by round-off, which Bullet takes
  x += "  <compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\" "
       "balanceinertia=\"true\"/>\n";
  x += "  <option timestep=\"" + num(settings.dt) + "\" gravity=\"0 0 " + num(-settings.gravity) +
       "\" integrator=\"Euler\">\n";
  x += std::string("    <flag warmstart=\"disable\" limit=\"") + (settings.joint_limits ? "enable" : "disable") +
       "\"/>\n  </option>\n";
  int colliders = 0;
  for (const model::Body& b : model.bodies)
    for (const model::Geometry& g : b.collisions) colliders += collides(g);
  const int contacts = std::max(100, 8 * colliders);  // a box on a plane makes up to 4 (mujoco_robot.hpp)
  x += "  <size nconmax=\"" + std::to_string(contacts) + "\" njmax=\"" +
       std::to_string(std::max(500, 6 * contacts + 2 * model.dofs())) + "\"/>\n";
  x += "  <worldbody>\n";
  if (settings.ground)
    x += std::string(
             "    <geom name=\"ground\" type=\"plane\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\" condim=\"") +
         (settings.ground_friction > 0.0 ? "3" : "1") + "\" friction=\"" + num(settings.ground_friction) + " 0 0\"/>\n";
  // depth-first, so a body's children are written inside it
  std::vector<std::pair<int, bool>> stack{{0, true}};  // (body, opening)
  std::string indent = "    ";
  while (!stack.empty()) {
    const auto [b, opening] = stack.back();
    stack.pop_back();
    const model::Body& body = model.bodies[static_cast<std::size_t>(b)];
    if (!opening) {
      indent.resize(indent.size() - 2);
      x += indent + "</body>\n";
      continue;
    }
    x += indent + "<body name=\"b" + std::to_string(b) + "\"" + (b == 0 ? std::string() : " " + pose(body.X_PB0)) +
         ">\n";
    indent += "  ";
    if (b == 0) {
      x += indent + "<freejoint name=\"base\"/>\n";
    } else {
      const model::Joint& j = model.joints[static_cast<std::size_t>(body.joint)];
      const bool limited = settings.joint_limits && std::isfinite(j.lower) && std::isfinite(j.upper) &&
                           j.lower > -1e299 && j.upper < 1e299;
      x += indent + "<joint name=\"j" + std::to_string(body.joint) + "\" type=\"hinge\" pos=\"0 0 0\" axis=\"" +
           vec(body.axis) + "\" limited=\"" + (limited ? "true" : "false") + "\"" +
           (limited ? " range=\"" + num(j.lower) + ' ' + num(j.upper) + "\"" : std::string()) + " damping=\"" +
           num(settings.joint_damping ? j.damping : 0.0) + "\" armature=\"0\" frictionloss=\"0\"/>\n";
    }
    x += indent + inertial(body.inertia) + "\n";
    for (const model::Geometry& g : body.collisions)
      if (collides(g)) x += indent + collisionGeom(g, settings.ground_friction) + "\n";
    stack.push_back({b, false});
    const std::vector<int>& kids = children[static_cast<std::size_t>(b)];
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back({*it, true});
  }
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

MujocoRobot::MujocoRobot(const model::RobotModel& model, const WorldSettings& settings)
    : model_(model), settings_(settings) {
  installHandlers();
  settings_.validate();
  nb_ = static_cast<int>(model.bodies.size());
  nj_ = model.dofs();
  const std::string where = "MujocoRobot(" + model.name + ")";
  if (nb_ < 1) throwInputError(where, "the model has no bodies");
  if (nj_ != nb_ - 1) throwInputError(where, "every non-base body needs exactly one controlled joint");
  const std::string xml = mujocoXml(model, settings_);
  {
    struct Vfs {  // the file system's buffers are freed by mj_deleteVFS, whatever throws
      mjVFS fs;
      Vfs() { mj_defaultVFS(&fs); }
      ~Vfs() { mj_deleteVFS(&fs); }
    };
    const auto vfs = std::make_unique<Vfs>();  // about 2 MB: not on the stack
    if (mj_makeEmptyFileVFS(&vfs->fs, kXmlName, static_cast<int>(xml.size())) != 0)
      throwInputError(where, "MuJoCo's virtual file system refused the model");
    std::memcpy(vfs->fs.filedata[mj_findFileVFS(&vfs->fs, kXmlName)], xml.data(), xml.size());
    char error[1024] = "";
    model_mj_.reset(mj_loadXML(kXmlName, &vfs->fs, error, sizeof error));
    if (!model_mj_) throwInputError(where, std::string("MuJoCo refused the generated model: ") + error);
  }
  m_ = model_mj_.get();
  data_.reset(mj_makeData(m_));  // MuJoCo's handler throws if it cannot allocate
  d_ = data_.get();
  qpos_of_joint_.assign(static_cast<std::size_t>(nj_), -1);
  dof_of_joint_.assign(static_cast<std::size_t>(nj_), -1);
  for (int j = 0; j < nj_; ++j) {
    const int id = mj_name2id(m_, mjOBJ_JOINT, ("j" + std::to_string(j)).c_str());
    qpos_of_joint_[j] = m_->jnt_qposadr[id];
    dof_of_joint_[j] = m_->jnt_dofadr[id];
  }
  has_colliders_.assign(static_cast<std::size_t>(nb_), 0);
  for (int g = 0; g < m_->ngeom; ++g)
    if (m_->geom_bodyid[g] > 0) has_colliders_[m_->geom_bodyid[g] - 1] = 1;
  // body b is MuJoCo body b+1: bodies are written depth-first, so check rather than assume the order
  for (int b = 0; b < nb_; ++b)
    if (mj_name2id(m_, mjOBJ_BODY, ("b" + std::to_string(b)).c_str()) != b + 1)  // the loader's walk is depth-first
      throwInputError(where, "the model's bodies are not in depth-first order");
  tau_ = Eigen::VectorXd::Zero(nj_);
  force_W_.assign(static_cast<std::size_t>(nb_), Vec3::Zero());
  moment_W_.assign(static_cast<std::size_t>(nb_), Vec3::Zero());
  X_WB_.assign(static_cast<std::size_t>(nb_), SE3::Identity());
  origin_W_.assign(static_cast<std::size_t>(nb_), Vec3::Zero());
  contacts_.assign(static_cast<std::size_t>(nb_), BodyContact{});
  qpos_saved_.assign(static_cast<std::size_t>(m_->nq), 0.0);
  qvel_saved_.assign(static_cast<std::size_t>(m_->nv), 0.0);
  mj_kinematics(m_, d_);
  updatePoses();
}

MujocoRobot::~MujocoRobot() = default;
void MujocoRobot::ModelDeleter::operator()(mjModel_* m) const {
  mj_deleteModel(m);
}
void MujocoRobot::DataDeleter::operator()(mjData_* d) const {
  mj_deleteData(d);
}

void MujocoRobot::setState(const Configuration& q, const Velocity& nu) {
  if (q.s.size() != nj_ || nu.size() != 6 + nj_)
    throwInputError("MujocoRobot::setState", "expected " + std::to_string(nj_) + " joint positions and " +
                                                 std::to_string(6 + nj_) + " velocities, got " +
                                                 std::to_string(q.s.size()) + " and " + std::to_string(nu.size()));
  if (!q.p_WB.allFinite() || !q.R_WB.allFinite() || !q.s.allFinite() || !nu.allFinite())
    throwInputError("MujocoRobot::setState", "non-finite state");
  const Eigen::Quaterniond quat_WB(q.R_WB);
  for (int i = 0; i < 3; ++i) d_->qpos[i] = q.p_WB[i];
  d_->qpos[3] = quat_WB.w();
  d_->qpos[4] = quat_WB.x();
  d_->qpos[5] = quat_WB.y();
  d_->qpos[6] = quat_WB.z();
  const Vec3 w_base = q.R_WB.transpose() * nu.segment<3>(3);
  for (int i = 0; i < 3; ++i) {
    d_->qvel[i] = nu[i];
    d_->qvel[3 + i] = w_base[i];
  }
  for (int j = 0; j < nj_; ++j) {
    d_->qpos[qpos_of_joint_[j]] = q.s[j];
    d_->qvel[dof_of_joint_[j]] = nu[6 + j];
  }
  mj_kinematics(m_, d_);
  updatePoses();
  for (int b = 0; b < nb_; ++b) {
    force_W_[b].setZero();
    moment_W_[b].setZero();
  }
}

void MujocoRobot::moveBase(const SE3& X_delta, const Vec3& v_B, const Vec3& omega_B) {
  if (!X_delta.R.allFinite() || !X_delta.p.allFinite() || !v_B.allFinite() || !omega_B.allFinite())
    throwInputError("MujocoRobot::moveBase", "non-finite motion");
  const SE3 X_WB = X_delta * X_WB_[0];
  const Eigen::Quaterniond quat_WB = Eigen::Quaterniond(X_WB.R).normalized();
  for (int i = 0; i < 3; ++i) d_->qpos[i] = X_WB.p[i];
  d_->qpos[3] = quat_WB.w();
  d_->qpos[4] = quat_WB.x();
  d_->qpos[5] = quat_WB.y();
  d_->qpos[6] = quat_WB.z();
  const Vec3 w_base = X_WB.R.transpose() * omega_B;
  for (int i = 0; i < 3; ++i) {
    d_->qvel[i] = v_B[i];
    d_->qvel[3 + i] = w_base[i];
  }
  for (SE3& X : X_WB_) X = X_delta * X;  // what mj_kinematics would give, without the pass
  for (int b = 0; b < nb_; ++b) {
    force_W_[b].setZero();
    moment_W_[b].setZero();
  }
}

void MujocoRobot::getState(Configuration& q, Velocity& nu) const {
  if (q.s.size() != nj_) q.s.resize(nj_);
  if (nu.size() != 6 + nj_) nu.resize(6 + nj_);
  const Eigen::Quaterniond quat_WB(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]);
  q.R_WB = quat_WB.normalized().toRotationMatrix();
  q.p_WB = Vec3(d_->qpos[0], d_->qpos[1], d_->qpos[2]);
  nu.segment<3>(0) = Vec3(d_->qvel[0], d_->qvel[1], d_->qvel[2]);
  nu.segment<3>(3) = q.R_WB * Vec3(d_->qvel[3], d_->qvel[4], d_->qvel[5]);
  for (int j = 0; j < nj_; ++j) {
    q.s[j] = d_->qpos[qpos_of_joint_[j]];
    nu[6 + j] = d_->qvel[dof_of_joint_[j]];
  }
}

void MujocoRobot::setJointTorques(const Eigen::VectorXd& tau) {
  if (tau.size() != nj_)
    throwInputError("MujocoRobot::setJointTorques",
                    "expected " + std::to_string(nj_) + " torques, got " + std::to_string(tau.size()));
  if (!tau.allFinite()) throwInputError("MujocoRobot::setJointTorques", "non-finite torque");
  tau_ = tau;
}

void MujocoRobot::addForceAtFrame(int frame, const Vec3& force_W) {
  if (frame < 0 || frame >= static_cast<int>(model_.frames.size()))
    throwInputError("MujocoRobot::addForceAtFrame", "no frame " + std::to_string(frame));
  if (!force_W.allFinite()) throwInputError("MujocoRobot::addForceAtFrame", "non-finite force");
  const model::Frame& f = model_.frames[static_cast<std::size_t>(frame)];
  const SE3& X_WB = X_WB_[static_cast<std::size_t>(f.body)];
  const Vec3 point = X_WB.act(f.X_BF.p);
  const Vec3 com = X_WB.act(model_.bodies[static_cast<std::size_t>(f.body)].inertia.com);
  force_W_[f.body] += force_W;
  moment_W_[f.body] += (point - com).cross(force_W);
}

void MujocoRobot::writeInputs() {
  for (int j = 0; j < nj_; ++j) d_->qfrc_applied[dof_of_joint_[j]] = tau_[j];
  for (int b = 0; b < nb_; ++b) {
    mjtNum* w = d_->xfrc_applied + 6 * (b + 1);
    for (int i = 0; i < 3; ++i) {
      w[i] = force_W_[b][i];
      w[3 + i] = moment_W_[b][i];
    }
  }
}

void MujocoRobot::step() {
  writeInputs();
  for (int b = 0; b < nb_; ++b) origin_W_[b] = X_WB_[b].p;
  const double t0 = d_->time;
  std::copy(d_->qpos, d_->qpos + m_->nq, qpos_saved_.begin());
  std::copy(d_->qvel, d_->qvel + m_->nv, qvel_saved_.begin());
  constexpr int kFatal[] = {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL};
  for (int w : kFatal) d_->warning[w].number = 0;
  try {
    mj_step(m_, d_);
  } catch (const std::exception& e) {  // MuJoCo's error handler (installHandlers) left its stack raised
    undoStep(t0);
    throw PhysicsError(e.what());
  }
  solver_iterations_ += d_->solver_iter;
  const char* what = nullptr;
  if (d_->warning[mjWARN_BADQPOS].number || d_->warning[mjWARN_BADQVEL].number || d_->warning[mjWARN_BADQACC].number)
    what = "non-finite positions, velocities or accelerations (the simulation diverged)";
  else if (d_->warning[mjWARN_CONTACTFULL].number || d_->warning[mjWARN_CNSTRFULL].number)
    what = "more contacts or constraint rows than the model's <size> holds";
  if (what) {
    undoStep(t0);
    throw PhysicsError(std::string("MuJoCo: ") + what);
  }
  collectContacts();
  for (int b = 0; b < nb_; ++b) {
    force_W_[b].setZero();
    moment_W_[b].setZero();
  }
  mj_kinematics(m_, d_);  // mj_step leaves the poses of the step's start
  updatePoses();
}

void MujocoRobot::undoStep(double time) {
  d_->pstack = 0;  // an error thrown out of MuJoCo leaves its stack raised
  for (int w = 0; w < mjNWARNING; ++w) d_->warning[w].number = 0;
  std::copy(qpos_saved_.begin(), qpos_saved_.end(), d_->qpos);
  std::copy(qvel_saved_.begin(), qvel_saved_.end(), d_->qvel);
  d_->time = time;
  d_->ncon = 0;
  for (BodyContact& c : contacts_) c = BodyContact{};
  for (int b = 0; b < nb_; ++b) {  // the failed step used them up, as a step does
    force_W_[b].setZero();
    moment_W_[b].setZero();
  }
  mj_kinematics(m_, d_);
  updatePoses();
}

void MujocoRobot::updatePoses() {
  for (int b = 0; b < nb_; ++b) {
    const int id = b + 1;
    X_WB_[b].p = Vec3(d_->xpos[3 * id], d_->xpos[3 * id + 1], d_->xpos[3 * id + 2]);
    X_WB_[b].R = rotation(d_->xmat + 9 * id);
  }
}

void MujocoRobot::collectContacts() {
  for (BodyContact& c : contacts_) c = BodyContact{};
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& con = d_->contact[i];
    mjtNum f[6];
    mj_contactForce(m_, d_, i, f);  // in the contact frame: normal, then the two tangents
    if (!(f[0] > 0.0)) continue;
    const mjtNum* frame = con.frame;  // rows: normal (from geom1 to geom2), tangents
    Vec3 F = Vec3::Zero();
    for (int r = 0; r < 3; ++r) F += f[r] * Vec3(frame[3 * r], frame[3 * r + 1], frame[3 * r + 2]);
    const Vec3 point(con.pos[0], con.pos[1], con.pos[2]);
    // the force acts on geom2's body and its opposite on geom1's
    const int bodies[2] = {m_->geom_bodyid[con.geom1] - 1, m_->geom_bodyid[con.geom2] - 1};
    for (int side = 0; side < 2; ++side) {
      const int b = bodies[side];
      if (b < 0) continue;  // the world
      const Vec3 Fb = side == 1 ? F : Vec3(-F);
      BodyContact& c = contacts_[static_cast<std::size_t>(b)];
      c.force_W += Fb;
      c.torque_W += (point - origin_W_[b]).cross(Fb);
      ++c.points;
    }
  }
}

const SE3& MujocoRobot::bodyPose(int body) const {
  if (body < 0 || body >= nb_) throwInputError("MujocoRobot::bodyPose", "no body " + std::to_string(body));
  return X_WB_[static_cast<std::size_t>(body)];
}

bool MujocoRobot::hasColliders(int body) const {
  return body >= 0 && body < nb_ && has_colliders_[static_cast<std::size_t>(body)];
}

const BodyContact& MujocoRobot::contact(int body) const {
  if (body < 0 || body >= nb_) throwInputError("MujocoRobot::contact", "no body " + std::to_string(body));
  return contacts_[static_cast<std::size_t>(body)];
}

int MujocoRobot::contactCount() const {
  return d_->ncon;
}

void MujocoRobot::generalizedAcceleration(Velocity& nu_dot_mixed) {
  if (nu_dot_mixed.size() != 6 + nj_) nu_dot_mixed.resize(6 + nj_);
  writeInputs();
  mj_forward(m_, d_);
  const Mat3 R_WB = X_WB_[0].R;
  nu_dot_mixed.segment<3>(0) = Vec3(d_->qacc_smooth[0], d_->qacc_smooth[1], d_->qacc_smooth[2]);
  nu_dot_mixed.segment<3>(3) = R_WB * Vec3(d_->qacc_smooth[3], d_->qacc_smooth[4], d_->qacc_smooth[5]);
  for (int j = 0; j < nj_; ++j) nu_dot_mixed[6 + j] = d_->qacc_smooth[dof_of_joint_[j]];
}

Eigen::MatrixXd MujocoRobot::massMatrixMixed() {
  mj_forward(m_, d_);
  const int nv = m_->nv;
  Eigen::Matrix<mjtNum, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(nv, nv);
  mj_fullM(m_, M.data(), d_->qM);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(nv, 6 + nj_);  // ν_mj = T ν
  T.block<3, 3>(0, 0).setIdentity();
  T.block<3, 3>(3, 3) = X_WB_[0].R.transpose();
  for (int j = 0; j < nj_; ++j) T(dof_of_joint_[j], 6 + j) = 1.0;
  return T.transpose() * M * T;
}

}  // namespace jetsim::sim
