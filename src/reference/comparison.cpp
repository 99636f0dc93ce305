#include "reference/comparison.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "planner/segment.h"

namespace ecovil::reference {

double RelativeCostDifference(double cost, double reference_cost) {
  return std::abs(cost - reference_cost) / std::max(std::abs(reference_cost), kCostFloor);
}

namespace {

// Speed of the stitched PMP trajectory (E6 per segment) at absolute time t.
double PmpSpeedAt(const planner::TimingProblem& problem, const planner::TimingSolution& sol,
                  double t_s) {
  const int n = problem.num_signals;
  int seg = 0;
  while (seg < n && t_s > sol.t_enter_s[seg]) ++seg;
  const planner::SegmentPolynomial poly = planner::SolutionSegment(problem, sol, seg);
  return planner::SegmentSpeed(poly, t_s - poly.start_time_s);
}

}  // namespace

TimingComparison CompareTiming(const planner::TimingProblem& problem,
                               const ComparisonOptions& options) {
  TimingComparison c;
  c.pmp = planner::SolveTiming(problem, options.pmp);
  const int repeats = std::max(1, options.pmp_timing_repeats);
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < repeats; ++r) {
    const planner::TimingSolution again = planner::SolveTiming(problem, options.pmp);
    if (again.cost != c.pmp.cost) c.pmp.iterations = -1;  // not deterministic: flag it
  }
  c.pmp_solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeats;

  c.ipopt = SolveTimingReference(problem, options.reference);
  c.both_usable = core::IsUsable(c.pmp.status) && core::IsUsable(c.ipopt.solution.status);
  const int n = problem.num_signals;
  if (core::IsUsable(c.pmp.status)) {
    c.pmp_max_speed_mps = -1e300;
    c.pmp_min_speed_mps = 1e300;
    for (int i = 0; i <= n; ++i) {
      const planner::SpeedRange range =
          planner::SegmentSpeedRange(planner::SolutionSegment(problem, c.pmp, i));
      c.pmp_max_speed_mps = std::max(c.pmp_max_speed_mps, range.max_mps);
      c.pmp_min_speed_mps = std::min(c.pmp_min_speed_mps, range.min_mps);
    }
  }
  if (c.both_usable) {
    c.cost_rel_diff = RelativeCostDifference(c.pmp.cost, c.ipopt.solution.cost);
    for (int i = 0; i < n; ++i) {
      c.max_enter_time_diff_s = std::max(
          c.max_enter_time_diff_s, std::abs(c.pmp.t_enter_s[i] - c.ipopt.solution.t_enter_s[i]));
    }
    std::array<double, planner::kMaxPoints> xi_s{}, v_s{};
    double prev_s = problem.t0_s;
    for (int i = 0; i <= n; ++i) {
      xi_s[i] = c.ipopt.solution.t_enter_s[i] - prev_s;
      prev_s = c.ipopt.solution.t_enter_s[i];
    }
    c.pmp_cost_at_ipopt_times =
        planner::SolveEnteringSpeeds(problem, xi_s, v_s) == core::SolveStatus::kSolved
            ? planner::TotalCost(problem, xi_s, v_s)
            : std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < c.ipopt.time_s.size(); ++k) {
      const double dv =
          std::abs(PmpSpeedAt(problem, c.pmp, c.ipopt.time_s[k]) - c.ipopt.speed_mps[k]);
      c.max_speed_diff_mps = std::max(c.max_speed_diff_mps, dv);
    }
  }
  if (options.run_constrained) {
    c.has_constrained = true;
    c.ipopt_constrained = SolveTimingReference(problem, options.constrained);
    c.pmp_guarded = planner::SolveTiming(problem, options.pmp_guarded);
    if (core::IsUsable(c.ipopt_constrained.solution.status) && core::IsUsable(c.pmp.status)) {
      c.constrained_gap_rel = (c.ipopt_constrained.solution.cost - c.pmp.cost) /
                              std::max(std::abs(c.pmp.cost), kCostFloor);
    }
    if (core::IsUsable(c.ipopt_constrained.solution.status) &&
        core::IsUsable(c.pmp_guarded.status)) {
      c.guarded_gap_rel = (c.pmp_guarded.cost - c.ipopt_constrained.solution.cost) /
                          std::max(std::abs(c.ipopt_constrained.solution.cost), kCostFloor);
    }
  }
  if (options.run_bounded) {
    c.has_bounded = true;
    c.ipopt_bounded = SolveTimingReference(problem, options.bounded);
    c.pmp_bounded = planner::SolveTiming(problem, options.pmp_guarded);
    if (core::IsUsable(c.pmp_bounded.status)) {
      c.pmp_bounded_max_speed_mps = -1e300;
      c.pmp_bounded_min_speed_mps = 1e300;
      for (int i = 0; i <= n; ++i) {
        const planner::SpeedRange range =
            planner::SegmentSpeedRange(planner::SolutionSegment(problem, c.pmp_bounded, i));
        c.pmp_bounded_max_speed_mps = std::max(c.pmp_bounded_max_speed_mps, range.max_mps);
        c.pmp_bounded_min_speed_mps = std::min(c.pmp_bounded_min_speed_mps, range.min_mps);
      }
    }
    if (core::IsUsable(c.ipopt_bounded.solution.status) && core::IsUsable(c.pmp_bounded.status)) {
      c.bounded_gap_rel = (c.pmp_bounded.cost - c.ipopt_bounded.solution.cost) /
                          std::max(std::abs(c.ipopt_bounded.solution.cost), kCostFloor);
    }
  }
  return c;
}

CarFollowingComparison CompareCarFollowing(const planner::CarFollowingProblem& problem,
                                           const CarFollowingReferenceOptions& options) {
  CarFollowingComparison c;
  c.closed_form = planner::SolveCarFollowing(problem);
  CarFollowingReferenceProblem rp;
  rp.s0_m = problem.s0_m;
  rp.v0_mps = problem.v0_mps;
  rp.horizon_s = problem.horizon_s;
  rp.lead_position_pred_m = planner::PredictLeadPosition(problem);  // E10, shared by both
  rp.time_gap_s = problem.time_gap_s;
  rp.standstill_gap_m = problem.standstill_gap_m;
  c.ipopt = SolveCarFollowingReference(rp, options);
  if (core::IsUsable(c.closed_form.status) && core::IsUsable(c.ipopt.status)) {
    c.cost_rel_diff = RelativeCostDifference(c.closed_form.cost, c.ipopt.cost);
    c.s_f_diff_m = std::abs(c.closed_form.s_f_m - c.ipopt.s_f_m);
    c.v_f_diff_mps = std::abs(c.closed_form.v_f_mps - c.ipopt.v_f_mps);
    c.accel_diff_mps2 = std::abs(c.closed_form.accel_mps2 - c.ipopt.accel_mps2);
  }
  return c;
}

}  // namespace ecovil::reference
