// Offline reference generator (controller-spec §6, paper Sec. VI): a hovering posture, attitude and thrust split
// for a robot that has lost one jet (or none), found by a nonlinear program solved with Ipopt.
//
//   x = (p_B [3], rpy_B [3], s [n], T [K])                                  (spec §6.1; world = l_sole at x₀)
//   min  W_Λ / (sqrt(det(C Cᵀ)) + δ)  +  ½ Σ_i W_i (x_i − x₀_i)²          (spec §6.2 + the paper's term)
//   s.t. ‖L̇‖² ≤ ε,  L̇ = A(q) T − m g e3                                   (spec §6.3.1)
//        ‖c_a − c_b‖² − (ρ_a + ρ_b)² ≥ 0        for sphere pairs of distinct, non-excluded links (§6.3.2)
//        (p_l − c_i)ᵀ (𝟙 − u_l u_lᵀ)(p_l − c_i) − ρ_i² ≥ 0  for exhaust lines l of healthy jets and
//                                                              lower-body spheres i (§6.3.3)
//        x_l ≤ x ≤ x_u, faulty jet's thrust in [0, 0]        (§6.4; healthy jets T ≤ (1 − margin) T_max)
// C = ∂L̇/∂s restricted to the joints that move a jet (torso and arms: the spec's Λ_s(:, 1:11)).
//
// Regularisation (the paper's first term, absent from the authors' code): W_i = w · f_Λ(x₀) / (x_u,i − x_l,i)²,
// i.e. each deviation is measured in units of its allowed range and the weight w is relative to the
// manipulability term at the initial guess, so w is dimensionless and independent of W_Λ. The cost, L̇ and the
// collisions are invariant to a translation of the whole robot and to a rotation about the vertical, so
// without the term p_B and the yaw would be undetermined; any w > 0 pins them to x₀ exactly. The default
// w = 1e-3 makes a deviation of a whole range cost 1e-3 of the manipulability term at x₀: enough to make
// the optimum unique in those flat directions, small enough not to compete with the manipulability elsewhere.
// (The problem stays nonconvex: other local optima exist, and Ipopt returns the one it reaches from x₀.)
//
// Thrust margin (deviation from spec §6.4, which bounds the thrusts by T_max): det(C Cᵀ) grows like T¹² and
// L̇ = 0 can be kept at any thrust level by tilting the jets against each other, so the optimum puts every
// healthy jet at its upper bound. A reference at T_max leaves the controller no authority to raise a thrust
// (see thrust_margin in the .cpp); the upper bound of the healthy jets is therefore (1 − margin) T_max.
//
// All derivatives are analytic (first-order kinematics for the constraints, second-order kinematics for the
// cost gradient); the Hessian is left to Ipopt's limited-memory quasi-Newton approximation. Ipopt itself is an
// implementation detail of src/ (no Ipopt header here).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/model/robot_model.hpp"

