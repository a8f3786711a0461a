#include "jetsim/render/scene.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <set>

#include "jetsim/common/error.hpp"

namespace jetsim::render {

namespace {

constexpr double kPi = 3.14159265358979323846;

const Rgba kShell(0.86, 0.87, 0.89, 1.0);
const Rgba kJointDark(0.27, 0.29, 0.32, 1.0);
const Rgba kTurbine(0.36, 0.37, 0.40, 1.0);
const Rgba kComColor(1.0, 0.0, 1.0, 1.0);
const Rgba kComRefColor(1.0, 0.85, 0.05, 1.0);

/// Rotation taking +z to the unit vector d.
Mat3 zTo(const Vec3& d) {
  return Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d).toRotationMatrix();
}

/// A capsule or sphere between two points of a body frame.
Shape segmentShape(const Vec3& a, const Vec3& b, double radius, const Rgba& color) {
  Shape s;
  const double len = (b - a).norm();
  s.kind = len > 1e-6 ? Shape::Kind::Capsule : Shape::Kind::Sphere;
  s.size = Vec3(radius, radius, len > 1e-6 ? len : radius);
  if (s.kind == Shape::Kind::Sphere) s.size = Vec3::Constant(radius);
  s.X_WS.p = 0.5 * (a + b);
  if (len > 1e-6) s.X_WS.R = zTo((b - a) / len);
  s.rgba = color;
  return s;
}

// One message per missing mesh URI for the whole process (several builders may load the same robot).
bool firstTimeFor(const std::string& uri) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(mutex);
  return seen.insert(uri).second;
}

/// Mass and CoM (link frame) of every URDF link with mass, read with urdfdom: the fallback for missing
/// meshes sizes each link's blob from them (the lumped model keeps only per-body totals).
std::map<std::string, std::pair<double, Vec3>> linkMasses(const std::string& urdf_path) {
  std::map<std::string, std::pair<double, Vec3>> out;
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(urdf_path);
  if (!urdf) return out;
  for (const auto& [name, link] : urdf->links_) {
    if (!link || !link->inertial || link->inertial->mass <= 0.0) continue;
    const urdf::Vector3& p = link->inertial->origin.position;
    out[name] = {link->inertial->mass, Vec3(p.x, p.y, p.z)};
  }
  return out;
}

}  // namespace

void Scene::clear() {
  shapes.clear();
  lines.clear();
  plumes.clear();
  overlay.clear();
  body_poses.clear();
}

std::vector<CollisionSphere> paperCollisionSpheres() {
  std::vector<CollisionSphere> out;
  auto both = [&](const std::string& suffix, std::initializer_list<std::pair<Vec3, double>> spheres,
                  std::initializer_list<const char*> prefixes) {
    for (const char* p : prefixes)
      for (const auto& [c, r] : spheres) out.push_back({std::string(p) + suffix, c, r});
  };
  both("arm_jet_turbine",
       {{Vec3(0, 0, -0.05), 0.050}, {Vec3(0, 0, -0.10), 0.055}, {Vec3(0, 0, -0.15), 0.055}, {Vec3(0, 0, -0.20), 0.055}},
       {"l_", "r_"});
  both(
      "_jet_turbine",
      {{Vec3(0, 0, -0.06), 0.050}, {Vec3(0, 0, -0.12), 0.060}, {Vec3(0, 0, -0.16), 0.060}, {Vec3(0, 0, -0.225), 0.060}},
      {"chest_l", "chest_r"});
  both("upper_arm", {{Vec3(-0.015, 0, 0.005), 0.0475}, {Vec3(-0.015, 0, 0.05), 0.0475}}, {"l_", "r_"});
  both("upper_leg", {{Vec3(0.005, 0, 0.01), 0.06}, {Vec3(0.01, 0, -0.06), 0.06}}, {"l_", "r_"});
  both("lower_leg", {{Vec3(0.01, 0, -0.04), 0.06}, {Vec3(0, 0, -0.10), 0.06}, {Vec3(0, 0, -0.14), 0.06}}, {"l_", "r_"});
  both("root_link", {{Vec3(0.02, 0.05, -0.02), 0.06}, {Vec3(0.02, -0.05, -0.02), 0.06}, {Vec3(0.02, 0, -0.09), 0.065}},
       {""});
  both("chest",
       {{Vec3(0, 0.04, 0.01), 0.08},
        {Vec3(-0.045, 0.02, -0.10), 0.06},
        {Vec3(0.045, 0.02, -0.10), 0.06},
        {Vec3(0, 0.10, -0.10), 0.095}},
       {""});
  return out;
}

