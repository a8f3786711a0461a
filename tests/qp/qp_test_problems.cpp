// Random strictly convex QPs and flight-like QP sequences (controller-spec §4.6–§4.7) for the qp tests.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "qp_test_problems.hpp"

namespace jetsim::qp::test_problems {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double uniform(std::mt19937& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}
double gaussian(std::mt19937& rng) {
  return std::normal_distribution<double>(0.0, 1.0)(rng);
}
Eigen::MatrixXd gaussianMatrix(std::mt19937& rng, int rows, int cols) {
  Eigen::MatrixXd M(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) M(i, j) = gaussian(rng);
  return M;
}

}  // namespace

/// H = D (MᵀM/k + δ I) D with k ≥ n rows of M, δ ∈ [0.01, 1], D = diag(10^U(−0.5, 0.5)) (cond ≲ 1e4).
Eigen::MatrixXd randomSpdMatrix(std::mt19937& rng, int n) {
  const int k = n + std::uniform_int_distribution<int>(0, n)(rng);
  const Eigen::MatrixXd M = gaussianMatrix(rng, k, n);
  const double delta = std::pow(10.0, uniform(rng, -2.0, 0.0));
  Eigen::MatrixXd H = M.transpose() * M / k + delta * Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd D(n);
  for (int j = 0; j < n; ++j) D[j] = std::pow(10.0, uniform(rng, -0.5, 0.5));
  H = D.asDiagonal() * H * D.asDiagonal();
  return 0.5 * (H + H.transpose());
}

/// A random feasible strictly convex QP. Box shapes have m = 0 rows. "Far" shapes put the unconstrained
/// minimiser far outside the feasible set, so that many bounds (and rows) are active. Some bounds are
/// infinite, a few variables fixed (lb = ub) and a few rows equalities; rows are built around a point x0
/// inside the box, so the problem is feasible.
/// feasible_point (optional) receives x0.
Problem randomProblem(std::mt19937& rng, int n, int m, Shape shape, Eigen::VectorXd* feasible_point) {
  const bool rows = shape == Shape::Rows || shape == Shape::RowsFar;
  const bool far = shape == Shape::BoxFar || shape == Shape::RowsFar;
  if (!rows) m = 0;
  Problem p(n, m);
  p.H = randomSpdMatrix(rng, n);
  const double g_scale = far ? 30.0 : 1.0;
  for (int j = 0; j < n; ++j) p.g[j] = g_scale * gaussian(rng) * std::sqrt(p.H(j, j));
  int equalities = 0;
  Eigen::VectorXd x0(n);
  for (int j = 0; j < n; ++j) {
    const double centre = uniform(rng, -1.0, 1.0);
    const double kind = uniform(rng, 0.0, 1.0);
    x0[j] = centre;
    if (kind < 0.04 && equalities < n / 3) {
      p.lb[j] = p.ub[j] = centre;
      ++equalities;
      continue;
    }
    p.lb[j] = kind < 0.14 ? -kInf : centre - uniform(rng, 0.1, 2.0);
    p.ub[j] = (kind > 0.14 && kind < 0.24) ? kInf : centre + uniform(rng, 0.1, 2.0);
    if (std::isfinite(p.lb[j]) && std::isfinite(p.ub[j])) x0[j] = uniform(rng, p.lb[j], p.ub[j]);
  }
  for (int i = 0; i < m; ++i) {
    const double scale = std::pow(10.0, uniform(rng, -1.0, 1.0));
    for (int j = 0; j < n; ++j) p.A(i, j) = scale * gaussian(rng);
    const double v = p.A.row(i).dot(x0);
    const double spread = scale * std::sqrt(static_cast<double>(n));
    const double kind = uniform(rng, 0.0, 1.0);
    if (kind < 0.05 && equalities < n / 2) {
      p.lA[i] = p.uA[i] = v;
      ++equalities;
    } else if (kind < 0.40) {
      p.lA[i] = v - spread * uniform(rng, 0.0, 0.5);
    } else if (kind < 0.75) {
      p.uA[i] = v + spread * uniform(rng, 0.0, 0.5);
    } else {
      p.lA[i] = v - spread * uniform(rng, 0.0, 0.5);
      p.uA[i] = v + spread * uniform(rng, 0.0, 0.5);
    }
  }
  if (feasible_point) *feasible_point = x0;
  return p;
}

