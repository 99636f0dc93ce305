#include "reference/qp_ipopt.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>

#include "reference/transcription.h"  // IpoptStatusName

namespace ecovil::reference {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// g(x) = A x with g_L = -inf, g_U = b; f = 1/2 x'Hx + g'x. Jacobian dense (A), Hessian the lower
// triangle of H; both constant.
class QpTnlp final : public Ipopt::TNLP {
 public:
  explicit QpTnlp(const control::QpProblem& p) : p_(p) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.num_vars;
    m = p_.num_constraints;
    nnz_jac_g = n * m;
    nnz_h_lag = n * (n + 1) / 2;
    index_style = TNLP::C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -1e20;  // below nlp_lower_bound_inf: free
      x_u[i] = 1e20;
    }
    for (Index r = 0; r < m; ++r) {
      g_l[r] = -1e20;
      g_u[r] = p_.bounds(r);
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (init_x) std::fill(x, x + n, 0.0);
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& obj) override {
    obj = 0.0;
    for (Index i = 0; i < n; ++i) {
      double hx = 0.0;
      for (Index k = 0; k < n; ++k) hx += H(i, k) * x[k];
      obj += x[i] * (0.5 * hx + p_.gradient(i));
    }
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    for (Index i = 0; i < n; ++i) {
      double hx = 0.0;
      for (Index k = 0; k < n; ++k) hx += H(i, k) * x[k];
      grad[i] = hx + p_.gradient(i);
    }
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    for (Index r = 0; r < m; ++r) {
      double v = 0.0;
      for (Index k = 0; k < n; ++k) v += p_.constraints(r, k) * x[k];
      g[r] = v;
    }
    return true;
  }
  bool eval_jac_g(Index n, const Number*, bool, Index m, Index, Index* i_row, Index* j_col,
                  Number* values) override {
    Index e = 0;
    for (Index r = 0; r < m; ++r) {
      for (Index k = 0; k < n; ++k, ++e) {
        if (values == nullptr) {
          i_row[e] = r;
          j_col[e] = k;
        } else {
          values[e] = p_.constraints(r, k);
        }
      }
    }
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* i_row, Index* j_col, Number* values) override {
    Index e = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index k = 0; k <= i; ++k, ++e) {
        if (values == nullptr) {
          i_row[e] = i;
          j_col[e] = k;
        } else {
          values[e] = obj_factor * H(i, k);
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
  }

  const std::vector<double>& x() const { return x_; }

 private:
  double H(Index i, Index k) const { return p_.hessian(std::max(i, k), std::min(i, k)); }
  const control::QpProblem& p_;
  std::vector<double> x_;
};

}  // namespace

QpIpoptResult SolveQpWithIpopt(const control::QpProblem& problem, const QpIpoptOptions& options) {
  QpIpoptResult result;
  if (problem.num_vars <= 0 || problem.num_constraints < 0) return result;
  Ipopt::SmartPtr<QpTnlp> nlp = new QpTnlp(problem);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", options.tol);
  app->Options()->SetNumericValue("constr_viol_tol", options.constr_viol_tol);
  app->Options()->SetIntegerValue("max_iter", options.max_iter);
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  // No bound relaxation: with slack weights up to 1e10 a 1e-8 relaxation moves the cost by 1e2.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  if (options.expect_infeasible) app->Options()->SetStringValue("expect_infeasible_problem", "yes");
  if (!options.gradient_scaling) app->Options()->SetStringValue("nlp_scaling_method", "none");
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    result.ipopt_status = "Initialize_Failed";
    result.status = core::SolveStatus::kNumericalError;
    return result;
  }
  const Ipopt::ApplicationReturnStatus s = app->OptimizeTNLP(nlp);
  result.ipopt_status = IpoptStatusName(static_cast<int>(s));
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      result.status = core::SolveStatus::kSolved;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      result.status = core::SolveStatus::kInfeasible;
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
      result.status = core::SolveStatus::kMaxIterations;
      break;
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Invalid_Number_Detected:
      result.status = core::SolveStatus::kInvalidInput;
      break;
    default:
      result.status = core::SolveStatus::kNumericalError;
  }
  if (Ipopt::IsValid(app->Statistics())) result.iterations = app->Statistics()->IterationCount();
  result.x = nlp->x();
  if (static_cast<int>(result.x.size()) == problem.num_vars) {
    Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(result.x.data(), problem.num_vars);
    result.objective = problem.Objective(xv);
    result.max_violation = problem.MaxViolation(xv);
  }
  return result;
}

}  // namespace ecovil::reference
