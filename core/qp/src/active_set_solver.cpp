// Goldfarb–Idnani dual active-set method (Math. Programming 27 (1983) 1–33); notation as in the header:
// H = L Lᵀ, J = L⁻ᵀ Q = [J₁ J₂] (J₁: first q columns), L⁻¹ N_W = Q [R; 0], d = Jᵀ n for a constraint
// normal n, primal step direction z = J₂ d₂, dual step direction r = R⁻¹ d₁.
#include "jetsim/qp/active_set_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "jetsim/common/error.hpp"

namespace jetsim::qp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr signed char kIgnored = 4;  // zero row of A (checked once for consistency)

// Rotation G = [c s; −s c] with G [a; b] = [ρ; 0]; returns ρ.
double makeGivens(double a, double b, double& c, double& s) {
  if (b == 0.0) {
    c = 1.0;
    s = 0.0;
    return a;
  }
  const double big = std::max(std::abs(a), std::abs(b));
  // sqrt(a² + b²) cannot over/underflow in this range; std::hypot (slow) only outside it
  const double rho = (big < 1e150 && big > 1e-150) ? std::sqrt(a * a + b * b) : std::hypot(a, b);
  c = a / rho;
  s = b / rho;
  return rho;
}

// Columns (i, k) of M ← (c M_i + s M_k, −s M_i + c M_k), i.e. M ← M Gᵀ on those two columns.
void rotateColumns(Eigen::MatrixXd& M, int i, int k, double c, double s) {
  double* mi = M.col(i).data();
  double* mk = M.col(k).data();
  for (Eigen::Index row = 0; row < M.rows(); ++row) {
    const double a = mi[row];
    const double b = mk[row];
    mi[row] = c * a + s * b;
    mk[row] = -s * a + c * b;
  }
}

}  // namespace

// ---- Settings ------------------------------------------------------------------------------------------

void Settings::validate() const {
  const char* where = "qp::Settings";
  auto positive = [&](const char* key, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      throwInputError(where, std::string(key) + " = " + std::to_string(v) + ", expected a finite value > 0");
  };
  if (max_iterations < 1)
    throwInputError(where, "max_iterations = " + std::to_string(max_iterations) + ", expected ≥ 1");
  positive("feasibility_tolerance", feasibility_tolerance);
  positive("linear_dependence_tolerance", linear_dependence_tolerance);
  positive("pivot_tolerance", pivot_tolerance);
  positive("acceptance_tolerance", acceptance_tolerance);
  if (linear_dependence_tolerance >= 1.0)
    throwInputError(where,
                    "linear_dependence_tolerance = " + std::to_string(linear_dependence_tolerance) + ", expected < 1");
  if (pivot_tolerance >= 1.0)
    throwInputError(where, "pivot_tolerance = " + std::to_string(pivot_tolerance) + ", expected < 1");
  if (refinement_steps < 0 || refinement_steps > 10)
    throwInputError(where, "refinement_steps = " + std::to_string(refinement_steps) + ", expected 0…10");
}

// ---- construction ---------------------------------------------------------------------------------------

ActiveSetSolver::ActiveSetSolver(const Settings& settings) : settings_(settings) {
  settings_.validate();
}

ActiveSetSolver::ActiveSetSolver(int n, int m, const Settings& settings) : settings_(settings) {
  settings_.validate();
  resize(n, m);
}

void ActiveSetSolver::setSettings(const Settings& settings) {
  settings.validate();
  settings_ = settings;
}

void ActiveSetSolver::resize(int n, int m) {
  if (n < 0 || m < 0)
    throwInputError("qp::ActiveSetSolver",
                    "resize(" + std::to_string(n) + ", " + std::to_string(m) + "): sizes must be ≥ 0");
  n_ = n;
  m_ = m;
  L_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  At_.setZero(n, m);
  row_norm_.setZero(m);
  x_.setZero(n);
  Ax_.setZero(m);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  w_.setZero(n);
  tmp_.setZero(n);
  u_.setZero(n);
  b_W_.setZero(n);
  rhs_g_.setZero(n);
  rhs_b_.setZero(n);
  dx_.setZero(n);
  du_.setZero(n);
  householder_.setZero(n);
  householder_w_.setZero(n);
  active_slot_.assign(n, 0);
  active_sigma_.assign(n, 0);
  active_equality_.assign(n, 0);
  slot_state_.assign(n + m, kInactive);
  warm_slot_.assign(n, 0);
  warm_sigma_.assign(n, 0);
  warm_count_ = -1;
  q_ = 0;
  result_.x.setZero(n);
  result_.lambda_x.setZero(n);
  result_.lambda_A.setZero(m);
}

