// URDF → lumped RobotModel (model-notes §10 describes the same construction for iRonCub-Mk1_1).
#include "jetsim/model/loader.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "jetsim/common/error.hpp"
#include "urdf_cycle.hpp"

namespace jetsim::model {

namespace {

using nlohmann::json;

std::string readFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInputError(path, "cannot open " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json parseJsonFile(const std::string& path, const std::string& what) {
  const std::string text = readFile(path, what);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throwInputError(path, "invalid JSON in " + what + ": " + withoutQuotedInput(e.what()));
  }
}

/// Collects urdfdom's console_bridge messages so that parse errors end up in our exception text.
class CollectingOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

Vec3 toVec(const urdf::Vector3& v) {
  return Vec3(v.x, v.y, v.z);
}

SE3 toSE3(const urdf::Pose& pose) {
  SE3 X;
  X.p = toVec(pose.position);
  X.R = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
            .normalized()
            .toRotationMatrix();
  return X;
}

bool isMoving(int type) {
  return type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS;
}

/// Transform child-link frame in parent-link frame for a joint held at position q.
SE3 jointTransform(const urdf::Joint& j, double q, const std::string& where) {
  SE3 X = toSE3(j.parent_to_joint_origin_transform);
  switch (j.type) {
    case urdf::Joint::FIXED:
      return X;
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: {
      const Vec3 axis = toVec(j.axis);
      if (axis.norm() < 1e-12) throwInputError(where, "joint '" + j.name + "' has a zero axis");
      return X * SE3{rotationAboutAxis(axis.normalized(), q), Vec3::Zero()};
    }
    case urdf::Joint::PRISMATIC: {
      const Vec3 axis = toVec(j.axis);
      if (axis.norm() < 1e-12) throwInputError(where, "joint '" + j.name + "' has a zero axis");
      return X * SE3{Mat3::Identity(), axis.normalized() * q};
    }
    default:
      throwInputError(where, "joint '" + j.name +
                                 "' is floating or planar; only revolute, continuous, "
                                 "prismatic (held fixed) and fixed joints are supported inside the tree");
  }
}

void checkInertial(const urdf::Link& link, const std::string& where) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  const std::string at = where + ": link '" + link.name + "'";
  if (!std::isfinite(in.mass)) throwInputError(at, "mass is not a finite number");
  if (in.mass < 0.0) throwInputError(at, "negative mass " + std::to_string(in.mass) + " kg");
  Mat3 I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I.allFinite()) throwInputError(at, "inertia has non-finite entries");
  if (in.mass == 0.0 && I.norm() == 0.0) return;  // massless frame
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(I);
  const Vec3 ev = eig.eigenvalues();
  if (in.mass == 0.0 || ev.minCoeff() <= 0.0) {
    std::ostringstream ss;
    ss << "inertia is not positive-definite (mass " << in.mass << " kg, eigenvalues " << ev.x() << ", " << ev.y()
       << ", " << ev.z() << " kg m^2)";
    throwInputError(at, ss.str());
  }
}

Geometry toGeometry(const urdf::Geometry& g, const urdf::Pose& origin, const std::string& link) {
  Geometry out;
  out.X_BG = toSE3(origin);
  out.link = link;
  switch (g.type) {
    case urdf::Geometry::BOX:
      out.type = Geometry::Type::Box;
      out.box_size = toVec(static_cast<const urdf::Box&>(g).dim);
      break;
    case urdf::Geometry::CYLINDER:
      out.type = Geometry::Type::Cylinder;
      out.radius = static_cast<const urdf::Cylinder&>(g).radius;
      out.length = static_cast<const urdf::Cylinder&>(g).length;
      break;
    case urdf::Geometry::SPHERE:
      out.type = Geometry::Type::Sphere;
      out.radius = static_cast<const urdf::Sphere&>(g).radius;
      break;
    case urdf::Geometry::MESH:
      out.type = Geometry::Type::Mesh;
      out.mesh_uri = static_cast<const urdf::Mesh&>(g).filename;
      out.mesh_scale = toVec(static_cast<const urdf::Mesh&>(g).scale);
      break;
  }
  return out;
}

