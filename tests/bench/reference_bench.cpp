// Ipopt reference vs the PMP planner, measured in one run (Google Benchmark).
//
// Problems: a synthetic corridor of N = 1..6 fixed-time signals 300 m apart (cycle 90 s = 46 g +
// 5 a + 39 r, first green onsets 57/47/73/59/65/52 s, the regression case's timings extended),
// stop sign 300 m after the last signal, speed limit 17.8 m/s, V2I range covering all N signals,
// vehicle at s = 0, t = 0, from rest (second argument 0) or at 10 m/s (10): the problems of
// tests/bench/planner_bench.cpp. "Full replan" = Planner::Reset() then one Planner::Plan() call
// (horizon, window selector E1-E4, PMP E6-E9 with the exact speed-bounded stage E15-E22 where the
// bound is active, ensemble E14). The Ipopt reference solves the TimingProblem that the same call's
// window selector built, with the same speed bounds (0 <= v <= v_max at the nodes, K = 24
// intervals per segment: ComparisonOptions::bounded), including Ipopt's application set-up.
// Counter bound_active = 1 where the planner's bounded stage ran (N = 3 and N = 6 here).
//
// Every benchmark times each call individually, on the wall clock and on the calling thread's CPU
// clock (CLOCK_THREAD_CPUTIME_ID: immune to preemption on a shared machine), and reports the
// per-call median and p99 as counters (bench_timing.h; Google Benchmark's own figure is the mean).
// BM_IpoptOverPlanner alternates both solvers in the same loop and reports the ratio of their
// medians and p99s (ratio_*: wall clock, cpu_ratio_*: thread CPU clock).
// Random problems (reference/random_problems.h, N fixed) are a second problem family.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "bench_timing.h"
#include "planner/planner.h"
#include "planner/signal_preview.h"
#include "planner/timing_solver.h"
#include "reference/comparison.h"
#include "reference/random_problems.h"
#include "reference/timing_reference.h"