// ---- solve ------------------------------------------------------------------------------------------------

const Result& ActiveSetSolver::solve(const Problem& problem, bool warm_start) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  Result& res = result_;
  res.iterations = 0;
  res.warm_started = false;
  res.active_constraints = 0;
  try {
    if (!problem.isWellFormed()) {
      res.status = Status::InvalidProblem;
    } else {
      if (problem.n() != n_ || problem.m() != m_) resize(problem.n(), problem.m());
      const bool use_warm = warm_start && warm_count_ >= 0;
      Status status = solveFrom(problem, use_warm);
      int iterations = iterations_;
      res.warm_started = use_warm;
      if (use_warm && status != Status::Solved) {  // the stored working set may not fit any more: retry cold
        status = solveFrom(problem, false);
        iterations += iterations_;
        res.warm_started = false;
      }
      res.status = status;
      res.iterations = iterations;
      res.active_constraints = q_;
    }
  } catch (...) {  // only resize() can throw (std::bad_alloc)
    res.status = Status::NumericalFailure;
  }
  res.solve_time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

Status ActiveSetSolver::solveFrom(const Problem& problem, bool use_warm_set) {
  iterations_ = 0;
  q_ = 0;
  Status status = Status::Solved;
  loadData(problem);
  // A zero row must hold on its own.
  for (int i = 0; i < m_; ++i) {
    if (slot_state_[n_ + i] == kIgnored &&
        (problem.lA[i] > settings_.feasibility_tolerance || problem.uA[i] < -settings_.feasibility_tolerance))
      status = Status::Infeasible;
  }
  if (status == Status::Solved && !factorise(problem)) status = Status::NumericalFailure;
  if (status == Status::Solved) status = addEqualities(problem);
  if (status == Status::Solved && use_warm_set) {
    addWarmInequalities(problem);
    recomputePrimalDual(problem);
    status = removeNegativeMultipliers(problem);
  }
  if (status == Status::Solved) status = dualIterations(problem);
  if (status == Status::Solved) polish(problem);
  writeResult(problem);
  if (status == Status::Solved && !accepted(problem)) status = Status::NumericalFailure;
  if (status == Status::Solved) {
    warm_count_ = q_;
    for (int j = 0; j < q_; ++j) {
      warm_slot_[j] = active_slot_[j];
      // for an equality, remember the side its multiplier pushes on (used if it becomes an inequality)
      warm_sigma_[j] = active_equality_[j] ? (u_[j] >= 0.0 ? 1 : -1) : active_sigma_[j];
    }
  }
  return status;
}

void ActiveSetSolver::loadData(const Problem& problem) {
  At_ = problem.A.transpose();
  for (int i = 0; i < m_; ++i) row_norm_[i] = At_.col(i).norm();
  std::fill(slot_state_.begin(), slot_state_.end(), static_cast<signed char>(kInactive));
  for (int i = 0; i < m_; ++i)
    if (row_norm_[i] == 0.0) slot_state_[n_ + i] = kIgnored;
}

