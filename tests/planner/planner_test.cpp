// Planner: full step (E1-E14), degenerate inputs, ensemble, and a closed loop on the synthetic route.
#include "planner/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace ecovil::planner {
namespace {

constexpr double kStopSignM = 1500.0;
constexpr double kPos[4] = {300.0, 600.0, 900.0, 1200.0};
constexpr double kOnset[4] = {57.0, 47.0, 73.0, 59.0};

// Synthetic route (SCENARIOS.md): cycle 90 = 46 g + 5 a + 39 r.
SignalPreview SyntheticRoute(double now_s) {
  SignalPreview sp;
  for (int i = 0; i < 4; ++i) AddSignal(sp, MakePeriodicSpat({kPos[i], 90.0, kOnset[i], 46.0, 5.0}, now_s));
  return sp;
}

bool IsGreen(int signal, double t_s) {
  const double phase = std::fmod(t_s - kOnset[signal] + 900.0, 90.0);
  return phase < 51.0;  // green + amber
}

PlannerOptions Tuning(double r_des, double dt_des, double dt_fea) {
  PlannerOptions o;
  o.v2i_range_m = 1500.0;
  o.r_des = r_des;
  o.dt_des_s = dt_des;
  o.dt_fea_s = dt_fea;
  return o;
}

void ExpectFinite(const PlanResult& r) {
  EXPECT_TRUE(std::isfinite(r.a_ref_mps2));
  EXPECT_TRUE(std::isfinite(r.v_ref_mps));
  EXPECT_TRUE(std::isfinite(r.a_ff_mps2));
  EXPECT_TRUE(std::isfinite(r.a_cf_mps2));
  EXPECT_TRUE(std::isfinite(r.cost));
}

TEST(Planner, RegressionCaseEntersEverySignalInsideItsFeasibleWindow) {
  Planner planner(Tuning(0.9, 5.0, 20.0));
  const PlanResult r = planner.Plan({0.0, 0.0, 0.0}, SyntheticRoute(0.0), kStopSignM, std::nullopt);
  ASSERT_EQ(r.status, core::SolveStatus::kSolved);
  ASSERT_EQ(r.source, PlanSource::kTrajectory);
  ASSERT_EQ(r.selection.num_signals, 4);
  EXPECT_TRUE(r.selection.ends_at_stop_sign);
  for (int i = 0; i < 4; ++i) {
    EXPECT_GE(r.timing.t_enter_s[i], r.selection.problem.t_min_s[i] - 1e-9);
    EXPECT_LE(r.timing.t_enter_s[i], r.selection.problem.t_max_s[i] + 1e-9);
    EXPECT_TRUE(IsGreen(i, r.timing.t_enter_s[i])) << i;
    EXPECT_LE(r.timing.v_peak_mps[i], 17.8);
    EXPECT_GE(r.timing.v_min_mps[i], -1e-9);
  }
  EXPECT_NEAR(r.timing.v_enter_mps[4], 0.0, 1e-12);  // at rest at the stop sign
  // The stitched trajectory is continuous and reaches the stop sign at t_f.
  const TrajectoryPoint end = EvaluateTrajectory(r, r.timing.t_enter_s[4]);
  EXPECT_NEAR(end.s_m, kStopSignM, 1e-6);
  for (int i = 0; i < 4; ++i) {
    const TrajectoryPoint before = EvaluateTrajectory(r, r.timing.t_enter_s[i] - 1e-9);
    const TrajectoryPoint after = EvaluateTrajectory(r, r.timing.t_enter_s[i] + 1e-9);
    EXPECT_NEAR(before.s_m, kPos[i], 1e-6);
    EXPECT_NEAR(before.v_mps, after.v_mps, 1e-6);
    EXPECT_NEAR(before.a_mps2, after.a_mps2, 1e-5);  // lambda2 continuity (E8): u is continuous
  }
  EXPECT_GT(r.a_ref_mps2, 0.0);  // from rest it moves off
}

TEST(Planner, ClosedLoopCrossesEverySignalInGreenAndStopsAtTheStopSign) {
  for (const PlannerOptions& o : {Tuning(0.9, 5.0, 20.0), Tuning(0.7, 5.0, 20.0), Tuning(0.9, 1.0, 2.0)}) {
    Planner planner(o);
    double t = 0.0, s = 0.0, v = 0.0, v_max_seen = 0.0;
    int next = 0;
    bool stopped = false;
    for (int k = 0; k < 4000 && !stopped; ++k) {
      const PlanResult r = planner.Plan({t, s, v}, SyntheticRoute(t), kStopSignM, std::nullopt);
      ExpectFinite(r);
      const double a = r.a_ref_mps2, dt = o.step_s;
      ASSERT_GE(a, o.accel_min_mps2 - 1e-12);
      ASSERT_LE(a, o.accel_max_mps2 + 1e-12);
      const double s_next = s + v * dt + 0.5 * a * dt * dt;
      while (next < 4 && s_next >= kPos[next]) {
        const double t_cross = t + (kPos[next] - s) / std::max(v, 1e-3);
        EXPECT_TRUE(IsGreen(next, t_cross)) << "signal " << next << " at " << t_cross << " r_des " << o.r_des;
        ++next;
      }
      s = s_next;
      v = std::max(0.0, v + a * dt);
      t += dt;
      v_max_seen = std::max(v_max_seen, v);
      stopped = s > kStopSignM - 0.5 && v < 0.05;
      ASSERT_LE(s, kStopSignM + 0.5) << "ran the stop sign";
    }
    EXPECT_TRUE(stopped);
    EXPECT_EQ(next, 4);
    EXPECT_LE(v_max_seen, o.speed_limit_mps + 1e-9);
  }
}

TEST(Planner, CommandedSpeedNeverExceedsTheLimit) {
  Planner planner(Tuning(0.9, 5.0, 20.0));
  for (double v0 : {17.0, 17.79, 17.8, 19.0}) {
    const PlanResult r = planner.Plan({10.0, 100.0, v0}, SyntheticRoute(10.0), kStopSignM, std::nullopt);
    ExpectFinite(r);
    EXPECT_LE(r.v_ref_mps, 17.8) << v0;
    EXPECT_GE(r.v_ref_mps, 0.0);
  }
}

TEST(Planner, NoSignalInRangeRecedesWithAFreeEnd) {
  PlannerOptions o = Tuning(0.9, 5.0, 20.0);
  o.v2i_range_m = 0.0;
  Planner planner(o);
  const PlanResult r = planner.Plan({0.0, 0.0, 5.0}, SyntheticRoute(0.0), -1.0, std::nullopt);
  EXPECT_EQ(r.status, core::SolveStatus::kSolved);
  EXPECT_EQ(r.selection.num_signals, 0);
  EXPECT_FALSE(r.selection.problem.fixed_final_speed);
  EXPECT_GT(r.a_ref_mps2, 0.0);  // speeds up towards v_des
  ExpectFinite(r);
}

TEST(Planner, HandlesASignalAtTheCurrentPosition) {
  Planner planner(Tuning(0.9, 5.0, 20.0));
  // At rest 1 mm before signal 1 during red (red until 57): must not move off.
  PlanResult r = planner.Plan({30.0, 300.0 - 1e-3, 0.0}, SyntheticRoute(30.0), kStopSignM, std::nullopt);
  ExpectFinite(r);
  EXPECT_LE(r.v_ref_mps, 0.5);  // creeps at most: the line is reached, not crossed, before green
  // Moving at 15 m/s 1 mm before the line in green: carries on.
  r = planner.Plan({70.0, 300.0 - 1e-3, 15.0}, SyntheticRoute(70.0), kStopSignM, std::nullopt);
  ExpectFinite(r);
  EXPECT_GT(r.v_ref_mps, 10.0);
}

TEST(Planner, UnreachableWindowFallsBackSafely) {
  // SPaT list with no usable window left for signal 1: plan to rest at its stop line.
  SignalPreview sp;
  SignalSpat s = MakePeriodicSpat({300.0, 90.0, 57.0, 46.0, 5.0}, 0.0, 1);  // only [57, 108)
  AddSignal(sp, s);
  Planner planner(Tuning(0.9, 5.0, 20.0));
  const PlanResult r = planner.Plan({100.0, 200.0, 10.0}, sp, -1.0, std::nullopt);
  EXPECT_EQ(r.status, core::SolveStatus::kInfeasible);
  ExpectFinite(r);
  EXPECT_LT(r.a_ref_mps2, 0.0);  // slows down for the line
}

TEST(Planner, HeldBackOnceDoesNotInheritAStretchedFinalTime) {
  // After the last signal, 400 m before the stop sign, slowed to 2 m/s once (e.g. by a queue): the
  // closed loop must reach the sign about as fast as from v_des, not on a final time stretched from
  // the slow speed and pinned (issue 8 cause 2: 1.5 * 400 / 8 = 75 s).
  Planner planner(Tuning(0.9, 5.0, 20.0));
  double t = 0.0, s = 800.0, v = 2.0;
  double reached_s = -1.0;
  for (int k = 0; k < 900 && reached_s < 0.0; ++k) {
    const PlanResult r = planner.Plan({t, s, v}, SignalPreview{}, 1200.0, std::nullopt);
    ASSERT_TRUE(core::IsUsable(r.status)) << core::ToString(r.status) << " at t " << t << " s " << s << " v " << v;
    const double a = r.a_ref_mps2, dt = 0.1;
    s += v * dt + 0.5 * a * dt * dt;
    v = std::max(0.0, v + a * dt);
    t += dt;
    if (s > 1195.0) reached_s = t;
  }
  ASSERT_GT(reached_s, 0.0);
  EXPECT_LT(reached_s, 45.0);  // measured 42 s; 400 m at v_des = 16 m/s plus a comfort stop is 30 s
}

TEST(Planner, FallbackNeverBrakesToRestBeforeAGreenReachableLine) {
  // The first signal is green for another 30 s and 100 m ahead: the fallback drives on towards
  // v_des (the host's light rule stays the safety net) instead of stopping on a green line.
  const PlannerOptions o = Tuning(0.9, 1.0, 2.0);
  SignalPreview sp;
  AddSignal(sp, MakePeriodicSpat({300.0, 90.0, 50.0, 46.0, 5.0}, 70.0));  // green 50..96, amber to 101
  SelectorOptions so;
  so.v2i_range_m = o.v2i_range_m;
  const VehicleState st{70.0, 200.0, 8.0};
  const WindowSelection sel = SelectWindows(st.t_s, st.s_m, st.v_mps, sp, -1.0, so);
  ASSERT_EQ(sel.num_signals, 1);
  EXPECT_GT(FallbackAcceleration(st, st.v_mps, sel, sp, o), 0.0);
  // Red now (next green at 140): brake for the line.
  const VehicleState red{110.0, 200.0, 8.0};
  const WindowSelection sel_red = SelectWindows(red.t_s, red.s_m, red.v_mps, sp, -1.0, so);
  ASSERT_EQ(sel_red.num_signals, 1);
  EXPECT_LT(FallbackAcceleration(red, red.v_mps, sel_red, sp, o), 0.0);
}

TEST(Planner, SetTuningSwitchesTheE4Window) {
  Planner planner(Tuning(0.9, 5.0, 20.0));
  const PlanResult loose = planner.Plan({0.0, 0.0, 0.0}, SyntheticRoute(0.0), kStopSignM, std::nullopt);
  ASSERT_TRUE(planner.SetTuning(kTuningUpstream));
  const PlanResult tight = planner.Plan({0.0, 0.0, 0.0}, SyntheticRoute(0.0), kStopSignM, std::nullopt);
  for (int i = 0; i < tight.selection.num_signals; ++i) {
    EXPECT_LE(tight.selection.problem.t_max_s[i] - tight.selection.problem.t_min_s[i], 2.0 + 1e-9);
  }
  EXPECT_GT(loose.selection.problem.t_max_s[0] - loose.selection.problem.t_min_s[0], 2.0 + 1e-9);
  EXPECT_FALSE(planner.SetTuning({1.5, 1.0, 2.0}));  // r_des out of range: kept
  EXPECT_DOUBLE_EQ(planner.tuning().dt_fea_s, 2.0);
}

TEST(Planner, NonFiniteStateGivesSafeOutput) {
  Planner planner;
  const PlanResult r = planner.Plan({0.0, std::nan(""), 10.0}, SyntheticRoute(0.0), kStopSignM, std::nullopt);
  EXPECT_EQ(r.status, core::SolveStatus::kInvalidInput);
  EXPECT_EQ(r.source, PlanSource::kFallback);
  ExpectFinite(r);
  EXPECT_LT(r.a_ref_mps2, 0.0);
}

TEST(Planner, EnsembleTakesTheCarFollowingAccelWhenTheLeaderIsClose) {
  Planner planner(Tuning(0.9, 5.0, 20.0));
  const VehicleState ego{60.0, 350.0, 14.0};
  const PlanResult free_flow = planner.Plan(ego, SyntheticRoute(60.0), kStopSignM, std::nullopt);
  const PlanResult close = planner.Plan(ego, SyntheticRoute(60.0), kStopSignM, LeadState{365.0, 8.0, 0.0});
  ASSERT_TRUE(close.has_leader);
  EXPECT_EQ(close.cf_status, core::SolveStatus::kSolved);
  EXPECT_LT(close.a_cf_mps2, free_flow.a_ff_mps2);
  // E14: min(a_FF, a_CF) clamped to the bounds.
  const double expected = std::clamp(std::min(close.a_ff_mps2, close.a_cf_mps2), planner.options().accel_min_mps2,
                                     planner.options().accel_max_mps2);
  EXPECT_NEAR(close.a_ref_mps2, expected, 1e-12);
  const PlanResult far = planner.Plan(ego, SyntheticRoute(60.0), kStopSignM, LeadState{600.0, 15.0, 0.0});
  EXPECT_NEAR(far.a_ref_mps2, far.a_ff_mps2, 1e-12);  // a distant leader does not constrain
}

TEST(Planner, RecedingHorizonFromAnyStateIsFinite) {
  Planner planner(Tuning(0.9, 5.0, 20.0));
  for (double s = 0.0; s < kStopSignM; s += 37.0) {
    for (double v : {0.0, 5.0, 12.0, 17.8}) {
      for (double t : {0.0, 40.0, 101.0}) {
        planner.Reset();
        const PlanResult r = planner.Plan({t, s, v}, SyntheticRoute(t), kStopSignM, std::nullopt);
        ExpectFinite(r);
        EXPECT_LE(r.v_ref_mps, 17.8);
        EXPECT_NE(r.status, core::SolveStatus::kInvalidInput);
      }
    }
  }
}

TEST(Planner, RandomInputsGiveBoundedFiniteCommands) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PlannerOptions o = Tuning(0.9, 5.0, 20.0);
  o.v2i_range_m = 600.0;
  Planner planner(o);
  int trajectories = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double t = 300.0 * u(rng), s = 1400.0 * u(rng), v = 20.0 * u(rng);
    SignalPreview sp;
    const int n = static_cast<int>(6 * u(rng));
    double pos = s - 100.0;
    for (int i = 0; i < n; ++i) {
      pos += 5.0 + 300.0 * u(rng);
      const double cycle = 40.0 + 80.0 * u(rng);
      AddSignal(sp, MakePeriodicSpat({pos, cycle, 200.0 * u(rng), 0.2 * cycle + 0.5 * cycle * u(rng), 3.0}, t,
                                     1 + static_cast<int>(5 * u(rng))));
    }
    const double stop = u(rng) < 0.5 ? s + 2000.0 * u(rng) : -1.0;
    std::optional<LeadState> lead;
    if (u(rng) < 0.5) lead = LeadState{s + 80.0 * u(rng), 20.0 * u(rng), -3.0 + 5.0 * u(rng)};
    if (u(rng) < 0.3) planner.Reset();
    const PlanResult r = planner.Plan({t, s, v}, sp, stop, lead);
    ExpectFinite(r);
    ASSERT_GE(r.a_ref_mps2, o.accel_min_mps2 - 1e-9) << trial;
    ASSERT_LE(r.a_ref_mps2, o.accel_max_mps2 + 1e-9) << trial;
    ASSERT_GE(r.v_ref_mps, 0.0) << trial;
    ASSERT_LE(r.v_ref_mps, o.speed_limit_mps) << trial;
    if (r.source == PlanSource::kTrajectory) ++trajectories;
  }
  EXPECT_GT(trajectories, 500);
}

