// Dense dual active-set solver for strictly convex QPs (qp::Problem), used for the 100 Hz flight QP of
// controller-spec §4.6–§4.9 in place of qpOASES (no QP library is packaged in Debian).
//
// Method: D. Goldfarb and A. Idnani, "A numerically stable dual method for solving strictly convex
// quadratic programs", Mathematical Programming 27 (1983) 1–33. Every finite bound and every finite
// side of a row is a constraint nᵀx ≥ b (lb_j ≤ x_j, −x_j ≥ −ub_j, a_iᵀx ≥ l_A,i, −a_iᵀx ≥ −u_A,i);
// lb_j = ub_j and l_A,i = u_A,i are equalities. Starting from the unconstrained minimiser −H⁻¹g, the
// method keeps x optimal on the working set W with non-negative multipliers (dual feasibility) and
// repeatedly adds the most violated constraint, taking partial dual steps that drop blocking
// constraints, until x is primal feasible. The factorisation is H = L Lᵀ (Cholesky, once per solve)
// and L⁻¹ N_W = Q [R; 0]; the solver stores J = L⁻ᵀ Q and the upper-triangular R and updates both when
// a constraint enters W (one Householder reflection of J₂) or leaves it (Givens rotations), §3–§4 of
// the paper.
//
// Warm start: the working set of the last successful solve (same n, m) is factorised first, the
// equality-constrained minimiser and its multipliers are computed in closed form
//     x = J₁ R⁻ᵀ b_W − J₂ J₂ᵀ g,        u = R⁻¹ (R⁻ᵀ b_W + J₁ᵀ g),
// constraints with negative multipliers are removed one at a time (each counted as an iteration), and
// the dual iterations continue from that dual-feasible point. The minimiser is unique, so the answer
// is the same as from a cold start; a warm solve that does not end Solved is retried cold.
// At the end the KKT system of the final working set is re-solved with one step of iterative
// refinement, active bounds are set exactly, and the residuals are measured on the original data.
//
// solve() never throws and does not allocate once the solver has the problem's size (constructor or
// resize(), or the first solve of that size).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "jetsim/qp/problem.hpp"
#include "jetsim/qp/result.hpp"

namespace jetsim::qp {

struct Settings {
  /// Maximum working-set changes (constraint additions + removals) per solve. qpOASES in the original
  /// controller is given 100 (§4.9); a dual active-set method needs about one per active constraint.
  int max_iterations = 1000;
  /// A constraint counts as violated when b − nᵀx exceeds this, with rows scaled to unit norm (units of x).
  double feasibility_tolerance = 1e-9;
  /// A new constraint is linearly dependent on W when the part of L⁻¹n orthogonal to L⁻¹N_W has norm
  /// ≤ this times ‖L⁻¹n‖ (then only a dual step is taken; if nothing can be dropped: Infeasible).
  double linear_dependence_tolerance = 1e-10;
  /// Cholesky pivots must exceed this times max(1, max_j H_jj); otherwise NumericalFailure.
  double pivot_tolerance = 1e-14;
  /// Steps of iterative refinement of the final working-set KKT system (0 = none).
  int refinement_steps = 1;
  /// Acceptance test after a solve: stationarity ≤ tol·max(1, ‖g‖∞, ‖Hx‖∞) and primal violation ≤
  /// tol·max(1, ‖x‖∞); a warm solve that fails it is retried cold, a cold one returns NumericalFailure.
  double acceptance_tolerance = 1e-6;

  /// Throws InputError naming the field if a value is out of range.
  void validate() const;
};

class ActiveSetSolver {
 public:
  /// Throws InputError if settings are invalid.
  explicit ActiveSetSolver(const Settings& settings = {});
  /// Preallocates for n variables and m rows.
  ActiveSetSolver(int n, int m, const Settings& settings = {});

  /// Allocates the workspace for n variables and m rows and forgets the warm-start working set.
  void resize(int n, int m);
  int n() const { return n_; }
  int m() const { return m_; }

