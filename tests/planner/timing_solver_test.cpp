// E8 (entering speeds) and E9 (outer problem, peak-speed guard) against hand-derived cases and
// brute-force searches.
#include "planner/timing_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace ecovil::planner {
namespace {

using Points = std::array<double, kMaxPoints>;

TimingProblem TwoSignalProblem() {
  TimingProblem p;
  p.v0_mps = 5.0;
  p.num_signals = 2;
  p.position_m = {200.0, 450.0, 550.0};
  p.xi_min_s = {200.0 / 17.8, 250.0 / 17.8, 100.0 / 17.8};
  p.t_min_s = {20.0, 40.0};
  p.t_max_s = {30.0, 48.0};
  p.t_final_s = 56.0;
  return p;
}

double CostAt(const TimingProblem& p, const double* t, Points* v_out = nullptr, double* violation = nullptr) {
  Points xi{}, v{};
  double prev = p.t0_s;
  for (int i = 0; i < p.num_signals; ++i) {
    xi[i] = t[i] - prev;
    prev = t[i];
  }
  xi[p.num_signals] = p.t_final_s - prev;
  if (SolveEnteringSpeeds(p, xi, v) != core::SolveStatus::kSolved) return INFINITY;
  if (violation) {
    *violation = 0.0;
    double s_prev = p.s0_m;
    for (int i = 0; i <= p.num_signals; ++i) {
      const SpeedRange r = SegmentSpeedRange(p.position_m[i] - s_prev, xi[i], i ? v[i - 1] : p.v0_mps, v[i]);
      *violation = std::max({*violation, r.max_mps - p.v_max_mps, -r.min_mps});
      s_prev = p.position_m[i];
    }
  }
  if (v_out) *v_out = v;
  return TotalCost(p, xi, v);
}

TEST(EnteringSpeeds, SplittingASegmentAtItsOptimalPointReproducesIt) {
  // Rest to rest, 20 m in 2 s, split at 10 m / 1 s (the mid-point by symmetry): the single segment
  // has v(1) = 6 L / T^2 * tau (1 - tau / T) = 15 m/s and J = 6 L^2 / T^3 = 300.
  TimingProblem p;
  p.num_signals = 1;
  p.position_m = {10.0, 20.0};
  p.fixed_final_speed = true;
  Points xi{1.0, 1.0}, v{};
  ASSERT_EQ(SolveEnteringSpeeds(p, xi, v), core::SolveStatus::kSolved);
  EXPECT_NEAR(v[0], 15.0, 1e-12);
  EXPECT_NEAR(v[1], 0.0, 1e-12);
  EXPECT_NEAR(TotalCost(p, xi, v), 6.0 * 400.0 / 8.0, 1e-9);
  EXPECT_NEAR(TotalCost(p, xi, v), SegmentCost(20.0, 2.0, 0.0, 0.0), 1e-9);
}

TEST(EnteringSpeeds, FreeEndHasZeroFinalAcceleration) {
  TimingProblem p = TwoSignalProblem();
  Points xi{24.0, 20.0, 9.0}, v{};
  ASSERT_EQ(SolveEnteringSpeeds(p, xi, v), core::SolveStatus::kSolved);
  const SegmentPolynomial last = MakeSegment(100.0, 9.0, v[1], v[2]);
  EXPECT_NEAR(SegmentAccel(last, 9.0), 0.0, 1e-10);  // natural condition u(t_f) = 0
}

TEST(EnteringSpeeds, AreTheMinimisersOfTheTotalCost) {
  // Brute force: every coordinate perturbation of v* (and of the free v_f) raises the E7 sum;
  // the cost is quadratic in v so the FD gradient must vanish.
  for (bool fixed : {true, false}) {
    TimingProblem p = TwoSignalProblem();
    p.fixed_final_speed = fixed;
    p.final_speed_mps = 3.0;
    Points xi{24.0, 20.0, 9.0}, v{};
    ASSERT_EQ(SolveEnteringSpeeds(p, xi, v), core::SolveStatus::kSolved);
    const double j0 = TotalCost(p, xi, v);
    const int free_count = fixed ? 2 : 3;
    for (int i = 0; i < free_count; ++i) {
      for (double dv : {-0.05, 0.05}) {
        Points vp = v;
        vp[i] += dv;
        EXPECT_GT(TotalCost(p, xi, vp), j0) << "fixed=" << fixed << " i=" << i;
      }
      const double h = 1e-4;
      Points vp = v, vm = v;
      vp[i] += h;
      vm[i] -= h;
      EXPECT_NEAR((TotalCost(p, xi, vp) - TotalCost(p, xi, vm)) / (2 * h), 0.0, 1e-6);
    }
  }
}

TEST(EnteringSpeeds, RejectsNonPositiveDuration) {
  TimingProblem p = TwoSignalProblem();
  Points xi{24.0, 0.0, 9.0}, v{};
  EXPECT_EQ(SolveEnteringSpeeds(p, xi, v), core::SolveStatus::kInvalidInput);
}

TEST(SolveTiming, SingleSegmentFreeEndMatchesClosedForm) {
  TimingProblem p;
  p.v0_mps = 8.0;
  p.position_m[0] = 100.0;
  p.xi_min_s[0] = 100.0 / 17.8;
  p.t_final_s = 10.0;
  const TimingSolution s = SolveTiming(p);
  ASSERT_EQ(s.status, core::SolveStatus::kSolved);
  const double vf = 0.5 * (3.0 * 100.0 / 10.0 - 8.0);  // E8 free v_f, hand-derived: 11
  EXPECT_NEAR(s.v_enter_mps[0], vf, 1e-12);
  EXPECT_NEAR(s.cost, SegmentCost(100.0, 10.0, 8.0, vf), 1e-12);
}

TEST(SolveTiming, MatchesBruteForceGridOnTwoSignals) {
  for (bool fixed : {false, true}) {
    TimingProblem p = TwoSignalProblem();
    p.fixed_final_speed = fixed;
    TimingOptions o;
    o.enforce_speed_bounds = false;
    const TimingSolution s = SolveTiming(p, o);
    ASSERT_TRUE(core::IsUsable(s.status));
    double best = INFINITY;
    const int k = 400;
    for (int a = 0; a <= k; ++a) {
      for (int b = 0; b <= k; ++b) {
        const double t[2] = {p.t_min_s[0] + (p.t_max_s[0] - p.t_min_s[0]) * a / k,
                             p.t_min_s[1] + (p.t_max_s[1] - p.t_min_s[1]) * b / k};
        if (t[1] - t[0] < p.xi_min_s[1] || p.t_final_s - t[1] < p.xi_min_s[2]) continue;
        best = std::min(best, CostAt(p, t));
      }
    }
    EXPECT_LE(s.cost, best + 1e-9) << "fixed=" << fixed;
    EXPECT_GE(s.cost, best - 1e-3 * best) << "fixed=" << fixed;  // grid resolution
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(s.t_enter_s[i], p.t_min_s[i] - 1e-9);
      EXPECT_LE(s.t_enter_s[i], p.t_max_s[i] + 1e-9);
    }
  }
}

