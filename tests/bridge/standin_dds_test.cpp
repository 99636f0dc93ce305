// The stand-in car as a separate process against a tiny fake server (VilBridge) in the test,
// over loopback DDS: reference tracking, dropouts, restarts, injected NaN and jumps, latency,
// signals and option errors.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "bridge/ego_validator.h"
#include "bridge/vil_bridge.h"
#include "dds_test_util.h"
#include "testing/process.h"
#include "testing/text.h"

namespace ecovil::bridge {
namespace {

using testing::kStandinDomains;
using testing::TestDomain;

using ecovil::testing::Child;
using ecovil::testing::WaitExit;

std::vector<std::string>& OutputFiles() {
  static std::vector<std::string> files;
  return files;
}

// Starts ecovil_standin with args; stdout and stderr go to a file.
Child SpawnStandin(const std::vector<std::string>& args, const std::string& tag) {
  const std::string output_path = std::string(ECOVIL_BINARY_DIR) + "/standin_test_" + tag + "_" +
                                  std::to_string(::getpid()) + ".out";
  std::vector<std::string> argv = {ECOVIL_STANDIN_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  Child c = ecovil::testing::Spawn(argv, output_path);
  OutputFiles().push_back(c.output_path);
  return c;
}

constexpr auto ReadAll = &ecovil::testing::ReadText;

std::map<std::string, std::string> Summary(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

// What the fake server saw.
struct ServerLog {
  std::vector<EgoSample> accepted;
  std::set<std::uint64_t> publishers;
  std::uint64_t deadline_missed = 0;
  std::uint64_t claimants = 0;  // writers refused by the binding (issue 21)
  EgoValidator validator;
};

// Runs a 10 Hz fake server for duration_ms: takes and validates ego samples and publishes a
// constant reference (ref_speed_mps, accel 0) plus surroundings and status.
void RunFakeServer(int domain_id, int duration_ms, double ref_speed_mps, ServerLog* log) {
  BridgeOptions o;
  o.domain_id = static_cast<dds_domainid_t>(domain_id);
  VilBridge server(o);
  std::array<EgoSample, 16> buf;
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  std::uint64_t tick = 0;
  while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(duration_ms)) {
    next += std::chrono::milliseconds(100);
    std::this_thread::sleep_until(next);
    const std::size_t n = server.TakeEgoSamples(buf, NowNs());
    for (std::size_t i = 0; i < n; ++i) {
      log->publishers.insert(buf[i].state.publisher_id);
      if (log->validator.Check(buf[i]).accepted()) log->accepted.push_back(buf[i]);
    }
    EgoReference ref;
    ref.vehicle_id = "ego";
    ref.tick = ++tick;
    ref.speed_mps = ref_speed_mps;
    ref.mode = ReferenceMode::kFreeFlow;
    ref.stamp_ns = NowNs();
    (void)server.PublishReference(ref);
    Surroundings sur;
    sur.ego_id = "ego";
    sur.tick = tick;
    (void)server.PublishSurroundings(sur);
  }
  log->deadline_missed = server.EgoDeadlineMissed().total;
  log->claimants = server.EgoWriterCounters().claimants;
}

class StandinDds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { testing::UseLoopbackConfig(); }
  // Output files are kept when the test failed (the assertion messages print them anyway).
  void TearDown() override {
    if (!HasFailure())
      for (const auto& f : OutputFiles()) std::remove(f.c_str());
    OutputFiles().clear();
  }
};

TEST_F(StandinDds, TracksTheFakeServersReferenceSpeed) {
  const int domain = TestDomain(kStandinDomains + 0);
  const std::string csv =
      std::string(ECOVIL_BINARY_DIR) + "/standin_test_track_" + std::to_string(::getpid()) + ".csv";
  const Child car = SpawnStandin({"--domain-id", std::to_string(domain), "--rate-hz", "20",
                                  "--duration-s", "4", "--initial-speed-mps", "5", "--csv", csv},
                                 "track");
  ASSERT_GT(car.pid, 0);
  ServerLog log;
  RunFakeServer(domain, 4500, 12.0, &log);
  ASSERT_EQ(WaitExit(car, 5000), 0) << ReadAll(car.output_path);
  const auto kv = Summary(ReadAll(car.output_path));
  EXPECT_GT(std::stoi(kv.at("references_received")), 20);
  EXPECT_EQ(log.validator.rejected_total(), 0u);
  ASSERT_GT(log.accepted.size(), 50u) << "20 Hz for 4 s";
  EXPECT_NEAR(log.accepted.back().state.speed_mps, 12.0, 0.5);
  EXPECT_NEAR(std::stod(kv.at("final_speed_mps")), 12.0, 0.5);
  // Speeds rise towards the reference (the car starts at 5 m/s, below it).
  EXPECT_LT(log.accepted.front().state.speed_mps, 8.0);
  EXPECT_EQ(log.publishers.size(), 1u);
  // The CSV has a header and one row per published sample.
  std::ifstream in(csv);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, std::stoi(kv.at("samples_published")) + 1);
  std::remove(csv.c_str());
}

TEST_F(StandinDds, DropoutMissesTheDeadlineAndSamplesResume) {
  const int domain = TestDomain(kStandinDomains + 1);
  const Child car =
      SpawnStandin({"--domain-id", std::to_string(domain), "--rate-hz", "10", "--duration-s", "4",
                    "--dropout", "1.5:1.0", "--initial-speed-mps", "8"},
                   "dropout");
  ASSERT_GT(car.pid, 0);
  ServerLog log;
  RunFakeServer(domain, 4500, 8.0, &log);
  ASSERT_EQ(WaitExit(car, 5000), 0) << ReadAll(car.output_path);
  const auto kv = Summary(ReadAll(car.output_path));
  EXPECT_NEAR(std::stoi(kv.at("samples_dropped")), 10, 1);
  EXPECT_GE(log.deadline_missed, 2u) << "1 s of silence, deadline 0.3 s";
  // A gap of about 1 s between consecutive accepted stamps, with samples after it.
  std::int64_t max_gap_ns = 0;
  std::size_t after_gap = 0;
  for (std::size_t i = 1; i < log.accepted.size(); ++i) {
    const std::int64_t gap = log.accepted[i].state.stamp_ns - log.accepted[i - 1].state.stamp_ns;
    if (gap > max_gap_ns) {
      max_gap_ns = gap;
      after_gap = log.accepted.size() - i;
    }
  }
  EXPECT_GT(max_gap_ns, 900'000'000);
  EXPECT_LT(max_gap_ns, 1'300'000'000);
  EXPECT_GE(after_gap, 8u);
  EXPECT_EQ(log.validator.rejected_total(), 0u);
}

TEST_F(StandinDds, InjectedNanAndJumpAreRejectedWithTheirReasons) {
  const int domain = TestDomain(kStandinDomains + 2);
  const Child car =
      SpawnStandin({"--domain-id", std::to_string(domain), "--rate-hz", "10", "--duration-s", "3",
                    "--initial-speed-mps", "8", "--nan-at-s", "1.0", "--jump-at", "2.0:40"},
                   "inject");
  ASSERT_GT(car.pid, 0);
  ServerLog log;
  RunFakeServer(domain, 3500, 8.0, &log);
  ASSERT_EQ(WaitExit(car, 5000), 0) << ReadAll(car.output_path);
  const auto kv = Summary(ReadAll(car.output_path));
  EXPECT_EQ(kv.at("nan_injected"), "1");
  EXPECT_EQ(kv.at("jumps_injected"), "1");
  EXPECT_EQ(log.validator.rejected(EgoRejection::kNonFinite), 1u);
  EXPECT_EQ(log.validator.rejected(EgoRejection::kPositionJump), 1u);
  EXPECT_EQ(log.validator.rejected_total(), 2u);
  EXPECT_GT(log.accepted.size(), 20u);
}

// Issue 21: a restart drops the participant; the car comes back as another DDS participant (a
// new GUID prefix), which is never bound automatically mid-run (no hand-over to a different
// participant: without security it cannot be told from an impersonator). It is refused and
// counted as a claimant (the server's ALARM line); the operator restarts the session.
TEST_F(StandinDds, RestartComesBackAsAnotherParticipantThatIsRefused) {
  const int domain = TestDomain(kStandinDomains + 3);
  const Child car =
      SpawnStandin({"--domain-id", std::to_string(domain), "--rate-hz", "10", "--duration-s", "4",
                    "--initial-speed-mps", "6", "--restart-at-s", "1.0", "--restart-gap-s", "1.5"},
                   "restart");
  ASSERT_GT(car.pid, 0);
  ServerLog log;
  RunFakeServer(domain, 4500, 6.0, &log);
  ASSERT_EQ(WaitExit(car, 5000), 0) << ReadAll(car.output_path);
  EXPECT_EQ(Summary(ReadAll(car.output_path)).at("restarts"), "1");
  EXPECT_EQ(log.publishers.size(), 1u) << "the restarted car's samples never reach the server";
  EXPECT_EQ(log.validator.publisher_changes(), 0u);
  EXPECT_EQ(log.claimants, 1u);
  EXPECT_EQ(log.accepted.front().state.publisher_id, log.accepted.back().state.publisher_id);
}

TEST_F(StandinDds, LatencyShowsUpBetweenStampAndArrival) {
  const int domain = TestDomain(kStandinDomains + 4);
  const Child car =
      SpawnStandin({"--domain-id", std::to_string(domain), "--rate-hz", "10", "--duration-s", "3",
                    "--latency-ms", "150", "--initial-speed-mps", "5"},
                   "latency");
  ASSERT_GT(car.pid, 0);
  ServerLog log;
  RunFakeServer(domain, 3500, 5.0, &log);
  ASSERT_EQ(WaitExit(car, 5000), 0) << ReadAll(car.output_path);
  ASSERT_GT(log.accepted.size(), 10u);
  std::vector<double> delay_ms;
  for (const auto& s : log.accepted)
    delay_ms.push_back(static_cast<double>(s.source_stamp_ns - s.state.stamp_ns) * 1e-6);
  std::nth_element(delay_ms.begin(), delay_ms.begin() + delay_ms.size() / 2, delay_ms.end());
  const double median_ms = delay_ms[delay_ms.size() / 2];
  EXPECT_GT(median_ms, 140.0);
  EXPECT_LT(median_ms, 175.0);
}

TEST_F(StandinDds, JitterSpreadsTheDelayAroundTheLatency) {
  const int domain = TestDomain(kStandinDomains + 6);
  const Child car = SpawnStandin(
      {"--domain-id", std::to_string(domain), "--rate-hz", "10", "--duration-s", "3",
       "--latency-ms", "60", "--jitter-ms", "40", "--initial-speed-mps", "5", "--seed", "7"},
      "jitter");
  ASSERT_GT(car.pid, 0);
  ServerLog log;
  RunFakeServer(domain, 3500, 5.0, &log);
  ASSERT_EQ(WaitExit(car, 5000), 0) << ReadAll(car.output_path);
  ASSERT_GT(log.accepted.size(), 10u);
  std::vector<double> d;
  for (const auto& s : log.accepted)
    d.push_back(static_cast<double>(s.source_stamp_ns - s.state.stamp_ns) * 1e-6);
  std::sort(d.begin(), d.end());
  auto quantile = [&](double q) { return d[static_cast<std::size_t>(q * (d.size() - 1))]; };
  // Uniform 60 +- 40 ms: p10 about 28, median 60, p90 about 92. Quantiles, not the extremes: on a
  // loaded machine a descheduled process delays single samples (the tail is scheduling, not the
  // stand-in's model); scheduling only lengthens delays, so the shortest one is still bounded.
  EXPECT_GT(d.front(), 10.0);  // latency 60 - jitter 40, less a model step
  EXPECT_LT(quantile(0.9), 115.0);
  EXPECT_GT(quantile(0.9) - quantile(0.1), 40.0) << "uniform +-40 ms should spread the delays";
  EXPECT_NEAR(quantile(0.5), 60.0, 15.0);
}

TEST_F(StandinDds, SigtermStopsItCleanly) {
  const Child car = SpawnStandin(
      {"--domain-id", std::to_string(TestDomain(kStandinDomains + 5)), "--duration-s", "0"},
      "sigterm");
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  ASSERT_EQ(::kill(car.pid, SIGTERM), 0);
  ASSERT_EQ(WaitExit(car, 3000), 0) << ReadAll(car.output_path);
  const auto kv = Summary(ReadAll(car.output_path));
  EXPECT_EQ(kv.at("stopped_by_signal"), "1");
  EXPECT_GT(std::stoi(kv.at("samples_published")), 3);
}

TEST_F(StandinDds, BadOptionsAreAClearError) {
  const Child zero_rate = SpawnStandin({"--rate-hz", "0"}, "badrate");
  EXPECT_EQ(WaitExit(zero_rate, 3000), 2);
  EXPECT_NE(ReadAll(zero_rate.output_path).find("--rate-hz"), std::string::npos);
  const Child unknown = SpawnStandin({"--frobnicate", "1"}, "unknown");
  EXPECT_NE(WaitExit(unknown, 3000), 0);
  EXPECT_NE(ReadAll(unknown.output_path).find("frobnicate"), std::string::npos);
  const Child bad_dropout = SpawnStandin({"--dropout", "soon"}, "baddropout");
  EXPECT_EQ(WaitExit(bad_dropout, 3000), 2);
  EXPECT_NE(ReadAll(bad_dropout.output_path).find("--dropout"), std::string::npos);
  // Issue 20 / 21 options: each refused with its name, exit 2.
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--lane-schedule", "5:9"}, "--lane-schedule"},
      {{"--lane-schedule", "5:1,4:0"}, "--lane-schedule"},
      {{"--lane-schedule", ""}, "--lane-schedule"},
      {{"--lane-width", "7"}, "--lane-width"},
      {{"--server-writer", "0110abcd"}, "--server-writer"},
      {{"--car", "al pha"}, "--car: car name 'al pha'"},
      {{"--car", "server"}, "--car: car name 'server'"},
  };
  for (const auto& [args, name] : bad) {
    const Child c = SpawnStandin(args, "badlane");
    EXPECT_EQ(WaitExit(c, 3000), 2) << name;
    EXPECT_NE(ReadAll(c.output_path).find(name), std::string::npos) << ReadAll(c.output_path);
  }
}

}  // namespace
}  // namespace ecovil::bridge
