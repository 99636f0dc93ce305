// Full replan (planner::Planner::Plan: horizon, window selector E1-E4, PMP E6-E9 with the exact
// speed-bounded stage E15-E22 where the bound is active, ensemble E14) for N = 1..6 connected
// signals.
//
// Corridor: N fixed-time signals 300 m apart (cycle 90 s = 46 g + 5 a + 39 r, first green onsets
// 57/47/73/59/65/52 s: the synthetic route's timings extended), stop sign 300 m after the last
// signal, speed limit 17.8 m/s, V2I range covering all N signals, default tuning (0.9, 5, 20).
// BM_FuelPlan*: the same replan followed by planner::SolveFuelTiming (MidSUV,
// docs/planner-fuel.md). States: from rest at s = 0, t = 0 (the regression case) and moving at 10
// m/s.
//
// Each call is timed individually; the per-call median and p99 are reported as counters
// (median_us, p99_us; Google Benchmark's own time column is the mean).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <vector>

#include "control/fuel_model.h"
#include "planner/fuel_planner.h"
#include "planner/planner.h"

namespace {

using ecovil::planner::MakePeriodicSpat;
using ecovil::planner::Planner;
using ecovil::planner::PlannerOptions;
using ecovil::planner::SignalPreview;

constexpr double kOnsetsS[6] = {57.0, 47.0, 73.0, 59.0, 65.0, 52.0};

SignalPreview Corridor(int n) {
  SignalPreview sp;
  for (int i = 0; i < n; ++i)
    ecovil::planner::AddSignal(sp, MakePeriodicSpat({300.0 * (i + 1), 90.0, kOnsetsS[i], 46.0, 5.0}, 0.0));
  return sp;
}

double MidSuvRate(double speed_mps, double accel_mps2, const void* context) {
  return ecovil::control::FuelRate(speed_mps, accel_mps2, 0.0,
                                   *static_cast<const ecovil::control::FuelModelParams*>(context));
}

// fuel_aware: Plan, then planner::SolveFuelTiming from its plan (MidSUV, default options): the
// per-replan cost of a fuel-aware CAV (docs/planner-fuel.md).
void RunPlan(benchmark::State& state, double v0_mps, bool fuel_aware = false) {
  const int n = static_cast<int>(state.range(0));
  PlannerOptions o;
  o.v2i_range_m = 300.0 * n;
  Planner planner(o);
  const SignalPreview sp = Corridor(n);
  const double stop_sign_m = 300.0 * (n + 1);
  std::vector<double> samples_us;
  samples_us.reserve(1 << 20);
  int iterations = 0;
  int solved = 0;
  int bound_active = 0;
  const ecovil::control::FuelModelParams fuel_params;
  const ecovil::planner::FuelRateModel rate{&MidSuvRate, &fuel_params};
  double fuel_gain_pct = 0.0;
  int fuel_evaluations = 0;
  for (auto _ : state) {
    planner.Reset();
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = planner.Plan({0.0, 0.0, v0_mps}, sp, stop_sign_m, std::nullopt);
    if (fuel_aware) {
      const auto f = ecovil::planner::SolveFuelTiming(r.selection.problem, r.timing, rate);
      benchmark::DoNotOptimize(f.fuel_g);
      fuel_gain_pct = f.start_fuel_g > 0.0 ? 100.0 * (1.0 - f.fuel_g / f.start_fuel_g) : 0.0;
      fuel_evaluations = f.evaluations;
    }
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.a_ref_mps2);
    if (samples_us.size() < samples_us.capacity())
      samples_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    iterations = r.timing.iterations;
    solved = r.status == ecovil::core::SolveStatus::kSolved;
    bound_active = r.timing.speed_guard_active;
  }
  std::sort(samples_us.begin(), samples_us.end());
  const auto at = [&](double q) {
    return samples_us.empty() ? 0.0 : samples_us[static_cast<size_t>(q * (samples_us.size() - 1))];
  };
  state.counters["median_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["newton_iters"] = iterations;
  state.counters["solved"] = solved;
  state.counters["bound_active"] = bound_active;
  if (fuel_aware) {
    state.counters["fuel_gain_pct"] = fuel_gain_pct;
    state.counters["fuel_evals"] = fuel_evaluations;
  }
}

void BM_PlanFromRest(benchmark::State& state) { RunPlan(state, 0.0); }
void BM_PlanMoving10(benchmark::State& state) { RunPlan(state, 10.0); }
void BM_FuelPlanFromRest(benchmark::State& state) { RunPlan(state, 0.0, true); }
void BM_FuelPlanMoving10(benchmark::State& state) { RunPlan(state, 10.0, true); }

BENCHMARK(BM_PlanFromRest)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlanMoving10)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FuelPlanFromRest)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FuelPlanMoving10)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