TEST(SolveTiming, InteriorOptimumIsStationary) {
  TimingProblem p = TwoSignalProblem();
  p.t_min_s = {5.0, 20.0};
  p.t_max_s = {45.0, 50.0};
  TimingOptions o;
  o.enforce_speed_bounds = false;
  const TimingSolution s = SolveTiming(p, o);
  ASSERT_EQ(s.status, core::SolveStatus::kSolved);
  int checked = 0;
  for (int i = 0; i < 2; ++i) {
    double tp[2] = {s.t_enter_s[0], s.t_enter_s[1]}, tm[2] = {s.t_enter_s[0], s.t_enter_s[1]};
    const double h = 1e-4;
    tp[i] += h;
    tm[i] -= h;
    if (tm[i] <= p.t_min_s[i] || tp[i] >= p.t_max_s[i]) continue;
    EXPECT_NEAR((CostAt(p, tp) - CostAt(p, tm)) / (2 * h), 0.0, 1e-5) << i;
    ++checked;
  }
  EXPECT_EQ(checked, 2);  // the optimum is interior in both coordinates
}

TEST(SolveTiming, WiderFeasibleWindowNeverRaisesCost) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    TimingProblem p;
    p.v0_mps = 17.0 * u(rng);
    p.num_signals = 3;
    double s = 0.0, t = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double l = 150.0 + 250.0 * u(rng);
      s += l;
      p.position_m[i] = s;
      p.xi_min_s[i] = l / 17.8;
      t += l / (8.0 + 8.0 * u(rng));
      p.t_min_s[i] = t;
      p.t_max_s[i] = t + 1.0 + 3.0 * u(rng);
    }
    p.position_m[3] = s + 100.0;
    p.xi_min_s[3] = 100.0 / 17.8;
    p.t_final_s = p.t_max_s[2] + 100.0 / 14.0;
    p.fixed_final_speed = trial % 2 == 0;
    TimingProblem wide = p;
    for (int i = 0; i < 3; ++i) {
      wide.t_min_s[i] -= 5.0 * u(rng);
      wide.t_max_s[i] += 5.0 * u(rng);
    }
    TimingOptions o;
    o.enforce_speed_bounds = false;
    const TimingSolution narrow_sol = SolveTiming(p, o);
    const TimingSolution wide_sol = SolveTiming(wide, o);
    if (!core::IsUsable(narrow_sol.status)) continue;
    ASSERT_TRUE(core::IsUsable(wide_sol.status));
    EXPECT_LE(wide_sol.cost, narrow_sol.cost + 1e-9 * (1.0 + narrow_sol.cost)) << trial;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

