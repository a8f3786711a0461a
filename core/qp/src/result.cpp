// Status names and KKT residuals (convention in result.hpp).
#include "jetsim/qp/result.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jetsim::qp {

const char* toString(Status status) {
  switch (status) {
    case Status::Solved:
      return "Solved";
    case Status::MaxIterations:
      return "MaxIterations";
    case Status::Infeasible:
      return "Infeasible";
    case Status::NumericalFailure:
      return "NumericalFailure";
    case Status::InvalidProblem:
      return "InvalidProblem";
  }
  return "Unknown";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Violation and complementarity of one value v with bounds [lo, hi] and multiplier λ (λ > 0: lower side).
void accumulate(double v, double lo, double hi, double lambda, double& violation, double& complementarity) {
  violation = std::max({violation, lo - v, v - hi});
  double c = 0.0;
  if (lambda > 0.0) c = (lo == -kInf) ? kInf : lambda * std::abs(v - lo);
  if (lambda < 0.0) c = (hi == kInf) ? kInf : -lambda * std::abs(hi - v);
  complementarity = std::max(complementarity, c);
}

}  // namespace

KktResiduals computeKktResiduals(const Problem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_x,
                                 const Eigen::VectorXd& lambda_A, Eigen::VectorXd& workspace) {
  KktResiduals kkt;
  const Eigen::Index n = problem.H.rows();
  const Eigen::Index m = problem.A.rows();
  workspace.noalias() = problem.H * x;
  workspace += problem.g - lambda_x;
  workspace.noalias() -= problem.A.transpose() * lambda_A;
  kkt.stationarity = n > 0 ? workspace.lpNorm<Eigen::Infinity>() : 0.0;
  for (Eigen::Index j = 0; j < n; ++j)
    accumulate(x[j], problem.lb[j], problem.ub[j], lambda_x[j], kkt.primal_violation, kkt.complementarity);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double v = problem.A.row(i).dot(x);
    accumulate(v, problem.lA[i], problem.uA[i], lambda_A[i], kkt.primal_violation, kkt.complementarity);
  }
  return kkt;
}

KktResiduals computeKktResiduals(const Problem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda_x,
                                 const Eigen::VectorXd& lambda_A) {
  Eigen::VectorXd workspace(problem.H.rows());
  return computeKktResiduals(problem, x, lambda_x, lambda_A, workspace);
}

}  // namespace jetsim::qp