TEST(ToPlannerSpat, FixedTimeWindowsAreKeptAsTheyAre) {
  core::SignalSpat spat;
  spat.position_m = 300.0;
  spat.num_windows = 3;
  spat.windows[0] = {-5'000, 20'050};
  spat.windows[1] = {95'000, 124'050};
  spat.windows[2] = {190'000, 190'000};  // empty but fixed: kept, as before
  const SignalSpat out = ToPlannerSpat(spat);
  EXPECT_EQ(out.position_m, 300.0);
  ASSERT_EQ(out.num_windows, 3);
  for (int w = 0; w < 3; ++w) {
    EXPECT_EQ(out.windows[w].start_s, core::ToSeconds(spat.windows[w].start_ms)) << w;
    EXPECT_EQ(out.windows[w].end_s, core::ToSeconds(spat.windows[w].end_ms)) << w;
  }
}

TEST(ToPlannerSpat, ActuatedWindowsBecomeTheirGuaranteedPart) {
  core::SignalSpat spat;
  spat.actuated = true;
  spat.num_windows = 3;
  spat.windows[0] = {0, 13'000, 0, 43'000};                // in progress: [0, 13)
  spat.windows[1] = {63'000, 76'000, 93'000, 136'000};     // latest onset after earliest end
  spat.windows[2] = {126'000, 200'000, 150'000, 260'000};  // [150, 200)
  const SignalSpat out = ToPlannerSpat(spat);
  ASSERT_EQ(out.num_windows, 3);  // each window keeps its index
  EXPECT_EQ(out.windows[0].start_s, 0.0);
  EXPECT_EQ(out.windows[0].end_s, 13.0);
  // No guaranteed part: empty at its earliest end, so no entry can be planned into it.
  EXPECT_EQ(out.windows[1].start_s, 76.0);
  EXPECT_EQ(out.windows[1].end_s, 76.0);
  EXPECT_EQ(out.windows[2].start_s, 150.0);
  EXPECT_EQ(out.windows[2].end_s, 200.0);
}