// The active-set solution is a KKT point, checked without the solver's multipliers: no feasible
// move of any block of consecutive entering times (a block keeps the order constraints inside it,
// so it is a feasible direction along tied neighbours too) lowers the E9 cost. A constraint wrongly
// kept in the working set (a multiplier of the wrong sign) leaves such a move.
// Synthetic, no traffic, CAV ego, V2I 1200 m, seed 2, t = 180.3 s: the ego 0.68 m before s2's stop
// line, whose green window opens 0.05 s later, the third segment saturated. With the sized first
// step off the saturation accepted on plain decrease, the bounded stage crawled for 60 iterations
// and stopped at 12.50 m^2/s^3 (kMaxIterations); the optimum is 8.8327476 m^2/s^3.
TimingProblem StopLineCrawl() {
  TimingProblem p;
  p.t0_s = 0x1.689999999999ap+7;
  p.s0_m = 0x1.2ba8fb1e61d68p+9;
  p.v0_mps = 0x1.5abb11b956a8dp+2;
  p.num_signals = 3;
  p.t_final_s = 0x1.f5a2099688265p+7;
  p.fixed_final_speed = true;
  p.final_speed_mps = 0.0;
  p.v_max_mps = 0x1.1cccccccccccdp+4;
  const double position[4] = {0x1.2cp+9, 0x1.c2p+9, 0x1.2cp+10, 0x1.77p+10};
  const double xi_min[4] = {0x1.999999999999ap-5, 0x1.0da9b536a6d4dp+4, 0x1.0da9b536a6d4dp+4,
                            0x1.0da9b536a6d4dp+4};
  const double t_min[3] = {0x1.68b3333333334p+7, 0x1.98p+7, 0x1.bb7403d5d00f5p+7};
  const double t_max[3] = {0x1.6cb3333333334p+7, 0x1.9cp+7, 0x1.bf7403d5d00f5p+7};
  for (int i = 0; i < 4; ++i) {
    p.position_m[i] = position[i];
    p.xi_min_s[i] = xi_min[i];
    p.segment_v_max_mps[i] = p.v_max_mps;
  }
  for (int i = 0; i < 3; ++i) {
    p.t_min_s[i] = t_min[i];
    p.t_max_s[i] = t_max[i];
  }
  return p;
}

