// Contact wrench rows of a flat sole (controller-spec §4.10, §4.11), shared by the controller's contact
// QP and the balancing joint servo (both pick feet wrenches that must respect them).
//
// Contact wrench constraints. A foot's wrench w_S = (f, τ) in its sole frame S, the torque about the sole
// origin, must satisfy
//   f_z ≥ f_z,min                                        (unilateral, with a minimum normal force)
//   n_iᵀ (f_x, f_y) ≤ μ cos(π/N) f_z,  i = 1…N            (friction cone: the N-sided polygon inscribed in
//                                                          the circle of radius μ f_z; edge normals n_i at
//                                                          angles (2i − 1)π/N)
//   |τ_z| ≤ μ_t f_z                                       (torsional friction)
//   x_min f_z ≤ −τ_y ≤ x_max f_z,  y_min f_z ≤ τ_x ≤ y_max f_z   (centre of pressure p = (−τ_y, τ_x)/f_z
//                                                          inside the sole rectangle)
// written as C w_S ≤ d. The controller's wrenches are "mixed" (world axes, about the sole origin), so
// the rows it uses are C blockdiag(R_WSᵀ, R_WSᵀ). Spec values: μ = 0.1, μ_t = 1/75, f_z,min = 1 N, N = 8,
// x ∈ [−0.07, 0.12] m, y ∈ [−0.045, 0.05] m.
#pragma once

#include <Eigen/Core>

#include "jetsim/common/spatial.hpp"

namespace jetsim::signals {

struct ContactWrenchSettings {
  double mu = 0.1;                                 // Coulomb coefficient [-], > 0
  double mu_torsional = 1.0 / 75.0;                // |τ_z| ≤ μ_t f_z [m], ≥ 0
  double fz_min_N = 1.0;                           // minimum normal force [N], ≥ 0
  int sides = 8;                                   // sides of the friction polygon, ≥ 3
  double cop_x_min_m = -0.07, cop_x_max_m = 0.12;  // sole rectangle in the sole frame [m]
  double cop_y_min_m = -0.045, cop_y_max_m = 0.05;
  void validate() const;  // throws InputError naming the field
  /// Centre of the sole rectangle, in the sole frame.
  Vec3 copCentre() const { return Vec3(0.5 * (cop_x_min_m + cop_x_max_m), 0.5 * (cop_y_min_m + cop_y_max_m), 0.0); }
};

/// Rows C (rows × 6) and bounds d of C w ≤ d for one foot: 1 + sides + 2 + 4 rows.
class ContactWrenchConstraints {
 public:
  explicit ContactWrenchConstraints(const ContactWrenchSettings& settings = {});
  int rows() const { return static_cast<int>(C_S_.rows()); }
  /// In the sole frame: w_S = (f, τ about the sole origin).
  const Eigen::MatrixXd& soleRows() const { return C_S_; }
  const Eigen::VectorXd& bounds() const { return d_; }
  /// Rows for a mixed wrench (world axes, about the sole origin) of a sole with orientation R_WS, written
  /// into C_W (resized once if needed).
  void mixedRows(const Mat3& R_WS, Eigen::MatrixXd& C_W) const;
  /// max_i (C w − d)_i for a mixed wrench: ≤ 0 when every constraint holds.
  double worstViolation(const Mat3& R_WS, const Vec6& w_W) const;
  const ContactWrenchSettings& settings() const { return settings_; }

 private:
  ContactWrenchSettings settings_;
  Eigen::MatrixXd C_S_;
  Eigen::VectorXd d_;
};

}  // namespace jetsim::signals
