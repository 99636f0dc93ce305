#pragma once
// Fuel-optimal reference for the free-flow problem (issue 14): the same selected green windows,
// entering-time bounds, interior points s(t_ent,i) = s_i, initial state and final time as E5, but
// the objective is the MidSUV fuel (CONTROLLERS.md "Fuel", grade 0) instead of integral u^2/2.
// Offline only (allocates, calls Ipopt).
//
// Transcription: reference/transcription.h (K intervals per segment, continuous piecewise-linear u,
// exact double-integrator integration), objective = integral of the smoothed fuel rate (trapezoidal
// rule on the nodes) + u2_weight * integral u^2/2 (a small regulariser: where the model is flat in
// a, e.g. inside the fuel cut, it picks the smoothest control), 0 <= v <= v_max and
// accel_min <= u <= accel_max at the nodes, Ipopt with the exact Hessian structure (the fuel rate's
// second derivatives by central differences). A free end speed is
// fixed to the acceleration-optimal plan's end speed, so both trajectories end with the same
// kinetic energy and the comparison is not won by arriving slower. Where the plan itself leaves the
// acceleration limits (an E6 segment may brake harder than accel_min) or v_max (v0 above it), the
// bounds are widened to the plan's range so the plan stays a feasible point. Ipopt starts from the
// plan and optionally from fuel plans (each a local optimum of a non-convex problem; the result is
// never worse than the plan under the smoothed model unless Ipopt fails).
//
// Smoothing (the model is not differentiable): max(a, a_v) -> smooth max with width eps_a
// (error <= eps_a / 2 in a+), max(fc, beta0) below v_c -> smooth max with width eps_f (<= eps_f / 2
// g/s), the fuel cut (fc = 0 for a below the cut line above v_c) and the v_c switch -> logistic
// blends of widths w_a, w_v, and the clip of the polynomial at 0 above v_c -> smooth max with width
// eps_f. The idle branch (fc_idle = beta0) is covered by the floor. The
// smoothing error is measured, not assumed: the exact and the smoothed model are integrated along
// both trajectories (FuelComparison fields) and a grid bound is reported by SmoothingErrorOnGrid.

#include <string>
#include <vector>

#include "control/fuel_model.h"
#include "core/status.h"
#include "planner/fuel_planner.h"
#include "planner/timing_problem.h"

namespace ecovil::reference {

struct SmoothFuelOptions {
  double accel_vertex_eps_mps2 = 0.05;  // eps_a
  double floor_eps_gps = 0.01;          // eps_f
  double cut_width_mps2 = 0.05;         // w_a
  double cut_speed_width_mps = 0.1;     // w_v
};

// Smoothed MidSUV fuel rate [g/s] at grade 0.
[[nodiscard]] double SmoothedFuelRate(double speed_mps, double accel_mps2,
                                      const control::FuelModelParams& params,
                                      const SmoothFuelOptions& options);

struct SmoothingError {
  double max_abs_gps = 0.0;  // over the whole grid
  double max_abs_away_gps =
      0.0;  // away from the switching lines (|a - cut| > 10 w_a, |v - v_c| > 10 w_v)
  double mean_abs_gps = 0.0;
};
// Grid v in [0, v_max], a in [accel_min, accel_max] (steps 0.05 m/s, 0.01 m/s^2).
[[nodiscard]] SmoothingError SmoothingErrorOnGrid(double v_max_mps, double accel_min_mps2,
                                                  double accel_max_mps2,
                                                  const control::FuelModelParams& params,
                                                  const SmoothFuelOptions& options);

struct FuelReferenceOptions {
  int intervals_per_segment = 40;
  double accel_min_mps2 = -4.5;
  double accel_max_mps2 = 2.0;
  double u2_weight = 1e-3;  // g per m^2/s^3 of integral u^2/2
  double tolerance = 1e-7;
  int max_iterations = 3000;
  double max_cpu_time_s = 60.0;
  double eval_step_s = 0.01;  // fine integration step of the fuel along a trajectory
  SmoothFuelOptions smoothing;
  control::FuelModelParams fuel;
};

// A trajectory sampled on a fine grid: fuel under the exact and the smoothed model.
struct TrajectoryFuel {
  double exact_g = 0.0;
  double smoothed_g = 0.0;
  double max_speed_mps = 0.0;
  double min_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;
  double min_accel_mps2 = 0.0;
  // Where the fuel goes (exact model, the same grid): time and grams while accelerating
  // (a > kPhaseAccel_mps2), holding speed (|a| <= kPhaseAccel_mps2) and braking, and the time in
  // the fuel cut (FuelBranch::kFuelCut, part of the braking time).
  double accel_s = 0.0, accel_g = 0.0;
  double hold_s = 0.0, hold_g = 0.0;
  double brake_s = 0.0, brake_g = 0.0;
  double fuel_cut_s = 0.0;
};
inline constexpr double kPhaseAccel_mps2 = 0.05;

struct FuelComparison {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;  // of the Ipopt fuel solve
  std::string ipopt_status_name;
  int iterations = 0;
  double solve_time_s = 0.0;
  TrajectoryFuel plan;     // the acceleration-optimal plan (planner::SolutionSegment, E6/E16)
  TrajectoryFuel optimum;  // Ipopt's fuel optimum (nodes, piecewise-linear u)
  double gap_rel = 0.0;    // (plan.exact - optimum.exact) / optimum.exact
  double duration_s = 0.0;
  double end_speed_mps = 0.0;
  double accel_min_used_mps2 =
      0.0;  // the acceleration bounds imposed (widened to the plan's range)
  double accel_max_used_mps2 = 0.0;
  // Ipopt's fuel optimum at its nodes (u piecewise linear between them; empty if Ipopt returned
  // nothing): for profile plots (ecovil reference --fuel --fuel-profiles DIR).
  std::vector<double> optimum_time_s, optimum_speed_mps, optimum_accel_mps2;
  // Which start the optimum came from (0: the plan, q + 1: more_starts[q]) and the exact fuel of
  // each start's Ipopt result (NaN: no usable solve), in that order.
  int optimum_start = 0;
  std::vector<double> optimum_start_g;
};

// `plan` must be a usable solution of `problem` (planner::SolveTiming or a Planner's timing).
// Ipopt starts from the plan and then from each usable fuel plan of `more_starts` (e.g. the
// fuel-aware planner's results: the problem is not convex, each start finds a local optimum); the
// optimum is the usable result with the least exact fuel. solve_time_s sums the solves.
[[nodiscard]] FuelComparison CompareFuel(
    const planner::TimingProblem& problem, const planner::TimingSolution& plan,
    const FuelReferenceOptions& options = {},
    const std::vector<const planner::FuelPlan*>& more_starts = {});

// The fuel-aware plan (planner::SolveFuelTiming) on the same fine grid and models as CompareFuel's
// trajectories (exact and smoothed MidSUV, standing still after an early arrival at a stop).
[[nodiscard]] TrajectoryFuel FuelOfPlan(const planner::TimingProblem& problem,
                                        const planner::FuelPlan& plan,
                                        const FuelReferenceOptions& options = {});

// The MidSUV rate (exact, grade 0) as the planner's fuel-rate model; `params` must outlive it.
[[nodiscard]] planner::FuelRateModel MidSuvRateModel(const control::FuelModelParams& params);

}  // namespace ecovil::reference