// The recorded problem above: the solver before the sized leave step existed
// (763a76b) found 8.8327476 m^2/s^3 in 12 iterations; with that step under the Armijo test it
// takes 13.
TEST(SolveTiming, BoundedStageReachesTheOptimumJustBeforeAStopLine) {
  const TimingProblem p = StopLineCrawl();
  const TimingSolution s = SolveTiming(p);
  EXPECT_EQ(s.status, core::SolveStatus::kSolved);
  EXPECT_TRUE(s.speed_guard_active);
  EXPECT_NEAR(s.cost, 8.83274763743, 1e-7);
  EXPECT_NEAR(s.t_enter_s[0], 180.4243989, 1e-6);
  EXPECT_LE(s.speed_violation_mps, 1e-9);
}

TEST(SolveTiming, ActiveSetSolutionsAdmitNoFeasibleDescent) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0, with_ties = 0, with_bounds = 0;
  for (int trial = 0; trial < 300; ++trial) {
    TimingProblem p;
    p.v0_mps = 15.0 * u(rng);
    p.num_signals = 2 + trial % 5;
    const int n = p.num_signals;
    const double v_max = 14.0 + 6.0 * u(rng);
    double s = 0.0, t = 0.0;
    for (int i = 0; i < n; ++i) {
      const double l = 150.0 + 300.0 * u(rng);
      s += l;
      p.position_m[i] = s;
      p.xi_min_s[i] = l / v_max;
      t += l / (v_max * (0.7 + 0.3 * u(rng)));  // some segments near their minimum time
      p.t_min_s[i] = t - 4.0 * u(rng);
      p.t_max_s[i] = t + 0.5 + 4.0 * u(rng);
    }
    p.position_m[n] = s + 150.0;
    p.xi_min_s[n] = 150.0 / v_max;
    p.t_final_s = p.t_max_s[n - 1] + 150.0 / (0.6 * v_max);
    p.fixed_final_speed = trial % 2 == 0;
    TimingOptions o;
    o.enforce_speed_bounds = false;
    const TimingSolution sol = SolveTiming(p, o);
    if (sol.status != core::SolveStatus::kSolved) continue;
    const double* x = sol.t_enter_s.data();
    auto feasible = [&](const double* y) {
      double prev = p.t0_s;
      for (int i = 0; i <= n; ++i) {
        const double ti = i < n ? y[i] : p.t_final_s;
        if (ti - prev < p.xi_min_s[i] - 1e-12) return false;
        if (i < n && (ti < p.t_min_s[i] - 1e-12 || ti > p.t_max_s[i] + 1e-12)) return false;
        prev = ti;
      }
      return true;
    };
    bool tie = false, bound = false;
    for (int i = 0; i < n; ++i) {
      const double prev = i == 0 ? p.t0_s : x[i - 1];
      tie = tie || x[i] - prev - p.xi_min_s[i] < 1e-7 ||
            (i == n - 1 && p.t_final_s - x[i] - p.xi_min_s[n] < 1e-7);
      bound = bound || x[i] - p.t_min_s[i] < 1e-7 || p.t_max_s[i] - x[i] < 1e-7;
    }
    const double f0 = CostAt(p, x);
    for (int first = 0; first < n; ++first) {
      for (int last = first; last < n; ++last) {
        for (const double h : {-1e-3, 1e-3}) {
          std::array<double, kMaxSignals> y{};
          for (int i = 0; i < n; ++i) y[i] = x[i] + (i >= first && i <= last ? h : 0.0);
          if (!feasible(y.data())) continue;
          EXPECT_GE(CostAt(p, y.data()), f0 - 1e-9 * (1.0 + f0))
              << "trial " << trial << ": moving t_ent," << first + 1 << ".." << last + 1 << " by "
              << h;
        }
      }
    }
    ++checked;
    with_ties += tie;
    with_bounds += bound;
  }
  EXPECT_GT(checked, 200);
  std::printf("%d solutions checked, %d with a tie, %d with a time on a window bound\n", checked,
              with_ties, with_bounds);
  EXPECT_GT(with_ties, 20);  // the set exercises both kinds of working constraint
  EXPECT_GT(with_bounds, 100);
}