namespace {

using namespace ecovil;
using bench::Quantile;
using bench::ReportQuantiles;
using bench::ReportRatio;
using bench::Samples;
using bench::TimeCall;

constexpr double kSpacingM = 300.0;
constexpr std::array<double, 6> kFirstGreenS{57.0, 47.0, 73.0, 59.0, 65.0, 52.0};

struct Corridor {
  planner::SignalPreview signals;
  double stop_sign_m = 0.0;
  planner::PlannerOptions options;
  planner::VehicleState state;
};

Corridor MakeCorridor(int n, double v0_mps) {
  Corridor c;
  for (int i = 0; i < n; ++i) {
    planner::PeriodicTiming t;
    t.position_m = kSpacingM * (i + 1);
    t.cycle_s = 90.0;
    t.green_onset_s = kFirstGreenS[i];
    t.green_s = 46.0;
    t.amber_s = 5.0;
    const bool added = planner::AddSignal(c.signals, planner::MakePeriodicSpat(t, 0.0));
    (void)added;
  }
  c.stop_sign_m = kSpacingM * (n + 1);
  c.options.v2i_range_m = kSpacingM * n;
  c.options.speed_limit_mps = 17.8;
  c.state = {0.0, 0.0, v0_mps};
  return c;
}

void BM_PlannerFullReplan(benchmark::State& state) {
  const Corridor c = MakeCorridor(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  planner::Planner planner(c.options);
  Samples t;
  t.Reserve(1 << 22);
  for (auto _ : state) {
    planner.Reset();  // full replan: no end-point memory from the previous call
    TimeCall(t, [&] {
      planner::PlanResult r = planner.Plan(c.state, c.signals, c.stop_sign_m, std::nullopt);
      benchmark::DoNotOptimize(r);
    });
  }
  ReportQuantiles(state, t, "us_", "", 1e6);
  planner.Reset();
  state.counters["bound_active"] = planner.Plan(c.state, c.signals, c.stop_sign_m, std::nullopt).timing.speed_guard_active;
}

void BM_IpoptReference(benchmark::State& state) {
  const Corridor c = MakeCorridor(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  planner::Planner planner(c.options);
  const planner::PlanResult plan = planner.Plan(c.state, c.signals, c.stop_sign_m, std::nullopt);
  const planner::TimingProblem& problem = plan.selection.problem;
  Samples t;
  std::vector<double> optimize_s;
  int failures = 0;
  for (auto _ : state) {
    reference::TimingReferenceResult r;
    TimeCall(t, [&] { r = reference::SolveTimingReference(problem); });
    optimize_s.push_back(r.optimize_time_s);
    if (!ecovil::core::IsUsable(r.solution.status)) ++failures;
    benchmark::DoNotOptimize(r);
  }
  ReportQuantiles(state, t, "ms_", "", 1e3);
  state.counters["ms_optimize_median"] = Quantile(optimize_s, 0.5) * 1e3;  // OptimizeTNLP alone, wall
  state.counters["failures"] = failures;
  state.counters["N"] = problem.num_signals;
}

void BM_IpoptOverPlanner(benchmark::State& state) {
  const Corridor c = MakeCorridor(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  planner::Planner planner(c.options);
  const reference::TimingReferenceOptions bounded = reference::ComparisonOptions{}.bounded;
  Samples planner_t, ipopt_t;
  planner_t.Reserve(1 << 16);
  bool bound_active = false;
  double cost_gap = 0.0;
  for (auto _ : state) {
    planner::PlanResult plan;
    // Many planner calls per Ipopt call keep the planner's sample large.
    for (int k = 0; k < 50; ++k) {
      planner.Reset();
      TimeCall(planner_t, [&] { plan = planner.Plan(c.state, c.signals, c.stop_sign_m, std::nullopt); });
      benchmark::DoNotOptimize(plan);
    }
    reference::TimingReferenceResult ref;
    TimeCall(ipopt_t, [&] { ref = reference::SolveTimingReference(plan.selection.problem, bounded); });
    benchmark::DoNotOptimize(ref);
    bound_active = plan.timing.speed_guard_active;
    cost_gap = (plan.timing.cost - ref.solution.cost) / std::max(std::abs(ref.solution.cost), reference::kCostFloor);
  }
  ReportQuantiles(state, planner_t, "planner_us_", "", 1e6);
  ReportQuantiles(state, ipopt_t, "ipopt_ms_", "", 1e3);
  ReportRatio(state, ipopt_t, planner_t);
  state.counters["bound_active"] = bound_active;
  state.counters["cost_gap_pct"] = 100.0 * cost_gap;  // planner vs the bounded Ipopt optimum
}

// Random feasible problems with exactly N signals: PMP SolveTiming vs Ipopt, cycling over 32 problems.
void BM_RandomIpoptOverPmp(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  reference::RandomProblemOptions ro;
  ro.min_signals = ro.max_signals = n;
  std::vector<planner::TimingProblem> problems;
  for (int i = 0; i < 32; ++i) problems.push_back(reference::RandomTimingProblem(2026, i, ro));
  Samples pmp_t, ipopt_t;
  std::size_t next = 0;
  for (auto _ : state) {
    const planner::TimingProblem& p = problems[next++ % problems.size()];
    for (int k = 0; k < 20; ++k) {
      TimeCall(pmp_t, [&] {
        planner::TimingSolution s = planner::SolveTiming(p);
        benchmark::DoNotOptimize(s);
      });
    }
    TimeCall(ipopt_t, [&] {
      reference::TimingReferenceResult r = reference::SolveTimingReference(p);
      benchmark::DoNotOptimize(r);
    });
  }
  ReportQuantiles(state, pmp_t, "pmp_us_", "", 1e6);
  ReportQuantiles(state, ipopt_t, "ipopt_ms_", "", 1e3);
  ReportRatio(state, ipopt_t, pmp_t);
}

BENCHMARK(BM_PlannerFullReplan)->ArgsProduct({{1, 2, 3, 4, 5, 6}, {0, 10}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IpoptReference)->ArgsProduct({{1, 2, 3, 4, 5, 6}, {0, 10}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IpoptOverPlanner)->ArgsProduct({{1, 2, 3, 4, 5, 6}, {0, 10}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RandomIpoptOverPmp)->DenseRange(1, 6)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
