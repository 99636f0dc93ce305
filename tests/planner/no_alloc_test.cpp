// Planner::Plan (and the solvers it calls) must not touch the heap. Counted by
// tests/testing/alloc_counter.h: operator new and the malloc family (Eigen's allocator) of the
// statically linked planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>

#include "planner/fuel_planner.h"
#include "planner/planner.h"
#include "testing/alloc_counter.h"

namespace ecovil::planner {
namespace {

SignalPreview Route(double now_s) {
  SignalPreview sp;
  const double pos[4] = {300.0, 600.0, 900.0, 1200.0}, onset[4] = {57.0, 47.0, 73.0, 59.0};
  for (int i = 0; i < 4; ++i) AddSignal(sp, MakePeriodicSpat({pos[i], 90.0, onset[i], 46.0, 5.0}, now_s));
  return sp;
}

TEST(PlannerNoAlloc, CounterSeesHeapAllocations) {
  // The counter itself must work, or the test below proves nothing.
  ecovil::testing::AllocationCounter malloc_counter;
  void* volatile p = std::malloc(64);
  EXPECT_EQ(malloc_counter.count(), 1);
  ecovil::testing::AllocationCounter new_counter;
  int* volatile q = new int(3);
  EXPECT_EQ(new_counter.count(), 1);
  std::free(p);
  delete q;
}

TEST(PlannerNoAlloc, PlanDoesNotAllocate) {
  // Every branch: bounded stage (tuning 1, the speed bound is active), free solve, fallback,
  // leader, N = 0, invalid input.
  PlannerOptions tight;
  tight.v2i_range_m = 1500.0;
  tight.dt_des_s = 5.0;
  tight.dt_fea_s = 2.0;
  PlannerOptions loose = tight;
  loose.dt_fea_s = 20.0;
  Planner a(tight), b(loose);
  const SignalPreview sp0 = Route(0.0), sp60 = Route(60.0);
  SignalPreview exhausted;
  AddSignal(exhausted, MakePeriodicSpat({300.0, 90.0, 57.0, 46.0, 5.0}, 0.0, 1));
  const LeadState lead{370.0, 9.0, -0.5};
  PlanResult warm = a.Plan({0.0, 0.0, 0.0}, sp0, 1500.0, std::nullopt);  // warm-up outside counting
  ASSERT_TRUE(warm.timing.speed_guard_active);  // the bounded stage (E20-E22) is exercised
  ASSERT_TRUE(warm.timing.bounded);

  volatile double nan_speed = std::nan("");
  ecovil::testing::AllocationCounter counter;
  double sink = 0.0;
  for (int k = 0; k < 20; ++k) {
    sink += a.Plan({0.0, 0.0, 0.0}, sp0, 1500.0, std::nullopt).a_ref_mps2;
    sink += b.Plan({0.0, 0.0, 0.0}, sp0, 1500.0, std::nullopt).a_ref_mps2;
    sink += b.Plan({60.0, 350.0, 14.0}, sp60, 1500.0, lead).a_ref_mps2;
    sink += b.Plan({60.0, 1300.0, 10.0}, sp60, 1500.0, std::nullopt).a_ref_mps2;
    sink += b.Plan({100.0, 200.0, 10.0}, exhausted, -1.0, std::nullopt).a_ref_mps2;
    sink += b.Plan({0.0, 0.0, nan_speed}, sp0, 1500.0, std::nullopt).a_ref_mps2;
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace ecovil::planner

namespace ecovil::planner {
namespace {

double SpeedSquaredRate(double speed_mps, double accel_mps2, const void*) {
  return 0.2 + 0.001 * speed_mps * speed_mps + 0.1 * std::max(accel_mps2, 0.0);
}

TEST(PlannerNoAlloc, FuelTimingDoesNotAllocate) {
  // SolveFuelTiming (E23-E31) from the bounded plan of the route, with and without virtual knots.
  PlannerOptions o;
  o.v2i_range_m = 1500.0;
  Planner planner(o);
  const PlanResult plan = planner.Plan({0.0, 0.0, 0.0}, Route(0.0), 1500.0, std::nullopt);
  ASSERT_TRUE(core::IsUsable(plan.timing.status));
  const FuelRateModel rate{&SpeedSquaredRate, nullptr};
  FuelPlanOptions split;
  split.max_evaluations = 300;
  FuelPlanOptions plain = split;
  plain.splits_per_segment = 0;
  ecovil::testing::AllocationCounter counter;
  const FuelPlan a = SolveFuelTiming(plan.selection.problem, plan.timing, rate, split);
  const FuelPlan b = SolveFuelTiming(plan.selection.problem, plan.timing, rate, plain);
  const FuelPlanState st = SampleFuelPlan(plan.selection.problem, a, 10.0);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(core::IsUsable(a.status));
  EXPECT_TRUE(core::IsUsable(b.status));
  EXPECT_TRUE(std::isfinite(st.speed_mps));
}

}  // namespace
}  // namespace ecovil::planner
