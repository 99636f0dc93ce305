// Speed-limit zones (E1 sub-segments): minimum times, v_max.c, the guard's per-segment bound.
#include "planner/speed_limits.h"

#include <gtest/gtest.h>

#include "planner/planner.h"
#include "planner/timing_solver.h"
#include "planner/window_selector.h"

namespace ecovil::planner {
namespace {

SpeedLimitProfile TwoZones() {
  SpeedLimitProfile p;
  p.num_zones = 2;
  p.zones[0] = {0.0, 20.0};
  p.zones[1] = {500.0, 10.0};
  return p;
}

TEST(SpeedLimits, MinTravelTimeSumsSubSegments) {
  const SpeedLimitProfile p = TwoZones();
  EXPECT_DOUBLE_EQ(MinTravelTime(p, 15.0, 300.0, 700.0), 200.0 / 20.0 + 200.0 / 10.0);
  EXPECT_DOUBLE_EQ(MinTravelTime(p, 15.0, -150.0, 0.0), 150.0 / 15.0);  // before the first zone: default
  EXPECT_DOUBLE_EQ(MinTravelTime(SpeedLimitProfile{}, 15.0, 0.0, 300.0), 20.0);
  EXPECT_DOUBLE_EQ(SpeedLimitAt(p, 15.0, 499.9), 20.0);
  EXPECT_DOUBLE_EQ(SpeedLimitAt(p, 15.0, 500.0), 10.0);
  EXPECT_DOUBLE_EQ(LowestLimit(p, 15.0, 100.0, 600.0), 10.0);
  EXPECT_DOUBLE_EQ(LowestLimit(p, 15.0, 100.0, 400.0), 20.0);
}

TEST(SpeedLimits, SelectorUsesZonesForE1) {
  SelectorOptions o;
  o.speed_limit_mps = 20.0;
  o.speed_limits = TwoZones();
  o.v2i_range_m = 1000.0;
  SignalPreview sp;
  AddSignal(sp, MakePeriodicSpat({400.0, 90.0, 0.0, 80.0, 5.0}, 0.0));
  AddSignal(sp, MakePeriodicSpat({800.0, 90.0, 0.0, 80.0, 5.0}, 0.0));
  const WindowSelection sel = SelectWindows(0.0, 0.0, 10.0, sp, -1.0, o);
  ASSERT_EQ(sel.num_signals, 2);
  EXPECT_DOUBLE_EQ(sel.problem.xi_min_s[0], 400.0 / 20.0);
  EXPECT_DOUBLE_EQ(sel.problem.xi_min_s[1], 100.0 / 20.0 + 300.0 / 10.0);
  // v_max.c = 800 m / (20 + 35) s, v_des = 0.9 v_max.c.
  EXPECT_NEAR(sel.v_des_mps, 0.9 * 800.0 / 55.0, 1e-12);
  EXPECT_DOUBLE_EQ(sel.problem.segment_v_max_mps[0], 20.0);
  EXPECT_DOUBLE_EQ(sel.problem.segment_v_max_mps[1], 10.0);
  EXPECT_DOUBLE_EQ(sel.problem.segment_v_max_mps[2], 10.0);
}

TEST(SpeedLimits, GuardRespectsTheLowerZoneLimit) {
  // Segment 2 (300..600 m) lies in a 12 m/s zone; its unconstrained optimum exceeds that.
  TimingProblem p;
  p.v0_mps = 6.020;
  p.num_signals = 2;
  p.position_m = {300.0, 600.0, 700.0};
  p.v_max_mps = 17.8;
  p.segment_v_max_mps = {17.8, 12.0, 17.8};
  p.xi_min_s = {300.0 / 17.8, 300.0 / 12.0, 100.0 / 17.8};
  p.t_min_s = {24.300, 57.382};
  p.t_max_s = {34.208, 60.630};
  p.t_final_s = 67.5;
  TimingOptions off;
  off.enforce_speed_bounds = false;
  const TimingSolution unguarded = SolveTiming(p, off);
  ASSERT_TRUE(core::IsUsable(unguarded.status));
  ASSERT_GT(unguarded.v_peak_mps[1], 12.2);  // the case is meaningful
  const TimingSolution guarded = SolveTiming(p);
  ASSERT_EQ(guarded.status, core::SolveStatus::kSolved);
  EXPECT_LE(guarded.v_peak_mps[1], 12.0 + 1e-3);
  EXPECT_LE(guarded.v_peak_mps[0], 17.8 + 1e-3);
  EXPECT_LE(guarded.v_peak_mps[2], 17.8 + 1e-3);
  EXPECT_GE(guarded.cost, unguarded.cost);
}

TEST(SpeedLimits, CommandedSpeedStaysUnderTheLocalLimit) {
  PlannerOptions o;
  o.speed_limit_mps = 20.0;
  o.speed_limits = TwoZones();
  Planner planner(o);
  const PlanResult r = planner.Plan({0.0, 600.0, 12.0}, SignalPreview{}, -1.0, std::nullopt);
  EXPECT_LE(r.v_ref_mps, 10.0);
  EXPECT_GE(r.a_ref_mps2, o.accel_min_mps2);
}

TEST(SpeedLimits, RejectsUnsortedZones) {
  PlannerOptions o;
  o.speed_limits.num_zones = 2;
  o.speed_limits.zones[0] = {500.0, 10.0};
  o.speed_limits.zones[1] = {0.0, 20.0};
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "speed_limits.zones[1]: zones must be sorted by start_m");
}

}  // namespace
}  // namespace ecovil::planner