/// One edge of the link graph as seen from the link we walk from.
struct Edge {
  urdf::JointConstSharedPtr joint;
  std::string other;
  bool forward;  // true: we walk parent → child
};

}  // namespace

ControlledJoints readControlledJoints(const std::string& path) {
  const json j = parseJsonFile(path, "controlled-joints file");
  ControlledJoints out;
  out.where = path;
  auto readNames = [&](const json& arr, const std::string& key) {
    if (!arr.is_array()) throwInputError(path, "'" + key + "' must be an array of joint names");
    for (std::size_t i = 0; i < arr.size(); ++i) {
      if (!arr[i].is_string())
        throwInputError(path, key + "[" + std::to_string(i) + "] must be a string (a joint name)");
      out.joints.push_back(arr[i].get<std::string>());
    }
  };
  if (j.is_array()) {
    readNames(j, "joints");
    return out;
  }
  if (!j.is_object()) throwInputError(path, "expected an object {\"base_link\", \"joints\", ...} or an array");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    if (key == "base_link") {
      if (!it->is_string()) throwInputError(path, "'base_link' must be a string");
      out.base_link = it->get<std::string>();
    } else if (key == "joints") {
      readNames(*it, "joints");
    } else if (key == "fixed_joint_positions") {
      if (!it->is_object()) throwInputError(path, "'fixed_joint_positions' must be an object name → rad");
      for (auto p = it->begin(); p != it->end(); ++p) {
        if (!p->is_number()) throwInputError(path, "fixed_joint_positions." + p.key() + " must be a number [rad]");
        out.fixed_positions[p.key()] = p->get<double>();
      }
    } else if (key != "description") {
      throwInputError(path, "unknown key '" + key + "' (expected base_link, joints, fixed_joint_positions)");
    }
  }
  return out;
}

std::vector<JetSpec> readJets(const std::string& path) {
  const json j = parseJsonFile(path, "jets file");
  const json* arr = &j;
  if (j.is_object()) {
    if (!j.contains("jets")) throwInputError(path, "missing key 'jets' (an array of jet descriptions)");
    arr = &j["jets"];
  }
  if (!arr->is_array()) throwInputError(path, "'jets' must be an array");
  std::vector<JetSpec> out;
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const json& e = (*arr)[k];
    const std::string at = path + ": jets[" + std::to_string(k) + "]";
    if (!e.is_object()) throwInputError(at, "must be an object");
    JetSpec s;
    s.where = at;
    auto str = [&](const char* key, bool required) -> std::string {
      if (!e.contains(key)) {
        if (required) throwInputError(at, std::string("missing '") + key + "'");
        return {};
      }
      if (!e[key].is_string()) throwInputError(at, std::string("'") + key + "' must be a string");
      return e[key].get<std::string>();
    };
    auto num = [&](const char* key, bool required, double fallback) -> double {
      if (!e.contains(key)) {
        if (required) throwInputError(at, std::string("missing '") + key + "'");
        return fallback;
      }
      if (!e[key].is_number()) throwInputError(at, std::string("'") + key + "' must be a number");
      return e[key].get<double>();
    };
    s.frame = str("frame", true);
    s.name = str("name", false);
    if (s.name.empty()) s.name = s.frame;
    s.max_thrust_N = num("max_thrust_n", true, 0.0);
    if (!(s.max_thrust_N > 0.0)) throwInputError(at, "'max_thrust_n' must be > 0");
    s.max_thrust_rate_Nps = num("max_thrust_rate_nps", false, 100.0);
    if (!(s.max_thrust_rate_Nps > 0.0)) throwInputError(at, "'max_thrust_rate_nps' must be > 0");
    if (e.contains("axis")) {
      const json& a = e["axis"];
      if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
        throwInputError(at, "'axis' must be an array of 3 numbers");
      s.axis = Vec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
      if (s.axis.norm() < 1e-9) throwInputError(at, "'axis' must not be zero");
      s.axis.normalize();
    }
    const std::string engine = str("engine", false);
    if (engine.empty() || engine == "arm") {
      s.engine = EngineClass::Arm;
    } else if (engine == "back") {
      s.engine = EngineClass::Back;
    } else {
      throwInputError(at, "'engine' must be \"arm\" or \"back\", got \"" + engine + "\"");
    }
    for (auto it = e.begin(); it != e.end(); ++it) {
      static const std::set<std::string> known{"name",   "frame",      "axis", "max_thrust_n", "max_thrust_rate_nps",
                                               "engine", "description"};
      if (!known.count(it.key())) throwInputError(at, "unknown key '" + it.key() + "'");
    }
    out.push_back(s);
  }
  return out;
}

