// Full replan (planner::Planner::Plan: horizon, window selector E1-E4, PMP E6-E9 with the exact
// speed-bounded stage E15-E22 where the bound is active, ensemble E14) for N = 1..6 connected
// signals, and cav-fuel's replan (the same Plan, then the controller's fuel refinement).
//
// Corridor: N fixed-time signals 300 m apart (cycle 90 s = 46 g + 5 a + 39 r, first green onsets
// 57/47/73/59/65/52 s: the synthetic route's timings extended), stop sign 300 m after the last
// signal, speed limit 17.8 m/s, V2I range covering all N signals, default tuning (0.9, 5, 20).
// States: from rest at s = 0, t = 0 (the regression case) and moving at 10 m/s. The bounded stage
// runs at N = 3 and N = 6 (counter bound_active).
//
// BM_PlanFromRest / BM_PlanMoving10: the planner (median_us, p99_us) and, interleaved in the same
// loop (the order alternates every iteration), the same replan by the timing solver before its
// speed-up (TimingOptions::legacy_solver: legacy_median_us, legacy_p99_us), and the ratio
// legacy / current (speedup_ratio_*).
// BM_FuelPlanFromRest / BM_FuelPlanMoving10: cav-fuel's per-replan cost (median_us, p99_us): Plan,
// then control::RefineCavPlanForFuel (what the cav-fuel controller runs every replan: E27 under
// MidSUV with the controller's evaluation cap and departure rule, docs/planner-fuel.md),
// interleaved with cav's (Plan alone: cav_median_us, cav_p99_us), and their ratio
// (fuel_over_cav_ratio_*).
// Every call is timed individually on the wall clock and on the thread's CPU clock (cpu_*
// counters, immune to preemption; bench_timing.h). The Ipopt reference on the same problems, in
// one run with the planner: reference_bench's BM_IpoptOverPlanner. tools/planner_bench.sh runs
// both.

#include <benchmark/benchmark.h>

#include <optional>

#include "bench_timing.h"
#include "control/cav_controller.h"
#include "planner/fuel_planner.h"
#include "planner/planner.h"

