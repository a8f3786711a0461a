// Ipopt as the independent reference for the QP solver (tests and benchmark): the QP as a TNLP with a
// dense Jacobian A and the dense lower triangle of H, tight tolerances, no options file.
#include "ipopt_reference.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace jetsim::qp::test_problems {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Ipopt reference: the QP as a TNLP (dense Jacobian A, dense lower triangle of H) ---------------------

class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const Problem& problem, IpoptSolution& out) : p_(problem), out_(out) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.n();
    m = p_.m();
    nnz_jac_g = p_.n() * p_.m();
    nnz_h_lag = p_.n() * (p_.n() + 1) / 2;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    for (int j = 0; j < n; ++j) {
      x_l[j] = std::isfinite(p_.lb[j]) ? p_.lb[j] : -1e20;
      x_u[j] = std::isfinite(p_.ub[j]) ? p_.ub[j] : 1e20;
    }
    for (int i = 0; i < m; ++i) {
      g_l[i] = std::isfinite(p_.lA[i]) ? p_.lA[i] : -1e20;
      g_u[i] = std::isfinite(p_.uA[i]) ? p_.uA[i] : 1e20;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    for (int j = 0; j < n; ++j) {
      const double lo = std::isfinite(p_.lb[j]) ? p_.lb[j] : -kInf;
      const double hi = std::isfinite(p_.ub[j]) ? p_.ub[j] : kInf;
      x[j] = std::clamp(0.0, lo, hi);
    }
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    obj_value = 0.5 * v.dot(p_.H * v) + p_.g.dot(v);
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(grad_f, n) = p_.H * v + p_.g;
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(g, m) = p_.A * v;
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    int e = 0;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j, ++e) {
        if (values) {
          values[e] = p_.A(i, j);
        } else {
          iRow[e] = i;
          jCol[e] = j;
        }
      }
    }
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    int e = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j, ++e) {
        if (values) {
          values[e] = obj_factor * p_.H(i, j);
        } else {
          iRow[e] = i;
          jCol[e] = j;
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number*, const Ipopt::Number* lambda,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    out_.status = static_cast<int>(status);
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    // Ipopt: ∇f + Aᵀλ − z_L + z_U = 0  ⇒  λ_x = z_L − z_U, λ_A = −λ
    out_.lambda_x = Eigen::Map<const Eigen::VectorXd>(z_L, n) - Eigen::Map<const Eigen::VectorXd>(z_U, n);
    out_.lambda_A = -Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

 private:
  const Problem& p_;
  IpoptSolution& out_;
};

Ipopt::SmartPtr<Ipopt::IpoptApplication> makeIpopt() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetIntegerValue("max_iter", 1000);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);  // no relaxation of the bounds by 1e-8
  // "" = read no ./ipopt.opt from the working directory (it would override the options above)
  if (app->Initialize("") != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialize");
  return app;
}

}  // namespace

IpoptSolution solveWithIpopt(const Problem& problem) {
  static Ipopt::SmartPtr<Ipopt::IpoptApplication> app = makeIpopt();
  IpoptSolution solution;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new QpTnlp(problem, solution);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  solution.ok = (status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level) &&
                solution.x.size() == problem.n();
  return solution;
}

}  // namespace jetsim::qp::test_problems