// Dense check of a solution's stitched trajectory, independent of the solver's bookkeeping: speed
// range, positions at the signals, and the optimality conditions of the bounded problem (E16, E21):
// u continuous at every signal whose entering speed is strictly inside its bounds, u(t_f) = 0 at a
// free end.
struct TrajectoryCheck {
  double v_max = -1e300, v_min = 1e300;
  double position_error_m = 0.0;
  double accel_jump_mps2 = 0.0;
  double final_accel_mps2 = 0.0;
  int flat_arcs = 0;
};
TrajectoryCheck CheckTrajectory(const TimingProblem& p, const TimingSolution& s) {
  TrajectoryCheck c;
  for (int i = 0; i <= p.num_signals; ++i) {
    const SegmentPolynomial seg = SolutionSegment(p, s, i);
    c.flat_arcs += seg.bound != 0;
    for (int k = 0; k <= 4000; ++k) {
      const double v = SegmentSpeed(seg, seg.duration_s * k / 4000.0);
      c.v_max = std::max(c.v_max, v);
      c.v_min = std::min(c.v_min, v);
    }
    c.position_error_m = std::max(c.position_error_m, std::abs(SegmentPosition(seg, seg.duration_s) - p.position_m[i]));
    if (i < p.num_signals) {
      const SegmentPolynomial next = SolutionSegment(p, s, i + 1);
      const double v = s.v_enter_mps[i];
      if (v > 1e-6 && v < p.v_max_mps - 1e-6)
        c.accel_jump_mps2 = std::max(c.accel_jump_mps2, std::abs(SegmentAccel(seg, seg.duration_s) - SegmentAccel(next, 0.0)));
    } else {
      c.final_accel_mps2 = SegmentAccel(seg, seg.duration_s);
    }
  }
  return c;
}

TEST(SolveTiming, BoundedStageKeepsEverySegmentWithinTheLimit) {
  // A case whose unconstrained optimum overshoots v_max on segment 2 but a feasible timing exists.
  TimingProblem p;
  p.v0_mps = 7.364;
  p.num_signals = 2;
  p.position_m = {307.43, 600.14, 700.14};
  p.xi_min_s = {307.43 / 17.8, (600.14 - 307.43) / 17.8, 100.0 / 17.8};
  p.t_min_s = {17.670, 36.891};
  p.t_max_s = {23.986, 39.136};
  p.t_final_s = 45.386;
  TimingOptions off;
  off.enforce_speed_bounds = false;
  const TimingSolution unguarded = SolveTiming(p, off);
  ASSERT_EQ(unguarded.status, core::SolveStatus::kSolved);
  ASSERT_GT(unguarded.speed_violation_mps, 0.1);  // the case is meaningful
  const TimingSolution bounded = SolveTiming(p);
  ASSERT_EQ(bounded.status, core::SolveStatus::kSolved);
  EXPECT_TRUE(bounded.speed_guard_active);
  EXPECT_GE(bounded.cost, unguarded.cost - 1e-9);
  const TrajectoryCheck c = CheckTrajectory(p, bounded);
  EXPECT_LE(c.v_max, p.v_max_mps + 1e-9);
  EXPECT_GE(c.v_min, -1e-9);
  EXPECT_GE(c.flat_arcs, 1);
  EXPECT_LT(c.position_error_m, 1e-6);
  EXPECT_LT(c.accel_jump_mps2, 1e-5);
  EXPECT_NEAR(c.final_accel_mps2, 0.0, 1e-5);  // free end: natural condition
  EXPECT_LE(bounded.speed_violation_mps, 1e-9);
  // Outer optimality: every timing on a grid (entering times pinned, bounded inner optimum) costs at
  // least as much.
  const int k = 40;
  double best = INFINITY;
  for (int a = 0; a <= k; ++a)
    for (int b = 0; b <= k; ++b) {
      TimingProblem q = p;  // pin the entering times to the grid point
      q.t_min_s = {p.t_min_s[0] + (p.t_max_s[0] - p.t_min_s[0]) * a / k,
                   p.t_min_s[1] + (p.t_max_s[1] - p.t_min_s[1]) * b / k};
      q.t_max_s = q.t_min_s;
      const TimingSolution g = SolveTiming(q);
      if (core::IsUsable(g.status) && g.speed_violation_mps <= 1e-9) best = std::min(best, g.cost);
    }
  EXPECT_LE(bounded.cost, best * (1.0 + 1e-9));
}

