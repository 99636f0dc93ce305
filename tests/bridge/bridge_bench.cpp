// Benchmarks of the bridge: validator cost, the server's per-tick publish cost, and the
// server -> car -> server round trip over loopback DDS between two processes (the car side is
// this executable re-started with --echo-car, which answers every reference with an ego state).
//
//   bridge_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bridge/ego_monitor.h"
#include "bridge/vil_bridge.h"
#include "dds_test_util.h"

extern char** environ;

namespace ecovil::bridge {
namespace {

int BenchDomain(int k) {
  return testing::TestDomain(testing::kBenchDomains + k);
}  // dds_test_util.h
constexpr std::int64_t kMs = 1'000'000;

void UseLoopback() {
  static const std::string uri =
      std::string("file://") + ECOVIL_SOURCE_DIR + "/tests/bridge/loopback.xml";
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
}

BridgeOptions Options(int domain) {
  BridgeOptions o;
  o.domain_id = static_cast<dds_domainid_t>(domain);
  return o;
}

void BM_EgoMonitorUpdate(benchmark::State& state) {
  EgoMonitor m;
  EgoSample s;
  s.state.vehicle_id = "ego";
  s.state.heading_deg = 90.0;
  s.state.speed_mps = 10.0;
  std::int64_t t = 1'700'000'000'000'000'000;
  for (auto _ : state) {
    t += 100 * kMs;
    s.state.stamp_ns = t;
    s.arrival_ns = t + kMs;
    s.state.x_m += 1.0;
    const EgoTick tick = m.Update({&s, 1}, t + 2 * kMs);
    benchmark::DoNotOptimize(ExtrapolateEgo(tick.newest.state, t + 2 * kMs, 500 * kMs));
  }
}
BENCHMARK(BM_EgoMonitorUpdate);

// One tick's outputs: surroundings (40 vehicles), 4 SPaT, a reference (30 points), the status;
// with a car participant matched in the same process (arg 1) or none (arg 0).
void BM_PublishTickOutputs(benchmark::State& state) {
  VilBridge server(Options(BenchDomain(1)));
  std::unique_ptr<CarBridge> car;
  if (state.range(0) == 1) car = std::make_unique<CarBridge>(Options(BenchDomain(1)));
  Surroundings sur;
  sur.ego_id = "ego";
  for (int i = 0; i < 40; ++i) {
    SurroundingVehicle v;
    v.vehicle_id = FixedId("veh." + std::to_string(i));
    (void)sur.vehicles.push_back(v);
  }
  std::array<SignalTiming, 4> spat;
  for (int i = 0; i < 4; ++i) {
    spat[i].signal_id = FixedId("J" + std::to_string(i));
    for (int w = 0; w < 4; ++w)
      (void)spat[i].green_windows.push_back({w * 60'000, w * 60'000 + 30'000});
  }
  EgoReference ref;
  ref.vehicle_id = "ego";
  for (int i = 0; i < 30; ++i) (void)ref.trajectory.push_back({i * 100, 0.0, 10.0, 0.0});
  SessionStatus status;
  Surroundings sur_in;
  EgoReference ref_in;
  SessionStatus status_in;
  for (auto _ : state) {
    ++sur.tick;
    bool ok = server.PublishSurroundings(sur);
    for (const auto& s : spat) ok = server.PublishSpat(s) && ok;
    ok = server.PublishReference(ref) && ok;
    ok = server.PublishStatus(status) && ok;
    if (!ok) state.SkipWithError("publish failed");
    if (car) {
      state.PauseTiming();
      (void)car->TakeSurroundings(&sur_in);
      std::array<SignalTiming, 8> sp;
      (void)car->TakeSpat(sp);
      (void)car->TakeReference(&ref_in);
      (void)car->TakeStatus(&status_in);
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_PublishTickOutputs)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Reference out, ego state back, through a second process. Manual time = the round trip only.
void BM_RoundTripTwoProcesses(benchmark::State& state) {
  const std::string exe = "/proc/self/exe";
  char arg0[] = "bridge_bench";
  char arg1[] = "--echo-car";
  char* argv[] = {arg0, arg1, nullptr};
  pid_t child = -1;
  if (posix_spawn(&child, exe.c_str(), nullptr, nullptr, argv, environ) != 0) {
    state.SkipWithError("cannot start the echo car");
    return;
  }
  {
    VilBridge server(Options(BenchDomain(0)));
    WaitSet ws(server.participant());
    ws.Attach(server.ego_reader_handle());
    // Wait for the echo car to match both ways.
    for (int i = 0;
         i < 1000 && (server.EgoWriters().current == 0 || server.ReferenceReaders().current == 0);
         ++i)
      ::usleep(5000);
    std::array<EgoSample, 4> buf;
    EgoReference ref;
    ref.vehicle_id = "ego";
    std::int64_t lost = 0;
    std::vector<double> rtt_us;
    rtt_us.reserve(static_cast<std::size_t>(state.max_iterations));
    for (auto _ : state) {
      ++ref.tick;
      const std::int64_t t0 = NowNs();
      if (!server.PublishReference(ref)) state.SkipWithError("publish failed");
      bool back = false;
      while (!back) {
        if (ws.Wait(100 * kMs) <= 0) break;  // best-effort ego state lost: counted below
        const std::size_t n = server.TakeEgoSamples(buf, NowNs());
        for (std::size_t i = 0; i < n; ++i) back = back || buf[i].state.sequence_number == ref.tick;
      }
      if (!back) ++lost;
      const std::int64_t rtt_ns = NowNs() - t0;
      state.SetIterationTime(static_cast<double>(rtt_ns) * 1e-9);
      rtt_us.push_back(static_cast<double>(rtt_ns) * 1e-3);
    }
    state.counters["lost"] = static_cast<double>(lost);
    if (!rtt_us.empty()) {
      std::sort(rtt_us.begin(), rtt_us.end());
      state.counters["p50_us"] = rtt_us[rtt_us.size() / 2];
      state.counters["p99_us"] = rtt_us[std::min(rtt_us.size() - 1, rtt_us.size() * 99 / 100)];
      state.counters["max_us"] = rtt_us.back();
    }
    ref.tick = 0;  // tells the echo car to exit
    ref.mode = ReferenceMode::kStopping;
    (void)server.PublishReference(ref);
    ::usleep(200'000);
  }
  ::kill(child, SIGTERM);
  ::waitpid(child, nullptr, 0);
}
BENCHMARK(BM_RoundTripTwoProcesses)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(2000);

// The car side of BM_RoundTripTwoProcesses.
int EchoCar() {
  CarBridge car(Options(BenchDomain(0)));
  EgoReference ref;
  EgoState ego;
  ego.vehicle_id = "ego";
  ego.publisher_id = 1;
  for (;;) {
    if (car.WaitForData(10'000 * kMs) <= 0) return 1;
    if (!car.TakeReference(&ref)) {
      SessionStatus st;
      Surroundings sur;
      std::array<SignalTiming, 4> sp;
      (void)car.TakeStatus(&st);
      (void)car.TakeSurroundings(&sur);
      (void)car.TakeSpat(sp);
      continue;
    }
    if (ref.tick == 0 && ref.mode == ReferenceMode::kStopping) return 0;
    ego.sequence_number = static_cast<std::uint32_t>(ref.tick);
    ego.stamp_ns = NowNs();
    (void)car.PublishEgoState(ego);
  }
}

}  // namespace
}  // namespace ecovil::bridge

int main(int argc, char** argv) {
  ecovil::bridge::UseLoopback();
  if (argc > 1 && std::strcmp(argv[1], "--echo-car") == 0) return ecovil::bridge::EchoCar();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