namespace {

using ecovil::bench::ReportQuantiles;
using ecovil::bench::ReportRatio;
using ecovil::bench::Samples;
using ecovil::bench::TimeCall;
using ecovil::planner::MakePeriodicSpat;
using ecovil::planner::Planner;
using ecovil::planner::PlannerOptions;
using ecovil::planner::PlanResult;
using ecovil::planner::SignalPreview;
using ecovil::planner::VehicleState;

constexpr double kOnsetsS[6] = {57.0, 47.0, 73.0, 59.0, 65.0, 52.0};

SignalPreview Corridor(int n) {
  SignalPreview sp;
  for (int i = 0; i < n; ++i)
    ecovil::planner::AddSignal(
        sp, MakePeriodicSpat({300.0 * (i + 1), 90.0, kOnsetsS[i], 46.0, 5.0}, 0.0));
  return sp;
}

PlannerOptions CorridorOptions(int n) {
  PlannerOptions o;
  o.v2i_range_m = 300.0 * n;
  return o;
}

void ReportPlan(benchmark::State& state, const PlanResult& r) {
  state.counters["newton_iters"] = r.timing.iterations;
  state.counters["solved"] = r.status == ecovil::core::SolveStatus::kSolved;
  state.counters["bound_active"] = r.timing.speed_guard_active;
}

// The current planner and the legacy timing solver, alternating in one loop.
void RunPlan(benchmark::State& state, double v0_mps) {
  const int n = static_cast<int>(state.range(0));
  PlannerOptions legacy_options = CorridorOptions(n);
  legacy_options.timing.legacy_solver = true;
  Planner planner(CorridorOptions(n)), legacy(legacy_options);
  const SignalPreview sp = Corridor(n);
  const double stop_sign_m = 300.0 * (n + 1);
  const VehicleState vehicle{0.0, 0.0, v0_mps};
  Samples current_t, legacy_t;
  current_t.Reserve(1 << 21);
  legacy_t.Reserve(1 << 21);
  PlanResult current_r, legacy_r;
  const auto time_current = [&] {
    planner.Reset();
    TimeCall(current_t, [&] { current_r = planner.Plan(vehicle, sp, stop_sign_m, std::nullopt); });
    benchmark::DoNotOptimize(current_r.a_ref_mps2);
  };
  const auto time_legacy = [&] {
    legacy.Reset();
    TimeCall(legacy_t, [&] { legacy_r = legacy.Plan(vehicle, sp, stop_sign_m, std::nullopt); });
    benchmark::DoNotOptimize(legacy_r.a_ref_mps2);
  };
  bool current_first = true;
  for (auto _ : state) {
    if (current_first) {
      time_current();
      time_legacy();
    } else {
      time_legacy();
      time_current();
    }
    current_first = !current_first;
  }
  ReportQuantiles(state, current_t, "", "_us", 1e6);
  ReportQuantiles(state, legacy_t, "legacy_", "_us", 1e6);
  ReportRatio(state, legacy_t, current_t, "speedup_");
  ReportPlan(state, current_r);
  state.counters["legacy_newton_iters"] = legacy_r.timing.iterations;
  state.counters["cost_diff"] = current_r.timing.cost - legacy_r.timing.cost;  // m^2/s^3
}

// cav-fuel's replan (Plan + RefineCavPlanForFuel) and cav's (Plan), alternating in one loop.
void RunFuelPlan(benchmark::State& state, double v0_mps) {
  const int n = static_cast<int>(state.range(0));
  ecovil::control::CavOptions cav_options;  // MidSUV, the controller's cap (kCavFuelMaxEvaluations)
  Planner planner(CorridorOptions(n));
  const SignalPreview sp = Corridor(n);
  const double stop_sign_m = 300.0 * (n + 1);
  const VehicleState vehicle{0.0, 0.0, v0_mps};
  Samples fuel_t, cav_t;
  fuel_t.Reserve(1 << 16);
  cav_t.Reserve(1 << 16);
  ecovil::planner::FuelPlan fuel;
  ecovil::control::CavFuelRefinement refinement;
  PlanResult r;
  bool fuel_first = true;
  for (auto _ : state) {
    for (int pass = 0; pass < 2; ++pass) {
      planner.Reset();
      if (fuel_first == (pass == 0)) {
        TimeCall(fuel_t, [&] {
          r = planner.Plan(vehicle, sp, stop_sign_m, std::nullopt);
          refinement = ecovil::control::RefineCavPlanForFuel(r, vehicle, planner.options().step_s,
                                                             cav_options, fuel);
        });
        benchmark::DoNotOptimize(refinement.a_ff_mps2);
      } else {
        TimeCall(cav_t, [&] { r = planner.Plan(vehicle, sp, stop_sign_m, std::nullopt); });
        benchmark::DoNotOptimize(r.a_ref_mps2);
      }
    }
    fuel_first = !fuel_first;
  }
  ReportQuantiles(state, fuel_t, "", "_us", 1e6);
  ReportQuantiles(state, cav_t, "cav_", "_us", 1e6);
  ReportRatio(state, fuel_t, cav_t, "fuel_over_cav_");
  ReportPlan(state, r);
  state.counters["fuel_tracked"] = refinement.tracked;
  state.counters["fuel_evals"] = fuel.evaluations;
  state.counters["fuel_gain_pct"] =
      fuel.start_fuel_g > 0.0 ? 100.0 * (1.0 - fuel.fuel_g / fuel.start_fuel_g) : 0.0;
}

void BM_PlanFromRest(benchmark::State& state) { RunPlan(state, 0.0); }
void BM_PlanMoving10(benchmark::State& state) { RunPlan(state, 10.0); }
void BM_FuelPlanFromRest(benchmark::State& state) { RunFuelPlan(state, 0.0); }
void BM_FuelPlanMoving10(benchmark::State& state) { RunFuelPlan(state, 10.0); }

BENCHMARK(BM_PlanFromRest)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlanMoving10)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FuelPlanFromRest)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FuelPlanMoving10)->DenseRange(1, 6)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