bool ActiveSetSolver::factorise(const Problem& problem) {
  const Eigen::MatrixXd& H = problem.H;
  double max_diagonal = 1.0;
  for (int j = 0; j < n_; ++j) max_diagonal = std::max(max_diagonal, std::abs(H(j, j)));
  const double threshold = settings_.pivot_tolerance * max_diagonal;
  // H = L Lᵀ from the lower triangle, right-looking by columns: after column j is final, it is subtracted
  // from the trailing columns (contiguous column operations only)
  L_.triangularView<Eigen::Lower>() = H;
  for (int j = 0; j < n_; ++j) {
    const double pivot = L_(j, j);
    if (!(pivot > threshold)) return false;  // also catches NaN
    const double l_jj = std::sqrt(pivot);
    double* col_j = L_.col(j).data();
    col_j[j] = l_jj;
    for (int i = j + 1; i < n_; ++i) col_j[i] /= l_jj;
    for (int k = j + 1; k < n_; ++k) {
      const double l_kj = col_j[k];
      if (l_kj == 0.0) continue;
      double* col_k = L_.col(k).data();
      for (int i = k; i < n_; ++i) col_k[i] -= l_kj * col_j[i];
    }
  }
  L_.triangularView<Eigen::StrictlyUpper>().setZero();
  // J = L⁻ᵀ: column j of L⁻¹ by forward substitution in axpy form (contiguous columns of L), then transpose
  J_.setZero();
  for (int j = 0; j < n_; ++j) {
    double* y = J_.col(j).data();
    y[j] = 1.0;
    for (int k = j; k < n_; ++k) {
      if (y[k] == 0.0) continue;
      y[k] /= L_(k, k);
      const double y_k = y[k];
      const double* l_k = L_.col(k).data();
      for (int i = k + 1; i < n_; ++i) y[i] -= y_k * l_k[i];
    }
  }
  J_.transposeInPlace();
  R_.setZero();
  return true;
}

// ---- primitives -------------------------------------------------------------------------------------------

void ActiveSetSolver::computeJtn(const Problem&, int slot, int sigma) {
  if (slot < n_) {
    d_ = J_.row(slot).transpose();
  } else {
    d_.noalias() = J_.transpose() * At_.col(slot - n_);
  }
  if (sigma < 0) d_ = -d_;
}

double ActiveSetSolver::slotValue(const Problem&, int slot) const {
  return slot < n_ ? x_[slot] : At_.col(slot - n_).dot(x_);
}

double ActiveSetSolver::boundOf(const Problem& problem, int slot, int sigma) const {
  if (slot < n_) return sigma > 0 ? problem.lb[slot] : -problem.ub[slot];
  const int i = slot - n_;
  return sigma > 0 ? problem.lA[i] : -problem.uA[i];
}

bool ActiveSetSolver::appendToFactorisation() {
  const int q = q_;
  if (q >= n_) return false;
  const double d1_sq = d_.head(q).squaredNorm();
  const double d2_sq = d_.tail(n_ - q).squaredNorm();
  const double tol = settings_.linear_dependence_tolerance;
  if (!(d2_sq > tol * tol * (d1_sq + d2_sq))) return false;
  // Householder reflection P = 𝟙 − β v vᵀ with P d₂ = ρ e₁, applied to the columns of J₂ (J₂ ← J₂ P):
  // afterwards Jᵀn = (d₁, ρ, 0 … 0), so n enters as column q of R.
  const int k = n_ - q;
  const double norm_d2 = std::sqrt(d2_sq);
  const double rho = d_[q] > 0.0 ? -norm_d2 : norm_d2;
  auto v = householder_.head(k);
  v = d_.tail(k);
  v[0] -= rho;
  const double beta = 1.0 / (-rho * v[0]);  // 2 / vᵀv, since vᵀv = 2(‖d₂‖² − ρ d_q) = −2 ρ v₀
  auto J2 = J_.rightCols(k);
  auto w = householder_w_.head(n_);
  w.noalias() = J2 * v;
  w *= beta;
  J2.noalias() -= w * v.transpose();
  d_[q] = rho;
  d_.tail(k - 1).setZero();
  R_.col(q).head(q + 1) = d_.head(q + 1);
  return true;
}

void ActiveSetSolver::pushActive(int slot, int sigma, double b, double u, bool equality) {
  active_slot_[q_] = slot;
  active_sigma_[q_] = static_cast<signed char>(sigma);
  active_equality_[q_] = equality ? 1 : 0;
  b_W_[q_] = b;
  u_[q_] = u;
  slot_state_[slot] = equality ? kEqualityActive : (sigma > 0 ? kLowerActive : kUpperActive);
  ++q_;
}