Rgba statusColor(int status) {
  switch (status) {
    case 0:
      return Rgba(1.00, 0.62, 0.10, 1.0);  // healthy: flame orange
    case 1:
      return Rgba(0.95, 0.05, 0.30, 1.0);  // fault: crimson
    default:
      return Rgba(0.42, 0.42, 0.46, 1.0);  // off: grey
  }
}

Rgba injectedOutlineColor() {
  return Rgba(0.10, 0.95, 1.00, 1.0);  // cyan: the truth, distinct from every status colour
}

const char* statusName(int status) {
  switch (status) {
    case 0:
      return "OK";
    case 1:
      return "FAULT";
    default:
      return "OFF";
  }
}

SceneBuilder::SceneBuilder(const model::RobotModel& model, SceneOptions options, std::vector<FaultMark> faults)
    : model_(model), options_(std::move(options)), faults_(std::move(faults)), dynamics_(model) {
  collectVisuals();
  for (const CollisionSphere& s : options_.spheres)
    if (const auto f = model_.frameIndex(s.link)) spheres_.push_back({*f, s});
}

void SceneBuilder::collectVisuals() {
  fallback_done_.assign(model_.bodies.size(), false);
  std::map<std::string, std::shared_ptr<const TriangleMesh>> cache;
  for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
    for (const model::Geometry& g : model_.bodies[b].visuals) {
      Shape s;
      s.body = static_cast<int>(b);
      s.X_WS = g.X_BG;
      s.rgba = g.rgba;
      switch (g.type) {
        case model::Geometry::Type::Box:
          s.kind = Shape::Kind::Box;
          s.size = g.box_size;
          break;
        case model::Geometry::Type::Cylinder:
          s.kind = Shape::Kind::Cylinder;
          s.size = Vec3(g.radius, g.radius, g.length);
          break;
        case model::Geometry::Type::Sphere:
          s.kind = Shape::Kind::Sphere;
          s.size = Vec3::Constant(g.radius);
          break;
        case model::Geometry::Type::Mesh: {
          const std::optional<std::string> path = resolveMeshUri(g.mesh_uri, model_.source);
          std::string problem;
          if (path) {
            auto it = cache.find(*path);
            if (it == cache.end()) {
              try {
                it = cache.emplace(*path, std::make_shared<const TriangleMesh>(loadMesh(*path))).first;
              } catch (const InputError& e) {
                problem = e.what();
              }
            }
            if (problem.empty()) {
              s.kind = Shape::Kind::Mesh;
              s.mesh = it->second;
              s.size = g.mesh_scale;
              break;
            }
          } else {
            problem = "file not found";
          }
          const std::string msg = "render: mesh '" + g.mesh_uri + "' of link '" + g.link + "' (" + problem +
                                  "): drawing body '" + model_.bodies[b].name + "' with its bounding primitives";
          warnings_.push_back(msg);
          if (firstTimeFor(g.mesh_uri)) std::cerr << msg << "\n";
          addFallback(static_cast<int>(b), g.link);
          continue;
        }
      }
      visuals_.push_back({static_cast<int>(b), s});
    }
  }
}

