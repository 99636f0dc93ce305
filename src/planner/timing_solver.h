#pragma once
// Bi-level PMP solution of the free-flow problem E5 (PLANNER.md §3) for fixed green windows.
//
// Inner problem (E6-E8): for fixed entering times the entering speeds v* solve the symmetric
// tridiagonal system A v* = y (Thomas algorithm, O(N)), fixed or free final speed.
//
// Outer problem (E9): minimise F(t) = sum_i J_i*(v*(t), xi(t)) over the entering times
// t = (t_ent,1..t_ent,N) (t_f fixed), subject to the linear constraints
//     t_min,n,i <= t_ent,i <= t_max,n,i,   t_ent,i - t_ent,i-1 >= xi_min,i  (i = 1..N+1, t_ent,0 = t0,
//     t_ent,N+1 = t_f),
// by a primal active-set Newton method: the gradient is exact by the envelope theorem
// (dF/dt_ent,i = dJ_i/dxi_i - dJ_i+1/dxi_i+1 at fixed v*), the Hessian is a forward difference of
// that gradient (F is not convex everywhere: the factored matrix is H + rho A_W' A_W, which leaves
// the working-set step unchanged, plus a diagonal shift only if the reduced Hessian is indefinite),
// each step solves the
// equality-constrained Newton problem on the working set (dense Cholesky, n <= 8, Schur complement
// for the multipliers), is cut at the first blocking constraint and globalised by an Armijo
// backtracking line search. A working-set constraint with a negative multiplier is dropped at a
// working-set stationary point, or earlier if the step without it moves off it. Start point: the
// mid-point of the smallest and the largest feasible entering times (both computed in closed form by
// a forward/backward pass; if they cross the problem is infeasible).
//
// Convergence test: the working-set Newton step satisfies max_i |d_i| <= step_tol_s AND every
// working-set multiplier is >= -multiplier_tol (KKT point to that tolerance). In the penalty stages
// below, three consecutive iterations with a relative decrease <= 1e-9 also end the stage (the
// max(0, .)^2 penalty is only C1, so Newton may crawl near a kink).
//
// Peak-speed guard: if the solution's speed leaves [0, v_max] on any segment (closed-form extremes
// of the quadratic v(tau)), the objective is augmented with the exterior penalty
//     (mu/2) sum_i [max(0, v_hi,i - (v_max - speed_margin))^2 + max(0, -v_lo,i)^2]
// (Gauss-Newton Hessian, forward-difference Jacobian) for mu = mu_0, mu_0*mu_growth, ... until the
// violation is within speed_tol_mps; if the schedule ends, or a stage with a heavier weight no
// longer cuts the violation by 10 %, the bounds cannot be met and status kInfeasible is reported
// (the fields then hold the least-violating iterate found).

#include "core/status.h"
#include "planner/segment.h"
#include "planner/timing_problem.h"

namespace ecovil::planner {

struct TimingOptions {
  int max_iterations = 100;          // outer Newton iterations per penalty stage
  double step_tol_s = 1e-7;          // convergence: max |Newton step| on the working set
  double multiplier_tol = 1e-9;      // convergence: working-set multipliers >= -multiplier_tol
  double hessian_step_s = 1e-6;      // forward-difference step for the Hessian of F
  bool enforce_speed_bounds = true;  // peak-speed guard (0 <= v <= v_max on every segment)
  double speed_margin_mps = 0.02;    // penalty target below v_max, so the result stays under v_max
  double speed_tol_mps = 1e-3;       // accepted residual violation of 0 <= v <= v_max
  double penalty_mu0 = 10.0;         // first penalty weight [1/s]
  double penalty_growth = 100.0;     // weight multiplier per stage
  int penalty_stages = 4;            // mu_0 .. mu_0 * growth^(stages-1)
  int penalty_max_iterations = 40;   // Newton iterations per penalty stage
};

// E8: entering speeds v_1..v_N for fixed segment durations xi_1..xi_N+1 (index i-1 for segment i);
// writes v_1..v_N to v_enter_mps[0..N-1] and v_{N+1} (given or free) to v_enter_mps[N].
// Returns kNumericalError if a pivot vanishes, kInvalidInput for a non-positive duration.
[[nodiscard]] core::SolveStatus SolveEnteringSpeeds(const TimingProblem& problem,
                                                    const std::array<double, kMaxPoints>& xi_s,
                                                    std::array<double, kMaxPoints>& v_enter_mps);

// Total E7 cost of the stitched trajectory for given durations and speeds.
[[nodiscard]] double TotalCost(const TimingProblem& problem, const std::array<double, kMaxPoints>& xi_s,
                               const std::array<double, kMaxPoints>& v_enter_mps);

// E6-E9. The solution holds t_ent,1..t_ent,N, t_f, the entering speeds and the cost; on failure the
// status says so and the fields hold the start point (feasible if the windows are) or zeros.
[[nodiscard]] TimingSolution SolveTiming(const TimingProblem& problem, const TimingOptions& options = {});

// Segment i (0-based, 0..N) of a solution as E6 polynomial in absolute time / position.
[[nodiscard]] SegmentPolynomial SolutionSegment(const TimingProblem& problem, const TimingSolution& solution,
                                                int segment_index);

}  // namespace ecovil::planner
