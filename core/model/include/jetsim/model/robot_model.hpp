// Immutable floating-base robot model: bodies after lumping, controlled joints in a chosen order, named
// frames and jets (controller-spec §1.1, §1.3; model-notes §10). Built once by loadRobotModel().
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jetsim/common/spatial.hpp"

namespace jetsim::model {

/// Mass properties of one body, in that body's frame: mass, CoM, rotational inertia about the CoM.
struct Inertia {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 I_com = Mat3::Zero();
};

/// A primitive shape (or a mesh reference) fixed to a body; used for drawing and for contact.
struct Geometry {
  enum class Type { Box, Cylinder, Sphere, Mesh };
  Type type = Type::Box;
  Vec3 box_size = Vec3::Zero();  // Box: full side lengths
  double radius = 0.0;           // Cylinder, Sphere
  double length = 0.0;           // Cylinder (along the geometry frame's z)
  std::string mesh_uri;          // Mesh
  Vec3 mesh_scale = Vec3::Ones();
  Vec4 rgba = Vec4(0.7, 0.7, 0.7, 1.0);
  SE3 X_BG;          // pose of the geometry frame in the body frame
  std::string link;  // URDF link it came from
};

/// A rigid body of the lumped tree. Body 0 is the floating base. Bodies are in topological order
/// (parent < child). A non-base body is moved by exactly one controlled revolute joint.
struct Body {
  std::string name;                // URDF link whose frame is the body frame
  int parent = -1;                 // parent body, -1 for the base
  int joint = -1;                  // index into RobotModel::joints, -1 for the base
  SE3 X_PB0;                       // body frame in the parent body frame at zero joint angle
  Vec3 axis = Vec3::UnitZ();       // joint axis in the body frame (unit)
  Inertia inertia;                 // lumped mass properties in the body frame
  std::vector<std::string> links;  // URDF links with mass lumped into this body (incl. itself)
  std::vector<Geometry> visuals;
  std::vector<Geometry> collisions;
};

/// A controlled revolute joint. Its generalized coordinate index is 6 + (index in RobotModel::joints).
struct Joint {
  std::string name;
  int body = -1;                         // the body it moves
  double lower = -1e300, upper = 1e300;  // [rad]; infinite for continuous joints
  double velocity_limit = 0.0;           // [rad/s], 0 when the URDF gives none
  double effort_limit = 0.0;             // [N m],   0 when the URDF gives none
  double damping = 0.0;                  // [N m s/rad]
  double friction = 0.0;                 // [N m]
};

/// A named frame fixed to a body (every URDF link becomes one).
struct Frame {
  std::string name;
  int body = -1;
  SE3 X_BF;         // frame pose in its body frame
  int parent = -1;  // frame of the URDF parent link (the URDF's own tree, for /tf); -1 for the URDF root
};

enum class EngineClass { Arm, Back };

/// A jet turbine: thrust T ≥ 0 acts along `axis_F` (unit, in the jet frame) at the jet frame origin.
struct Jet {
  std::string name;
  int frame = -1;                // index into RobotModel::frames
  Vec3 axis_F = -Vec3::UnitZ();  // thrust axis in the jet frame (spec §1.3: −z)
  double max_thrust_N = 0.0;
  double max_thrust_rate_Nps = 0.0;
  EngineClass engine = EngineClass::Arm;
};

class RobotModel {
 public:
  std::string name;
  std::string source;  // file the model was loaded from
  std::vector<Body> bodies;
  std::vector<Joint> joints;
  std::vector<Frame> frames;
  std::vector<Jet> jets;

  int dofs() const { return static_cast<int>(joints.size()); }
  int nv() const { return 6 + dofs(); }
  double totalMass() const;

  /// Index lookups; std::nullopt when absent.
  std::optional<int> frameIndex(const std::string& name) const;
  std::optional<int> jointIndex(const std::string& name) const;
  std::optional<int> bodyIndex(const std::string& name) const;
  /// Like frameIndex but throws InputError naming the frame and the model.
  int requireFrame(const std::string& name) const;
};

}  // namespace jetsim::model