void ActiveSetSolver::removeActive(int position) {
  const int q = q_;
  slot_state_[active_slot_[position]] = kInactive;
  for (int j = position; j + 1 < q; ++j) {
    active_slot_[j] = active_slot_[j + 1];
    active_sigma_[j] = active_sigma_[j + 1];
    active_equality_[j] = active_equality_[j + 1];
    b_W_[j] = b_W_[j + 1];
    u_[j] = u_[j + 1];
    R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
  }
  // R is now upper Hessenberg in columns position…q−2: restore the triangle with rotations of rows (j, j+1).
  for (int j = position; j + 1 < q; ++j) {
    double c, s;
    R_(j, j) = makeGivens(R_(j, j), R_(j + 1, j), c, s);
    R_(j + 1, j) = 0.0;
    for (int k = j + 1; k + 1 < q; ++k) {
      const double a = R_(j, k);
      const double b = R_(j + 1, k);
      R_(j, k) = c * a + s * b;
      R_(j + 1, k) = -s * a + c * b;
    }
    rotateColumns(J_, j, j + 1, c, s);
  }
  R_.col(q - 1).setZero();
  u_[q - 1] = 0.0;
  --q_;
}

void ActiveSetSolver::solveWorkingSetKkt(const Eigen::VectorXd& rhs_g, const Eigen::VectorXd& rhs_b, Eigen::VectorXd& x,
                                         Eigen::VectorXd& u) {
  const int q = q_;
  // w = R⁻ᵀ b (forward substitution)
  for (int i = 0; i < q; ++i) {
    double v = rhs_b[i];
    for (int k = 0; k < i; ++k) v -= R_(k, i) * w_[k];
    w_[i] = v / R_(i, i);
  }
  tmp_.noalias() = J_.transpose() * rhs_g;
  x.noalias() = J_.leftCols(q) * w_.head(q);
  x.noalias() -= J_.rightCols(n_ - q) * tmp_.tail(n_ - q);
  // u = R⁻¹ (w + J₁ᵀ g) (back substitution)
  for (int i = q - 1; i >= 0; --i) {
    double v = w_[i] + tmp_[i];
    for (int k = i + 1; k < q; ++k) v -= R_(i, k) * u[k];
    u[i] = v / R_(i, i);
  }
}

void ActiveSetSolver::recomputePrimalDual(const Problem& problem) {
  rhs_g_ = problem.g;
  solveWorkingSetKkt(rhs_g_, b_W_, x_, u_);
}

// ---- phases ---------------------------------------------------------------------------------------------

Status ActiveSetSolver::addEqualities(const Problem& problem) {
  bool redundant = false;
  for (int slot = 0; slot < n_ + m_; ++slot) {
    if (slot_state_[slot] != kInactive) continue;
    const bool equality =
        slot < n_ ? problem.lb[slot] == problem.ub[slot] : problem.lA[slot - n_] == problem.uA[slot - n_];
    if (!equality) continue;
    computeJtn(problem, slot, +1);
    if (appendToFactorisation()) {
      pushActive(slot, +1, boundOf(problem, slot, +1), 0.0, true);
    } else {
      slot_state_[slot] = kEqualityRedundant;
      redundant = true;
    }
  }
  recomputePrimalDual(problem);
  if (redundant) {  // a dependent equality must be implied by the independent ones
    for (int slot = 0; slot < n_ + m_; ++slot) {
      if (slot_state_[slot] != kEqualityRedundant) continue;
      const double norm = slot < n_ ? 1.0 : row_norm_[slot - n_];
      const double b = boundOf(problem, slot, +1);
      if (std::abs(slotValue(problem, slot) - b) > settings_.feasibility_tolerance * norm * std::max(1.0, std::abs(b)))
        return Status::Infeasible;
    }
  }
  return Status::Solved;
}