TEST(SolveTiming, PlansThroughWindowsThePenaltyGuardCouldNotMeet) {
  // 300 m by t = 17 s from 15 m/s: a single quadratic v(tau) with peak <= 17.8 averages at most
  // 15 + 2/3 * 2.8 = 16.9 m/s < 300 / 17 = 17.6 m/s, so adjusting the entering time alone (the old
  // guard) fails; a flat arc at the limit covers it.
  TimingProblem p;
  p.v0_mps = 15.0;
  p.num_signals = 1;
  p.position_m = {300.0, 400.0};
  p.xi_min_s = {300.0 / 17.8, 100.0 / 17.8};
  p.t_min_s = {16.0};
  p.t_max_s = {17.0};
  p.t_final_s = 16.0 + 100.0 / 12.0;
  const TimingSolution s = SolveTiming(p);
  ASSERT_EQ(s.status, core::SolveStatus::kSolved);
  EXPECT_TRUE(s.speed_guard_active);
  const TrajectoryCheck c = CheckTrajectory(p, s);
  EXPECT_LE(c.v_max, 17.8 + 1e-9);
  EXPECT_GE(c.v_min, -1e-9);
  EXPECT_GE(c.flat_arcs, 1);
  EXPECT_LT(c.position_error_m, 1e-6);
}

TEST(SolveTiming, ReportsWhenSpeedBoundsCannotBeMet) {
  // As above, but a 15 m/s zone on segment 1: 300 m cannot be covered by t = 17 s below 15 m/s.
  TimingProblem p;
  p.v0_mps = 15.0;
  p.num_signals = 1;
  p.position_m = {300.0, 400.0};
  p.xi_min_s = {300.0 / 17.8, 100.0 / 17.8};
  p.segment_v_max_mps = {15.0, 0.0};
  p.t_min_s = {16.0};
  p.t_max_s = {17.0};
  p.t_final_s = 16.0 + 100.0 / 12.0;
  const TimingSolution s = SolveTiming(p);
  EXPECT_EQ(s.status, core::SolveStatus::kInfeasible);
  EXPECT_TRUE(s.speed_guard_active);
  EXPECT_GT(s.speed_violation_mps, 0.5);  // the fields hold the unconstrained (best-effort) plan
  EXPECT_TRUE(std::isfinite(s.cost));
}

TEST(SolveTiming, OptimumInsideTheBoundsIsBitIdenticalWithAndWithoutThem) {
  const TimingProblem p = TwoSignalProblem();
  TimingOptions off;
  off.enforce_speed_bounds = false;
  const TimingSolution a = SolveTiming(p), b = SolveTiming(p, off);
  ASSERT_EQ(a.status, core::SolveStatus::kSolved);
  EXPECT_FALSE(a.speed_guard_active);
  EXPECT_FALSE(a.bounded);
  for (int i = 0; i <= p.num_signals; ++i) {
    EXPECT_EQ(a.t_enter_s[i], b.t_enter_s[i]);
    EXPECT_EQ(a.v_enter_mps[i], b.v_enter_mps[i]);
  }
  EXPECT_EQ(a.cost, b.cost);
}