RobotModel buildRobotModel(const std::string& urdf_xml, const std::string& source, const ControlledJoints& controlled,
                           const std::vector<JetSpec>& jets) {
  if (const auto cycle = detail::findJointCycle(urdf_xml))
    throwInputError(source, "not a valid URDF: the joints form a cycle (" + *cycle + ")");
  CollectingOutput collector;
  console_bridge::useOutputHandler(&collector);
  urdf::ModelInterfaceSharedPtr urdf_model;
  try {
    urdf_model = urdf::parseURDF(urdf_xml);
  } catch (const std::exception& e) {
    collector.messages.push_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!urdf_model) {
    std::string msg = "not a valid URDF";
    for (const std::string& m : collector.messages) msg += "; " + m;
    if (std::any_of(collector.messages.begin(), collector.messages.end(),
                    [](const std::string& m) { return m.find("root") != std::string::npos; }))
      msg += " (no root link: the joints form a cycle or the links are not connected as one tree)";
    throwInputError(source, msg);
  }

  const std::string ctrl_where = controlled.where.empty() ? source : controlled.where;

  // Undirected link graph.
  std::map<std::string, std::vector<Edge>> graph;
  for (const auto& [name, joint] : urdf_model->joints_) {
    graph[joint->parent_link_name].push_back({joint, joint->child_link_name, true});
    graph[joint->child_link_name].push_back({joint, joint->parent_link_name, false});
  }
  for (auto& [name, edges] : graph)
    std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) { return a.joint->name < b.joint->name; });

  const std::string base = controlled.base_link.empty() ? urdf_model->getRoot()->name : controlled.base_link;
  if (!urdf_model->getLink(base)) throwInputError(ctrl_where, "base link '" + base + "' is not a link of " + source);

  // Controlled joints: validate names and types.
  std::vector<std::string> joint_names = controlled.joints;
  const bool default_joints = joint_names.empty();
  std::map<std::string, int> joint_slot;
  for (std::size_t i = 0; i < joint_names.size(); ++i) {
    const std::string& n = joint_names[i];
    auto j = urdf_model->getJoint(n);
    if (!j) throwInputError(ctrl_where, "unknown joint '" + n + "' in the controlled list (not in " + source + ")");
    if (!isMoving(j->type)) throwInputError(ctrl_where, "controlled joint '" + n + "' is not revolute or continuous");
    if (joint_slot.count(n)) throwInputError(ctrl_where, "joint '" + n + "' is listed twice in the controlled list");
    joint_slot[n] = static_cast<int>(i);
  }
  for (const auto& [n, q] : controlled.fixed_positions) {
    if (!urdf_model->getJoint(n)) throwInputError(ctrl_where, "unknown joint '" + n + "' in fixed_joint_positions");
    if (joint_slot.count(n)) throwInputError(ctrl_where, "joint '" + n + "' is both controlled and held fixed");
    if (!std::isfinite(q)) throwInputError(ctrl_where, "fixed position of '" + n + "' is not finite");
  }

  RobotModel model;
  model.name = urdf_model->getName();
  model.source = source;
  model.joints.resize(joint_names.size());

  // Walk the tree from the base. Each link is assigned to a body with its pose in that body's frame.
  struct Placement {
    int body;
    SE3 X_BL;
  };
  std::map<std::string, Placement> placed;
  std::vector<std::pair<std::string, Placement>> order;  // links in walk order

  std::function<void(const std::string&, int, const SE3&)> walk = [&](const std::string& link_name, int body,
                                                                      const SE3& X_BL) {
    placed[link_name] = {body, X_BL};
    order.push_back({link_name, placed[link_name]});
    for (const Edge& e : graph[link_name]) {
      if (placed.count(e.other)) continue;
      const urdf::Joint& j = *e.joint;
      const std::string jw = source + ": joint '" + j.name + "'";
      bool controlled_here = joint_slot.count(j.name) > 0;
      if (default_joints && isMoving(j.type) && e.forward && !controlled.fixed_positions.count(j.name)) {
        joint_slot[j.name] = static_cast<int>(joint_names.size());
        joint_names.push_back(j.name);
        model.joints.emplace_back();
        controlled_here = true;
      }
      if (controlled_here) {
        if (!e.forward)
          throwInputError(ctrl_where, "controlled joint '" + j.name +
                                          "' lies between the URDF root and the base link '" + base +
                                          "'; choose a base link above it");
        const int slot = joint_slot[j.name];
        Body b;
        b.name = e.other;
        b.parent = body;
        b.joint = slot;
        b.X_PB0 = X_BL * toSE3(j.parent_to_joint_origin_transform);
        b.axis = toVec(j.axis);
        if (b.axis.norm() < 1e-12) throwInputError(jw, "zero joint axis");
        b.axis.normalize();
        Joint& jt = model.joints[slot];
        jt.name = j.name;
        jt.body = static_cast<int>(model.bodies.size());
        if (j.type == urdf::Joint::REVOLUTE && j.limits) {
          if (!(j.limits->lower <= j.limits->upper))
            throwInputError(jw, "lower limit " + std::to_string(j.limits->lower) + " exceeds upper limit " +
                                    std::to_string(j.limits->upper));
          jt.lower = j.limits->lower;
          jt.upper = j.limits->upper;
        }
        if (j.limits) {
          jt.velocity_limit = j.limits->velocity;
          jt.effort_limit = j.limits->effort;
        }
        if (j.dynamics) {
          jt.damping = j.dynamics->damping;
          jt.friction = j.dynamics->friction;
        }
        model.bodies.push_back(b);
        walk(e.other, static_cast<int>(model.bodies.size()) - 1, SE3::Identity());
      } else {
        const auto fp = controlled.fixed_positions.find(j.name);
        const double q = fp == controlled.fixed_positions.end() ? 0.0 : fp->second;
        const SE3 X_PC = jointTransform(j, q, source);
        walk(e.other, body, e.forward ? X_BL * X_PC : X_BL * X_PC.inverse());
      }
    }
  };

  Body base_body;
  base_body.name = base;
  model.bodies.push_back(base_body);
  walk(base, 0, SE3::Identity());

  for (const auto& [n, slot] : joint_slot)
    if (model.joints[slot].body < 0)
      throwInputError(ctrl_where, "controlled joint '" + n + "' is not reachable from the base link '" + base + "'");

  // Lump mass properties, collect frames and geometry.
  std::vector<double> mass(model.bodies.size(), 0.0);
  std::vector<Vec3> first_moment(model.bodies.size(), Vec3::Zero());
  for (const auto& [link_name, pl] : order) {
    const urdf::LinkConstSharedPtr link = urdf_model->getLink(link_name);
    checkInertial(*link, source);
    model.frames.push_back({link_name, pl.body, pl.X_BL, -1});
    Body& b = model.bodies[pl.body];
    for (const auto& v : link->visual_array) {
      if (!v || !v->geometry) continue;
      Geometry g = toGeometry(*v->geometry, v->origin, link_name);
      g.X_BG = pl.X_BL * g.X_BG;
      if (v->material)
        g.rgba = Vec4(v->material->color.r, v->material->color.g, v->material->color.b, v->material->color.a);
      b.visuals.push_back(g);
    }
    for (const auto& c : link->collision_array) {
      if (!c || !c->geometry) continue;
      Geometry g = toGeometry(*c->geometry, c->origin, link_name);
      g.X_BG = pl.X_BL * g.X_BG;
      b.collisions.push_back(g);
    }
    if (link->inertial && link->inertial->mass > 0.0) {
      const urdf::Inertial& in = *link->inertial;
      const SE3 X_BI = pl.X_BL * toSE3(in.origin);
      mass[pl.body] += in.mass;
      first_moment[pl.body] += in.mass * X_BI.p;
      b.links.push_back(link_name);
    }
  }
  for (std::size_t i = 0; i < model.bodies.size(); ++i)
    model.bodies[i].inertia.com = mass[i] > 0.0 ? Vec3(first_moment[i] / mass[i]) : Vec3::Zero();
  for (const auto& [link_name, pl] : order) {
    const urdf::LinkConstSharedPtr link = urdf_model->getLink(link_name);
    if (!link->inertial || link->inertial->mass <= 0.0) continue;
    const urdf::Inertial& in = *link->inertial;
    const SE3 X_BI = pl.X_BL * toSE3(in.origin);
    Mat3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    Inertia& lumped = model.bodies[pl.body].inertia;
    const Vec3 d = X_BI.p - lumped.com;
    lumped.I_com +=
        X_BI.R * I * X_BI.R.transpose() + in.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  for (std::size_t i = 0; i < model.bodies.size(); ++i) model.bodies[i].inertia.mass = mass[i];
  for (Frame& f : model.frames)  // the URDF's own link tree, whatever link is the base
    if (const urdf::JointConstSharedPtr pj = urdf_model->getLink(f.name)->parent_joint)
      f.parent = model.frameIndex(pj->parent_link_name).value_or(-1);

  if (!(model.totalMass() > 0.0)) throwInputError(source, "the robot has no mass (no link with a positive <mass>)");

  // Jets.
  for (const JetSpec& s : jets) {
    const auto f = model.frameIndex(s.frame);
    if (!f)
      throwInputError(s.where.empty() ? source : s.where, "jet frame '" + s.frame + "' is not a link of " + source);
    for (const Jet& other : model.jets)
      if (other.name == s.name) throwInputError(s.where, "duplicate jet name '" + s.name + "'");
    model.jets.push_back({s.name, *f, s.axis, s.max_thrust_N, s.max_thrust_rate_Nps, s.engine});
  }
  return model;
}

