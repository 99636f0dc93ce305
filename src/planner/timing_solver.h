#pragma once
// Bi-level PMP solution of the free-flow problem E5 (PLANNER.md §3) for fixed green windows.
//
// Inner problem (E6-E8): for fixed entering times the entering speeds v* solve the symmetric
// tridiagonal system A v* = y (Thomas algorithm, O(N)), fixed or free final speed.
//
// Outer problem (E9): minimise F(t) = sum_i J_i*(v*(t), xi(t)) over the entering times
// t = (t_ent,1..t_ent,N) (t_f fixed), subject to the linear constraints
//     t_min,n,i <= t_ent,i <= t_max,n,i,   t_ent,i - t_ent,i-1 >= xi_min,i  (i = 1..N+1, t_ent,0 =
//     t0, t_ent,N+1 = t_f),
// by a primal active-set Newton method: the gradient is exact by the envelope theorem
// (dF/dt_ent,i = dJ_i/dxi_i - dJ_i+1/dxi_i+1 at fixed v*), the Hessian is exact by implicit
// differentiation of E8 (E22 in docs/planner-bounds.md: H = J_xixi - B' A^-1 B, N + 1 tridiagonal
// solves). Each step solves the equality-constrained Newton problem on the working set in its null
// space (every working constraint fixes one time or ties two neighbours, so the free times form
// chains that move as one: reduced Hessian Z'HZ by LDL', multipliers by one pass along the
// chains; F is not convex everywhere, so a shift s Z'Z is added only if Z'HZ is not positive
// definite), is cut at the first blocking constraint and globalised by an Armijo
// backtracking line search. A working-set constraint with a negative multiplier is dropped at a
// working-set stationary point, or earlier if the step without it moves off it. Start point: the
// mid-point of the smallest and the largest feasible entering times (both computed in closed form
// by a forward/backward pass; if they cross the problem is infeasible).
//
// Convergence test: the working-set Newton step satisfies max_i |d_i| <= step_tol_s, its predicted
// decrease -g'd <= decrease_tol (1 + |F|), AND every working-set multiplier is >= -multiplier_tol
// (KKT point to that tolerance).
//
// Speed bounds (docs/planner-bounds.md, E15-E22): if the unconstrained optimum leaves [0, v_max] on
// any segment by more than speed_tol_mps (closed-form extremes of the quadratic v(tau)), the
// state-constrained problem is solved exactly, starting from it: each segment's cost is its
// bounded optimum E18 (the E6 cubic where that stays inside the bounds, else cubic arc -> flat arc
// at the bound -> cubic arc, E16), the entering speeds (and a free final speed) minimise the convex
// sum of those costs inside 0 <= v_i <= v_max (E21, projected Newton on a tridiagonal Hessian,
// warm-started from the first-order prediction of the last outer point), and the same active-set
// Newton method runs on the entering times with the envelope gradient and the exact Hessian by
// implicit differentiation (E22). The unconstrained stage hands over early once it is near its
// optimum (predicted decrease < 3 %) and clearly outside the bounds (> 0.05 m/s); problems whose
// unconstrained optimum meets the bounds and whose late iterates stay near them never enter the
// bounded stage (their result is the same with the bounds switched off).

#include <string>

#include "core/status.h"
#include "planner/segment.h"
#include "planner/timing_problem.h"

namespace ecovil::planner {

struct TimingOptions {
  int max_iterations = 100;          // outer Newton iterations per penalty stage
  double step_tol_s = 1e-7;          // convergence: max |Newton step| on the working set
  double multiplier_tol = 1e-9;      // convergence: working-set multipliers >= -multiplier_tol
  double decrease_tol = 1e-12;       // convergence: predicted decrease -g'd <= decrease_tol (1 + |F|)
  bool enforce_speed_bounds = true;  // solve the speed-bounded problem where the free optimum leaves [0, v_max]
  double speed_tol_mps = 1e-6;       // accepted violation of 0 <= v <= v_max by the unconstrained optimum
  int bounded_max_iterations = 60;   // outer Newton iterations of the bounded stage
  double bounded_stall_rel = 1e-13;  // bounded stage: 3 iterations with less relative decrease end it
  int inner_max_iterations = 30;     // projected-Newton iterations of the inner speed problem E21
  double inner_step_tol_mps = 1e-10; // inner convergence: max |speed step|
  // The solver before its speed-up (issue 22), kept for the interleaved benchmark
  // (tests/bench/planner_bench.cpp) and the agreement test (tests/planner/timing_legacy_test.cpp):
  // it solves E8 again at a point whose derivatives or hand-over test follow its line search, and
  // factors the reduced Newton system by Cholesky. The default reuses that E8 solve (same
  // arithmetic) and factors by LDL' (no square roots; the steps differ at round-off level).
  bool legacy_solver = false;

  // Iteration limits >= 1, tolerances finite and >= 0 (planner/validation.cpp).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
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

// E6-E9 (E15-E22 where the speed bounds are active). The solution holds t_ent,1..t_ent,N, t_f, the
// entering speeds and the cost; on failure the status says so and the fields hold the start point
// (feasible if the windows are), the unconstrained solution (bounded stage failed: kInfeasible with
// speed_guard_active) or zeros.
[[nodiscard]] TimingSolution SolveTiming(const TimingProblem& problem, const TimingOptions& options = {});

// Segment i (0-based, 0..N) of a solution in absolute time / position: E6, or E16 where the solution
// is bounded and the segment's cubic would leave its bounds.
[[nodiscard]] SegmentPolynomial SolutionSegment(const TimingProblem& problem, const TimingSolution& solution,
                                                int segment_index);

}  // namespace ecovil::planner
