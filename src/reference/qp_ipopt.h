#pragma once
// Reference solver for the dense QP of the control layer (control/qp_solver.h): the same
//   minimise 1/2 x'Hx + g'x  s.t.  A x <= b
// through Ipopt 3.11 (TNLP with exact, constant derivatives). Offline verification only: it
// allocates and is never called from the control loop.

#include <string>
#include <vector>

#include "control/qp_solver.h"
#include "core/status.h"

namespace ecovil::reference {

struct QpIpoptOptions {
  double tol = 1e-12;             // Ipopt "tol"
  double constr_viol_tol = 1e-9;  // Ipopt "constr_viol_tol"
  int max_iter = 3000;
  int print_level = 0;
  bool gradient_scaling = false;   // false: nlp_scaling_method none (the QP is scaled by design)
  bool expect_infeasible = false;  // Ipopt "expect_infeasible_problem"
};

struct QpIpoptResult {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  std::string ipopt_status;  // Ipopt's ApplicationReturnStatus, as text
  std::vector<double> x;
  double objective = 0.0;      // 1/2 x'Hx + g'x at x
  double max_violation = 0.0;  // max_i (Ax - b)_i clipped at 0
  int iterations = 0;
};

[[nodiscard]] QpIpoptResult SolveQpWithIpopt(const control::QpProblem& problem,
                                             const QpIpoptOptions& options = {});

}  // namespace ecovil::reference
