// cav-fuel (CavOptions::fuel_aware, docs/controllers.md "cav-fuel"): the CAV whose replans refine
// the acceleration-optimal timing for MidSUV fuel (planner::SolveFuelTiming, docs/planner-fuel.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "closed_loop.h"
#include "control/cav_controller.h"
#include "control/fuel_model.h"
#include "testing/alloc_counter.h"

namespace ecovil::control {
namespace {

constexpr core::SimTimeMs kStepMs = 100;

using test::PeriodicSignal;

CavOptions Options(bool fuel_aware) {
  CavOptions o;
  o.planner.v2i_range_m = 600.0;
  o.planner.speed_limit_mps = 15.0;
  o.fuel_aware = fuel_aware;
  return o;
}

// Two fixed-time signals ahead of a vehicle at 12 m/s: the first red now (green from 20 s), the
// second green later, so the plan slows for the first window.
const planner::PeriodicTiming kS1{200.0, 60.0, 20.0, 25.0, 3.0};
const planner::PeriodicTiming kS2{500.0, 60.0, 45.0, 25.0, 3.0};

ControllerInput ApproachInput(double t_s, double position_m, double speed_mps) {
  ControllerInput in;
  in.now_ms = core::FromSeconds(t_s);
  in.position_m = position_m;
  in.speed_mps = speed_mps;
  in.speed_limit_mps = 15.0;
  for (const auto* p : {&kS1, &kS2}) {
    if (p->position_m > position_m) (void)AddSignal(in, PeriodicSignal(*p, t_s));
  }
  return in;
}

struct DriveLog {
  double fuel_g = 0.0;
  double cross_s1_s = -1.0;
  double cross_s2_s = -1.0;
  bool crossed_on_red = false;
};

// The controller drives the lag vehicle model through both signals; MidSUV fuel of the driven
// trajectory (grade 0) until the vehicle passes 600 m or the time runs out.
DriveLog Drive(CavController& cav) {
  DriveLog log;
  VehicleModel ego({}, {0.0, 12.0, 0.0});
  FuelAccumulator fuel;
  for (int i = 0; i < 900 && ego.state().position_m < 600.0; ++i) {
    const double t_s = core::ToSeconds(i * kStepMs);
    const ControllerInput in = ApproachInput(t_s, ego.state().position_m, ego.state().speed_mps);
    const ControllerOutput out = cav.Step(in, kStepMs);
    const double before_m = ego.state().position_m;
    (void)ego.Step(out.command_mps2, kStepMs);
    (void)fuel.Add(ego.state().speed_mps, ego.state().accel_mps2, 0.0, kStepMs);
    for (const auto* p : {&kS1, &kS2}) {
      if (before_m <= p->position_m && ego.state().position_m > p->position_m) {
        (p == &kS1 ? log.cross_s1_s : log.cross_s2_s) = t_s;
        log.crossed_on_red |= PeriodicSignal(*p, t_s).state == LightState::kRed;
      }
    }
  }
  log.fuel_g = fuel.total_fuel_g();
  return log;
}

TEST(CavFuel, IsNamedCavFuelAndKeepsTheAnalyticPlanOfCav) {
  CavController cav(Options(false)), fuel(Options(true));
  EXPECT_EQ(cav.name(), "cav");
  EXPECT_EQ(fuel.name(), "cav-fuel");
  const ControllerInput in = ApproachInput(0.0, 0.0, 12.0);
  (void)cav.Step(in, kStepMs);
  (void)fuel.Step(in, kStepMs);
  // Same horizon, windows and acceleration-optimal plan: only a_FF's source differs.
  ASSERT_EQ(fuel.info().plan.source, planner::PlanSource::kTrajectory);
  EXPECT_EQ(fuel.info().plan.timing.t_enter_s, cav.info().plan.timing.t_enter_s);
  EXPECT_EQ(fuel.info().plan.a_ref_mps2, cav.info().plan.a_ref_mps2);
  EXPECT_FALSE(cav.info().fuel_tracked);
  EXPECT_EQ(cav.fuel_counts().tracked, 0);
  EXPECT_TRUE(fuel.info().fuel_tracked);
  EXPECT_EQ(fuel.fuel_counts().tracked, 1);
}

TEST(CavFuel, RefinedPlanUsesLessModelFuelThanCavsPlanOnTheSameProblem) {
  CavController cav(Options(false)), fuel(Options(true));
  const ControllerInput in = ApproachInput(0.0, 0.0, 12.0);
  (void)cav.Step(in, kStepMs);
  (void)fuel.Step(in, kStepMs);
  const planner::FuelPlan& f = fuel.info().fuel;
  ASSERT_TRUE(core::IsUsable(f.status));
  // The start of the search is cav's plan: its E23 fuel, evaluated independently here.
  planner::FuelPlanOptions one;
  one.max_evaluations = 1;
  const FuelModelParams params;
  const planner::FuelRateModel rate{[](double v, double a, const void* c) {
                                      return FuelRate(v, a, 0.0,
                                                      *static_cast<const FuelModelParams*>(c));
                                    },
                                    &params};
  const planner::FuelPlan start = planner::SolveFuelTiming(cav.info().plan.selection.problem,
                                                           cav.info().plan.timing, rate, one);
  ASSERT_TRUE(core::IsUsable(start.status));
  EXPECT_NEAR(f.start_fuel_g, start.fuel_g, 1e-9);
  EXPECT_LT(f.fuel_g, 0.99 * start.fuel_g) << "refined " << f.fuel_g << " g, cav " << start.fuel_g;
  // The refined plan keeps the selected windows: it still enters signal 1 inside its bounds.
  const planner::TimingProblem& p = cav.info().plan.selection.problem;
  EXPECT_GE(f.timing.t_enter_s[0], p.t_min_s[0] - 1e-9);
  EXPECT_LE(f.timing.t_enter_s[0], p.t_max_s[0] + 1e-9);
}

TEST(CavFuel, DrivesTheRefinedPlanWithLessFuelAndNoRedCrossing) {
  CavController cav(Options(false)), fuel(Options(true));
  const DriveLog a = Drive(cav);
  const DriveLog b = Drive(fuel);
  ASSERT_GT(a.cross_s2_s, 0.0);
  ASSERT_GT(b.cross_s2_s, 0.0);
  EXPECT_FALSE(a.crossed_on_red);
  EXPECT_FALSE(b.crossed_on_red);
  EXPECT_LT(b.fuel_g, a.fuel_g) << "cav-fuel " << b.fuel_g << " g, cav " << a.fuel_g << " g";
  std::printf("closed loop: cav %.3f g (s2 at %.1f s), cav-fuel %.3f g (s2 at %.1f s)\n", a.fuel_g,
              a.cross_s2_s, b.fuel_g, b.cross_s2_s);
  EXPECT_NEAR(b.cross_s2_s, a.cross_s2_s, 5.0);
  EXPECT_GT(fuel.fuel_counts().tracked, 0);
  // At most the replan at the first line: at t = 21.0 s the vehicle is 4 cm before it, 0.05 s
  // before its window opens, and the analytic plan stands at the line 0.05 s later (outside E24:
  // the search has no feasible start, the analytic plan drives; cav commands the same -4.5 m/s^2
  // there).
  EXPECT_LE(fuel.fuel_counts().fallbacks, 1);
}

TEST(CavFuel, WithOneEvaluationTheRefinedPlanIsCavsAndDrivesLikeIt) {
  CavOptions o = Options(true);
  o.fuel_plan.max_evaluations = 1;  // the start plan only (kMaxIterations, usable)
  CavController cav(Options(false)), fuel(o);
  const ControllerInput in = ApproachInput(0.0, 0.0, 12.0);
  (void)cav.Step(in, kStepMs);
  (void)fuel.Step(in, kStepMs);
  ASSERT_TRUE(fuel.info().fuel_tracked);
  EXPECT_NEAR(fuel.info().a_ff_mps2, cav.info().plan.a_ff_mps2, 1e-6);
  EXPECT_NEAR(fuel.info().a_ref_mps2, cav.info().a_ref_mps2, 1e-6);
}

TEST(CavFuel, AStopAtALineWithNoGreenAheadIsRefinedAndEndsBeforeTheLine) {
  // The only signal shows no green within the horizon: the plan ends at rest on its line (a
  // stop-ending replan, where the refinement gains most); the refined stop still ends before it.
  CavController fuel(Options(true));
  VehicleModel ego({}, {0.0, 10.0, 0.0});
  int tracked_replans = 0;
  for (int i = 0; i < 300; ++i) {
    ControllerInput in;
    in.now_ms = i * kStepMs;
    in.position_m = ego.state().position_m;
    in.speed_mps = ego.state().speed_mps;
    in.speed_limit_mps = 15.0;
    SignalAhead s;
    s.position_m = 100.0;
    s.state = LightState::kRed;
    s.next_change_ms = 200'000;
    s.num_windows = 0;
    (void)AddSignal(in, s);
    (void)ego.Step(fuel.Step(in, kStepMs).command_mps2, kStepMs);
    tracked_replans += fuel.info().fuel_tracked ? 1 : 0;
  }
  EXPECT_GT(tracked_replans, 0);
  EXPECT_LT(ego.state().position_m, 100.0);
  EXPECT_GT(ego.state().position_m, 90.0);
  EXPECT_LT(ego.state().speed_mps, 0.1);
  const CavFuelCounts& c = fuel.fuel_counts();
  EXPECT_EQ(c.tracked + c.fallbacks + c.not_refined, 300);  // a replan every step (100 ms)
}

TEST(CavFuel, FromRestNeverLeavesLaterThanCav) {
  // Standing costs MidSUV's floor rate, as creeping does: a refined plan from rest that departs
  // later is not tracked (RefineForFuel), so the receding horizon cannot postpone the departure.
  int deferred = 0;
  for (int k = 0; k <= 40; ++k) {
    const double t_s = 0.5 * k;
    for (const double s_m : {0.0, 150.0, 195.0}) {
      CavController cav(Options(false)), fuel(Options(true));
      const ControllerInput in = ApproachInput(t_s, s_m, 0.0);
      (void)cav.Step(in, kStepMs);
      (void)fuel.Step(in, kStepMs);
      EXPECT_GE(fuel.info().a_ref_mps2, cav.info().a_ref_mps2 - 1e-12)
          << t_s << " s, " << s_m << " m";
      deferred += fuel.fuel_counts().fallbacks;
    }
  }
  EXPECT_GT(deferred, 0) << "no state at rest where the refined plan would depart later";
}

TEST(CavFuel, BadFuelPlanOptionsThrow) {
  CavOptions o = Options(true);
  o.fuel_plan.samples_per_segment = 0;
  EXPECT_THROW(CavController{o}, std::invalid_argument);
}

TEST(CavFuel, StepDoesNotAllocate) {
  CavController fuel(Options(true));
  (void)fuel.Step(ApproachInput(0.0, 0.0, 12.0), kStepMs);
  long allocations = 0;
  {
    ecovil::testing::AllocationCounter counter;
    for (int i = 1; i <= 50; ++i) {
      ControllerInput in = ApproachInput(core::ToSeconds(i * kStepMs), 1.1 * i, 11.0);
      in.leader = LeaderObservation{40.0, 10.0, -0.2};
      (void)fuel.Step(in, kStepMs);
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(fuel.fuel_counts().tracked, 0);
}

}  // namespace
}  // namespace ecovil::control
