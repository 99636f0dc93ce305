// Fuel-aware timing (docs/planner-fuel.md E23-E31) with synthetic fuel-rate models whose integrals
// are known in closed form.
#include "planner/fuel_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "planner/timing_solver.h"

namespace ecovil::planner {
namespace {

// Two signals, free end (the TimingSolver tests' problem).
TimingProblem TwoSignalProblem(bool stop) {
  TimingProblem p;
  p.v0_mps = 5.0;
  p.num_signals = 2;
  p.position_m = {200.0, 450.0, 550.0};
  p.xi_min_s = {200.0 / 17.8, 250.0 / 17.8, 100.0 / 17.8};
  p.t_min_s = {20.0, 40.0};
  p.t_max_s = {30.0, 48.0};
  p.t_final_s = 60.0;
  p.fixed_final_speed = stop;
  p.final_speed_mps = 0.0;
  return p;
}

double ConstantRate(double, double, const void* c) { return *static_cast<const double*>(c); }
double SpeedRate(double v, double, const void*) { return v; }
double EffortRate(double, double a, const void*) { return 0.5 * a * a; }
// Moving costs 1 g/s, standing is free: the cheapest stop arrives as early as it can.
double MovingRate(double v, double a, const void*) {
  return v > 1e-9 || std::abs(a) > 1e-9 ? 1.0 : 0.0;
}
double DragRate(double v, double a, const void*) { return 0.01 * v * v + 0.05 * std::max(a, 0.0); }

TimingSolution Start(const TimingProblem& p) {
  const TimingSolution s = SolveTiming(p);
  EXPECT_TRUE(core::IsUsable(s.status));
  return s;
}

TEST(FuelTiming, E23ConstantRateIntegratesToRateTimesHorizon) {
  const TimingProblem p = TwoSignalProblem(true);
  const double c = 0.37;
  FuelPlanOptions o;
  o.max_evaluations = 1;  // the start plan only
  const FuelPlan plan = SolveFuelTiming(p, Start(p), {&ConstantRate, &c}, o);
  ASSERT_TRUE(core::IsUsable(plan.status));
  EXPECT_NEAR(plan.start_fuel_g, c * (p.t_final_s - p.t0_s), 1e-9);
}

TEST(FuelTiming, E23SpeedRateIntegratesToTheDistance) {
  for (int splits : {0, 1, 3}) {
    const TimingProblem p = TwoSignalProblem(false);
    FuelPlanOptions o;
    o.max_evaluations = 1;
    o.splits_per_segment = splits;
    o.samples_per_segment = 256;
    const FuelPlan plan = SolveFuelTiming(p, Start(p), {&SpeedRate, nullptr}, o);
    ASSERT_TRUE(core::IsUsable(plan.status));
    EXPECT_NEAR(plan.start_fuel_g, p.position_m[2] - p.s0_m, 1e-2) << splits;
  }
}

TEST(FuelTiming, E24RejectsASpeedAboveTheCapAWindowMissAndTheAccelLimit) {
  const TimingProblem p = TwoSignalProblem(false);
  FuelPlanOptions o;
  o.max_evaluations = 1;
  o.splits_per_segment = 0;
  const FuelRateModel rate{&SpeedRate, nullptr};
  const FuelPlan plan = SolveFuelTiming(p, Start(p), rate, o);
  ASSERT_TRUE(std::isfinite(PlanFuel(p, plan, rate, o)));
  FuelPlan fast = plan;
  fast.knot_speed_mps[0] = p.v_max_mps + 0.5;  // entering speed above the cap
  EXPECT_TRUE(std::isinf(PlanFuel(p, fast, rate, o)));
  FuelPlan late = plan;
  late.knot_time_s[1] = p.t_max_s[1] + 1.0;  // second signal outside its window
  EXPECT_TRUE(std::isinf(PlanFuel(p, late, rate, o)));
  FuelPlanOptions gentle = o;
  gentle.accel_max_mps2 = 1e-3;  // the start plan accelerates harder than this
  gentle.accel_min_mps2 = -1e-3;
  EXPECT_TRUE(std::isinf(PlanFuel(p, plan, rate, gentle)));
}

TEST(FuelTiming, E25AnEarlyArrivalStandsStillAtTheIdleRate) {
  const TimingProblem p = TwoSignalProblem(true);
  FuelPlanOptions o;
  o.splits_per_segment = 0;
  const FuelPlan early = SolveFuelTiming(p, Start(p), {&MovingRate, nullptr}, o);
  ASSERT_TRUE(core::IsUsable(early.status));
  EXPECT_LT(early.arrival_s, p.t_final_s - 1.0);
  EXPECT_NEAR(early.fuel_g, early.arrival_s - p.t0_s, 1e-6);  // 1 g/s moving, 0 standing
  const FuelPlanState standing = SampleFuelPlan(p, early, 0.5 * (early.arrival_s + p.t_final_s));
  EXPECT_EQ(standing.speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(standing.position_m, p.position_m[2]);
  o.early_stop = false;
  const FuelPlan on_time = SolveFuelTiming(p, Start(p), {&MovingRate, nullptr}, o);
  EXPECT_DOUBLE_EQ(on_time.arrival_s, p.t_final_s);
}

TEST(FuelTiming, E26VirtualKnotsStartOnTheAccelerationOptimalTrajectory) {
  const TimingProblem p = TwoSignalProblem(false);
  const TimingSolution s = Start(p);
  FuelPlanOptions o;
  o.max_evaluations = 1;
  o.splits_per_segment = 2;
  const FuelPlan plan = SolveFuelTiming(p, s, {&SpeedRate, nullptr}, o);
  ASSERT_EQ(plan.num_knots, 9);
  for (double t = 1.0; t < p.t_final_s; t += 3.7) {
    int i = 0;
    while (i < p.num_signals && t > s.t_enter_s[i]) ++i;
    const SegmentPolynomial seg = SolutionSegment(p, s, i);
    const FuelPlanState st = SampleFuelPlan(p, plan, t);
    EXPECT_NEAR(st.position_m, SegmentPosition(seg, t - seg.start_time_s), 1e-6) << t;
    EXPECT_NEAR(st.speed_mps, SegmentSpeed(seg, t - seg.start_time_s), 1e-6) << t;
  }
}

TEST(FuelTiming, E27NeverWorseThanTheStartAndKeepsTheEffortOptimum) {
  const TimingProblem p = TwoSignalProblem(false);
  const TimingSolution s = Start(p);
  // Rate u^2/2: the fuel is the E7 effort, whose optimum the start already is.
  FuelPlanOptions o;
  o.samples_per_segment = 128;
  o.splits_per_segment = 0;
  const FuelPlan effort = SolveFuelTiming(p, s, {&EffortRate, nullptr}, o);
  ASSERT_TRUE(core::IsUsable(effort.status));
  EXPECT_LE(effort.fuel_g, effort.start_fuel_g);
  EXPECT_NEAR(effort.fuel_g, s.cost, 1e-3 * s.cost);
  for (int i = 0; i < p.num_signals; ++i)
    EXPECT_NEAR(effort.timing.t_enter_s[i], s.t_enter_s[i], 0.05);
  // A drag-like rate rewards a steadier speed: the search finds less fuel than the start.
  const FuelPlan drag = SolveFuelTiming(p, s, {&DragRate, nullptr});
  ASSERT_TRUE(core::IsUsable(drag.status));
  EXPECT_LT(drag.fuel_g, 0.99 * drag.start_fuel_g);
  EXPECT_TRUE(std::isfinite(PlanFuel(p, drag, {&DragRate, nullptr})));
}

// MidSUV's shape: a fuel cut (free) above 5 m/s for a <= -0.3 m/s^2, 1 g/s otherwise, also
// standing (the floor equals the idle rate).
double CutRate(double v, double a, const void*) { return v > 5.0 && a <= -0.3 ? 0.0 : 1.0; }
// Hard acceleration is expensive: the search would leave rest more gently than the start plan.
double CubedAccelRate(double, double a, const void*) { return std::pow(std::max(a, 0.0), 3); }

TEST(FuelTiming, E28CoastThenBrakeCoversTheLengthInTheDurationAndEndsAtRest) {
  const double l = 300.0, dt = 30.0, v_a = 15.0, b = 2.0;
  const CoastBrake cb = MakeCoastBrake(l, dt, v_a, b);
  ASSERT_TRUE(cb.ok);
  EXPECT_NEAR(cb.coast_s, (2.0 * l - b * dt * dt) / (v_a - b * dt), 1e-12);
  EXPECT_GT(cb.coast_s, 0.0);
  EXPECT_LT(cb.coast_s, dt);
  EXPECT_NEAR(cb.switch_speed_mps, v_a + cb.coast_accel_mps2 * cb.coast_s, 1e-9);
  EXPECT_NEAR(cb.coast_s + cb.switch_speed_mps / b, dt, 1e-9);  // at rest at dt
  const double covered = v_a * cb.coast_s + 0.5 * cb.coast_accel_mps2 * cb.coast_s * cb.coast_s +
                         cb.switch_speed_mps * cb.switch_speed_mps / (2.0 * b);
  EXPECT_NEAR(covered, l, 1e-9);
  // Too short to need a coast (below the mean speed of braking straight to rest): no profile.
  EXPECT_FALSE(MakeCoastBrake(100.0, 30.0, 15.0, 2.0).ok);
  // Singular: braking at b from the start takes exactly dt.
  EXPECT_FALSE(MakeCoastBrake(56.25, 7.5, 15.0, 2.0).ok);
}

TEST(FuelTiming, E29AStopIsApproachedByACoastWhereTheCutMakesItCheaper) {
  const TimingProblem p = TwoSignalProblem(true);
  FuelPlanOptions o;
  const FuelRateModel rate{&CutRate, nullptr};
  const FuelPlan coast = SolveFuelTiming(p, Start(p), rate, o);
  ASSERT_TRUE(core::IsUsable(coast.status));
  EXPECT_TRUE(coast.stop_coast);
  EXPECT_LE(coast.coast_accel_mps2, -0.3);  // inside the cut
  o.stop_coast = false;
  const FuelPlan cubic = SolveFuelTiming(p, Start(p), rate, o);
  ASSERT_TRUE(core::IsUsable(cubic.status));
  EXPECT_FALSE(cubic.stop_coast);
  EXPECT_LT(coast.fuel_g, cubic.fuel_g - 0.1) << coast.fuel_g << " " << cubic.fuel_g;
  // The sampled plan ends at rest at the stop at t_arr and brakes at b just before.
  const FuelPlanState end = SampleFuelPlan(p, coast, coast.arrival_s - 1e-9);
  EXPECT_NEAR(end.position_m, p.position_m[2], 1e-6);
  EXPECT_NEAR(end.speed_mps, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(end.accel_mps2, -o.stop_brake_decel_mps2);
}

TEST(FuelTiming, E30TheDepartureFloorKeepsALeaveFromRest) {
  TimingProblem p = TwoSignalProblem(true);
  p.v0_mps = 0.0;
  const TimingSolution s = Start(p);
  FuelPlanOptions o;
  o.splits_per_segment = 0;
  const FuelRateModel rate{&CubedAccelRate, nullptr};
  const double check_s = 2.0;
  const FuelPlan free_plan = SolveFuelTiming(p, s, rate, o);
  const double v_start = SolutionSegment(p, s, 0).start_speed_mps +
                         SegmentSpeed(SolutionSegment(p, s, 0), check_s) -
                         SolutionSegment(p, s, 0).start_speed_mps;
  ASSERT_GT(v_start, 0.0);
  // Without E30 the search leaves more gently than the start plan.
  EXPECT_LT(SampleFuelPlan(p, free_plan, p.t0_s + check_s).speed_mps, v_start - 1e-3);
  o.departure_time_s = check_s;
  o.departure_min_speed_mps = v_start - 1e-9;
  const FuelPlan kept = SolveFuelTiming(p, s, rate, o);
  ASSERT_TRUE(core::IsUsable(kept.status));
  EXPECT_GE(SampleFuelPlan(p, kept, p.t0_s + check_s).speed_mps, v_start - 1e-9);
  EXPECT_LE(kept.fuel_g, kept.start_fuel_g);
}

TEST(FuelTiming, E31CoarseToFineIsANoOpWithoutVirtualKnotsAndStaysWithinTheCap) {
  for (bool stop : {false, true}) {
    const TimingProblem p = TwoSignalProblem(stop);
    const TimingSolution s = Start(p);
    FuelPlanOptions on, off;
    off.coarse_to_fine = false;
    // k = 0: the coarse search is the search; the option changes nothing.
    on.splits_per_segment = off.splits_per_segment = 0;
    const FuelPlan a = SolveFuelTiming(p, s, {&DragRate, nullptr}, on);
    const FuelPlan b = SolveFuelTiming(p, s, {&DragRate, nullptr}, off);
    EXPECT_EQ(a.fuel_g, b.fuel_g);
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.knot_time_s, b.knot_time_s);
    // k = 1: the coarse phase counts against the cap, and the result never exceeds the start.
    for (int cap : {2, 10, 60, 4000}) {
      on.splits_per_segment = 1;
      on.max_evaluations = cap;
      const FuelPlan c = SolveFuelTiming(p, s, {&DragRate, nullptr}, on);
      ASSERT_TRUE(core::IsUsable(c.status)) << cap;
      EXPECT_LE(c.evaluations, cap);
      EXPECT_LE(c.fuel_g, c.start_fuel_g);
      EXPECT_NEAR(PlanFuel(p, c, {&DragRate, nullptr}, on), c.fuel_g, 1e-9 * (1.0 + c.fuel_g))
          << cap;
    }
  }
}

TEST(FuelTiming, BadInputIsRefused) {
  const TimingProblem p = TwoSignalProblem(false);
  const TimingSolution s = Start(p);
  EXPECT_EQ(SolveFuelTiming(p, s, {}).status, core::SolveStatus::kInvalidInput);
  FuelPlanOptions o;
  o.splits_per_segment = 9;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "splits_per_segment: must be in 0..3");
  EXPECT_EQ(SolveFuelTiming(p, s, {&SpeedRate, nullptr}, o).status,
            core::SolveStatus::kInvalidInput);
  FuelPlanOptions brake;
  brake.stop_brake_decel_mps2 = 0.0;
  EXPECT_FALSE(brake.IsValid(&why));
  EXPECT_EQ(why, "stop_brake_decel_mps2: must be finite and > 0");
  TimingSolution failed = s;
  failed.status = core::SolveStatus::kInfeasible;
  EXPECT_EQ(SolveFuelTiming(p, failed, {&SpeedRate, nullptr}).status,
            core::SolveStatus::kInvalidInput);
}

}  // namespace
}  // namespace ecovil::planner