// Bounding primitives of a body whose mesh is missing: a capsule from each massive link's origin through its
// CoM (radius from its mass at 1200 kg/m³), bones to the child bodies' joints, and a plate under each sole.
void SceneBuilder::addFallback(int body, const std::string& link) {
  static thread_local std::map<std::string, std::map<std::string, std::pair<double, Vec3>>> masses_by_urdf;
  auto found = masses_by_urdf.find(model_.source);
  if (found == masses_by_urdf.end()) found = masses_by_urdf.emplace(model_.source, linkMasses(model_.source)).first;
  const auto& masses = found->second;
  constexpr double kDensity = 1200.0;
  const Rgba color = link.find("turbine") != std::string::npos ? kTurbine : kShell;
  if (const auto f = model_.frameIndex(link); f && masses.count(link)) {
    const auto& [m, c_L] = masses.at(link);
    const SE3& X_BL = model_.frames[*f].X_BF;
    if (c_L.norm() > 0.03) {
      const Vec3 end = std::min(1.0, 0.25 / c_L.norm()) * 2.0 * c_L;  // at most 0.5 m long
      const double r = std::clamp(std::sqrt(m / (kDensity * kPi * end.norm())), 0.02, 0.11);
      Shape s = segmentShape(X_BL.p, X_BL.act(end), r, color);
      visuals_.push_back({body, s});
    } else {
      const double r = std::clamp(std::cbrt(3.0 * m / (4.0 * kPi * kDensity)), 0.02, 0.11);
      Shape s = segmentShape(X_BL.act(c_L), X_BL.act(c_L), r, color);
      visuals_.push_back({body, s});
    }
  }
  if (fallback_done_[static_cast<std::size_t>(body)]) return;
  fallback_done_[static_cast<std::size_t>(body)] = true;
  for (std::size_t c = 0; c < model_.bodies.size(); ++c) {
    if (model_.bodies[c].parent != body) continue;
    const Vec3 to = model_.bodies[c].X_PB0.p;
    Shape joint = segmentShape(to, to, 0.026, kJointDark);
    visuals_.push_back({body, joint});
    if (to.norm() > 0.01) visuals_.push_back({body, segmentShape(Vec3::Zero(), to, 0.018, kJointDark)});
  }
  for (const model::Frame& f : model_.frames) {
    if (f.body != body || f.name.size() < 4 || f.name.compare(f.name.size() - 4, 4, "sole") != 0) continue;
    Shape plate;
    plate.kind = Shape::Kind::Box;
    plate.size = Vec3(0.20, 0.08, 0.02);
    plate.X_WS = f.X_BF * SE3{Mat3::Identity(), Vec3(0.03, 0.0, 0.01)};
    plate.rgba = kJointDark;
    plate.body = body;
    visuals_.push_back({body, plate});
  }
}

void SceneBuilder::pushTrail(double t, const Vec3& com) {
  if (!trail_.empty() && t < trail_.back().first - 1e-9) trail_.clear();
  if (!trail_.empty() && t <= trail_.back().first + 1e-9) return;
  trail_.push_back({t, com});
  std::size_t drop = 0;
  while (drop < trail_.size() && trail_[drop].first < t - options_.trail_s) ++drop;
  if (drop > 0) trail_.erase(trail_.begin(), trail_.begin() + static_cast<long>(drop));
}

Configuration SceneBuilder::configurationOf(const telemetry::TelemetryFrame& f) const {
  Configuration q = Configuration::zero(model_.dofs());
  q.p_WB = f.base_position;
  q.R_WB = rotationFromRpy(f.rpy);
  if (f.joint_positions.size() == model_.dofs()) q.s = f.joint_positions;
  return q;
}

Scene SceneBuilder::build(const telemetry::TelemetryFrame& frame) {
  Scene s;
  build(frame, s);
  return s;
}

