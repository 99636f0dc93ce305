// Fuel-optimal reference (reference/fuel_reference.h): the smoothed MidSUV model and the Ipopt
// fuel optimum through the planner-only case's windows.

#include "reference/fuel_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "control/fuel_model.h"
#include "planner/fuel_planner.h"
#include "planner/timing_solver.h"
#include "reference/regression_case.h"

namespace ecovil::reference {
namespace {

TEST(SmoothedFuel, MatchesTheModelAwayFromItsSwitchingLines) {
  const control::FuelModelParams p;
  const SmoothFuelOptions o;
  // CONTROLLERS.md spot values away from the switches.
  EXPECT_NEAR(SmoothedFuelRate(15.0, 0.0, p, o), control::FuelRate(15.0, 0.0), 2e-3);
  EXPECT_NEAR(SmoothedFuelRate(10.0, 1.0, p, o), control::FuelRate(10.0, 1.0), 2e-3);
  EXPECT_NEAR(SmoothedFuelRate(5.0, 2.0, p, o), control::FuelRate(5.0, 2.0), 2e-3);
  EXPECT_NEAR(SmoothedFuelRate(15.0, -1.0, p, o), 0.0, 1e-6);  // deep in the fuel cut
  const SmoothingError e = SmoothingErrorOnGrid(22.2, -4.5, 2.0, p, o);
  EXPECT_LT(e.max_abs_away_gps, 5e-3);
  EXPECT_LT(e.mean_abs_gps, 5e-3);
  EXPECT_GT(e.max_abs_gps,
            e.max_abs_away_gps);  // the error sits at the switches (not assumed away)
}

// Second differences of the smoothed rate along a in [a_lo, a_hi] at speed v: bounded where the
// model is smooth, of order |slope jump| / h at a kink.
double MaxSecondDifference(double v, double a_lo, double a_hi, double h) {
  const control::FuelModelParams p;
  const SmoothFuelOptions o;
  double worst = 0.0;
  for (double a = a_lo; a <= a_hi; a += h / 3.0) {
    const double d2 = (SmoothedFuelRate(v, a + h, p, o) - 2.0 * SmoothedFuelRate(v, a, p, o) +
                       SmoothedFuelRate(v, a - h, p, o)) /
                      (h * h);
    worst = std::max(worst, std::abs(d2));
  }
  return worst;
}

TEST(SmoothedFuel, HasNoKinkWhereThePolynomialCrossesZeroInsideTheCutBlend) {
  // At 15 m/s the polynomial is 0 at about -0.43 m/s^2, 0.07 m/s^2 below the cut line, where the
  // cut logistic still weighs it by about 0.2. The blends of width 0.05 bend the rate by at most
  // a few hundred g/s per (m/s^2)^2; a hard clip there jumps the slope by ~0.4, i.e. ~4000 at
  // h=1e-4.
  for (const double v : {12.0, 15.0, 18.0}) {
    EXPECT_LT(MaxSecondDifference(v, -1.0, 0.0, 1e-4), 1000.0) << "v " << v;
  }
}

TEST(FuelReference, OptimumThroughThePlannerOnlyWindowsIsNoWorseThanThePlanAndMeetsTheBounds) {
  const FuelReferenceOptions o;
  int compared = 0;
  for (const RegressionCase& rc : BuildRegressionCases()) {
    if (rc.tuning.label != "no_traffic" && rc.tuning.label != "upstream") continue;
    const planner::TimingProblem& p = rc.selection.problem;
    const planner::TimingSolution plan = planner::SolveTiming(p);
    ASSERT_TRUE(core::IsUsable(plan.status)) << rc.tuning.label;
    const FuelComparison c = CompareFuel(p, plan, o);
    ASSERT_EQ(c.status, core::SolveStatus::kSolved)
        << rc.tuning.label << " " << c.ipopt_status_name;
    // Ipopt starts from the plan: its optimum is no worse (exact model, up to the smoothing error).
    EXPECT_LE(c.optimum.exact_g, c.plan.exact_g + 0.01 * c.plan.exact_g) << rc.tuning.label;
    EXPECT_GT(c.optimum.exact_g, 0.5 * c.plan.exact_g) << rc.tuning.label;
    EXPECT_NEAR(c.gap_rel, (c.plan.exact_g - c.optimum.exact_g) / c.optimum.exact_g, 1e-12);
    // Speed bounds hold at the nodes; between them v is quadratic and may pass a bound by up to
    // h^2 |u'| / 8 (measured here: 0.055 m/s below zero while the optimum stops).
    EXPECT_LE(c.optimum.max_speed_mps, p.v_max_mps + 0.1) << rc.tuning.label;
    EXPECT_GE(c.optimum.min_speed_mps, -0.1) << rc.tuning.label;
    EXPECT_GE(c.optimum.min_accel_mps2, o.accel_min_mps2 - 1e-6) << rc.tuning.label;
    EXPECT_LE(c.optimum.max_accel_mps2, o.accel_max_mps2 + 1e-6) << rc.tuning.label;
    // The smoothing changes the fuel of either trajectory by well under 2 %.
    EXPECT_LT(std::abs(c.optimum.smoothed_g - c.optimum.exact_g), 0.02 * c.optimum.exact_g)
        << rc.tuning.label;
    EXPECT_LT(std::abs(c.plan.smoothed_g - c.plan.exact_g), 0.02 * c.plan.exact_g)
        << rc.tuning.label;
    // The phases split the same grid: their times add up to the horizon and their grams to the
    // total; the fuel cut is braking (its line lies below a = 0).
    for (const TrajectoryFuel* t : {&c.plan, &c.optimum}) {
      EXPECT_NEAR(t->accel_s + t->hold_s + t->brake_s, c.duration_s, 1e-6) << rc.tuning.label;
      EXPECT_NEAR(t->accel_g + t->hold_g + t->brake_g, t->exact_g, 1e-9 * t->exact_g)
          << rc.tuning.label;
      EXPECT_GT(t->accel_g, 0.0) << rc.tuning.label;  // both leave s = 0 from rest
      EXPECT_GT(t->brake_s, 0.0) << rc.tuning.label;  // and stop at the stop sign
      EXPECT_GT(t->fuel_cut_s, 0.0) << rc.tuning.label;
      EXPECT_LE(t->fuel_cut_s, t->brake_s + 1e-9) << rc.tuning.label;
    }
    ++compared;
  }
  EXPECT_EQ(compared, 2);
}

TEST(FuelAwarePlan, MidSuvRateModelIsTheControlLayersRate) {
  const control::FuelModelParams params;
  const planner::FuelRateModel rate = MidSuvRateModel(params);
  for (double v : {0.0, 5.0, 9.0, 12.0, 17.8})
    for (double a : {-2.0, -0.3, 0.0, 0.5, 1.5})
      EXPECT_EQ(rate(v, a), control::FuelRate(v, a, 0.0, params));
}

TEST(FuelAwarePlan, SavesFuelOnThePlannerOnlyCasesOnTheFineGrid) {
  // The planner-only cases (stop-ending): the fuel-aware plan burns less than the
  // acceleration-optimal plan on the reference's own 0.01 s grid (not only under E23), and the
  // start of its search integrates to the plan's fuel there (same trajectory).
  const control::FuelModelParams params;
  const planner::FuelRateModel rate = MidSuvRateModel(params);
  for (const RegressionCase& rc : BuildRegressionCases()) {
    const planner::TimingProblem& p = rc.selection.problem;
    const planner::TimingSolution s = planner::SolveTiming(p);
    ASSERT_TRUE(core::IsUsable(s.status)) << rc.tuning.label;
    planner::FuelPlanOptions start_only;
    start_only.max_evaluations = 1;
    const planner::FuelPlan start = planner::SolveFuelTiming(p, s, rate, start_only);
    const planner::FuelPlan fuel = planner::SolveFuelTiming(p, s, rate);
    ASSERT_TRUE(core::IsUsable(fuel.status)) << rc.tuning.label;
    const double start_g = FuelOfPlan(p, start).exact_g;
    const double fuel_g = FuelOfPlan(p, fuel).exact_g;
    EXPECT_NEAR(start_g, start.start_fuel_g, 5e-3 * start_g)
        << rc.tuning.label;  // E23 vs fine grid
    EXPECT_LT(fuel_g, start_g - 0.002 * start_g) << rc.tuning.label;
  }
}

// The synthetic corridor's stop-ending replan at t = 220.1 s of a cav run (ecovil reference
// --fuel, rounded): one signal at 1200 m, a stop sign at 1500 m.
planner::TimingProblem SyntheticStopReplan() {
  planner::TimingProblem p;
  p.t0_s = 220.1;
  p.s0_m = 1077.574;
  p.v0_mps = 16.178;
  p.num_signals = 1;
  p.position_m = {1200.0, 1500.0};
  p.xi_min_s = {6.8779, 16.8539};
  p.t_min_s = {226.9779};
  p.t_max_s = {228.9779};
  p.t_final_s = 255.832;
  p.fixed_final_speed = true;
  p.final_speed_mps = 0.0;
  return p;
}

TEST(FuelAwarePlan, E31TheCoarseSearchLeavesTheBasinTheFullSearchIsStuckIn) {
  // From the acceleration-optimal plan the full search (one virtual knot per segment) accelerates
  // to the signal and then coasts in the fuel cut; leaving it raises the rate on every sample of
  // the coast at once, so no single compass step is a descent. The coarse search (the signal's
  // entering time and speed and the arrival only, E28 from the signal) moves the whole coast with
  // the entering speed and finds the cheaper plan; measured +22.9 % above the Ipopt optimum
  // without E31, -4.2 % with it (ecovil reference --fuel).
  const planner::TimingProblem p = SyntheticStopReplan();
  const planner::TimingSolution s = planner::SolveTiming(p);
  ASSERT_TRUE(core::IsUsable(s.status));
  const control::FuelModelParams params;
  const planner::FuelRateModel rate = MidSuvRateModel(params);
  planner::FuelPlanOptions without;
  without.coarse_to_fine = false;
  const planner::FuelPlan stuck = planner::SolveFuelTiming(p, s, rate, without);
  const planner::FuelPlan e31 = planner::SolveFuelTiming(p, s, rate);
  ASSERT_TRUE(core::IsUsable(stuck.status));
  ASSERT_TRUE(core::IsUsable(e31.status));
  const double stuck_g = FuelOfPlan(p, stuck).exact_g;
  const double e31_g = FuelOfPlan(p, e31).exact_g;
  EXPECT_LT(e31_g, 0.9 * stuck_g) << "E31 " << e31_g << " g, without " << stuck_g << " g";
  EXPECT_LE(e31.fuel_g, e31.start_fuel_g);
  EXPECT_LE(e31.evaluations, planner::FuelPlanOptions{}.max_evaluations);
  // The Ipopt fuel optimum from the plan and from both fuel plans: E31's plan within 1 % of the
  // best of them (below it here: Ipopt's smoothed cut charges a coast just inside the cut line).
  const FuelComparison c = CompareFuel(p, s, {}, {&stuck, &e31});
  ASSERT_TRUE(core::IsUsable(c.status)) << c.ipopt_status_name;
  ASSERT_EQ(c.optimum_start_g.size(), 3u);
  EXPECT_LT(e31_g, 1.01 * c.optimum.exact_g) << "optimum " << c.optimum.exact_g << " g";
  EXPECT_GT(stuck_g, 1.1 * c.optimum.exact_g);
  // The optimum is the best usable start's.
  for (double g : c.optimum_start_g)
    if (std::isfinite(g)) EXPECT_LE(c.optimum.exact_g, g + 1e-12);
}

}  // namespace
}  // namespace ecovil::reference
