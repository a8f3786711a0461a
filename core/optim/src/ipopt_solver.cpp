// Ipopt front end of the reference generator (controller-spec §6.5, ported from fmincon's interior point to
// Ipopt with a limited-memory quasi-Newton Hessian). The only file of jetsim that includes Ipopt headers.
//
// Options: limited-memory Hessian, adaptive barrier update (monotone needed up to 1100 iterations on one case),
// no bound relaxation (the returned point satisfies every bound and collision constraint exactly, not within
// 1e-8), tol 1e-8, constr_viol_tol 1e-9, MUMPS, no options file.
// Scaling (user-scaling): the objective by 1 / f(x₀) (the manipulability term is ~1e-11 in SI units); the
// collision constraints by 1 / ρ², so that they read (distance / ρ)² − 1 in dimensionless units; the balance
// rows in N and N·m; variables unscaled except the thrusts (by 1 / 100 N, so that a unit step is comparable
// with 1 rad).
#include <unistd.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "jetsim/optim/reference_generator.hpp"

namespace jetsim::optim {

namespace {

using Ipopt::Index;
using Ipopt::Number;

const char* statusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "Unknown";
}

/// The NLP as an Ipopt TNLP, with the balance constraint lifted: z = (x, v) with v ∈ R⁶ and
///   L̇(x) − v = 0  (6 equalities),   ‖v‖² ≤ ε,   collision rows as in ReferenceProblem.
/// The feasible set in x is exactly {‖L̇(x)‖² ≤ ε}, but the Lagrangian no longer carries the large Gauss–Newton
/// curvature 2 λ ∂L̇ᵀ∂L̇ of the squared norm, which the limited-memory Hessian learns poorly (without the lift
/// Ipopt ran into its iteration limit on every case). Counts evaluations and keeps the final point.
class ReferenceTnlp : public Ipopt::TNLP {
 public:
  ReferenceTnlp(ReferenceProblem& p, const Eigen::VectorXd& start) : p_(p), start_(start), nx_(p.nx()) {
    // Ipopt rows: 0..5 lift, 6 ball, then the problem's rows 1.. (collisions), same columns.
    const int L = kLift;
    for (const auto& [r, c] : p_.jacobianStructure())
      if (r == 0) balance_cols_.push_back(c);
    for (int i = 0; i < L; ++i) {
      for (int c : balance_cols_) structure_.emplace_back(i, c);
      structure_.emplace_back(i, nx_ + i);
    }
    for (int i = 0; i < L; ++i) structure_.emplace_back(L, nx_ + i);
    for (const auto& [r, c] : p_.jacobianStructure())
      if (r > 0) structure_.emplace_back(r + L, c);
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = nx_ + kLift;
    m = p_.ng() + kLift;
    nnz_jac_g = static_cast<Index>(structure_.size());
    nnz_h_lag = 0;  // limited-memory Hessian
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (int i = 0; i < nx_; ++i) {
      x_l[i] = p_.lower()[i];
      x_u[i] = p_.upper()[i];
    }
    for (int i = 0; i < kLift; ++i) {
      x_l[nx_ + i] = -2e19;
      x_u[nx_ + i] = 2e19;
      g_l[i] = g_u[i] = 0.0;
    }
    g_l[kLift] = p_.constraintLower()[0];
    g_u[kLift] = p_.constraintUpper()[0];
    for (Index i = kLift + 1; i < m; ++i) {
      g_l[i] = p_.constraintLower()[i - kLift];
      g_u[i] = p_.constraintUpper()[i - kLift];
    }
    return true;
  }
  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n, Number* x_scaling, bool& use_g_scaling,
                              Index m, Number* g_scaling) override {
    const double f0 = p_.objective(p_.x0());
    obj_scaling = f0 > 0.0 ? 1.0 / f0 : 1.0;
    use_x_scaling = true;
    for (Index i = 0; i < n; ++i) x_scaling[i] = (i >= p_.thrustOffset() && i < nx_) ? 0.01 : 1.0;
    use_g_scaling = true;
    const std::vector<double> rho2 = p_.constraintRadiusSquared();
    for (Index i = 0; i <= kLift; ++i) g_scaling[i] = 1.0;
    for (Index i = kLift + 1; i < m; ++i) g_scaling[i] = 1.0 / rho2[i - kLift];
    return true;
  }
  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (!init_x) return true;
    for (int i = 0; i < nx_; ++i) x[i] = start_[i];
    const Vec6 L_dot = p_.momentumRate(start_);
    for (int i = 0; i < kLift; ++i) x[nx_ + i] = L_dot[i];
    return true;
  }
  bool eval_f(Index, const Number* z, bool, Number& f) override {
    ++objective_evaluations;
    f = p_.objective(Eigen::Map<const Eigen::VectorXd>(z, nx_));
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* z, bool, Number* grad) override {
    ++gradient_evaluations;
    p_.objectiveGradient(Eigen::Map<const Eigen::VectorXd>(z, nx_), grad_);
    for (int i = 0; i < nx_; ++i) grad[i] = grad_[i];
    for (int i = 0; i < kLift; ++i) grad[nx_ + i] = 0.0;
    return grad_.allFinite();
  }
  bool eval_g(Index, const Number* z, bool, Index m, Number* g) override {
    ++constraint_evaluations;
    const Eigen::Map<const Eigen::VectorXd> x(z, nx_);
    const Eigen::Map<const Vec6> v(z + nx_);
    const Vec6 L_dot = p_.momentumRate(x);
    p_.constraints(x, g_);
    for (int i = 0; i < kLift; ++i) g[i] = L_dot[i] - v[i];
    g[kLift] = v.squaredNorm();
    for (Index i = kLift + 1; i < m; ++i) g[i] = g_[i - kLift];
    return g_.allFinite();
  }
  bool eval_jac_g(Index, const Number* z, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {
        iRow[e] = structure_[e].first;
        jCol[e] = structure_[e].second;
      }
      return true;
    }
    ++jacobian_evaluations;
    const Eigen::Map<const Eigen::VectorXd> x(z, nx_);
    const Eigen::Map<const Vec6> v(z + nx_);
    p_.momentumRateJacobian(x, dL_);
    p_.constraintJacobian(x, J_);
    Index e = 0;
    for (int i = 0; i < kLift; ++i) {
      for (int c : balance_cols_) values[e++] = dL_(i, c);
      values[e++] = -1.0;
    }
    for (int i = 0; i < kLift; ++i) values[e++] = 2.0 * v[i];
    for (; e < nele; ++e) values[e] = J_(structure_[e].first - kLift, structure_[e].second);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index, const Number* z, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    x_ = Eigen::Map<const Eigen::VectorXd>(z, nx_);
    objective = obj;
  }

  const Eigen::VectorXd& x() const { return x_; }
  int objective_evaluations = 0, gradient_evaluations = 0, constraint_evaluations = 0, jacobian_evaluations = 0;
  double objective = 0.0;

 private:
  static constexpr int kLift = 6;
  ReferenceProblem& p_;
  Eigen::VectorXd start_;
  int nx_ = 0;
  std::vector<int> balance_cols_;
  std::vector<std::pair<int, int>> structure_;
  Eigen::VectorXd x_, g_, grad_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> dL_;
  Eigen::MatrixXd J_;
};