void SceneBuilder::build(const telemetry::TelemetryFrame& f, Scene& out) {
  out.clear();
  out.t = f.t;
  out.ground = options_.ground;
  const Configuration q = configurationOf(f);
  dynamics_.setConfiguration(q);
  for (std::size_t b = 0; b < model_.bodies.size(); ++b)
    out.body_poses.push_back(dynamics_.bodyPose(static_cast<int>(b)));
  for (const BodyShape& v : visuals_) {
    Shape s = v.shape;
    s.body = v.body;
    s.X_WS = out.body_poses[static_cast<std::size_t>(v.body)] * v.shape.X_WS;
    out.shapes.push_back(std::move(s));
  }
  out.focus = dynamics_.com();
  out.com = f.com.allFinite() ? f.com : dynamics_.com();
  const bool has_ref = f.com_ref.allFinite();
  out.com_ref = has_ref ? f.com_ref : out.com;
  const Vec3 fwd = q.R_WB * options_.forward_B;
  out.heading_rad = std::hypot(fwd.x(), fwd.y()) > 1e-6 ? std::atan2(fwd.y(), fwd.x()) : f.rpy.z();

  if (options_.plumes) addPlumes(f, out);

  if (options_.collision_spheres) {
    for (const auto& [frame, sphere] : spheres_) {
      Shape s;
      s.kind = Shape::Kind::Sphere;
      s.layer = Shape::Layer::Translucent;
      s.size = Vec3::Constant(sphere.radius);
      s.X_WS = dynamics_.framePose(frame) * SE3{Mat3::Identity(), sphere.center};
      s.rgba = Rgba(0.35, 0.65, 1.0, 0.35);
      s.casts_shadow = false;
      s.body = model_.frames[static_cast<std::size_t>(frame)].body;
      out.shapes.push_back(s);
    }
  }

  if (options_.com_markers) {
    Shape com;
    com.kind = Shape::Kind::Sphere;
    com.layer = Shape::Layer::Marker;
    com.size = Vec3::Constant(0.028);
    com.X_WS.p = out.com;
    com.rgba = kComColor;
    com.lit = false;
    com.casts_shadow = false;
    out.shapes.push_back(com);
  }
  if (options_.com_markers && has_ref) {
    Shape ref;
    ref.kind = Shape::Kind::Sphere;
    ref.layer = Shape::Layer::Marker;
    ref.lit = false;
    ref.casts_shadow = false;
    ref.size = Vec3::Constant(0.014);
    ref.X_WS.p = out.com_ref;
    ref.rgba = kComRefColor;
    out.shapes.push_back(ref);
    Lines cross;
    cross.rgba = kComRefColor;
    cross.on_top = true;
    cross.width_px = 2.0;
    for (int a = 0; a < 3; ++a) {
      cross.points.push_back(out.com_ref - 0.07 * Vec3::Unit(a));
      cross.points.push_back(out.com_ref + 0.07 * Vec3::Unit(a));
    }
    out.lines.push_back(std::move(cross));
  }

  if (options_.com_trail) {
    pushTrail(f.t, out.com);
    if (trail_.size() >= 2) {
      Lines trail;
      trail.strip = true;
      trail.rgba = Rgba(0.85, 0.1, 0.85, 0.9);
      trail.width_px = 2.0;
      for (const auto& [t, p] : trail_) trail.points.push_back(p);
      out.lines.push_back(std::move(trail));
    }
  }

  if (options_.overlay) addOverlay(f, out);
}

