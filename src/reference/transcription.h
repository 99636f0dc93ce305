#pragma once
// Direct transcription of the minimum-effort double-integrator problem behind E5 and E11
// (PLANNER.md), solved by Ipopt 3.11 (MUMPS). This is the offline reference, not per-step code:
// it allocates freely and is never called from the control loop.
//
// Discretisation (stated once, used by every reference problem):
// - The horizon is split into S segments by boundary times T_0 < T_1 < ... < T_S. Every T_b is a
//   decision variable inside [time_lo_s[b], time_hi_s[b]] (equal bounds fix it), and
//   T_b - T_{b-1} >= min_duration_s[b-1].
// - Each segment is split into K equal intervals of duration h_b = (T_b - T_{b-1}) / K, so the
//   interval lengths move with the boundary times.
// - States (s, v) and the control u live at the S K + 1 nodes; u is continuous and piecewise linear
//   in time (linear on each interval), and the double integrator is integrated exactly:
//       v_{k+1} = v_k + h (u_k + u_{k+1}) / 2
//       s_{k+1} = s_k + h v_k + h^2 (2 u_k + u_{k+1}) / 6
//   and the cost integral of u^2/2 is exact: h (u_k^2 + u_k u_{k+1} + u_{k+1}^2) / 6.
// - Consequence: the unconstrained optimum of E5/E11 (u linear on every segment, continuous because
//   lambda2 is continuous at the interior point constraints) lies inside the transcription for any
//   K >= 1, so the transcription has no discretisation error there; K > 1 only gives the solver
//   more freedom than the PMP solution has, which is what makes the comparison a check.
// - Speed and acceleration bounds are imposed at the nodes. u is linear between nodes, so the
//   acceleration bounds hold everywhere; v is quadratic between nodes, so a speed bound can be
//   exceeded between nodes by at most h^2 |u'| / 8 (measured, not assumed: compare K and 2K).
// Gradient, Jacobian and Hessian of the Lagrangian are hand-coded (no finite differences).

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/status.h"

namespace ecovil::reference {

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

struct TranscriptionProblem {
  // Boundary times T_0..T_S (S = number of segments = size - 1), their bounds and a starting guess.
  std::vector<double> time_lo_s;
  std::vector<double> time_hi_s;
  std::vector<double> time_guess_s;
  std::vector<double> min_duration_s;  // size S: T_b - T_{b-1} >= min_duration_s[b-1] (> 0)
  // Position s(T_b) at each boundary: a finite value fixes it (interior point constraint), NaN
  // leaves it free. Boundary 0 is the initial position and must be finite.
  std::vector<double> position_m;
  std::vector<double> position_guess_m;  // starting guess at every boundary (finite)
  double v0_mps = 0.0;                   // initial speed (fixed)
  bool fixed_final_speed = false;        // v(T_S) = final_speed_mps
  double final_speed_mps = 0.0;
  // Optional linear terminal condition s(T_S) + terminal_speed_coeff_s * v(T_S) = terminal_rhs_m
  // (the desired-gap line of E11).
  bool terminal_line = false;
  double terminal_speed_coeff_s = 0.0;
  double terminal_rhs_m = 0.0;
  // Node bounds (the constrained variant); +-kUnbounded = none.
  double speed_min_mps = -kUnbounded;
  double speed_max_mps = kUnbounded;
  double accel_min_mps2 = -kUnbounded;
  double accel_max_mps2 = kUnbounded;
  // Optional running cost L(v, u) (the fuel reference): the objective becomes
  //   u2_weight * integral u^2/2 (exact, as above) + integral L(v, u) dt (trapezoidal rule on the
  //   nodes).
  // The callback returns L and writes dL/dv,
  // dL/du; its second derivatives enter the Hessian by central differences of these. Empty: the
  // objective is integral u^2/2 (E5, E11).
  std::function<double(double v, double u, double* dl_dv, double* dl_du)> running_cost;
  double u2_weight = 1.0;
  // Optional starting guess at the S K + 1 nodes (all three or none): replaces the constant-speed
  // guess.
  std::vector<double> node_guess_s_m, node_guess_v_mps, node_guess_u_mps2;
};

struct TranscriptionOptions {
  int intervals_per_segment = 12;  // K
  double tolerance = 1e-9;         // Ipopt `tol` (scaled NLP error)
  int max_iterations = 1000;
  double max_cpu_time_s = 30.0;
};

struct TranscriptionResult {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  int ipopt_status = 0;  // Ipopt's ApplicationReturnStatus, for the record
  std::string ipopt_status_name;
  int iterations = 0;
  double cost = 0.0;  // objective: integral of u^2/2, m^2/s^3 (with a running cost: see above)
  double solve_time_s = 0.0;     // wall time of the whole call (application set-up + optimisation)
  double optimize_time_s = 0.0;  // wall time of IpoptApplication::OptimizeTNLP alone
  std::vector<double> boundary_time_s;  // T_0..T_S at the solution
  // Node trajectories, S K + 1 entries each.
  std::vector<double> time_s;
  std::vector<double> position_m;
  std::vector<double> speed_mps;
  std::vector<double> accel_mps2;
};

// Validates the problem (sizes, finiteness, ordering of the bounds), then solves it.
[[nodiscard]] TranscriptionResult SolveTranscription(const TranscriptionProblem& problem,
                                                     const TranscriptionOptions& options);

// Ipopt's ApplicationReturnStatus -> core::SolveStatus. Solved_To_Acceptable_Level maps to
// kMaxIterations (usable, flagged: only the looser acceptable tolerance was met).
[[nodiscard]] core::SolveStatus StatusFromIpopt(int ipopt_status);
[[nodiscard]] std::string IpoptStatusName(int ipopt_status);

}  // namespace ecovil::reference