// An actuated signal whose green begins between 10 s and 30 s and lasts at least until 60 s: the
// planner enters in the guaranteed part [30, 60), though a fixed window [10, 60) lets it enter at
// about its free-flow arrival (300 m at 12 m/s: 25 s).
TEST(Planner, EntersAnActuatedWindowInsideItsGuaranteedPart) {
  core::SignalSpat actuated;
  actuated.position_m = 300.0;
  actuated.state = core::LightState::kRed;
  actuated.actuated = true;
  actuated.num_windows = 2;
  actuated.windows[0] = {10'000, 60'000, 30'000, 90'000};
  actuated.windows[1] = {100'000, 120'000, 150'000, 200'000};  // no guaranteed part
  core::SignalSpat fixed = actuated;
  fixed.actuated = false;
  fixed.windows[0] = {10'000, 60'000};
  fixed.windows[1] = {100'000, 120'000};

  Planner planner(Tuning(0.9, 5.0, 20.0));
  SignalPreview with_bounds;
  ASSERT_TRUE(AddSignal(with_bounds, ToPlannerSpat(actuated)));
  ASSERT_EQ(with_bounds.signals[0].num_windows, 2);
  EXPECT_EQ(with_bounds.signals[0].windows[1].start_s, with_bounds.signals[0].windows[1].end_s);
  const PlanResult r = planner.Plan({0.0, 0.0, 12.0}, with_bounds, -1.0, std::nullopt);
  ASSERT_EQ(r.status, core::SolveStatus::kSolved);
  ASSERT_EQ(r.source, PlanSource::kTrajectory);
  ASSERT_EQ(r.selection.num_signals, 1);
  EXPECT_GE(r.selection.selected[0].start_s, 30.0);
  EXPECT_GE(r.timing.t_enter_s[0], 30.0);
  EXPECT_LT(r.timing.t_enter_s[0], 60.0);
  ExpectFinite(r);

  SignalPreview fixed_preview;
  ASSERT_TRUE(AddSignal(fixed_preview, ToPlannerSpat(fixed)));
  const PlanResult f = planner.Plan({0.0, 0.0, 12.0}, fixed_preview, -1.0, std::nullopt);
  ASSERT_EQ(f.status, core::SolveStatus::kSolved);
  EXPECT_LT(f.timing.t_enter_s[0], 30.0);  // the bounds are what moved the entry
}

TEST(Planner, RejectsInvalidOptionsAtConstruction) {
  PlannerOptions o;
  EXPECT_TRUE(o.IsValid());
  o.r_des = 1.5;
  EXPECT_FALSE(o.IsValid());
  EXPECT_THROW(Planner{o}, std::invalid_argument);
  o = PlannerOptions{};
  o.cf_horizon_s = 0.0;
  EXPECT_THROW(Planner{o}, std::invalid_argument);
}

}  // namespace
}  // namespace ecovil::planner