namespace jetsim::optim {

/// Spheres rigidly attached to one frame (centres in that frame).
struct SphereSet {
  std::string link;
  std::vector<Vec3> centres_L;
  std::vector<double> radii;
};

/// The robot-specific data of the reference generator, read from a JSON file (scenarios/robots/*/refgen.json).
struct ReferenceConfig {
  std::string where;                                                // file, for messages
  std::string world_frame = "l_sole";                               // world = this frame at x₀; "" = base
  std::vector<SphereSet> sphere_sets;                               // order = constraint order
  std::vector<std::pair<std::string, std::string>> excluded_pairs;  // link pairs without self collision
  std::vector<std::string> cone_links;                              // lower-body links checked against cones
  double cone_half_angle_rad = 10.0 * M_PI / 180.0;                 // α
  double cone_nozzle_radius_m = 0.025;                              // r
  int cone_lines = 8;
  std::map<std::string, double> initial_joint_positions_rad;  // initial guess; joints not named: 0
  bool has_initial_posture = false;                           // false: the robot's posture file is used
  std::map<std::string, double> initial_thrusts_N;            // by jet name; missing: static balance share
};

/// Reads and checks a reference-generator file; throws InputError "FILE: key: what".
ReferenceConfig readReferenceConfig(const std::string& path);

struct ReferenceSettings {
  double epsilon = 0.01;                        // ‖L̇‖² ≤ ε  [N² + (N·m)²]
  double W_Lambda = 1.0;                        // manipulability weight W_Λ
  double det_offset = 1e-5;                     // δ in W_Λ / (sqrt(det) + δ)
  double regularization = 1e-3;                 // w (dimensionless, see the header comment)
  double thrust_margin = 0.1;                   // healthy jets: T ≤ (1 − margin) T_max (deviation, see .cpp)
  double tilt_range_rad = 50.0 * M_PI / 180.0;  // roll, pitch ∈ x₀ ± this
  double gravity = 9.81;                        // optimizer gravity (spec §1.2)
  double base_position_range_m = 0.1;           // p_B ∈ p_B0 ± this
  double yaw_range_rad = M_PI / 10.0;           // yaw ∈ x₀ ± this
  int max_iterations = 3000;
  double tolerance = 1e-8;             // Ipopt tol (scaled NLP error)
  double constraint_tolerance = 1e-9;  // Ipopt constr_viol_tol (unscaled)
  int print_level = 0;                 // Ipopt print_level (0 = silent)
  // Landing posture (this project, not in the spec): with `landing`, rows keep both soles level (their
  // normals' x, y components within ±sin(landing_sole_tilt_rad)), at one height and the CoM over the point
  // c = Σ_i w_i c_i of the soles' centres (|(p_G − c)_x|, |(p_G − c)_y| ≤ landing_com_box_m; w =
  // landing_com_sole_weights, the mid-point by default, (1, 0) puts the CoM over the first sole); the joints that move
  // a sole get landing_leg_range of their model range about its middle instead of the §6.4 leg bounds, the torso and
  // arms the §6.4 table's unscaled range (with its 0.2–0.5 fractions no single-jet failure has a solution; with the
  // whole range an arm-jet failure has one, a back-jet failure none over the mid-point but one over or near the
  // sole on the lost jet's side, e.g. (0.9, 0.1): docs/decisions/015-landing-posture-arm-jet.md,
  // 016-one-sole-landing-posture.md).
  bool landing = false;
  std::string landing_soles[2] = {"l_sole", "r_sole"};
  Vec3 landing_sole_centre_S = Vec3(0.025, 0.0025, 0.0);  // sole centre in the sole frame: the controller's CoP box
  double landing_sole_tilt_rad = 0.5 * M_PI / 180.0;
  double landing_com_box_m = 0.01;
  Eigen::Vector2d landing_com_sole_weights = Eigen::Vector2d(0.5, 0.5);  // w_i ≥ 0, Σ w_i = 1
  double landing_leg_range = 0.9;
  void validate(const std::string& where) const;
};

/// Joint bounds of spec §6.4 generalised to any failed jet (documented in the .cpp). Joints whose names the
/// table does not know keep the model's limits. whole_upper_body_range (the landing posture): the torso and
/// arm joints get the table's unscaled range (within the model's) instead of its 0.2–0.5 fractions.
std::pair<Eigen::VectorXd, Eigen::VectorXd> referenceJointBounds(const model::RobotModel& model,
                                                                 std::optional<int> failed_jet,
                                                                 bool whole_upper_body_range = false);

struct SphereWorld {
  std::string link;
  Vec3 centre_W;
  double radius = 0.0;
};
struct ConeLineWorld {
  std::string jet;
  Vec3 origin_W;
  Vec3 direction_W;  // unit, pointing downstream (exhaust side)
};

/// The NLP: layout, bounds, initial guess, and the cost/constraints with their analytic derivatives.
/// Not thread-safe (evaluations share a kinematics cache).
class ReferenceProblem {
 public:
  /// s0: joint positions of the initial guess (controlled-joint order); T0: initial thrusts (the failed
  /// jet's entry is forced to 0).
  ReferenceProblem(const model::RobotModel& model, const ReferenceConfig& config, std::optional<int> failed_jet,
                   const Eigen::VectorXd& s0, const Eigen::VectorXd& T0, const ReferenceSettings& settings = {});

  const model::RobotModel& model() const { return model_; }
  const ReferenceSettings& settings() const { return settings_; }
  const ReferenceConfig& config() const { return config_; }
  std::optional<int> failedJet() const { return failed_jet_; }

  // ---- layout: x = (p_B, rpy_B, s, T) ---------------------------------------------------------------
  static constexpr int kPosition = 0;
  static constexpr int kRpy = 3;
  static constexpr int kJoints = 6;
  int nx() const { return nx_; }
  int thrustOffset() const { return kJoints + n_; }
  const Eigen::VectorXd& x0() const { return x0_; }
  const Eigen::VectorXd& lower() const { return x_l_; }
  const Eigen::VectorXd& upper() const { return x_u_; }
  /// The pose of the base and joints that x describes (world = the chosen world frame at x₀).
  Configuration configuration(const Eigen::VectorXd& x) const;

