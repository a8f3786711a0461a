// Scene description (no GL): what one telemetry frame looks like. The SceneBuilder turns RobotModel +
// telemetry::TelemetryFrame into world-placed shapes — every body's visuals at its forward-kinematics pose,
// mesh visuals as triangle meshes when their files exist or else the body's bounding primitives, jet
// plumes (cone length ∝ thrust, colour = detector status, outline = injected truth), CoM and CoM-reference
// markers, the CoM trail, optional collision spheres and exhaust-cone lines (model-notes §8), a ground plane
// with grid and shadow, and the text overlay. The renderer draws a Scene; tests inspect it without GL.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "jetsim/common/spatial.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/robot_model.hpp"
#include "jetsim/render/mesh.hpp"
#include "jetsim/telemetry/frame.hpp"

namespace jetsim::render {

using Rgba = Eigen::Vector4d;  // linear 0–1 components

/// One drawable solid, placed in the world.
struct Shape {
  enum class Kind {
    Box,       ///< size = full side lengths, centred on the shape frame
    Cylinder,  ///< size = (radius, radius, length), axis z, centred
    Sphere,    ///< size = (radius, radius, radius)
    Capsule,   ///< size = (radius, radius, length of the axis segment between the cap centres), axis z, centred
    Cone,      ///< size = (base radius, base radius, length): base disc at z = 0, apex at z = length
    Mesh       ///< `mesh` scaled by size (per axis)
  };
  enum class Layer {
    Opaque,       ///< lit, depth-tested, casts a shadow when casts_shadow
    Translucent,  ///< blended after the opaque pass, no depth writes (plumes)
    Marker        ///< drawn last without depth test so it shows through the robot (CoM markers)
  };
  Kind kind = Kind::Box;
  Layer layer = Layer::Opaque;
  SE3 X_WS;                  ///< pose of the shape frame in the world
  Vec3 size = Vec3::Ones();  ///< see Kind
  Rgba rgba = Rgba(0.7, 0.7, 0.7, 1.0);
  bool lit = true;  ///< false: flat colour (plumes, markers)
  bool casts_shadow = true;
  int body = -1;  ///< robot body it belongs to, -1 for none
  int jet = -1;   ///< jet whose plume it draws, -1 for none
  std::shared_ptr<const TriangleMesh> mesh;
};

/// Line segments (pairs of points) or a polyline, in the world.
struct Lines {
  std::vector<Vec3> points;
  bool strip = false;  ///< false: segments (p0,p1), (p2,p3)…; true: a polyline
  Rgba rgba = Rgba(1, 1, 1, 1);
  double width_px = 1.5;  ///< at 480 lines of image height; the renderer scales it with the height
  bool on_top = false;    ///< drawn without depth test
};

/// What the scene says about one jet's plume (also used by the overlay and by tests).
struct Plume {
  int jet = 0;
  Vec3 nozzle_W = Vec3::Zero();    ///< jet frame origin
  Vec3 exhaust_W = Vec3::UnitZ();  ///< unit direction the exhaust leaves in (−a_k)
  double thrust_N = 0.0;           ///< measured thrust drawn
  double thrust_true_N = 0.0;      ///< true thrust (NaN when the frame does not carry it)
  double length_m = 0.0;           ///< cone length drawn
  int status = 0;                  ///< detector status: 0 healthy, 1 fault, 2 off
  bool injected = false;           ///< a fault was injected on this jet (truth) at or before t
  std::string injected_kind;       ///< its kind ("shutdown", …), empty when none
  Rgba rgba = Rgba(1, 1, 1, 1);    ///< status colour
};

/// One overlay line, drawn top-left in screen space.
struct TextLine {
  std::string text;
  Rgba rgba = Rgba(1, 1, 1, 1);
};

struct Ground {
  bool enabled = true;
  double z = 0.0;             ///< [m] height of the plane
  double grid_spacing = 1.0;  ///< [m]; 0: no grid
  double extent = 60.0;       ///< [m] half size of the drawn square around the focus
  Rgba color = Rgba(0.56, 0.60, 0.58, 1.0);
  Rgba grid_color = Rgba(0.40, 0.44, 0.43, 1.0);
  bool shadow = true;                                ///< the robot's shadow (planar projection along the sun direction)
  Rgba shadow_color = Rgba(0.08, 0.10, 0.16, 0.45);  ///< blended once over the ground (a cool, sky-lit shade)
  double shadow_softness_rad = 0.035;  ///< penumbra: half as dark, from sun directions this far off (0: hard)
};

struct Scene {
  double t = 0.0;
  std::vector<Shape> shapes;
  std::vector<Lines> lines;
  std::vector<Plume> plumes;
  std::vector<TextLine> overlay;
  Ground ground;
  Vec3 sun_W = Vec3(0.25, 0.15, 1.0).normalized();  ///< direction towards the key light (and shadow source)
  Rgba sky_top = Rgba(0.42, 0.60, 0.85, 1.0), sky_horizon = Rgba(0.82, 0.88, 0.94, 1.0);
  Vec3 focus = Vec3::Zero();  ///< the point cameras follow (the CoM)
  double heading_rad = 0.0;   ///< yaw of the robot's forward axis (camera presets)
  Vec3 com = Vec3::Zero(), com_ref = Vec3::Zero();
  std::vector<SE3> body_poses;  ///< X_WB per body, from forward kinematics

