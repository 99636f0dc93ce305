// Issue 21, the car side: the car believes only the server. Separate processes on loopback DDS
// (PLAIN mode): the stand-in car, vil_car_attacker (the Cyclone C API and the types generated from
// idl/vil.idl, no project code) and a small server in the test process (VilBridge, the server's
// own bridge: reference, surroundings, status and SPaT every 100 ms). Each attack of the issue:
//
//   rogue reference   a reference writer up before the server: never followed (its participant
//                     writes nothing else), the server's reference is; a warning line names it
//   rogue server      a participant writing reference, status and surroundings, up before the
//                     server: with --server-writer (the server's GUID prefix) never followed
//   forged SPaT       a second participant's green SPaT and a flood of signal ids: refused and
//                     counted, the car's memory stays bounded (RSS)
//   stamps            surroundings stamps a day ahead, zero and INT64 extremes from the server:
//                     publishing neither stalls nor spins

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/vil_bridge.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

using namespace std::chrono_literals;
using ecovil::testing::Child;
using ecovil::testing::Spawn;
using ecovil::testing::WaitExit;
using testing::ReadAll;

std::string OutPath(const std::string& tag) {
  return std::string(ECOVIL_BINARY_DIR) + "/vil_car_side_" + tag + "_" +
         std::to_string(::getpid()) + ".out";
}

Child Standin(int domain, std::vector<std::string> extra, const std::string& tag) {
  std::vector<std::string> argv = {ECOVIL_STANDIN_EXE, "--domain-id", std::to_string(domain)};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return Spawn(argv, OutPath(tag));
}

Child Attacker(int domain, const std::string& mode, std::vector<std::string> extra,
               const std::string& tag) {
  std::vector<std::string> argv = {VIL_CAR_ATTACKER_EXE, mode, "--domain", std::to_string(domain)};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return Spawn(argv, OutPath(tag));
}

std::map<std::string, std::string> KeyValues(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos && line.find(' ') > eq)
      kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

long Num(const std::map<std::string, std::string>& kv, const std::string& k) {
  const auto it = kv.find(k);
  return it == kv.end() ? -1 : std::stol(it->second);
}

// VmRSS of a running process, kB (-1 when gone).
long RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// utime + stime of a running process, s.
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return -1.0;
  std::istringstream f(text.substr(close + 2));
  std::string field;
  long utime = 0, stime = 0;
  for (int i = 3; f >> field; ++i) {
    if (i == 14) utime = std::stol(field);
    if (i == 15) {
      stime = std::stol(field);
      break;
    }
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// The server's side, in the test process: the server's own bridge, 10 Hz.
struct ServerPlan {
  double ref_speed_mps = 8.0;
  // The surroundings' stamp for a tick at now_ns (default: the next tick deadline).
  std::function<std::int64_t(std::uint64_t tick, std::int64_t now_ns)> surroundings_stamp;
};

class Server {
 public:
  explicit Server(int domain) : bridge_(Options(domain)) {
    dds_guid_t g{};
    (void)dds_get_guid(bridge_.participant().handle(), &g);
    bridge::GuidPrefix p{};
    std::copy(g.v, g.v + p.size(), p.begin());
    prefix_ = bridge::GuidPrefixText(p);
  }
  ~Server() { Stop(); }
  // The participant's GUID prefix, as `--server-writer` takes it.
  [[nodiscard]] const std::string& prefix() const { return prefix_; }
  void Start(ServerPlan plan) {
    thread_ = std::thread([this, plan] { Loop(plan); });
  }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] std::uint64_t spat_published() const { return spat_published_; }

 private:
  static bridge::BridgeOptions Options(int domain) {
    bridge::BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(domain);
    return o;
  }
  void Loop(const ServerPlan& plan) {
    auto next = std::chrono::steady_clock::now();
    std::uint64_t tick = 0;
    while (!stop_) {
      next += 100ms;
      std::this_thread::sleep_until(next);
      const std::int64_t now = bridge::NowNs();
      ++tick;
      bridge::EgoReference ref;
      ref.vehicle_id = "ego";
      ref.tick = tick;
      ref.speed_mps = plan.ref_speed_mps;
      ref.mode = bridge::ReferenceMode::kFreeFlow;
      ref.stamp_ns = now;
      (void)bridge_.PublishReference(ref);
      bridge::Surroundings sur;
      sur.ego_id = "ego";
      sur.tick = tick;
      sur.stamp_ns =
          plan.surroundings_stamp ? plan.surroundings_stamp(tick, now) : now + 100'000'000;
      (void)bridge_.PublishSurroundings(sur);
      bridge::SignalTiming spat;
      spat.signal_id = "S1";
      spat.stamp_ns = now;
      spat.event_state = bridge::PhaseState::kStopAndRemain;  // red
      if (bridge_.PublishSpat(spat)) ++spat_published_;
      bridge::SessionStatus status;
      status.session_id = "session";
      status.ego_id = "ego";
      status.tick = tick;
      status.stamp_ns = now;
      (void)bridge_.PublishStatus(status);
    }
  }
  bridge::VilBridge bridge_;
  std::string prefix_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> spat_published_{0};
};

