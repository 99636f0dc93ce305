// AV MPC per-step solve time (condensed QP build + dual active-set solve), median and p99 over
// a fixed set of random but realistic inputs; and the CAV step for comparison.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "control/av_mpc.h"
#include "control/cav_controller.h"

namespace {

using namespace ecovil;

std::vector<control::ControllerInput> MakeInputs(int count) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  std::vector<control::ControllerInput> inputs(count);
  for (auto& in : inputs) {
    in.position_m = uni(0.0, 1000.0);
    in.speed_mps = uni(0.0, 17.0);
    in.accel_mps2 = uni(-2.0, 1.5);
    in.speed_limit_mps = 15.0;
    if (u01(rng) < 0.6) in.leader = control::LeaderObservation{uni(3.0, 80.0), uni(0.0, 17.0), uni(-3.0, 1.5)};
    if (u01(rng) < 0.6) {
      control::SignalAhead s;
      s.position_m = in.position_m + uni(5.0, 400.0);
      const double r = u01(rng);
      s.state = r < 0.4 ? control::LightState::kRed
                        : (r < 0.6 ? control::LightState::kAmber : control::LightState::kGreen);
      s.next_change_ms = in.now_ms + core::FromSeconds(uni(0.5, 30.0));
      (void)control::AddSignal(in, s);
    }
  }
  return inputs;
}

void SetPercentiles(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["max_us"] = us.back();
}

void BM_AvMpcSolve(benchmark::State& state) {
  const auto inputs = MakeInputs(1000);
  control::AvMpc mpc;
  std::vector<double> us;
  us.reserve(1 << 22);
  std::size_t i = 0;
  long iterations_total = 0;
  int iterations_max = 0;
  for (auto _ : state) {
    const auto& in = inputs[i++ % inputs.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const core::SolveStatus s = mpc.Solve(in);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(s);
    iterations_total += mpc.plan().qp_iterations;
    iterations_max = std::max(iterations_max, mpc.plan().qp_iterations);
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  state.counters["qp_iterations_max"] = iterations_max;
  state.counters["qp_iterations_mean"] =
      static_cast<double>(iterations_total) / static_cast<double>(std::max<long>(1, state.iterations()));
  SetPercentiles(state, us);
}
BENCHMARK(BM_AvMpcSolve);

void BM_CavStep(benchmark::State& state) {
  const auto inputs = MakeInputs(1000);
  control::CavOptions o;
  o.planner.v2i_range_m = 500.0;
  o.planner.speed_limit_mps = 15.0;
  control::CavController cav(o);
  std::vector<double> us;
  us.reserve(1 << 22);
  std::size_t i = 0;
  // Two fixed-time signals ahead with SPaT (green windows) so the planner has work to do.
  std::vector<control::ControllerInput> with_spat = inputs;
  for (auto& in : with_spat) {
    in.num_signals = 0;
    for (double ahead_m : {120.0, 420.0}) {
      const planner::PeriodicTiming t{in.position_m + ahead_m, 60.0, ahead_m / 10.0, 25.0, 3.0};
      const planner::SignalSpat spat = planner::MakePeriodicSpat(t, 0.0);
      control::SignalAhead sig;
      sig.position_m = t.position_m;
      sig.state = control::LightState::kRed;
      sig.next_change_ms = in.now_ms + core::FromSeconds(t.green_onset_s);
      sig.num_windows = spat.num_windows;
      for (int w = 0; w < spat.num_windows; ++w) {
        sig.windows[w] = {core::FromSeconds(spat.windows[w].start_s),
                          core::FromSeconds(spat.windows[w].end_s)};
      }
      (void)control::AddSignal(in, sig);
    }
  }
  int planned_signals = 0;
  for (auto _ : state) {
    control::ControllerInput in = with_spat[i % with_spat.size()];
    in.now_ms = 0;
    cav.Reset();  // every step re-plans from scratch at t = 0
    ++i;
    const auto t0 = std::chrono::steady_clock::now();
    const control::ControllerOutput out = cav.Step(in, 100);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out);
    planned_signals += cav.info().plan.selection.num_signals;
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  state.counters["signals_planned_mean"] =
      static_cast<double>(planned_signals) / static_cast<double>(std::max<long>(1, state.iterations()));
  SetPercentiles(state, us);
}
BENCHMARK(BM_CavStep);

}  // namespace

BENCHMARK_MAIN();
