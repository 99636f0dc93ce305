// Step cost of the corridor at 1 and 2 lanes (issue 20), measured in one run (Google Benchmark):
//   BM_Step/<lanes>/<virtual vehicles>: one Corridor::Step (hosted CAV ego, SUMO's humans with
//   lane changing on two lanes), after the string has left the start signal; counters: step_us
//   (median), p99_us and rtf (simulated seconds per wall second at the median).
//   BM_LaneQueries/<vehicles>: on two lanes, the per-step cost of the lane-aware queries the
//   corridor makes for every vehicle: getLeader (lane-aware: its own lane ahead), getLaneIndex
//   (read on multi-lane roads only) and getFollower (hosted vehicles on imported networks).
// The ratios printed at the end compare the benchmarks of this one run:
//   2 lanes / 1 lane at 13 vehicles, 200 / 50 vehicles at 2 lanes, the queries' share of a step.
// Build in Release (tests/bench/CMakeLists.txt) and run: build/release/tests/bench/lanes_bench

#include <benchmark/benchmark.h>
#include <libsumo/libsumo.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "experiment/behaviours.h"
#include "sim/corridor.h"

namespace {

using namespace ecovil;

// Peachtree with room for 200 queued vehicles before the start signal (network_start -1400 m),
// the start signal green at 3 s; every vehicle human but the hosted CAV ego.
core::Scenario Scenario(int lanes, int vehicles) {
  return core::LoadScenario(
      std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml",
      {"road.lanes=" + std::to_string(lanes),
       "traffic.virtual_vehicles=" + std::to_string(vehicles), "road.network_start_m=-1400",
       "start_signal.green_onset_s=3", "traffic.ego_controller=cav", "max_duration_s=3600"});
}

std::string WorkDir(const std::string& tag) { return "/tmp/ecovil-lanes-bench-" + tag; }

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

std::map<std::string, double> g_median_us;  // benchmark name -> median per-iteration time

void Record(benchmark::State& state, const std::string& name, const std::vector<double>& us,
            double step_s) {
  const double median = Percentile(us, 0.5);
  state.counters["step_us"] = median;
  state.counters["p99_us"] = Percentile(us, 0.99);
  if (step_s > 0.0) state.counters["rtf"] = median > 0.0 ? step_s * 1e6 / median : 0.0;
  g_median_us[name] = median;
}

// Steps until 20 s after the start signal's green: the string is moving, lanes are in use.
void WarmUp(sim::Corridor& c) {
  while (core::ToSeconds(c.now_ms()) < 23.0 && !c.AllArrived()) c.Step();
}

void BM_Step(benchmark::State& state) {
  const int lanes = static_cast<int>(state.range(0));
  const int vehicles = static_cast<int>(state.range(1));
  const core::Scenario sc = Scenario(lanes, vehicles);
  const std::string tag = std::to_string(lanes) + "_" + std::to_string(vehicles);
  std::vector<double> us;
  {
    sim::Corridor c(sc, {WorkDir(tag), false, false});
    (void)experiment::AttachBehaviours(c, sc);
    WarmUp(c);
    us.reserve(static_cast<std::size_t>(state.max_iterations));
    for (auto _ : state) {
      const auto t0 = std::chrono::steady_clock::now();
      c.Step();
      us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  Record(state, "step/" + tag, us, core::ToSeconds(sc.step_ms));
}
BENCHMARK(BM_Step)
    ->Args({1, 13})
    ->Args({2, 13})
    ->Args({2, 50})
    ->Args({2, 200})
    ->Iterations(600)
    ->Unit(benchmark::kMicrosecond);

void BM_LaneQueries(benchmark::State& state) {
  const int vehicles = static_cast<int>(state.range(0));
  const core::Scenario sc = Scenario(2, vehicles);
  std::vector<double> leader_us, lane_us, follower_us;
  {
    sim::Corridor c(sc, {WorkDir("queries"), false, false});
    (void)experiment::AttachBehaviours(c, sc);
    WarmUp(c);
    const auto ids = libsumo::Vehicle::getIDList();
    const auto time_all = [&](auto&& query) {
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& id : ids) benchmark::DoNotOptimize(query(id));
      return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
          .count();
    };
    for (auto _ : state) {
      leader_us.push_back(
          time_all([](const std::string& id) { return libsumo::Vehicle::getLeader(id, 250.0); }));
      lane_us.push_back(
          time_all([](const std::string& id) { return libsumo::Vehicle::getLaneIndex(id); }));
      follower_us.push_back(
          time_all([](const std::string& id) { return libsumo::Vehicle::getFollower(id, 250.0); }));
    }
    state.counters["vehicles_in_net"] = static_cast<double>(ids.size());
  }
  const std::string tag = std::to_string(vehicles);
  g_median_us["leader/" + tag] = Percentile(leader_us, 0.5);
  g_median_us["lane/" + tag] = Percentile(lane_us, 0.5);
  g_median_us["follower/" + tag] = Percentile(follower_us, 0.5);
  state.counters["leader_us"] = g_median_us["leader/" + tag];
  state.counters["lane_index_us"] = g_median_us["lane/" + tag];
  state.counters["follower_us"] = g_median_us["follower/" + tag];
}
BENCHMARK(BM_LaneQueries)->Arg(50)->Iterations(300)->Unit(benchmark::kMicrosecond);

double Ratio(const std::string& a, const std::string& b) {
  const auto ia = g_median_us.find(a), ib = g_median_us.find(b);
  if (ia == g_median_us.end() || ib == g_median_us.end() || ib->second <= 0.0) return -1.0;
  return ia->second / ib->second;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\nratios of medians, this run:\n");
  std::printf("  step, 2 lanes / 1 lane, 13 vehicles:        %.2f\n",
              Ratio("step/2_13", "step/1_13"));
  std::printf("  step, 2 lanes, 50 / 13 vehicles:            %.2f\n",
              Ratio("step/2_50", "step/2_13"));
  std::printf("  step, 2 lanes, 200 / 50 vehicles:           %.2f\n",
              Ratio("step/2_200", "step/2_50"));
  std::printf("  getLaneIndex (all) / step, 2 lanes, 50 veh: %.3f\n",
              Ratio("lane/50", "step/2_50"));
  std::printf("  getLeader (all) / step, 2 lanes, 50 veh:    %.3f\n",
              Ratio("leader/50", "step/2_50"));
  std::printf("  getFollower (all) / step, 2 lanes, 50 veh:  %.3f\n",
              Ratio("follower/50", "step/2_50"));
  return 0;
}