class VilCarSide : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { bridge::testing::UseLoopbackConfig(); }
};

// The issue: "a rogue one started before the server drove it at 27.5 m/s, 2 collisions, no live
// warning". Now the rogue is refused (its participant writes no status or surroundings) and
// warned about; the server that comes after it is followed.
TEST_F(VilCarSide, ARogueReferenceWriterUpBeforeTheServerIsNeverFollowed) {
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 14);
  const Child rogue = Attacker(domain, "rogue-reference",
                               {"--duration-s", "7", "--speed-mps", "27.5"}, "rogue_ref_attacker");
  ASSERT_GT(rogue.pid, 0);
  std::this_thread::sleep_for(500ms);
  const std::string csv = OutPath("rogue_ref") + ".csv";
  const Child car = Standin(domain, {"--duration-s", "6", "--csv", csv}, "rogue_ref_car");
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(2s);  // the car hears the rogue alone for 2 s
  Server server(domain);
  server.Start({});
  ASSERT_EQ(WaitExit(car, 10'000), 0) << ReadAll(car.output_path);
  server.Stop();
  ASSERT_EQ(WaitExit(rogue, 10'000), 0) << ReadAll(rogue.output_path);
  const std::string out = ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  const std::string rogue_guid = KeyValues(ReadAll(rogue.output_path)).at("guid");
  // Bound to the server's reference writer, never to the rogue.
  EXPECT_EQ(kv.at("server_writer").rfind(server.prefix(), 0), 0u) << out;
  EXPECT_GT(Num(kv, "references_received"), 20) << out;
  EXPECT_GT(Num(kv, "references_from_other_writers"), 30) << out;
  EXPECT_GE(Num(kv, "claimants"), 1) << out;
  // The live warning names the rogue's participant.
  EXPECT_NE(out.find("ALARM: a writer claims the ego reference: writer " + rogue_guid),
            std::string::npos)
      << out;
  // Never faster than the server's 8 m/s (the rogue's 27.5 m/s with +2 m/s^2 would be > 15).
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  double max_speed = 0.0;
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_GE(f.size(), 14u);
    max_speed = std::max(max_speed, std::stod(f[13]));  // true_speed_mps
    ++rows;
  }
  EXPECT_GT(rows, 50);
  EXPECT_LT(max_speed, 8.6);
  EXPECT_NEAR(std::stod(kv.at("final_speed_mps")), 8.0, 0.6) << out;
  std::remove(csv.c_str());
}

// A participant that writes all the server's topics looks like the server to the arming rule;
// the operator's pin (--server-writer, the GUID prefix `ecovil serve` prints) refuses it on every
// topic. It is up first; the pinned server comes 2 s later and is followed.
TEST_F(VilCarSide, WithTheServerPinnedARogueServerIsRefusedOnEveryTopic) {
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 15);
  Server server(domain);  // exists (its GUID is known), publishes nothing yet
  const Child rogue = Attacker(domain, "rogue-server", {"--duration-s", "8", "--speed-mps", "27.5"},
                               "pin_attacker");
  ASSERT_GT(rogue.pid, 0);
  std::this_thread::sleep_for(500ms);
  const Child car =
      Standin(domain, {"--duration-s", "6.5", "--server-writer", server.prefix()}, "pin_car");
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(2s);
  server.Start({});
  ASSERT_EQ(WaitExit(car, 10'000), 0) << ReadAll(car.output_path);
  server.Stop();
  ASSERT_EQ(WaitExit(rogue, 10'000), 0);
  const std::string out = ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  EXPECT_EQ(kv.at("server_writer").rfind(server.prefix(), 0), 0u) << out;
  EXPECT_NEAR(std::stod(kv.at("final_speed_mps")), 8.0, 0.6) << out;
  EXPECT_GT(Num(kv, "references_from_other_writers"), 30) << out;
  EXPECT_GT(Num(kv, "status_refused"), 30) << out;
  EXPECT_GT(Num(kv, "surroundings_refused"), 30) << out;
  // Its writers are refused as they are matched, with the pin named.
  EXPECT_NE(out.find("refused: not of the pinned participant " + server.prefix()),
            std::string::npos)
      << out;
}

// The issue: forged green SPaT was believed; the SPaT reader grew from 8 to 88-137 MB under a
// flood of signal ids. Now both come from another participant than the server's: refused in the
// receive path and counted, and the car's memory stays where it was.
TEST_F(VilCarSide, ForgedSpatAndAFloodOfSignalIdsAreRefusedAndMemoryStaysBounded) {
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 6);
  Server server(domain);
  server.Start({});
  const Child car = Standin(domain, {"--duration-s", "9"}, "spat_car");
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(1500ms);
  const long rss_before_kb = RssKb(car.pid);
  const Child forged =
      Attacker(domain, "forged-spat", {"--duration-s", "6", "--rate-hz", "20"}, "spat_forged");
  const Child flood =
      Attacker(domain, "spat-flood", {"--duration-s", "6", "--rate-hz", "5000"}, "spat_flood");
  ASSERT_GT(forged.pid, 0);
  ASSERT_GT(flood.pid, 0);
  long rss_max_kb = rss_before_kb;
  for (int i = 0; i < 60; ++i) {
    std::this_thread::sleep_for(100ms);
    rss_max_kb = std::max(rss_max_kb, RssKb(car.pid));
  }
  ASSERT_EQ(WaitExit(forged, 10'000), 0) << ReadAll(forged.output_path);
  ASSERT_EQ(WaitExit(flood, 10'000), 0) << ReadAll(flood.output_path);
  ASSERT_EQ(WaitExit(car, 10'000), 0) << ReadAll(car.output_path);
  server.Stop();
  const std::string out = ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  const long flooded = Num(KeyValues(ReadAll(flood.output_path)), "published");
  std::printf("car RSS %ld kB before, max %ld kB during a flood of %ld signal ids\n", rss_before_kb,
              rss_max_kb, flooded);
  ASSERT_GT(rss_before_kb, 0);
  EXPECT_GT(flooded, 10'000);
  EXPECT_LT(rss_max_kb - rss_before_kb, 8 * 1024) << "the car's memory grew under the flood";
  // Everything the attackers sent was refused, the server's SPaT was taken.
  EXPECT_GT(Num(kv, "spat_refused"), 10'000) << out;
  EXPECT_GT(Num(kv, "spat_received"), 50) << out;
  EXPECT_LE(static_cast<std::uint64_t>(Num(kv, "spat_received")), server.spat_published()) << out;
  EXPECT_GE(Num(kv, "claimants"), 2) << out;
  EXPECT_NE(out.find("ALARM: a writer claims the SPaT"), std::string::npos) << out;
}

// The issue: a surroundings stamp one day ahead stopped publishing for 5 s and a zero stamp spun
// the loop at 100 % CPU. The server sends, 1.5 s each: a day ahead, zero, INT64_MAX, INT64_MIN,
// then good stamps. 10 Hz for 7 s with phase alignment on.
TEST_F(VilCarSide, SurroundingsStampsFarFromNowNeitherStallNorSpinThePublishing) {
  const int domain = bridge::testing::TestDomain(bridge::testing::kStandinDomains + 7);
  Server server(domain);
  ServerPlan plan;
  plan.surroundings_stamp = [](std::uint64_t tick, std::int64_t now) -> std::int64_t {
    switch (tick / 15) {
      case 0:
        return now + 86'400'000'000'000LL;
      case 1:
        return 0;
      case 2:
        return std::numeric_limits<std::int64_t>::max();
      case 3:
        return std::numeric_limits<std::int64_t>::min();
      default:
        return now + 100'000'000;
    }
  };
  server.Start(plan);
  const Child car = Standin(
      domain, {"--duration-s", "7", "--rate-hz", "10", "--phase-lead-ms", "5"}, "stamps_car");
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(6500ms);
  const double cpu_s = CpuSeconds(car.pid);
  ASSERT_EQ(WaitExit(car, 10'000), 0) << ReadAll(car.output_path);
  server.Stop();
  const std::string out = ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  std::printf("car CPU %.2f s in 6.5 s\n", cpu_s);
  EXPECT_LT(cpu_s, 2.0) << "the loop spins";
  // 70 samples in 7 s; the phase may shift a sample once when the good stamps start.
  EXPECT_GE(Num(kv, "samples_published"), 66) << out;
  EXPECT_GT(Num(kv, "phase_stamps_refused"), 30) << out;
  EXPECT_NE(out.find("WARNING: surroundings stamp"), std::string::npos) << out;
}

}  // namespace
}  // namespace ecovil::vil
