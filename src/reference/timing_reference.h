#pragma once
// Ipopt reference for the free-flow problem E5 (PLANNER.md §3): the entering times are decision
// variables inside the same bounds the PMP solver sees (t_min,n,i <= t_ent,i <= t_max,n,i,
// t_ent,i - t_ent,i-1 >= xi_min,i, fixed t_f, s(t_ent,i) = s_i, initial state, v(t_f) fixed or
// free). Discretisation: see reference/transcription.h (one segment per road segment, K intervals,
// continuous piecewise-linear u, exact integration; no discretisation error without bounds).
//
// The constrained variant adds 0 <= v <= v_max and accel_min <= u <= accel_max at every node, to
// measure how far the unconstrained PMP solution is from the constrained optimum.

#include <array>
#include <string>
#include <vector>

#include "core/status.h"
#include "planner/timing_problem.h"
#include "reference/transcription.h"

namespace ecovil::reference {

struct TimingReferenceOptions {
  int intervals_per_segment = 12;  // K
  bool constrained = false;        // add the speed and acceleration bounds below
  double speed_min_mps = 0.0;      // constrained variant: v >= speed_min (v_max from the problem)
  double accel_min_mps2 = -4.5;    // constrained variant: u >= accel_min
  double accel_max_mps2 = 2.5;     // constrained variant: u <= accel_max
  double tolerance = 1e-9;         // Ipopt `tol`
  int max_iterations = 1000;
};

struct TimingReferenceResult {
  // Same shape as the planner's output: t_ent,1..t_ent,N then t_f; v at the entering times then
  // v(t_f); cost = integral of u^2/2; iterations = Ipopt iterations.
  planner::TimingSolution solution;
  int ipopt_status = 0;
  std::string ipopt_status_name;
  double solve_time_s = 0.0;     // whole call, wall time
  double optimize_time_s = 0.0;  // Ipopt's OptimizeTNLP alone (without application set-up)
  double max_speed_mps = 0.0;    // over the nodes
  double min_speed_mps = 0.0;
  // Exact extremes of the continuous speed (v is quadratic on each interval, vertex where the
  // linear u crosses 0): how far a node-only speed bound is exceeded between nodes.
  double max_speed_between_nodes_mps = 0.0;
  double min_speed_between_nodes_mps = 0.0;
  double max_abs_accel_mps2 = 0.0;
  // Node trajectory (S K + 1 nodes, S = N + 1).
  std::vector<double> time_s, position_m, speed_mps, accel_mps2;
};

// The E5 transcription data of a (valid) problem: boundary times T_0 = t0, T_i = t_ent,i inside
// [t_min,n,i, t_max,n,i], T_N+1 = t_f; positions s_i; minimum durations xi_min; time guess
// proportional to distance; initial speed and the final-speed condition. No node bounds.
[[nodiscard]] TranscriptionProblem TimingTranscription(const planner::TimingProblem& problem);

// kInvalidInput: N outside 0..kMaxSignals, a non-finite field, positions not increasing from s0,
// t_f <= t0, negative xi_min. kInfeasible: the entering-time bounds cannot all be met (checked in
// closed form before Ipopt is called, and reported by Ipopt otherwise).
[[nodiscard]] TimingReferenceResult SolveTimingReference(
    const planner::TimingProblem& problem, const TimingReferenceOptions& options = {});

}  // namespace ecovil::reference