TEST(SolveTiming, ReportsInfeasibleWindows) {
  TimingProblem p = TwoSignalProblem();
  p.t_min_s[1] = 49.0;  // t_min,n > t_max,n
  const TimingSolution s = SolveTiming(p);
  EXPECT_EQ(s.status, core::SolveStatus::kInfeasible);
  for (double v : s.v_enter_mps) EXPECT_TRUE(std::isfinite(v));
  TimingProblem q = TwoSignalProblem();
  q.t_max_s[0] = 11.0;  // before the vehicle can get there at the limit (xi_min,1 = 11.2 s)
  EXPECT_EQ(SolveTiming(q).status, core::SolveStatus::kInfeasible);
}

TEST(SolveTiming, RejectsNonFiniteInput) {
  TimingProblem p = TwoSignalProblem();
  p.v0_mps = std::nan("");
  EXPECT_EQ(SolveTiming(p).status, core::SolveStatus::kInvalidInput);
  TimingProblem q = TwoSignalProblem();
  q.t_final_s = -1.0;
  EXPECT_EQ(SolveTiming(q).status, core::SolveStatus::kInvalidInput);
}

TEST(SolveTiming, HandlesNearZeroSegmentTime) {
  // A signal 0.01 m ahead (xi_min floored at 0.05 s): finite, usable or reported.
  TimingProblem p;
  p.v0_mps = 0.0;
  p.num_signals = 1;
  p.position_m = {0.01, 100.01};
  p.xi_min_s = {0.05, 100.0 / 17.8};
  p.t_min_s = {0.05};
  p.t_max_s = {5.0};
  p.t_final_s = 15.0;
  const TimingSolution s = SolveTiming(p);
  EXPECT_TRUE(std::isfinite(s.cost));
  for (int i = 0; i < 2; ++i) EXPECT_TRUE(std::isfinite(s.v_enter_mps[i]));
}

// Known defect, kept as a reproducer (disabled: it fails today; run with
// --gtest_also_run_disabled_tests). The Peachtree cav ego's replan at t = 130.7 s, 3.2 m before s2
// (green), seed 1 (`ecovil run scenarios/peachtree.yaml --seed 1 --ego-controller cav`): the
// replan 0.1 s earlier entered s2 at 131.09 s at 8.0 m/s (cost 8.94); here the outer Newton (E9)
// ends at the window's upper bound with v_1 = -1.94 m/s (unconstrained cost 37.6), and the bounded
// stage stands at the s2 line (v_1 = 0, cost 45.8): the CAV brakes at up to -3.8 m/s^2 until it
// has passed the green line (all five seeds). Entering s2 near 131.09 s is still feasible and
// costs about 9.
TEST(TimingSolver, DISABLED_APeachtreeReplanNearAGreenLineFindsTheCheapEnteringTime) {
  TimingProblem p;
  p.t0_s = 130.7;
  p.s0_m = 616.83278551053741;
  p.v0_mps = 8.3612605849451249;
  p.num_signals = 2;
  p.position_m = {620.0, 780.0, 880.0};
  p.xi_min_s = {0.1779333982844154, 8.9887640449438191, 5.6179775280898872};
  p.t_min_s = {130.8779333982844, 171.0};
  p.t_max_s = {132.8779333982844, 171.62421972534332};
  p.t_final_s = 177.2421972534332;
  p.v_max_mps = 17.8;
  const double t_alt[] = {131.0862, 171.0};
  Points v_alt{};
  double violation = 0.0;
  const double alt_cost = CostAt(p, t_alt, &v_alt, &violation);
  ASSERT_GT(v_alt[0], 0.0);
  ASSERT_LE(violation, 0.0);  // inside 0 <= v <= v_max on every segment
  ASSERT_LT(alt_cost, 12.0);
  const TimingSolution s = SolveTiming(p);
  ASSERT_TRUE(core::IsUsable(s.status));
  EXPECT_LE(s.cost, 1.05 * alt_cost)
      << "entering s2 at " << s.t_enter_s[0] << " s, " << s.v_enter_mps[0] << " m/s";
}

}  // namespace
}  // namespace ecovil::planner