  /// Solves the problem. warm_start = true starts from the working set of the last successful solve
  /// when it had the same size (otherwise cold). Never throws; the returned reference stays valid until
  /// the next call. If the size differs from the preallocated one the workspace is resized (allocates).
  const Result& solve(const Problem& problem, bool warm_start = true) noexcept;
  const Result& result() const { return result_; }

  /// Forget the stored working set: the next solve starts cold.
  void clearWarmStart() { warm_count_ = -1; }
  bool hasWarmStart() const { return warm_count_ >= 0; }

  const Settings& settings() const { return settings_; }
  /// Throws InputError if settings are invalid.
  void setSettings(const Settings& settings);

 private:
  // Slot k ∈ [0, n) is the bound pair of x_k, slot n + i the side pair of row i. An active constraint
  // is (slot, σ) with normal σ·e_k or σ·a_i (σ = +1 lower side, −1 upper side) and right-hand side b.
  enum SlotState : signed char {
    kInactive = 0,
    kLowerActive = 1,
    kUpperActive = -1,
    kEqualityActive = 2,
    kEqualityRedundant = 3
  };

  Status solveFrom(const Problem& problem, bool use_warm_set);
  bool factorise(const Problem& problem);
  void loadData(const Problem& problem);
  Status addEqualities(const Problem& problem);
  void addWarmInequalities(const Problem& problem);
  Status removeNegativeMultipliers(const Problem& problem);
  Status dualIterations(const Problem& problem);
  bool selectViolated(const Problem& problem, int& slot, int& sigma, double& violation);
  void polish(const Problem& problem);
  void writeResult(const Problem& problem);
  bool accepted(const Problem& problem) const;

  // primitives on the factorisation
  void computeJtn(const Problem& problem, int slot, int sigma);  // d = Jᵀ n
  double slotValue(const Problem& problem, int slot) const;      // e_kᵀ x or a_iᵀ x
  double boundOf(const Problem& problem, int slot, int sigma) const;
  bool appendToFactorisation();  // W ← W ∪ {n} using d = Jᵀn; false (nothing changed) if n depends on W
  void pushActive(int slot, int sigma, double b, double u, bool equality);
  void removeActive(int position);
  void solveWorkingSetKkt(const Eigen::VectorXd& rhs_g, const Eigen::VectorXd& rhs_b, Eigen::VectorXd& x,
                          Eigen::VectorXd& u);  // x = J₁R⁻ᵀb − J₂J₂ᵀg, u = R⁻¹(R⁻ᵀb + J₁ᵀg)
  void recomputePrimalDual(const Problem& problem);

  Settings settings_;
  int n_ = -1;
  int m_ = -1;

  Eigen::MatrixXd L_;   // Cholesky factor of H (lower)
  Eigen::MatrixXd J_;   // L⁻ᵀ Q
  Eigen::MatrixXd R_;   // upper triangular, leading q×q block used
  Eigen::MatrixXd At_;  // Aᵀ (n×m): rows of A as contiguous columns
  Eigen::VectorXd row_norm_;
  Eigen::VectorXd x_;
  Eigen::VectorXd Ax_;
  Eigen::VectorXd d_, z_, r_, w_, tmp_;
  Eigen::VectorXd u_;    // multipliers of W (size n)
  Eigen::VectorXd b_W_;  // right-hand sides of W (size n)
  Eigen::VectorXd rhs_g_, rhs_b_, dx_, du_;
  Eigen::VectorXd householder_, householder_w_;  // reflection vector v and J₂ v
  std::vector<int> active_slot_;
  std::vector<signed char> active_sigma_;
  std::vector<unsigned char> active_equality_;
  std::vector<signed char> slot_state_;  // n + m
  int q_ = 0;                            // |W|
  int iterations_ = 0;
  double min_inequality_multiplier_ = 0.0;  // before clamping, for the acceptance test
  double max_multiplier_ = 0.0;
  double hx_norm_ = 0.0;  // ‖H x‖∞

  std::vector<int> warm_slot_;  // working set of the last successful solve (inequalities)
  std::vector<signed char> warm_sigma_;
  int warm_count_ = -1;  // −1: none

  Result result_;
};

using Solver = ActiveSetSolver;

}  // namespace jetsim::qp