void ActiveSetSolver::addWarmInequalities(const Problem& problem) {
  for (int j = 0; j < warm_count_; ++j) {
    const int slot = warm_slot_[j];
    const int sigma = warm_sigma_[j];
    if (slot >= n_ + m_ || slot_state_[slot] != kInactive) continue;
    const double b = boundOf(problem, slot, sigma);
    if (!std::isfinite(b)) continue;
    computeJtn(problem, slot, sigma);
    if (appendToFactorisation()) pushActive(slot, sigma, b, 0.0, false);
  }
}

Status ActiveSetSolver::removeNegativeMultipliers(const Problem& problem) {
  for (;;) {
    double scale = 1.0;
    for (int j = 0; j < q_; ++j) scale = std::max(scale, std::abs(u_[j]));
    int worst = -1;
    double worst_u = -1e-12 * scale;
    for (int j = 0; j < q_; ++j) {
      if (!active_equality_[j] && u_[j] < worst_u) {
        worst_u = u_[j];
        worst = j;
      }
    }
    if (worst < 0) return Status::Solved;
    if (iterations_ >= settings_.max_iterations) return Status::MaxIterations;
    removeActive(worst);
    ++iterations_;
    recomputePrimalDual(problem);
  }
}

bool ActiveSetSolver::selectViolated(const Problem& problem, int& slot, int& sigma, double& violation) {
  double best = settings_.feasibility_tolerance;
  slot = -1;
  for (int j = 0; j < n_; ++j) {
    if (slot_state_[j] != kInactive) continue;
    const double below = problem.lb[j] - x_[j];
    const double above = x_[j] - problem.ub[j];
    if (below > best) {
      best = below;
      slot = j;
      sigma = +1;
    } else if (above > best) {
      best = above;
      slot = j;
      sigma = -1;
    }
  }
  if (m_ > 0) Ax_.noalias() = At_.transpose() * x_;
  for (int i = 0; i < m_; ++i) {
    if (slot_state_[n_ + i] != kInactive) continue;
    const double below = (problem.lA[i] - Ax_[i]) / row_norm_[i];
    const double above = (Ax_[i] - problem.uA[i]) / row_norm_[i];
    if (below > best) {
      best = below;
      slot = n_ + i;
      sigma = +1;
    } else if (above > best) {
      best = above;
      slot = n_ + i;
      sigma = -1;
    }
  }
  if (slot < 0) return false;
  violation = sigma * slotValue(problem, slot) - boundOf(problem, slot, sigma);  // s_p < 0
  return true;
}

Status ActiveSetSolver::dualIterations(const Problem& problem) {
  for (;;) {
    int p = -1, sigma = 0;
    double s_p = 0.0;
    if (!selectViolated(problem, p, sigma, s_p)) return Status::Solved;
    const double b_p = boundOf(problem, p, sigma);
    double u_p = 0.0;  // multiplier of the entering constraint, grows along the dual steps
    for (;;) {
      if (iterations_ >= settings_.max_iterations) return Status::MaxIterations;
      const int q = q_;
      computeJtn(problem, p, sigma);
      // r = R⁻¹ d₁
      for (int i = q - 1; i >= 0; --i) {
        double v = d_[i];
        for (int k = i + 1; k < q; ++k) v -= R_(i, k) * r_[k];
        r_[i] = v / R_(i, i);
      }
      const double d1_sq = d_.head(q).squaredNorm();
      const double d2_sq = d_.tail(n_ - q).squaredNorm();
      const double tol = settings_.linear_dependence_tolerance;
      const bool dependent = q >= n_ || !(d2_sq > tol * tol * (d1_sq + d2_sq));
      // partial (dual) step length t₁ and the constraint l that blocks it
      double t1 = kInf;
      int l = -1;
      for (int j = 0; j < q; ++j) {
        if (active_equality_[j] || !(r_[j] > 0.0)) continue;
        const double ratio = std::max(u_[j], 0.0) / r_[j];
        if (ratio < t1) {
          t1 = ratio;
          l = j;
        }
      }
      // full (primal) step length t₂ that makes the entering constraint active
      const double t2 = dependent ? kInf : std::max(-s_p, 0.0) / d2_sq;
      if (t1 == kInf && t2 == kInf) return Status::Infeasible;  // dual unbounded
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) return Status::NumericalFailure;
      if (!dependent) {
        z_.noalias() = J_.rightCols(n_ - q) * d_.tail(n_ - q);
        x_ += t * z_;
      }
      u_.head(q) -= t * r_.head(q);
      u_p += t;
      ++iterations_;
      if (!dependent && t2 <= t1) {
        if (!appendToFactorisation()) return Status::NumericalFailure;  // cannot happen: same test as above
        pushActive(p, sigma, b_p, u_p, false);
        break;
      }
      removeActive(l);
      s_p = sigma * slotValue(problem, p) - b_p;
      if (!std::isfinite(s_p) || !x_.allFinite()) return Status::NumericalFailure;
    }
    if (!x_.allFinite()) return Status::NumericalFailure;
  }
}