Ipopt::SmartPtr<Ipopt::IpoptApplication> makeApplication(const ReferenceSettings& s) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(true);
  auto& o = *app->Options();
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("print_level", s.print_level);
  o.SetStringValue("hessian_approximation", "limited-memory");
  o.SetStringValue("nlp_scaling_method", "user-scaling");
  o.SetStringValue("linear_solver", "mumps");
  o.SetNumericValue("tol", s.tolerance);
  o.SetNumericValue("constr_viol_tol", s.constraint_tolerance);
  o.SetIntegerValue("max_iter", s.max_iterations);
  o.SetStringValue("honor_original_bounds", "yes");
  o.SetStringValue("mu_strategy", "adaptive");
  // No relaxation of the bounds (variables and constraints): the solution is strictly feasible.
  o.SetNumericValue("bound_relax_factor", 0.0);
  return app;
}

}  // namespace

ReferenceSolution solveReference(ReferenceProblem& problem) {
  ReferenceSolution sol;
  sol.manipulability_initial = problem.manipulability(problem.x0());
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = makeApplication(problem.settings());
  std::istringstream no_options_file;  // never read ./ipopt.opt
  Ipopt::ApplicationReturnStatus st = app->Initialize(no_options_file);
  Ipopt::SmartPtr<ReferenceTnlp> nlp = new ReferenceTnlp(problem, problem.x0());
  const auto t0 = std::chrono::steady_clock::now();
  if (st == Ipopt::Solve_Succeeded) st = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  sol.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sol.status = statusName(st);
  sol.success = st == Ipopt::Solve_Succeeded;
  if (Ipopt::IsValid(app->Statistics())) sol.iterations = app->Statistics()->IterationCount();
  sol.objective_evaluations = nlp->objective_evaluations;
  sol.gradient_evaluations = nlp->gradient_evaluations;
  sol.constraint_evaluations = nlp->constraint_evaluations;
  sol.jacobian_evaluations = nlp->jacobian_evaluations;
  sol.x = nlp->x().size() == problem.nx() ? nlp->x() : problem.x0();
  sol.objective = problem.objective(sol.x);
  sol.L_dot = problem.momentumRate(sol.x);
  sol.manipulability_final = problem.manipulability(sol.x);
  const auto [self, cone] = problem.minimumClearances(sol.x);
  sol.self_collision_min_m = self;
  sol.exhaust_cone_min_m = cone;
  return sol;
}

int ipoptDerivativeCheckErrors(ReferenceProblem& problem, const Eigen::VectorXd& x, double tolerance) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = makeApplication(problem.settings());
  auto& o = *app->Options();
  o.SetStringValue("derivative_test", "first-order");
  o.SetNumericValue("derivative_test_tol", tolerance);
  o.SetStringValue("derivative_test_print_all", "no");
  o.SetIntegerValue("max_iter", 0);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("jetsim_derivative_check_" + std::to_string(::getpid()) + ".txt"))
          .string();
  o.SetStringValue("output_file", path);
  o.SetIntegerValue("file_print_level", 5);
  std::istringstream no_options_file;
  if (app->Initialize(no_options_file) != Ipopt::Solve_Succeeded) return -1;
  Ipopt::SmartPtr<ReferenceTnlp> nlp = new ReferenceTnlp(problem, x);
  app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  app = nullptr;  // closes the output file
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(path);
  const std::string report = text.str();
  if (report.find("No errors detected by derivative checker") != std::string::npos) return 0;
  std::smatch m;
  if (std::regex_search(report, m, std::regex("Derivative checker detected ([0-9]+) error"))) return std::stoi(m[1]);
  return -1;
}

}  // namespace jetsim::optim