// ---- flight-like QP (§4.6–§4.7): u = (Ṫ 4, ṡ 23), box bounds only --------------------------------------

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// scaled controller joint limits of §4.7 [deg]: torso (3), left arm (4), right arm (4), left leg (6), right leg (6)
constexpr double kJointMin[23] = {-14, -21, -35, -72, 0,  -28, 12, -72, 0,   -28, 12, -7,
                                  -3,  -14, -20, -6,  -4, -7,  -3, -14, -20, -6,  -4};
constexpr double kJointMax[23] = {49, 21, 35, 8, 128, 64, 84, 8, 128, 64, 84, 16, 18, 14, 0, 6, 4, 16, 18, 14, 0, 6, 4};
constexpr double kInitialPosture[23] = {10, 0, 0, -10, 25, 40, 15, -10, 25, 40, 15, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
constexpr double kThrustMax[4] = {160, 160, 220, 220};

}  // namespace

/// A slowly varying sequence of flight-like QPs: H = W_mom MᵀM + diag(0.01·𝟙₄, 15·𝟙₂₃) + 1e-4 𝟙 with M (6×27)
/// a momentum task [A(q) | Λ_s] that drifts slowly, g = −W_mom Mᵀ L̈* + 5 K_s (s − s_d) (L̈* a smooth random
/// momentum-acceleration demand, mostly in the range of the jets), and the tanh bounds of §4.7 evaluated on drifting
/// thrusts and joints (knees sit on their upper limit, so those bounds are 0). Every problem has slices "T_dot" and
/// "s_dot".
std::vector<Problem> flightLikeSequence(unsigned seed, int length, double demand) {
  std::mt19937 rng(seed);
  Eigen::MatrixXd M(6, 27);
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d a = Eigen::Vector3d(0, 0, 1) + 0.3 * Eigen::Vector3d(gaussian(rng), gaussian(rng), gaussian(rng));
    a.normalize();
    const Eigen::Vector3d r = 0.25 * Eigen::Vector3d(gaussian(rng), gaussian(rng), gaussian(rng));
    M.col(k) << a, r.cross(a);
  }
  M.rightCols(23) = 0.15 * gaussianMatrix(rng, 6, 23);
  const Eigen::MatrixXd M_drift = 0.02 * gaussianMatrix(rng, 6, 27);
  Eigen::VectorXd T(4), s(23), s_d(23);
  for (int k = 0; k < 4; ++k) T[k] = uniform(rng, 40.0, 0.8 * kThrustMax[k]);
  for (int j = 0; j < 23; ++j) {
    s[j] = kInitialPosture[j] * kDeg;
    s_d[j] = std::clamp(s[j] + 0.3 * gaussian(rng), kJointMin[j] * kDeg - 0.1, kJointMax[j] * kDeg + 0.1);
  }
  // demand L̈*(t) = A v(t) + w(t): thrust-rate demand v (4, amplitude `demand`, saturates the ±100 N/s bounds
  // when demand > 100) plus a residual w (6, 10 % of it) that only the joints can produce
  Eigen::Matrix<double, 10, 3> amplitude, frequency, phase;
  for (int i = 0; i < 10; ++i) {
    for (int c = 0; c < 3; ++c) {
      amplitude(i, c) = demand * uniform(rng, 0.2, 0.6) * (i < 4 ? 1.0 : 0.1);
      frequency(i, c) = uniform(rng, 0.1, 1.5);
      phase(i, c) = uniform(rng, 0.0, 2.0 * std::numbers::pi);
    }
  }
  const double Ts = 0.01, W_mom = 10.0;
  std::vector<Problem> sequence;
  sequence.reserve(length);
  for (int step = 0; step < length; ++step) {
    const double t = step * Ts;
    Problem p(27, 0);
    p.addSlice("T_dot", 0, 4);
    p.addSlice("s_dot", 4, 23);
    const Eigen::MatrixXd M_t = M + std::sin(0.5 * t) * M_drift;
    Eigen::Matrix<double, 10, 1> signal;
    for (int i = 0; i < 10; ++i) {
      signal[i] = 0.0;
      for (int c = 0; c < 3; ++c)
        signal[i] += amplitude(i, c) * std::sin(2.0 * std::numbers::pi * frequency(i, c) * t + phase(i, c));
    }
    const Eigen::Matrix<double, 6, 1> L_ddot_star = M_t.leftCols(4) * signal.head(4) + signal.tail(6);
    p.H = W_mom * M_t.transpose() * M_t;
    p.H.diagonal().head(4).array() += 0.01;
    p.H.diagonal().tail(23).array() += 15.0;
    p.H.diagonal().array() += 1e-4;
    p.H = 0.5 * (p.H + p.H.transpose()).eval();
    p.g = -W_mom * M_t.transpose() * L_ddot_star;
    for (int j = 0; j < 23; ++j) {
      const double K_s = (j < 3 || j >= 11) ? 2.0 : 4.0 / 3.0;
      p.g[4 + j] += 5.0 * K_s * (s[j] - s_d[j]);
    }
    for (int k = 0; k < 4; ++k) {
      p.lb[k] = -100.0 * std::tanh(2.0 * T[k]);
      p.ub[k] = 100.0 * std::tanh(2.0 * (kThrustMax[k] - T[k]));
    }
    for (int j = 0; j < 23; ++j) {
      p.lb[4 + j] = -0.785398 * std::tanh(5.0 * (s[j] - kJointMin[j] * kDeg));
      p.ub[4 + j] = 0.785398 * std::tanh(5.0 * (kJointMax[j] * kDeg - s[j]));
    }
    sequence.push_back(std::move(p));
    // slow drift of the measured state (independent of the QP solution, so the sequence is fixed)
    for (int k = 0; k < 4; ++k) T[k] = std::clamp(T[k] + Ts * 20.0 * gaussian(rng), 1.0, kThrustMax[k] - 1.0);
    for (int j = 0; j < 23; ++j)
      s[j] = std::clamp(s[j] + Ts * 0.05 * gaussian(rng), kJointMin[j] * kDeg, kJointMax[j] * kDeg);
  }
  return sequence;
}