  // ---- constraints: row 0 = ‖L̇‖², then self-collision pairs, then cone lines, then (landing) the sole
  // normals' x, y (left, right), the soles' height difference z_L − z_R and (p_G − c)_x, (p_G − c)_y ---------
  static constexpr int kLandingRows = 7;
  int ng() const {
    return 1 + static_cast<int>(pairs_.size()) + static_cast<int>(cones_.size()) +
           (settings_.landing ? kLandingRows : 0);
  }
  int landingRowOffset() const { return 1 + static_cast<int>(pairs_.size()) + static_cast<int>(cones_.size()); }
  int selfCollisionCount() const { return static_cast<int>(pairs_.size()); }
  int coneCount() const { return static_cast<int>(cones_.size()); }
  const Eigen::VectorXd& constraintLower() const { return g_l_; }
  const Eigen::VectorXd& constraintUpper() const { return g_u_; }
  /// Per row: the squared radius sum (ρ_a + ρ_b)² or ρ² of a collision row, 1 for the balance row (scaling).
  std::vector<double> constraintRadiusSquared() const;
  /// Structural nonzeros of ∂g/∂x, (row, column), row-major.
  const std::vector<std::pair<int, int>>& jacobianStructure() const { return structure_; }

  // ---- evaluation ---------------------------------------------------------------------------------
  double objective(const Eigen::VectorXd& x);
  void objectiveGradient(const Eigen::VectorXd& x, Eigen::VectorXd& grad);
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g);
  /// Dense ng × nx Jacobian (entries outside jacobianStructure() are zero).
  void constraintJacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J);
  /// Values at jacobianStructure(), in its order.
  void constraintJacobianValues(const Eigen::VectorXd& x, double* values);

  // ---- diagnostics ---------------------------------------------------------------------------------
  /// L̇ = A T − m g e3 (6: force; moment about the CoM).
  Vec6 momentumRate(const Eigen::VectorXd& x);
  /// ∂L̇/∂x (6 × nx): zero for p_B, [−S(Σ T a); −S(Σ T r × a)] E(rpy) for rpy, Λ_s for s, A for T.
  void momentumRateJacobian(const Eigen::VectorXd& x, Eigen::Matrix<double, 6, Eigen::Dynamic>& dL);
  /// C = ∂L̇/∂s restricted to the jet-moving joints (6 × nc).
  Eigen::MatrixXd manipulabilityMatrix(const Eigen::VectorXd& x);
  /// det(C Cᵀ).
  double manipulability(const Eigen::VectorXd& x);
  /// The controlled joints whose columns form C, in order.
  const std::vector<int>& manipulabilityJoints() const { return c_joints_; }
  /// min over pairs of ‖c_a − c_b‖ − ρ_a − ρ_b, and min over (line, sphere) of distance − ρ [m].
  std::pair<double, double> minimumClearances(const Eigen::VectorXd& x);
  /// Landing: the soles' tilts [rad] and the CoM's horizontal offset from c [m] at x (zeros without landing).
  struct LandingGeometry {
    double sole_tilt_rad[2] = {0.0, 0.0};
    double height_difference_m = 0.0;
    Eigen::Vector2d com_offset_m = Eigen::Vector2d::Zero();
  };
  LandingGeometry landingGeometry(const Eigen::VectorXd& x);
  std::vector<SphereWorld> spheres(const Eigen::VectorXd& x);
  std::vector<ConeLineWorld> coneLines(const Eigen::VectorXd& x);

 private:
  struct Sphere {
    int set = -1, frame = -1, body = -1;
    Vec3 centre_L;
    double radius = 0.0;
  };
  struct Pair {
    int a = -1, b = -1;  // sphere indices
  };
  struct Line {
    int jet = -1, frame = -1, body = -1;
    Vec3 offset_F, direction_F;  // in the jet frame
  };
  struct Cone {
    int line = -1, sphere = -1;
  };

  void update(const Eigen::VectorXd& x);  // kinematics cache for x
  bool ancestor(int joint, int body) const { return anc_(joint, body) != 0; }
  // First-order motion of a point / vector fixed to a body, as 3 × nx Jacobians wrt x.
  void pointJacobianX(int body, const Vec3& p, Eigen::Matrix<double, 3, Eigen::Dynamic>& J) const;
  void vectorJacobianX(int body, const Vec3& v, Eigen::Matrix<double, 3, Eigen::Dynamic>& J) const;
  Vec6 momentumColumn(int joint) const;  // ∂(A T)/∂s_j at the cached state

  const model::RobotModel& model_;
  ReferenceConfig config_;
  std::optional<int> failed_jet_;
  ReferenceSettings settings_;
  int n_ = 0, K_ = 0, nx_ = 0;
  double m_ = 0.0;
  std::vector<int> c_joints_;
  Eigen::VectorXd x0_, x_l_, x_u_, W_reg_, g_l_, g_u_;
  double f_Lambda0_ = 0.0;
  std::vector<Sphere> spheres_;
  std::vector<Pair> pairs_;
  std::vector<Line> lines_;
  std::vector<Cone> cones_;
  std::vector<std::pair<int, int>> structure_;
  Eigen::Matrix<unsigned char, Eigen::Dynamic, Eigen::Dynamic> anc_;  // joint × body: joint on root→body path

  // cache
  dynamics::FloatingBaseDynamics dyn_;
  bool cached_ = false;
  Eigen::VectorXd x_cached_;
  Mat3 E_ = Mat3::Identity();  // rpy rates → world angular velocity
  Vec3 p_B_ = Vec3::Zero(), p_G_ = Vec3::Zero();
  Eigen::VectorXd T_;
  std::vector<std::vector<int>> anc_list_;  // per body: joints on the root→body path
  std::vector<Vec3> z_, p_;                 // joint axes and points (world)
  std::vector<double> mu_;                  // subtree masses, per joint
  std::vector<Vec3> Mc_;                    // subtree first moments Σ m c, per joint
  std::vector<Vec3> p_jet_, a_jet_;         // jet origins and thrust axes (world)
  std::vector<Vec3> c_sphere_;              // sphere centres (world)
  std::vector<Vec3> p_line_, u_line_;       // line points and directions (world)
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_sphere_, J_line_p_, J_line_u_;
  int sole_frame_[2] = {-1, -1}, sole_body_[2] = {-1, -1};
  Vec3 n_sole_[2], p_sole_[2], c_sole_[2];  // landing: sole normals, origins, centres (world)
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_n_sole_[2], J_p_sole_[2], J_c_sole_[2], J_G_;
};

