#include "jetsim/signals/contact_wrench.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "jetsim/common/error.hpp"

namespace jetsim::signals {

void ContactWrenchSettings::validate() const {
  const std::string where = "contact wrench settings";
  if (!(mu > 0.0) || !std::isfinite(mu)) throwInputError(where + ".mu", "must be a finite coefficient > 0");
  if (!(mu_torsional >= 0.0) || !std::isfinite(mu_torsional))
    throwInputError(where + ".mu_torsional", "must be a finite length >= 0 m");
  if (!(fz_min_N >= 0.0) || !std::isfinite(fz_min_N)) throwInputError(where + ".fz_min_N", "must be >= 0 N");
  if (sides < 3) throwInputError(where + ".sides", "must be >= 3, got " + std::to_string(sides));
  if (!(cop_x_min_m < cop_x_max_m) || !(cop_y_min_m < cop_y_max_m))
    throwInputError(where + ".cop", "the sole rectangle needs min < max on both axes");
}

ContactWrenchConstraints::ContactWrenchConstraints(const ContactWrenchSettings& settings) : settings_(settings) {
  settings_.validate();
  const ContactWrenchSettings& s = settings_;
  const int n = 1 + s.sides + 2 + 4;
  C_S_ = Eigen::MatrixXd::Zero(n, 6);
  d_ = Eigen::VectorXd::Zero(n);
  int r = 0;
  // −f_z ≤ −f_z,min
  C_S_(r, 2) = -1.0;
  d_[r++] = -s.fz_min_N;
  // n_iᵀ f_t − μ cos(π/N) f_z ≤ 0
  const double inner = s.mu * std::cos(M_PI / s.sides);
  for (int i = 1; i <= s.sides; ++i) {
    const double a = (2.0 * i - 1.0) * M_PI / s.sides;
    C_S_(r, 0) = std::cos(a);
    C_S_(r, 1) = std::sin(a);
    C_S_(r++, 2) = -inner;
  }
  // ±τ_z − μ_t f_z ≤ 0
  for (double sign : {1.0, -1.0}) {
    C_S_(r, 5) = sign;
    C_S_(r++, 2) = -s.mu_torsional;
  }
  // CoP: −τ_y − x_max f_z ≤ 0, τ_y + x_min f_z ≤ 0, τ_x − y_max f_z ≤ 0, −τ_x + y_min f_z ≤ 0
  C_S_(r, 4) = -1.0;
  C_S_(r++, 2) = -s.cop_x_max_m;
  C_S_(r, 4) = 1.0;
  C_S_(r++, 2) = s.cop_x_min_m;
  C_S_(r, 3) = 1.0;
  C_S_(r++, 2) = -s.cop_y_max_m;
  C_S_(r, 3) = -1.0;
  C_S_(r++, 2) = s.cop_y_min_m;
}

void ContactWrenchConstraints::mixedRows(const Mat3& R_WS, Eigen::MatrixXd& C_W) const {
  if (C_W.rows() != rows() || C_W.cols() != 6) C_W.resize(rows(), 6);
  // w_S = blockdiag(R_WSᵀ, R_WSᵀ) w_W, so C_W = C_S blockdiag(R_WSᵀ, R_WSᵀ)
  C_W.leftCols<3>().noalias() = C_S_.leftCols<3>() * R_WS.transpose();
  C_W.rightCols<3>().noalias() = C_S_.rightCols<3>() * R_WS.transpose();
}

double ContactWrenchConstraints::worstViolation(const Mat3& R_WS, const Vec6& w_W) const {
  Vec6 w_S;
  w_S << R_WS.transpose() * w_W.head<3>(), R_WS.transpose() * w_W.tail<3>();
  double worst = -std::numeric_limits<double>::infinity();  // row by row: no temporary vector
  for (Eigen::Index i = 0; i < C_S_.rows(); ++i) worst = std::max(worst, C_S_.row(i).dot(w_S) - d_[i]);
  return worst;
}

}  // namespace jetsim::signals