void SceneBuilder::addPlumes(const telemetry::TelemetryFrame& f, Scene& out) {
  const int K = static_cast<int>(model_.jets.size());
  for (int k = 0; k < K; ++k) {
    const model::Jet& jet = model_.jets[static_cast<std::size_t>(k)];
    const SE3 X_WJ = dynamics_.framePose(jet.frame);
    Plume p;
    p.jet = k;
    p.nozzle_W = X_WJ.p;
    p.exhaust_W = -(X_WJ.R * jet.axis_F).normalized();
    p.thrust_N = k < f.thrust_N.size() ? std::max(0.0, f.thrust_N[k]) : 0.0;
    p.thrust_true_N = k < f.thrust_true_N.size() ? f.thrust_true_N[k] : std::nan("");
    p.status = k < f.status.size() ? f.status[k] : 0;
    p.length_m = std::max(options_.plume_min_m, options_.plume_m_per_N * p.thrust_N);
    p.rgba = statusColor(p.status);
    for (const FaultMark& m : faults_)
      if (m.jet == k && m.t_s <= f.t + 1e-9) {
        p.injected = true;
        p.injected_kind = m.kind;
      }

    const Mat3 R = zTo(p.exhaust_W);
    // Translucent outer flame and an opaque flat-coloured core: the core's pixels carry the status colour
    // exactly, the outer cone (same colour) only softens the edges.
    Shape outer;
    outer.kind = Shape::Kind::Cone;
    outer.layer = Shape::Layer::Translucent;
    outer.X_WS = SE3{R, p.nozzle_W};
    outer.size = Vec3(options_.plume_radius_m, options_.plume_radius_m, p.length_m);
    outer.rgba = Rgba(p.rgba[0], p.rgba[1], p.rgba[2], 0.45);
    outer.lit = false;
    outer.casts_shadow = false;
    outer.jet = k;
    Shape core = outer;
    core.layer = Shape::Layer::Opaque;
    core.size = Vec3(0.55 * options_.plume_radius_m, 0.55 * options_.plume_radius_m, 0.7 * p.length_m);
    core.rgba = p.rgba;
    out.shapes.push_back(core);
    out.shapes.push_back(outer);

    if (p.injected) {
      // Outline of the plume the true thrust would draw, and a ring at the nozzle.
      const double L_true =
          std::isfinite(p.thrust_true_N)
              ? std::max(options_.plume_min_m, options_.plume_m_per_N * std::max(0.0, p.thrust_true_N))
              : p.length_m;
      const double r = 1.3 * options_.plume_radius_m;
      Lines outline;
      outline.rgba = injectedOutlineColor();
      outline.width_px = 2.0;
      constexpr int kN = 16;
      for (int i = 0; i < kN; ++i) {
        const double a0 = 2.0 * kPi * i / kN, a1 = 2.0 * kPi * (i + 1) / kN;
        const Vec3 c0 = p.nozzle_W + R * Vec3(r * std::cos(a0), r * std::sin(a0), 0.0);
        const Vec3 c1 = p.nozzle_W + R * Vec3(r * std::cos(a1), r * std::sin(a1), 0.0);
        outline.points.push_back(c0);
        outline.points.push_back(c1);
        if (i % 4 == 0) {
          outline.points.push_back(c0);
          outline.points.push_back(p.nozzle_W + L_true * p.exhaust_W);
        }
      }
      out.lines.push_back(std::move(outline));
    }

    if (options_.exhaust_lines && p.status != 2) {
      // model-notes §8: 8 lines from a 2.5 cm circle at the nozzle, flaring 10° outward along the exhaust.
      Lines cone;
      cone.rgba = Rgba(1.0, 1.0, 1.0, 0.8);
      const double alpha = 10.0 * kPi / 180.0;
      for (int i = 0; i < 8; ++i) {
        const double phi = i * kPi / 4.0;
        const Vec3 start_J(0.025 * std::cos(phi), 0.025 * std::sin(phi), 0.0);
        const Vec3 dir_J(std::sin(alpha) * std::cos(phi), std::sin(alpha) * std::sin(phi), std::cos(alpha));
        // jet z is the exhaust side (the thrust acts along −z)
        const Vec3 a = X_WJ.act(start_J);
        cone.points.push_back(a);
        cone.points.push_back(a + 0.6 * (X_WJ.R * dir_J));
      }
      out.lines.push_back(std::move(cone));
    }
    out.plumes.push_back(std::move(p));
  }
}

void SceneBuilder::addOverlay(const telemetry::TelemetryFrame& f, Scene& out) const {
  char buf[160];
  const std::string name = options_.scenario_name.empty() ? model_.name : options_.scenario_name;
  std::snprintf(buf, sizeof buf, "%s   t = %.2f s", name.c_str(), f.t);
  out.overlay.push_back({buf, Rgba(1, 1, 1, 1)});
  for (const Plume& p : out.plumes) {
    // short label: the jet's name without the "_jet_turbine"/"_turbine" suffix (l_arm, chest_r, …)
    std::string jet = model_.jets[static_cast<std::size_t>(p.jet)].name;
    for (const char* suffix : {"_jet_turbine", "_turbine", "_jet"}) {
      const std::string sfx(suffix);
      if (jet.size() > sfx.size() && jet.compare(jet.size() - sfx.size(), sfx.size(), sfx) == 0) {
        jet.resize(jet.size() - sfx.size());
        break;
      }
    }
    if (jet.size() > 10) jet.resize(10);
    std::snprintf(buf, sizeof buf, "J%d %-10s %6.1f N %-5s", p.jet + 1, jet.c_str(), p.thrust_N, statusName(p.status));
    std::string line = buf;
    if (p.injected) line += "  injected " + p.injected_kind;
    const Rgba text = p.status == 0   ? Rgba(1.0, 0.80, 0.45, 1.0)
                      : p.status == 1 ? Rgba(1.0, 0.35, 0.50, 1.0)
                                      : Rgba(0.75, 0.75, 0.78, 1.0);
    out.overlay.push_back({line, text});
  }
}

}  // namespace jetsim::render
