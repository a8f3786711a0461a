// Description of a dense, strictly convex quadratic program, kept apart from any solver (house rule 5):
//
//     minimise    ½ xᵀ H x + gᵀ x                    x ∈ Rⁿ
//     subject to  lb  ≤ x   ≤ ub                     (entries may be ±∞; lb_j = ub_j fixes x_j)
//                 l_A ≤ A x ≤ u_A                    A ∈ R^{m×n}, m ≥ 0 (rows may be one-sided or equalities)
//
// with H symmetric positive definite. This is the shape of the flight QP of controller-spec §4.6–§4.7
// (27 variables u = (Ṫ 4, ṡ 23), box bounds only) and of the take-off QP of §4.11 (39 variables plus
// friction-cone rows). Named slices of the decision vector (e.g. "T_dot" = [0, 4), "s_dot" = [4, 27))
// let the builder of the problem and the reader of the solution address blocks by name.
//
// Storage is allocated by resize(); filling the members afterwards does not allocate.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace jetsim::qp {

/// A named contiguous block [offset, offset + size) of the decision vector.
struct Slice {
  std::string name;
  int offset = 0;
  int size = 0;
};

struct Problem {
  Eigen::MatrixXd H;   // n×n, symmetric positive definite (the solver reads the lower triangle)
  Eigen::VectorXd g;   // n
  Eigen::VectorXd lb;  // n, −∞ allowed
  Eigen::VectorXd ub;  // n, +∞ allowed
  Eigen::MatrixXd A;   // m×n
  Eigen::VectorXd lA;  // m, −∞ allowed
  Eigen::VectorXd uA;  // m, +∞ allowed

  Problem() = default;
  Problem(int n, int m) { resize(n, m); }

  /// Allocates every member for n variables and m rows and resets the data (see resetData()).
  /// Slices are kept.
  void resize(int n, int m);
  /// H = 0, g = 0, A = 0, all bounds ±∞ (unconstrained); sizes unchanged, no allocation.
  void resetData();

  int n() const { return n_; }  // number of variables
  int m() const { return m_; }  // number of rows of A

  /// Names the block [offset, offset + size) of x. Throws InputError on a duplicate name or a block
  /// outside [0, n). Allocates (call it at set-up time).
  void addSlice(std::string name, int offset, int size);
  /// The slice called name; throws InputError if there is none.
  const Slice& slice(std::string_view name) const;
  bool hasSlice(std::string_view name) const;
  const std::vector<Slice>& slices() const { return slices_; }
  /// v.segment of the named slice (v is any n-vector: x, g, lb, ub, a multiplier vector …).
  template <typename Vector>
  auto segment(Vector& v, std::string_view name) const {
    const Slice& s = slice(name);
    return v.segment(s.offset, s.size);
  }

  /// Throws InputError (with the offending member, index and value) on: member sizes that differ from
  /// (n, m); NaN or ±∞ in H, g, A; NaN bounds; lb = +∞, ub = −∞, lb > ub, lA > uA; H not symmetric
  /// (|H_ij − H_ji| > 1e-9·max(1, max|H|)); slices outside [0, n). Positive definiteness is not
  /// checked here (the solver reports it as NumericalFailure).
  void validate() const;
  /// Non-throwing, non-allocating form of the size/NaN/ordering checks of validate() (symmetry is not
  /// checked), used by the solver before it touches the data.
  bool isWellFormed() const noexcept;

 private:
  int n_ = 0;
  int m_ = 0;
  std::vector<Slice> slices_;
};

}  // namespace jetsim::qp