/// Outcome of one Ipopt solve.
struct ReferenceSolution {
  Eigen::VectorXd x;
  std::string status;  // Ipopt's ApplicationReturnStatus, spelled out
  bool success = false;
  int iterations = 0;
  int objective_evaluations = 0, gradient_evaluations = 0, constraint_evaluations = 0, jacobian_evaluations = 0;
  double solve_time_s = 0.0;
  Vec6 L_dot = Vec6::Zero();
  double manipulability_initial = 0.0, manipulability_final = 0.0;
  double self_collision_min_m = 0.0, exhaust_cone_min_m = 0.0;
  double objective = 0.0;
};

/// Solves the NLP with Ipopt from problem.x0().
ReferenceSolution solveReference(ReferenceProblem& problem);
/// Runs Ipopt's first-order derivative checker at x (no iterations) on the NLP as solveReference hands it to
/// Ipopt; returns the number of Jacobian/gradient entries it flags (relative tolerance `tolerance`), or −1 when
/// its report could not be read.
int ipoptDerivativeCheckErrors(ReferenceProblem& problem, const Eigen::VectorXd& x, double tolerance = 1e-5);

/// The contract file "jetsim-references/1" (see docs of `jetsim refgen`), as JSON text.
std::string referenceJson(ReferenceProblem& problem, const ReferenceSolution& solution,
                          const std::string& robot_source);

/// The files `jetsim refgen` reads.
struct ReferenceFiles {
  std::string urdf, jets, joints, posture, config;  // posture may be empty (all joints 0 unless config has one)
};
/// A robot directory: model.urdf (or its only *.urdf), jets.json, joints.json, initial_posture.json (optional)
/// and refgen.json. Throws InputError naming the missing file.
ReferenceFiles referenceFilesInDirectory(const std::string& dir);

/// Everything `jetsim refgen` does before solving, for the CLI, the tests and the benchmark.
struct ReferenceInputs {
  std::string robot_source;  // URDF path as given
  model::RobotModel model;
  ReferenceConfig config;
  Eigen::VectorXd s0, T0;  // initial guess; T0 before the failed jet is zeroed
};
ReferenceInputs loadReferenceInputs(const ReferenceFiles& files);
/// Index of a jet by name; "none" → nullopt; otherwise InputError listing the names.
std::optional<int> jetByName(const model::RobotModel& model, const std::string& name, const std::string& where);

}  // namespace jetsim::optim
