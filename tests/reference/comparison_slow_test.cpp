// The long sweep of PMP vs Ipopt (label slow): 500 random feasible problems.

#include <gtest/gtest.h>

#include <string>

#include "reference/comparison.h"
#include "reference/random_problems.h"

namespace ecovil::reference {
namespace {

constexpr double kCostRelTol = 0.005;  // PMP cost within 0.5% of the Ipopt cost
constexpr double kEnterTimeTolS = 1e-3;

TEST(PmpVsIpoptSlow, CostsAgreeOnFiveHundredRandomProblems) {
  int compared = 0;
  for (int index = 0; index < 500; ++index) {
    const planner::TimingProblem p = RandomTimingProblem(424242, index);
    ComparisonOptions o;
    o.run_constrained = false;
    o.pmp_timing_repeats = 1;
    const TimingComparison c = CompareTiming(p, o);
    ASSERT_TRUE(core::IsUsable(c.pmp.status)) << index;  // kMaxIterations is usable
    ASSERT_EQ(c.ipopt.solution.status, core::SolveStatus::kSolved) << index;
    EXPECT_LE(c.cost_rel_diff, kCostRelTol) << index;
    EXPECT_LE(c.max_enter_time_diff_s, kEnterTimeTolS) << index;
    ++compared;
  }
  EXPECT_EQ(compared, 500);
}

}  // namespace
}  // namespace ecovil::reference
