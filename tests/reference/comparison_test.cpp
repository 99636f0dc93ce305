// PMP planner (E6-E9, E10-E13) against the Ipopt references (reference/comparison.h).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "planner/timing_solver.h"
#include "reference/comparison.h"
#include "reference/random_problems.h"
#include "reference/regression_case.h"
#include "reference/timing_reference.h"

namespace ecovil::reference {
namespace {

// Named tolerances (task brief and what the two solvers' stopping rules give).
constexpr double kCostRelTol = 0.005;      // PMP cost within 0.5% of the Ipopt cost
constexpr double kEnterTimeTolS = 1e-3;    // entering times (measured: < 1e-5 s on these sets)
constexpr double kSpeedTolMps = 1e-3;      // speed profiles at the Ipopt nodes
constexpr double kCfRelTol = 1e-7;         // E13 closed form vs Ipopt (both exact up to solver tol)

void ExpectAgreement(const planner::TimingProblem& p, const TimingComparison& c, const std::string& what) {
  // kMaxIterations is usable (core/status.h): the cost is still compared. The planner's outer solver
  // currently stops at its iteration cap on a few of these problems (counted and printed).
  ASSERT_TRUE(core::IsUsable(c.pmp.status)) << what;
  ASSERT_EQ(c.ipopt.solution.status, core::SolveStatus::kSolved) << what << " " << c.ipopt.ipopt_status_name;
  EXPECT_LE(c.cost_rel_diff, kCostRelTol) << what << ": PMP " << c.pmp.cost << " Ipopt " << c.ipopt.solution.cost;
  EXPECT_LE(c.max_enter_time_diff_s, kEnterTimeTolS) << what;
  // Ipopt's schedule priced by the planner's own inner problem (E8 + E7) gives Ipopt's cost.
  EXPECT_LE(RelativeCostDifference(c.pmp_cost_at_ipopt_times, c.ipopt.solution.cost), 1e-6) << what;
  EXPECT_LE(c.max_speed_diff_mps, kSpeedTolMps) << what;
  EXPECT_NEAR(c.pmp.t_enter_s[p.num_signals], c.ipopt.solution.t_enter_s[p.num_signals], 1e-9) << what;
}

ComparisonOptions UnconstrainedOnly() {
  ComparisonOptions o;
  o.run_constrained = false;
  o.pmp_timing_repeats = 1;
  return o;
}

TEST(PmpVsIpopt, CostsAgreeOnSixtyRandomFeasibleProblems) {
  double max_rel = 0.0, max_dt = 0.0;
  int pmp_at_cap = 0;
  int count_n[planner::kMaxSignals + 1] = {};
  int fixed_end = 0;
  for (int index = 0; index < 60; ++index) {
    const planner::TimingProblem p = RandomTimingProblem(2026, index);
    ++count_n[p.num_signals];
    fixed_end += p.fixed_final_speed ? 1 : 0;
    const TimingComparison c = CompareTiming(p, UnconstrainedOnly());
    ExpectAgreement(p, c, "random " + std::to_string(index));
    pmp_at_cap += c.pmp.status == core::SolveStatus::kMaxIterations ? 1 : 0;
    max_rel = std::max(max_rel, c.cost_rel_diff);
    max_dt = std::max(max_dt, c.max_enter_time_diff_s);
  }
  // The set covers N = 1..6 and both end conditions.
  for (int n = 1; n <= 6; ++n) EXPECT_GT(count_n[n], 0) << "N=" << n;
  EXPECT_GT(fixed_end, 0);
  EXPECT_LT(fixed_end, 60);
  std::printf("60 random problems: max cost rel diff %.3e, max |dt_ent| %.3e s, PMP at its iteration cap: %d\n",
              max_rel, max_dt, pmp_at_cap);
}

TEST(PmpVsIpopt, CostsAgreeOnTheRegressionCaseForAllFourTunings) {
  const auto cases = BuildRegressionCases();
  ASSERT_EQ(cases.size(), 4u);
  for (const RegressionCase& rc : cases) {
    ASSERT_EQ(rc.selection.status, core::SolveStatus::kSolved) << rc.tuning.label;
    const planner::TimingProblem& p = rc.selection.problem;
    EXPECT_EQ(p.num_signals, 4) << rc.tuning.label;
    EXPECT_TRUE(p.fixed_final_speed) << rc.tuning.label;  // stop sign at 1500 m
    EXPECT_DOUBLE_EQ(p.position_m[4], kRegressionStopSign_m);
    ExpectAgreement(p, CompareTiming(p, UnconstrainedOnly()), rc.tuning.label);
  }
}

TEST(PmpVsIpopt, IpoptDoesNotBeatPmpWhenGivenMoreControlFreedom) {
  // The PMP optimum is one line of u per segment; the transcription with K intervals can represent
  // far more. Ipopt finding the same cost at K = 1 and K = 24 shows the PMP optimum is optimal among
  // the richer controls, and that the transcription has no discretisation error without bounds.
  for (int index = 0; index < 8; ++index) {
    const planner::TimingProblem p = RandomTimingProblem(77, index);
    TimingReferenceOptions coarse, fine;
    coarse.intervals_per_segment = 1;
    fine.intervals_per_segment = 24;
    const TimingReferenceResult rc = SolveTimingReference(p, coarse);
    const TimingReferenceResult rf = SolveTimingReference(p, fine);
    ASSERT_EQ(rc.solution.status, core::SolveStatus::kSolved);
    ASSERT_EQ(rf.solution.status, core::SolveStatus::kSolved);
    EXPECT_LE(RelativeCostDifference(rc.solution.cost, rf.solution.cost), 1e-6) << index;
    const planner::TimingSolution pmp = planner::SolveTiming(p, UnconstrainedOnly().pmp);
    ASSERT_TRUE(core::IsUsable(pmp.status));
    EXPECT_GE(pmp.cost, rf.solution.cost * (1.0 - 1e-6)) << index;
  }
}

TEST(PmpVsIpopt, ConstrainedOptimumCostsAtLeastTheUnconstrainedPmpOptimum) {
  ComparisonOptions o;
  o.pmp_timing_repeats = 1;
  int binding = 0;
  const auto check = [&](const planner::TimingProblem& p, const std::string& what) {
    const TimingComparison c = CompareTiming(p, o);
    ASSERT_TRUE(core::IsUsable(c.pmp.status)) << what;
    ASSERT_TRUE(core::IsUsable(c.ipopt_constrained.solution.status))
        << what << " " << c.ipopt_constrained.ipopt_status_name;
    EXPECT_GE(c.constrained_gap_rel, -1e-6) << what;
    EXPECT_LE(c.ipopt_constrained.max_speed_mps, p.v_max_mps + 1e-6) << what;
    EXPECT_GE(c.ipopt_constrained.min_speed_mps, -1e-6) << what;
    // Where the unconstrained PMP profile leaves [0, v_max], the bound must cost something.
    if (c.pmp_max_speed_mps > p.v_max_mps + 0.05 || c.pmp_min_speed_mps < -0.05) {
      ++binding;
      EXPECT_GT(c.constrained_gap_rel, 1e-6) << what;
    }
    // The planner's bounded PMP meets the speed bounds but not the acceleration bounds, so it may
    // undercut this optimum only where an acceleration bound binds (checked against the
    // speed-bounds-only reference in BoundedPlannerMatchesIpoptWhereTheSpeedBoundIsActive).
    if (core::IsUsable(c.pmp_guarded.status) && c.ipopt_constrained.max_abs_accel_mps2 < 2.5 - 1e-3) {
      EXPECT_GE(c.guarded_gap_rel, -1e-4) << what;
    }
  };
  for (const RegressionCase& rc : BuildRegressionCases()) check(rc.selection.problem, rc.tuning.label);
  for (int index = 0; index < 20; ++index) check(RandomTimingProblem(99, index), "random " + std::to_string(index));
  EXPECT_GT(binding, 0) << "no problem exercised the speed bounds";
}

// The planner's exact bounded solution (docs/planner-bounds.md) against Ipopt with the same bounds
// (0 <= v <= v_max at the nodes, no acceleration bounds): problems whose unconstrained optimum
// leaves the bounds, picked from a random sequence, and the regression case.
TEST(PmpVsIpopt, BoundedPlannerMatchesIpoptWhereTheSpeedBoundIsActive) {
  ComparisonOptions o;
  o.run_constrained = false;
  o.run_bounded = true;
  o.pmp_timing_repeats = 1;
  int active = 0;
  const auto check = [&](const planner::TimingProblem& p, const std::string& what) {
    const TimingComparison c = CompareTiming(p, o);
    ASSERT_TRUE(core::IsUsable(c.pmp_bounded.status)) << what;
    ASSERT_TRUE(core::IsUsable(c.ipopt_bounded.solution.status)) << what << " " << c.ipopt_bounded.ipopt_status_name;
    EXPECT_LE(std::abs(c.bounded_gap_rel), kCostRelTol) << what << ": PMP " << c.pmp_bounded.cost << " Ipopt "
                                                        << c.ipopt_bounded.solution.cost;
    EXPECT_LE(c.pmp_bounded_max_speed_mps, std::max(p.v_max_mps, p.v0_mps) + 1e-9) << what;
    EXPECT_GE(c.pmp_bounded_min_speed_mps, -1e-9) << what;
    active += c.pmp_bounded.speed_guard_active;
  };
  for (const RegressionCase& rc : BuildRegressionCases()) check(rc.selection.problem, rc.tuning.label);
  planner::TimingOptions free_options;
  free_options.enforce_speed_bounds = false;
  int picked = 0;
  for (int index = 0; index < 2000 && picked < 8; ++index) {
    const planner::TimingProblem p = RandomTimingProblem(7, index);
    if (planner::SolveTiming(p, free_options).speed_violation_mps < 0.05) continue;
    ++picked;
    check(p, "random " + std::to_string(index));
  }
  EXPECT_EQ(picked, 8);
  EXPECT_GE(active, 9);  // the eight picked and the upstream-traffic tuning of the regression case
}

TEST(PmpVsIpopt, CarFollowingClosedFormEqualsIpopt) {
  for (int index = 0; index < 30; ++index) {
    const planner::CarFollowingProblem p = RandomCarFollowingProblem(5, index);
    const CarFollowingComparison c = CompareCarFollowing(p);
    ASSERT_EQ(c.closed_form.status, core::SolveStatus::kSolved) << index;
    ASSERT_EQ(c.ipopt.status, core::SolveStatus::kSolved) << index;
    EXPECT_LE(c.cost_rel_diff, kCfRelTol) << index;
    EXPECT_NEAR(c.closed_form.s_f_m, c.ipopt.s_f_m, 1e-6) << index;
    EXPECT_NEAR(c.closed_form.v_f_mps, c.ipopt.v_f_mps, 1e-6) << index;
    EXPECT_NEAR(c.closed_form.accel_mps2, c.ipopt.accel_mps2, 1e-6) << index;
    // Terminal state on the desired-gap line (E11).
    EXPECT_NEAR(c.ipopt.s_f_m + p.time_gap_s * c.ipopt.v_f_mps + p.standstill_gap_m,
                planner::PredictLeadPosition(p), 1e-6);
  }
}

}  // namespace
}  // namespace ecovil::reference