void ActiveSetSolver::polish(const Problem& problem) {
  recomputePrimalDual(problem);
  for (int step = 0; step < settings_.refinement_steps; ++step) {
    // r₁ = H x + g − N_W u,  r₂ = N_Wᵀ x − b_W;  correction solves the same KKT system with (g, b) = (r₁, −r₂)
    rhs_g_.noalias() = problem.H * x_;
    rhs_g_ += problem.g;
    for (int j = 0; j < q_; ++j) {
      const int slot = active_slot_[j];
      const double su = active_sigma_[j] * u_[j];
      if (slot < n_) {
        rhs_g_[slot] -= su;
      } else {
        rhs_g_ -= su * At_.col(slot - n_);
      }
      rhs_b_[j] = b_W_[j] - active_sigma_[j] * slotValue(problem, slot);
    }
    solveWorkingSetKkt(rhs_g_, rhs_b_, dx_, du_);
    x_ += dx_;
    u_.head(q_) += du_.head(q_);
  }
  // active bounds hold exactly
  for (int j = 0; j < q_; ++j) {
    const int slot = active_slot_[j];
    if (slot < n_) x_[slot] = active_sigma_[j] * b_W_[j];
  }
}

void ActiveSetSolver::writeResult(const Problem& problem) {
  Result& res = result_;
  res.x = x_;
  res.lambda_x.setZero();
  res.lambda_A.setZero();
  min_inequality_multiplier_ = 0.0;
  double max_multiplier = 0.0;
  for (int j = 0; j < q_; ++j) {
    double u = u_[j];
    max_multiplier = std::max(max_multiplier, std::abs(u));
    if (!active_equality_[j] && u < 0.0) {  // dual feasibility up to round-off: clamp, but remember
      min_inequality_multiplier_ = std::min(min_inequality_multiplier_, u);
      u = 0.0;
    }
    const int slot = active_slot_[j];
    if (slot < n_) {
      res.lambda_x[slot] = active_sigma_[j] * u;
    } else {
      res.lambda_A[slot - n_] = active_sigma_[j] * u;
    }
  }
  max_multiplier_ = max_multiplier;
  tmp_.noalias() = problem.H * x_;
  hx_norm_ = n_ > 0 ? tmp_.lpNorm<Eigen::Infinity>() : 0.0;
  res.objective = 0.5 * x_.dot(tmp_) + problem.g.dot(x_);
  res.kkt = computeKktResiduals(problem, res.x, res.lambda_x, res.lambda_A, tmp_);
}

bool ActiveSetSolver::accepted(const Problem& problem) const {
  const KktResiduals& kkt = result_.kkt;
  const double tol = settings_.acceptance_tolerance;
  const double g_norm = n_ > 0 ? problem.g.lpNorm<Eigen::Infinity>() : 0.0;
  const double x_norm = n_ > 0 ? x_.lpNorm<Eigen::Infinity>() : 0.0;
  if (!std::isfinite(kkt.stationarity) || !std::isfinite(kkt.primal_violation)) return false;
  if (kkt.stationarity > tol * std::max({1.0, g_norm, hx_norm_})) return false;
  if (kkt.primal_violation > tol * std::max(1.0, x_norm)) return false;
  if (min_inequality_multiplier_ < -tol * std::max(1.0, max_multiplier_)) return false;
  return true;
}

}  // namespace jetsim::qp
