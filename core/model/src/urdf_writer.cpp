#include "jetsim/model/urdf_writer.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace jetsim::model {

namespace {

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string v3(const Vec3& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

std::string origin(const SE3& X) {
  return "<origin xyz=\"" + v3(X.p) + "\" rpy=\"" + v3(rpyFromRotation(X.R)) + "\"/>";
}

std::string rgba(const Vec4& c) {
  return num(c[0]) + " " + num(c[1]) + " " + num(c[2]) + " " + num(c[3]);
}

std::string geometryXml(const Geometry& g) {
  switch (g.type) {
    case Geometry::Type::Box:
      return "<box size=\"" + v3(g.box_size) + "\"/>";
    case Geometry::Type::Cylinder:
      return "<cylinder radius=\"" + num(g.radius) + "\" length=\"" + num(g.length) + "\"/>";
    case Geometry::Type::Sphere:
      return "<sphere radius=\"" + num(g.radius) + "\"/>";
    case Geometry::Type::Mesh:
      break;
  }
  return "<mesh filename=\"" + g.mesh_uri + "\" scale=\"" + v3(g.mesh_scale) + "\"/>";
}

/// A cylinder whose axis runs from a to b (body frame).
Geometry bone(const Vec3& a, const Vec3& b, double radius, const Vec4& color) {
  Geometry g;
  g.type = Geometry::Type::Cylinder;
  g.radius = radius;
  g.length = (b - a).norm();
  g.rgba = color;
  g.X_BG.p = 0.5 * (a + b);
  g.X_BG.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), (b - a).normalized()).toRotationMatrix();
  return g;
}

/// Primitive visuals for one body: bones to each child joint, a sphere at the joint, turbines as cylinders.
std::vector<Geometry> primitiveVisuals(const RobotModel& model, int body) {
  const Vec4 shell(0.85, 0.86, 0.88, 1.0), joint_color(0.25, 0.27, 0.30, 1.0), turbine(0.35, 0.36, 0.38, 1.0);
  std::vector<Geometry> out;
  for (const Geometry& g : model.bodies[body].visuals)
    if (g.type != Geometry::Type::Mesh) out.push_back(g);
  if (!out.empty()) return out;
  const Body& b = model.bodies[body];
  if (body > 0) {
    Geometry s;
    s.type = Geometry::Type::Sphere;
    s.radius = 0.028;
    s.rgba = joint_color;
    out.push_back(s);
  }
  for (std::size_t c = 0; c < model.bodies.size(); ++c) {
    if (model.bodies[c].parent != body) continue;
    const Vec3 to = model.bodies[c].X_PB0.p;
    if (to.norm() > 0.01) out.push_back(bone(Vec3::Zero(), to, 0.022, shell));
  }
  if (b.inertia.mass > 3.0) {  // trunk-like bodies: a box around the CoM
    Geometry box;
    box.type = Geometry::Type::Box;
    box.box_size = Vec3::Constant(std::cbrt(b.inertia.mass / 1000.0) * 0.9);
    box.X_BG.p = b.inertia.com;
    box.rgba = shell;
    out.push_back(box);
  }
  for (const Jet& jet : model.jets) {
    const Frame& f = model.frames[jet.frame];
    if (f.body != body) continue;
    const Vec3 nozzle = f.X_BF.p;
    const Vec3 axis = f.X_BF.R * jet.axis_F;  // turbine body extends along the thrust direction
    out.push_back(bone(nozzle, nozzle + 0.24 * axis, jet.max_thrust_N > 180 ? 0.055 : 0.048, turbine));
  }
  return out;
}

}  // namespace

void writeLumpedUrdf(const RobotModel& model, std::ostream& out) {
  out << "<?xml version=\"1.0\"?>\n";
  out << "<!-- Lumped model written by `jetsim model --export-urdf` from " << model.source << " -->\n";
  out << "<robot name=\"" << model.name << "\">\n";
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    const Inertia& in = b.inertia;
    out << "  <link name=\"" << b.name << "\">\n";
    if (in.mass > 0.0) {
      out << "    <inertial>\n      <origin xyz=\"" << v3(in.com) << "\" rpy=\"0 0 0\"/>\n";
      out << "      <mass value=\"" << num(in.mass) << "\"/>\n";
      out << "      <inertia ixx=\"" << num(in.I_com(0, 0)) << "\" ixy=\"" << num(in.I_com(0, 1)) << "\" ixz=\""
          << num(in.I_com(0, 2)) << "\" iyy=\"" << num(in.I_com(1, 1)) << "\" iyz=\"" << num(in.I_com(1, 2))
          << "\" izz=\"" << num(in.I_com(2, 2)) << "\"/>\n    </inertial>\n";
    }
    int k = 0;
    for (const Geometry& g : primitiveVisuals(model, static_cast<int>(i))) {
      out << "    <visual>\n      " << origin(g.X_BG) << "\n      <geometry>" << geometryXml(g) << "</geometry>\n";
      out << "      <material name=\"" << b.name << "_" << k++ << "\"><color rgba=\"" << rgba(g.rgba)
          << "\"/></material>\n    </visual>\n";
    }
    for (const Geometry& g : b.collisions) {
      if (g.type == Geometry::Type::Mesh) continue;
      out << "    <collision>\n      " << origin(g.X_BG) << "\n      <geometry>" << geometryXml(g)
          << "</geometry>\n    </collision>\n";
    }
    out << "  </link>\n";
  }
  for (const Joint& j : model.joints) {
    const Body& b = model.bodies[j.body];
    const bool bounded = std::isfinite(j.lower) && std::isfinite(j.upper) && j.upper < 1e299;
    out << "  <joint name=\"" << j.name << "\" type=\"" << (bounded ? "revolute" : "continuous") << "\">\n";
    out << "    " << origin(b.X_PB0) << "\n";
    out << "    <parent link=\"" << model.bodies[b.parent].name << "\"/>\n    <child link=\"" << b.name << "\"/>\n";
    out << "    <axis xyz=\"" << v3(b.axis) << "\"/>\n";
    out << "    <limit lower=\"" << num(bounded ? j.lower : 0.0) << "\" upper=\"" << num(bounded ? j.upper : 0.0)
        << "\" effort=\"" << num(j.effort_limit) << "\" velocity=\"" << num(j.velocity_limit) << "\"/>\n";
    out << "    <dynamics damping=\"" << num(j.damping) << "\" friction=\"" << num(j.friction) << "\"/>\n";
    out << "  </joint>\n";
  }
  for (const Frame& f : model.frames) {
    if (f.name == model.bodies[f.body].name) continue;
    out << "  <link name=\"" << f.name << "\"/>\n";
    out << "  <joint name=\"" << f.name << "_frame\" type=\"fixed\">\n    " << origin(f.X_BF) << "\n";
    out << "    <parent link=\"" << model.bodies[f.body].name << "\"/>\n    <child link=\"" << f.name
        << "\"/>\n  </joint>\n";
  }
  out << "</robot>\n";
}

}  // namespace jetsim::model
