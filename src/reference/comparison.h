#pragma once
// PMP (planner, E6-E9 / E10-E13) against the Ipopt references, on one problem: what the tests,
// `ecovil reference` and the benchmark report.

#include <string>

#include "planner/car_following.h"
#include "planner/timing_problem.h"
#include "planner/timing_solver.h"
#include "reference/car_following_reference.h"
#include "reference/timing_reference.h"

namespace ecovil::reference {

// Relative cost differences use max(|J_ipopt|, kCostFloor) as denominator, so a problem whose
// optimum is (nearly) free of effort (J ~ 0, e.g. cruising at a constant speed that fits every
// window) is judged on an absolute 1e-3 m^2/s^3 scale instead of dividing by ~0.
inline constexpr double kCostFloor = 1e-3;  // m^2/s^3
inline constexpr double kUnboundedAccel =
    1e30;  // "no acceleration bound" for TimingReferenceOptions

[[nodiscard]] double RelativeCostDifference(double cost, double reference_cost);

struct ComparisonOptions {
  TimingReferenceOptions reference{};  // unconstrained Ipopt reference
  TimingReferenceOptions constrained = [] {
    TimingReferenceOptions o;
    o.constrained = true;
    o.intervals_per_segment = 24;
    return o;
  }();
  bool run_constrained = true;
  // Speed bounds only (0 <= v <= v_max at the nodes, no acceleration bounds): exactly the planner's
  // bounded problem E15, against which the planner's bounded stage is judged.
  TimingReferenceOptions bounded = [] {
    TimingReferenceOptions o;
    o.constrained = true;
    o.intervals_per_segment = 24;
    o.accel_min_mps2 = -kUnboundedAccel;
    o.accel_max_mps2 = kUnboundedAccel;
    return o;
  }();
  bool run_bounded = false;
  // PMP without the peak-speed guard: the same mathematical problem as the unconstrained reference.
  planner::TimingOptions pmp = [] {
    planner::TimingOptions o;
    o.enforce_speed_bounds = false;
    return o;
  }();
  planner::TimingOptions pmp_guarded{};  // the planner's default (peak-speed guard on)
  int pmp_timing_repeats = 200;          // PMP solve time = mean over this many calls
};

struct TimingComparison {
  planner::TimingSolution pmp;         // unconstrained PMP (guard off)
  double pmp_solve_time_s = 0.0;       // mean over pmp_timing_repeats calls
  TimingReferenceResult ipopt;         // unconstrained Ipopt
  double cost_rel_diff = 0.0;          // RelativeCostDifference(J_pmp, J_ipopt)
  double max_enter_time_diff_s = 0.0;  // max_i |t_ent,i^pmp - t_ent,i^ipopt|
  double max_speed_diff_mps = 0.0;     // PMP E6 trajectory vs Ipopt at the Ipopt nodes
  // E8 + E7 (the PMP inner problem) evaluated at Ipopt's entering times: an independent check of
  // the Ipopt schedule in the planner's own model. Below J_pmp means the PMP outer problem (E9)
  // stopped short of the optimum.
  double pmp_cost_at_ipopt_times = 0.0;
  double pmp_max_speed_mps = 0.0;  // closed-form extremes of the unconstrained PMP speed
  double pmp_min_speed_mps = 0.0;
  bool has_constrained = false;
  TimingReferenceResult ipopt_constrained;  // 0 <= v <= v_max, accel bounds
  planner::TimingSolution pmp_guarded;      // planner default, guard on
  double constrained_gap_rel = 0.0;         // (J_con - J_pmp) / max(J_pmp, kCostFloor)
  double guarded_gap_rel = 0.0;             // (J_pmp_guarded - J_con) / max(J_con, kCostFloor)
  bool has_bounded = false;
  TimingReferenceResult ipopt_bounded;  // 0 <= v <= v_max only (options.bounded)
  planner::TimingSolution pmp_bounded;  // planner default (bounded stage where needed)
  double bounded_gap_rel =
      0.0;  // (J_pmp_bounded - J_ipopt_bounded) / max(J_ipopt_bounded, kCostFloor)
  double pmp_bounded_max_speed_mps =
      0.0;  // closed-form speed extremes of the planner's plan (E6/E16)
  double pmp_bounded_min_speed_mps = 0.0;
  bool both_usable = false;  // PMP and unconstrained Ipopt both usable
};

[[nodiscard]] TimingComparison CompareTiming(const planner::TimingProblem& problem,
                                             const ComparisonOptions& options = {});

struct CarFollowingComparison {
  planner::CarFollowingSolution closed_form;  // E10-E13
  CarFollowingReferenceResult ipopt;
  double cost_rel_diff = 0.0;
  double s_f_diff_m = 0.0;
  double v_f_diff_mps = 0.0;
  double accel_diff_mps2 = 0.0;
};

[[nodiscard]] CarFollowingComparison CompareCarFollowing(
    const planner::CarFollowingProblem& problem, const CarFollowingReferenceOptions& options = {});

}  // namespace ecovil::reference