  void clear();  ///< empties the containers (keeps their capacity)
};

/// An injected fault (truth): from summary.json `faults` or the scenario's timeline.
struct FaultMark {
  int jet = 0;
  std::string kind;
  double t_s = 0.0;
};

/// A self-collision sphere fixed to a URDF link (model-notes §8).
struct CollisionSphere {
  std::string link;
  Vec3 center = Vec3::Zero();  ///< in the link frame [m]
  double radius = 0.0;         ///< [m]
};
/// The offline optimizer's sphere table of model-notes §8 (iRonCub link names, both sides).
std::vector<CollisionSphere> paperCollisionSpheres();

struct SceneOptions {
  bool plumes = true;
  bool com_markers = true;
  bool com_trail = true;
  bool collision_spheres = false;  ///< the optimizer's posture spheres
  bool exhaust_lines = false;      ///< the optimizer's 8 exhaust-cone lines per running jet
  bool overlay = true;
  Ground ground;                    ///< ground.enabled, grid, shadow
  double plume_m_per_N = 0.004;     ///< plume length per newton of thrust
  double plume_min_m = 0.04;        ///< stub drawn at zero thrust so the status colour stays visible
  double plume_radius_m = 0.045;    ///< cone radius at the nozzle
  double trail_s = 4.0;             ///< length of the CoM trail [s]
  Vec3 forward_B = -Vec3::UnitX();  ///< robot's forward axis in the base frame (iCub: −x, model-notes §1)
  std::vector<CollisionSphere> spheres = paperCollisionSpheres();
  std::string scenario_name;  ///< shown in the overlay
};

/// Status colours (0 healthy, 1 fault, 2 off; anything else is drawn as off) and the truth outline colour.
Rgba statusColor(int status);
Rgba injectedOutlineColor();
const char* statusName(int status);

/// Builds Scenes for one robot. Not thread-safe: each rendering thread owns its builder.
class SceneBuilder {
 public:
  explicit SceneBuilder(const model::RobotModel& model, SceneOptions options = {}, std::vector<FaultMark> faults = {});

  const model::RobotModel& model() const { return model_; }
  const SceneOptions& options() const { return options_; }
  SceneOptions& options() { return options_; }
  void setFaults(std::vector<FaultMark> faults) { faults_ = std::move(faults); }
  void addFault(const FaultMark& fault) { faults_.push_back(fault); }
  const std::vector<FaultMark>& faults() const { return faults_; }

  /// Adds a CoM sample to the trail (samples older than trail_s are dropped; a time going backwards
  /// starts a new trail). build() adds the frame's CoM itself.
  void pushTrail(double t, const Vec3& com);
  void clearTrail() { trail_.clear(); }

  /// The scene of one frame (reuses `out`'s storage). Missing fields are tolerated: joints default to 0
  /// when joint_positions has the wrong size, true thrusts to NaN.
  void build(const telemetry::TelemetryFrame& frame, Scene& out);
  Scene build(const telemetry::TelemetryFrame& frame);

  /// The configuration a frame describes: base position, R_WB from rpy, joint positions.
  Configuration configurationOf(const telemetry::TelemetryFrame& frame) const;

  /// Messages about mesh visuals drawn with bounding primitives (one per mesh URI).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  /// A visual in its body's frame, ready to be placed.
  struct BodyShape {
    int body = 0;
    Shape shape;  // X_WS holds X_BS until placed
  };
  void collectVisuals();
  void addFallback(int body, const std::string& link);
  void addPlumes(const telemetry::TelemetryFrame& frame, Scene& out);
  void addOverlay(const telemetry::TelemetryFrame& frame, Scene& out) const;

  const model::RobotModel& model_;
  SceneOptions options_;
  std::vector<FaultMark> faults_;
  dynamics::FloatingBaseDynamics dynamics_;
  std::vector<BodyShape> visuals_;
  std::vector<bool> fallback_done_;                       // per body
  std::vector<std::pair<int, CollisionSphere>> spheres_;  // frame index, sphere
  std::vector<std::pair<double, Vec3>> trail_;
  std::vector<std::string> warnings_;
};

}  // namespace jetsim::render
