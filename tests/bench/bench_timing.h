#pragma once
// Per-call timing shared by the Google Benchmark executables (planner_bench, reference_bench):
// each call is timed individually on the wall clock and on the calling thread's CPU clock
// (CLOCK_THREAD_CPUTIME_ID: immune to preemption on a shared machine), and the per-call median
// and p99 are reported as counters (Google Benchmark's own time column is the mean).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <ctime>
#include <string>
#include <vector>

namespace ecovil::bench {

inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Per-call samples on both clocks [s].
struct Samples {
  std::vector<double> wall_s, cpu_s;
  void Reserve(std::size_t n) {
    wall_s.reserve(n);
    cpu_s.reserve(n);
  }
};

// Times one call of f into `samples`.
template <typename F>
void TimeCall(Samples& samples, F&& f) {
  const double c0 = ThreadCpuSeconds();
  const auto w0 = std::chrono::steady_clock::now();
  f();
  const auto w1 = std::chrono::steady_clock::now();
  const double c1 = ThreadCpuSeconds();
  samples.wall_s.push_back(std::chrono::duration<double>(w1 - w0).count());
  samples.cpu_s.push_back(c1 - c0);
}

// The q-quantile (nearest rank) of v; 0 for no sample.
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

// Counters <prefix>median<suffix>, <prefix>p99<suffix> (wall clock) and the same names with cpu_
// in front (thread CPU clock), in seconds times `scale`.
inline void ReportQuantiles(benchmark::State& state, const Samples& t, const std::string& prefix,
                            const std::string& suffix, double scale) {
  state.counters[prefix + "median" + suffix] = Quantile(t.wall_s, 0.5) * scale;
  state.counters[prefix + "p99" + suffix] = Quantile(t.wall_s, 0.99) * scale;
  state.counters["cpu_" + prefix + "median" + suffix] = Quantile(t.cpu_s, 0.5) * scale;
  state.counters["cpu_" + prefix + "p99" + suffix] = Quantile(t.cpu_s, 0.99) * scale;
}

// Counters <prefix>ratio_median, <prefix>ratio_p99 (wall clock) and cpu_<prefix>ratio_* (thread
// CPU clock): slow over fast.
inline void ReportRatio(benchmark::State& state, const Samples& slow, const Samples& fast,
                        const std::string& prefix = "") {
  state.counters[prefix + "ratio_median"] = Quantile(slow.wall_s, 0.5) / Quantile(fast.wall_s, 0.5);
  state.counters[prefix + "ratio_p99"] = Quantile(slow.wall_s, 0.99) / Quantile(fast.wall_s, 0.99);
  state.counters["cpu_" + prefix + "ratio_median"] =
      Quantile(slow.cpu_s, 0.5) / Quantile(fast.cpu_s, 0.5);
  state.counters["cpu_" + prefix + "ratio_p99"] =
      Quantile(slow.cpu_s, 0.99) / Quantile(fast.cpu_s, 0.99);
}

}  // namespace ecovil::bench
