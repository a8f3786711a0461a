// Outcome of a QP solve: status code, primal/dual solution and the KKT residuals that certify it.
//
// Multiplier convention (one multiplier per variable and per row; the sign says which side is active):
//
//     H x + g = λ_x + Aᵀ λ_A,
//     λ_x,j > 0  ⇒  x_j = lb_j,     λ_x,j < 0  ⇒  x_j = ub_j,     (same for λ_A,i and (A x)_i ∈ [l_A,i, u_A,i])
//
// i.e. λ = (multiplier of the lower side) − (multiplier of the upper side), both ≥ 0.
#pragma once

#include <Eigen/Core>

#include "jetsim/qp/problem.hpp"

namespace jetsim::qp {

enum class Status {
  Solved,            // KKT point found (unique minimiser, H being positive definite)
  MaxIterations,     // Settings::max_iterations working-set changes without convergence; x is the last iterate
  Infeasible,        // the constraints admit no x (proved by the dual method: the dual is unbounded)
  NumericalFailure,  // H not numerically positive definite, or the iterates lost accuracy / became non-finite
  InvalidProblem,    // Problem::isWellFormed() is false (sizes, NaN, lb > ub …); validate() says why
};

const char* toString(Status status);

/// ∞-norm KKT residuals of (x, λ_x, λ_A) for a Problem, in the problem's own units.
struct KktResiduals {
  double stationarity = 0.0;      // ‖H x + g − λ_x − Aᵀ λ_A‖∞
  double primal_violation = 0.0;  // max(0, lb − x, x − ub, l_A − A x, A x − u_A)  (∞-norm)
  // max_j λ⁺_j (x_j − lb_j) + λ⁻_j (ub_j − x_j), rows alike; ∞ if λ pushes on an infinite bound, so a
  // multiplier of the wrong sign shows up here
  double complementarity = 0.0;
};

struct Result {
  Status status = Status::InvalidProblem;
  Eigen::VectorXd x;         // n: solution (on failure: last iterate, do not use)
  Eigen::VectorXd lambda_x;  // n: bound multipliers (convention above)
  Eigen::VectorXd lambda_A;  // m: row multipliers
  double objective = 0.0;    // ½ xᵀ H x + gᵀ x
  // Working-set changes: constraints added or removed by the dual iterations plus the removals of the warm
  // start (re-factorising the stored working set is not counted; a cold retry after a failed warm start
  // adds its own iterations)
  int iterations = 0;
  int active_constraints = 0;  // size of the final working set (equalities included)
  bool warm_started = false;   // the previous working set was used as the starting point
  KktResiduals kkt;            // residuals of (x, λ_x, λ_A) against the problem data
  double solve_time_us = 0.0;  // wall time of solve() (steady clock), µs

  bool solved() const { return status == Status::Solved; }
};

/// KKT residuals of a candidate primal–dual point. `workspace` must have size n (it receives
/// H x + g − λ_x − Aᵀ λ_A); no allocation.
KktResiduals computeKktResiduals(const Problem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_x,
                                 const Eigen::VectorXd& lambda_A, Eigen::VectorXd& workspace);
/// Same, allocating its own workspace (tests, diagnostics).
KktResiduals computeKktResiduals(const Problem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_x,
                                 const Eigen::VectorXd& lambda_A);

}  // namespace jetsim::qp
