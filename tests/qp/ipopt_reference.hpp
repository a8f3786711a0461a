// Ipopt as the independent reference solver for the QP tests and the QP benchmark.
#pragma once

#include <Eigen/Core>

#include "jetsim/qp/problem.hpp"

namespace jetsim::qp::test_problems {

struct IpoptSolution {
  bool ok = false;
  int status = 0;                         // Ipopt::SolverReturn
  Eigen::VectorXd x, lambda_x, lambda_A;  // multipliers in the convention of result.hpp
};

/// Solves the QP with Ipopt (tol 1e-12, exact constant Hessian, no bound relaxation, no ./ipopt.opt).
IpoptSolution solveWithIpopt(const Problem& problem);

}  // namespace jetsim::qp::test_problems