/// A random feasible QP and `length − 1` slightly perturbed copies (g, bounds, row bounds, H drift by
/// `relative` of their size per step): the sequence for the warm-start tests with rows.
std::vector<Problem> perturbedSequence(unsigned seed, int n, int m, int length, double relative) {
  std::mt19937 rng(seed);
  Eigen::VectorXd x0;
  Problem p = randomProblem(rng, n, m, Shape::RowsFar, &x0);
  const Eigen::MatrixXd E = randomSpdMatrix(rng, n);
  const Eigen::VectorXd Ax0 = p.A * x0;
  std::vector<Problem> sequence;
  sequence.reserve(length);
  // bounds move, but never across x0, so every problem stays feasible
  for (int step = 0; step < length; ++step) {
    sequence.push_back(p);
    for (int j = 0; j < n; ++j) {
      p.g[j] += relative * 30.0 * gaussian(rng) * std::sqrt(p.H(j, j));
      if (p.lb[j] != p.ub[j]) {
        const double shift = relative * gaussian(rng);
        if (std::isfinite(p.lb[j])) p.lb[j] = std::min(p.lb[j] + shift, x0[j]);
        if (std::isfinite(p.ub[j])) p.ub[j] = std::max(p.ub[j] + shift, x0[j]);
      }
    }
    for (int i = 0; i < m; ++i) {
      if (p.lA[i] != p.uA[i]) {
        const double shift = relative * p.A.row(i).norm() * gaussian(rng);
        if (std::isfinite(p.lA[i])) p.lA[i] = std::min(p.lA[i] + shift, Ax0[i]);
        if (std::isfinite(p.uA[i])) p.uA[i] = std::max(p.uA[i] + shift, Ax0[i]);
      }
    }
    p.H += relative * E;
  }
  return sequence;
}

}  // namespace jetsim::qp::test_problems