RobotModel loadRobotModel(const std::string& urdf_path, const ControlledJoints& controlled,
                          const std::vector<JetSpec>& jets) {
  return buildRobotModel(readFile(urdf_path, "URDF file"), urdf_path, controlled, jets);
}

Eigen::VectorXd readPosture(const std::string& path, const RobotModel& model) {
  const json j = parseJsonFile(path, "posture file");
  Eigen::VectorXd s = Eigen::VectorXd::Zero(model.dofs());
  if (!j.is_object()) throwInputError(path, "expected an object with 'joint_positions_deg' or 'joint_positions_rad'");
  bool found = false;
  for (const auto& [key, scale] : {std::pair<const char*, double>{"joint_positions_deg", M_PI / 180.0},
                                   std::pair<const char*, double>{"joint_positions_rad", 1.0}}) {
    if (!j.contains(key)) continue;
    found = true;
    const json& obj = j[key];
    if (!obj.is_object()) throwInputError(path, std::string("'") + key + "' must be an object joint → value");
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const auto idx = model.jointIndex(it.key());
      if (!idx) throwInputError(path, std::string(key) + ": '" + it.key() + "' is not a controlled joint of the model");
      if (!it->is_number()) throwInputError(path, std::string(key) + "." + it.key() + " must be a number");
      s[*idx] = it->get<double>() * scale;
    }
  }
  if (!found) throwInputError(path, "expected 'joint_positions_deg' or 'joint_positions_rad'");
  return s;
}

}  // namespace jetsim::model
