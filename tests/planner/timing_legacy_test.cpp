// The timing solver's default path (issue 22: one E8 solve per point, LDL' Newton steps) against
// TimingOptions::legacy_solver (the path before the speed-up, kept for the interleaved benchmark):
// same status, stage, cost and entering times within the tolerances below, on random problems
// (reference/random_problems.h, up to kMaxSignals signals, both stages) and on the benchmark's
// corridors (tests/bench/planner_bench.cpp) through Planner::Plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "planner/planner.h"
#include "planner/timing_solver.h"
#include "reference/random_problems.h"

namespace ecovil::planner {
namespace {

// The two paths differ at round-off level in the Newton steps (measured on 20000 random problems:
// 65 % bit-identical, cost within 4e-13 relative). Where the cost is flat along a direction, the
// solver's flat-decrease test (1e-12 relative) leaves the times undetermined to about
// sqrt(2e-12 F / H) ~ 1e-5 s: one problem in 20000 ends 7.9e-6 s apart (3e-6 m/s) at the same cost.
constexpr double kTimeTol_s = 2e-5;
constexpr double kSpeedTol_mps = 1e-5;
constexpr double kCostTolRel = 1e-11;  // relative to 1 + |cost|

TimingOptions Legacy() {
  TimingOptions o;
  o.legacy_solver = true;
  return o;
}

// Empty if the solutions agree, else what differs.
std::string Disagreement(const TimingSolution& a, const TimingSolution& b) {
  if (a.status != b.status) return "status";
  if (a.bounded != b.bounded || a.speed_guard_active != b.speed_guard_active) return "stage";
  if (!core::IsUsable(a.status)) return "";
  if (std::abs(a.cost - b.cost) > kCostTolRel * (1.0 + std::abs(a.cost))) return "cost";
  for (int i = 0; i <= a.num_signals; ++i) {
    if (std::abs(a.t_enter_s[i] - b.t_enter_s[i]) > kTimeTol_s)
      return "t_enter " + std::to_string(i);
    if (std::abs(a.v_enter_mps[i] - b.v_enter_mps[i]) > kSpeedTol_mps)
      return "v_enter " + std::to_string(i);
  }
  return "";
}

TEST(TimingLegacy, DefaultPathAgreesWithTheLegacyPathOnRandomProblems) {
  reference::RandomProblemOptions ro;
  ro.max_signals = kMaxSignals;
  int bounded = 0, solved = 0, identical = 0;
  constexpr int kProblems = 4000;
  for (int k = 0; k < kProblems; ++k) {
    const TimingProblem p = reference::RandomTimingProblem(2026, k, ro);
    const TimingSolution legacy = SolveTiming(p, Legacy());
    const TimingSolution fast = SolveTiming(p);
    const std::string why = Disagreement(legacy, fast);
    ASSERT_EQ(why, "") << "problem " << k << " (N = " << p.num_signals << "): cost " << legacy.cost
                       << " vs " << fast.cost << ", iterations " << legacy.iterations << " vs "
                       << fast.iterations;
    solved += legacy.status == core::SolveStatus::kSolved;
    bounded += legacy.bounded;
    identical += legacy.cost == fast.cost && legacy.t_enter_s == fast.t_enter_s;
  }
  // Both stages are exercised, and most problems are solved (not stopped at an iteration cap).
  EXPECT_GT(bounded, kProblems / 40);  // 4.5 % of them
  EXPECT_GT(solved, kProblems * 9 / 10);
  RecordProperty("bounded", bounded);
  RecordProperty("bit_identical", identical);
}

TEST(TimingLegacy, DefaultPathAgreesWithTheLegacyPathOnTheBenchmarkCorridors) {
  constexpr double kOnsetsS[6] = {57.0, 47.0, 73.0, 59.0, 65.0, 52.0};
  int bounded = 0;
  for (double v0_mps : {0.0, 10.0}) {
    for (int n = 1; n <= 6; ++n) {
      SignalPreview sp;
      for (int i = 0; i < n; ++i)
        ASSERT_TRUE(
            AddSignal(sp, MakePeriodicSpat({300.0 * (i + 1), 90.0, kOnsetsS[i], 46.0, 5.0}, 0.0)));
      PlannerOptions o;
      o.v2i_range_m = 300.0 * n;
      PlannerOptions legacy_options = o;
      legacy_options.timing.legacy_solver = true;
      Planner fast(o), legacy(legacy_options);
      const PlanResult a = legacy.Plan({0.0, 0.0, v0_mps}, sp, 300.0 * (n + 1), std::nullopt);
      const PlanResult b = fast.Plan({0.0, 0.0, v0_mps}, sp, 300.0 * (n + 1), std::nullopt);
      EXPECT_EQ(Disagreement(a.timing, b.timing), "") << "N = " << n << ", v0 = " << v0_mps;
      EXPECT_EQ(a.status, core::SolveStatus::kSolved);
      EXPECT_NEAR(a.a_ref_mps2, b.a_ref_mps2, 1e-9);
      bounded += a.timing.bounded;
    }
  }
  EXPECT_EQ(bounded, 4);  // N = 3 and N = 6, from rest and moving
}

}  // namespace
}  // namespace ecovil::planner
