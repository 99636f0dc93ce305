// Issue 21, the car side: the car believes only the server. End to end, separate processes on
// loopback DDS (PLAIN mode): `ecovil serve` on the short scenario (--duration-s bounded), the
// stand-in car at its start pose and vil_car_attacker (the Cyclone C API and the types generated
// from idl/vil.idl, no project code). One session per attack:
//
//   rogue reference   a reference writer at 27.5 m/s up before the server: never followed (its
//                     participant writes nothing else), the server's reference is; an ALARM line
//   rogue server      a participant writing reference, status and surroundings, up before the
//                     car: with --server-writer (the GUID prefix serve prints) refused on every
//                     topic, the server followed
//   forged topics     a second participant's green SPaT, forged surroundings and a flood of
//                     distinct signal ids: refused and counted, ALARM lines naming each, the
//                     car's peak RSS (VmHWM) bounded
//   stamps            surroundings stamps a day ahead, 0, INT64_MAX and INT64_MIN from the
//                     participant the car is pinned to: publishing neither stalls nor spins
//
// Each is checked against serve's session.json (no collision, no red violation; the car's samples
// accepted) and the stand-in's own key=value summary and CSV. 17-27 s of wall time each.
//
// Shown to fail on the stand-in before b8072d8 (built at b8072d8^ with today's idl/vil.idl and
// Surroundings.msg, the wire types of d91c954), through VIL_CAR_SIDE_STANDIN=PATH, which runs
// these tests with another stand-in binary: the rogue reference is followed (reference 27.5 m/s,
// speed 29.5 m/s), the flood raises VmHWM from 8.5 to 42.6 MB and nothing is refused or alarmed.
// The stamps attack by hand (that stand-in has no --server-writer; it takes anyone's
// surroundings): 5.7 s CPU in 11.5 s, 42 of 120 samples, a 7.65 s gap. The rogue server test
// without the pin: the car binds the rogue (27.5 m/s, 4 collisions in serve's session.json).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/scenario.h"
#include "test_dirs.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

using namespace std::chrono_literals;
using testing::CarRow;
using testing::Child;
using testing::ReadCarCsv;

const std::string kScenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml";

// The stand-in under test: VIL_CAR_SIDE_STANDIN (another build, to show a test fails on older
// behaviour) or this build's.
std::string StandinExe() {
  const char* other = std::getenv("VIL_CAR_SIDE_STANDIN");
  return other != nullptr && *other != '\0' ? other : ECOVIL_STANDIN_EXE;
}

Child Serve(int domain, double duration_s, const std::string& dir) {
  return testing::Spawn({ECOVIL_EXE, "serve", kScenario, "--rate", "10", "--domain",
                         std::to_string(domain), "--ego-controller", "cav", "--duration-s",
                         std::to_string(duration_s), "--out", dir + "/serve", "--no-plot"},
                        dir + "/serve.out");
}

// The stand-in at the scenario's start pose, 10 Hz, its sample phase aligned 3 ms ahead of the
// server's tick (as in vil_attack_test), one CSV row per sample in dir/car.csv.
Child Car(int domain, double duration_s, const std::string& dir, std::vector<std::string> extra) {
  std::vector<std::string> a = {StandinExe(),
                                "--domain-id",
                                std::to_string(domain),
                                "--rate-hz",
                                "10",
                                "--duration-s",
                                std::to_string(duration_s),
                                "--csv",
                                dir + "/car.csv",
                                "--phase-lead-ms",
                                "3"};
  for (const auto& s : testing::StandinStartArgs(core::LoadScenario(kScenario))) a.push_back(s);
  a.insert(a.end(), extra.begin(), extra.end());
  return testing::Spawn(a, dir + "/car.out");
}

Child Attacker(int domain, const std::string& mode, std::vector<std::string> extra,
               const std::string& dir) {
  std::vector<std::string> a = {VIL_CAR_ATTACKER_EXE, mode, "--domain", std::to_string(domain)};
  a.insert(a.end(), extra.begin(), extra.end());
  return testing::Spawn(a, dir + "/" + mode + ".out");
}

// The first value of `key=` in a child's output, once it is there (empty after timeout_ms).
std::string WaitForValue(const Child& c, const std::string& key, int timeout_ms = 10'000) {
  std::string value;
  (void)bridge::testing::WaitUntil(
      [&] {
        const std::string text = testing::ReadAll(c.output_path);
        const auto at = text.find(key);
        if (at == std::string::npos) return false;
        const auto end = text.find_first_of(" \n)", at + key.size());
        if (end == std::string::npos) return false;
        value = text.substr(at + key.size(), end - at - key.size());
        return true;
      },
      timeout_ms);
  return value;
}

// serve prints "server participant PREFIX (...)" once its participant exists.
std::string ServerPrefix(const Child& serve) {
  return WaitForValue(serve, "ecovil serve: server participant ", 15'000);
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

std::string Str(const std::map<std::string, std::string>& kv, const std::string& k) {
  const auto it = kv.find(k);
  return it == kv.end() ? "" : it->second;
}

long Num(const std::map<std::string, std::string>& kv, const std::string& k) {
  const auto it = kv.find(k);
  return it == kv.end() ? -1 : std::stol(it->second);
}

// A field of /proc/PID/status in kB (VmHWM: the peak resident set), -1 when gone.
long StatusKb(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

// utime + stime of a running process (fields 14 and 15 of /proc/PID/stat), s; -1 when gone.
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return -1.0;
  std::istringstream f(text.substr(close + 2));
  std::string field;
  long utime = 0, stime = 0;
  for (int i = 3; f >> field && i <= 15; ++i) {
    if (i == 14) utime = std::stol(field);
    if (i == 15) stime = std::stol(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

nlohmann::json SessionJson(const std::string& dir) {
  return nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));
}

std::string FreshDir(const std::string& name) {
  const std::string dir = ecovil::testing::FreshTestDir(name);
  std::filesystem::create_directories(dir);
  return dir;
}

// The car drove the server's CAV reference and never the rogue's 27.5 m/s: every reference it
// tracked and its own speed stay within the scenario's speed limit (17.8 m/s: the CAV plans below
// it; +0.5 m/s for the reference, +1 m/s for the vehicle model's overshoot), and it did drive
// (the server's reference after the start signal's green at 4 s; the rogue's alone would exceed
// the limit within 7 s, the car holding 0 without any reference).
void ExpectDroveTheServersReference(const std::string& dir) {
  const core::Scenario sc = core::LoadScenario(kScenario);
  const std::vector<CarRow> rows = ReadCarCsv(dir + "/car.csv");
  ASSERT_GT(rows.size(), 150u);
  double max_ref = 0.0, max_speed = 0.0;
  for (const CarRow& r : rows) {
    max_ref = std::max(max_ref, r.ref_speed_mps);
    max_speed = std::max(max_speed, r.true_speed_mps);
  }
  std::printf("car: max reference %.2f m/s, max speed %.2f m/s (speed limit %.1f)\n", max_ref,
              max_speed, sc.speed_limit_mps);
  EXPECT_LT(max_ref, sc.speed_limit_mps + 0.5) << "the car tracked a rogue reference";
  EXPECT_LT(max_speed, sc.speed_limit_mps + 1.0);
  EXPECT_GT(max_speed, 5.0) << "the car never drove the server's reference";
}

void ExpectNoCollisionNoRedViolation(const nlohmann::json& session) {
  EXPECT_EQ(session["collisions"].get<int>(), 0);
  EXPECT_EQ(session["red_violations"].get<int>(), 0);
}

class VilCarSide : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { bridge::testing::UseLoopbackConfig(); }
  // A test's scratch folder (serve's outputs, the car's CSV, every process's output), kept when
  // the test failed.
  std::string Dir(const std::string& name) {
    dir_ = FreshDir(name);
    return dir_;
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) std::filesystem::remove_all(dir_);
  }

 private:
  std::string dir_;
};

// The issue: "a rogue one started before the server drove it at 27.5 m/s, 2 collisions, no live
// warning". The rogue is up 2.5 s before serve, the car hears it alone for 2 s.
TEST_F(VilCarSide, ARogueReferenceWriterUpBeforeTheServerIsNeverFollowed) {
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 14);
  const std::string dir = Dir("vil_car_side_rogue_ref");
  const Child rogue =
      Attacker(domain, "rogue-reference",
               {"--duration-s", "14", "--speed-mps", "27.5", "--accel-mps2", "2"}, dir);
  ASSERT_GT(rogue.pid, 0);
  const std::string rogue_guid = WaitForValue(rogue, "guid=");
  ASSERT_FALSE(rogue_guid.empty()) << testing::ReadAll(rogue.output_path);
  std::this_thread::sleep_for(500ms);
  const Child car = Car(domain, 24.0, dir, {});
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(2s);
  const Child serve = Serve(domain, 20.0, dir);
  ASSERT_GT(serve.pid, 0);
  const std::string server = ServerPrefix(serve);
  EXPECT_EQ(testing::WaitExit(rogue, 20'000), 0) << testing::ReadAll(rogue.output_path);
  EXPECT_EQ(testing::WaitExit(serve, 30'000), 0) << testing::ReadAll(serve.output_path);
  ASSERT_EQ(testing::WaitExit(car, 10'000), 0) << testing::ReadAll(car.output_path);
  const std::string out = testing::ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  ASSERT_FALSE(server.empty()) << testing::ReadAll(serve.output_path);
  // Bound to serve's participant, never to the rogue; the rogue's references counted, one ALARM.
  EXPECT_EQ(Str(kv, "server_writer").rfind(server, 0), 0u) << out;
  EXPECT_GT(Num(kv, "references_received"), 100) << out;
  EXPECT_GT(Num(kv, "references_from_other_writers"), 50) << out;
  EXPECT_EQ(testing::Count(out, "ALARM: a writer claims the ego reference: writer " + rogue_guid),
            1u)
      << out;
  ExpectDroveTheServersReference(dir);
  ExpectNoCollisionNoRedViolation(SessionJson(dir));
}

// A participant that writes all the server's topics looks like the server to the arming rule (it
// is up first: without a pin the car binds it); the operator's pin (--server-writer, the GUID
// prefix `ecovil serve` prints) refuses it on every topic and the car drives serve's reference.
TEST_F(VilCarSide, WithTheServerPinnedARogueServerIsRefusedOnEveryTopic) {
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 15);
  const std::string dir = Dir("vil_car_side_pin");
  const Child rogue =
      Attacker(domain, "rogue-server",
               {"--duration-s", "16", "--speed-mps", "27.5", "--accel-mps2", "2"}, dir);
  ASSERT_GT(rogue.pid, 0);
  const Child serve = Serve(domain, 20.0, dir);
  ASSERT_GT(serve.pid, 0);
  const std::string server = ServerPrefix(serve);
  ASSERT_FALSE(server.empty()) << testing::ReadAll(serve.output_path);
  const Child car = Car(domain, 21.0, dir, {"--server-writer", server});
  ASSERT_GT(car.pid, 0);
  EXPECT_EQ(testing::WaitExit(rogue, 20'000), 0) << testing::ReadAll(rogue.output_path);
  EXPECT_EQ(testing::WaitExit(serve, 30'000), 0) << testing::ReadAll(serve.output_path);
  ASSERT_EQ(testing::WaitExit(car, 10'000), 0) << testing::ReadAll(car.output_path);
  const std::string out = testing::ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  EXPECT_EQ(Str(kv, "server_writer").rfind(server, 0), 0u) << out;
  EXPECT_GT(Num(kv, "references_from_other_writers"), 50) << out;
  EXPECT_GT(Num(kv, "status_refused"), 50) << out;
  EXPECT_GT(Num(kv, "surroundings_refused"), 50) << out;
  // Its writers are refused as they are matched, with the pin named.
  EXPECT_NE(out.find("refused: not of the pinned participant " + server), std::string::npos) << out;
  ExpectDroveTheServersReference(dir);
  ExpectNoCollisionNoRedViolation(SessionJson(dir));
}

// The issue: forged green SPaT was believed (a SPaT-driven car ran a red) and the car's SPaT
// reader grew from 8 to 88-137 MB under a flood of signal ids. Here, while the car drives serve's
// session: green SPaT of s1 at 20 Hz, forged surroundings (a phantom car 8 m ahead, a stamp off
// the tick) at 20 Hz and a new signal id per sample at 5 kHz, 8 s each, from three participants.
// All refused in the receive path and counted, each attacker named in an ALARM line, the car's
// SPaT only serve's (at most one sample per signal and tick: serve has 3 signals), and the car's
// peak resident set (VmHWM) below kMaxCarHwmKb. The stand-in has no SPaT-following controller
// (reference or cruise), so "does not run the red" is what serve records of the reference-driven
// car: no red violation and no collision.
TEST_F(VilCarSide, ForgedSpatSurroundingsAndASignalIdFloodAreRefusedAndMemoryStaysBounded) {
  // Over 3x the 8.5 MB the car needs (measured: 8.5 MB before, 9.2 MB after 40000 signal ids);
  // a SPaT reader without resource limits: 42.6 MB for this flood, 88-137 MB in the issue.
  constexpr long kMaxCarHwmKb = 32 * 1024;
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 6);
  const std::string dir = Dir("vil_car_side_forged");
  const Child serve = Serve(domain, 22.0, dir);
  ASSERT_GT(serve.pid, 0);
  const std::string server = ServerPrefix(serve);
  ASSERT_FALSE(server.empty()) << testing::ReadAll(serve.output_path);
  const Child car = Car(domain, 23.0, dir, {});
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(3s);  // bound and driving
  const long hwm_before_kb = StatusKb(car.pid, "VmHWM");
  const std::vector<std::string> eight_s = {"--duration-s", "8"};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), eight_s.begin(), eight_s.end());
    return a;
  };
  const Child spat =
      Attacker(domain, "forged-spat", with({"--rate-hz", "20", "--signal", "s1"}), dir);
  const Child sur = Attacker(domain, "forged-surroundings", with({"--rate-hz", "20"}), dir);
  const Child flood = Attacker(domain, "spat-flood", with({"--rate-hz", "5000"}), dir);
  ASSERT_GT(spat.pid, 0);
  ASSERT_GT(sur.pid, 0);
  ASSERT_GT(flood.pid, 0);
  EXPECT_EQ(testing::WaitExit(spat, 20'000), 0) << testing::ReadAll(spat.output_path);
  EXPECT_EQ(testing::WaitExit(sur, 20'000), 0) << testing::ReadAll(sur.output_path);
  EXPECT_EQ(testing::WaitExit(flood, 20'000), 0) << testing::ReadAll(flood.output_path);
  const long hwm_kb = StatusKb(car.pid, "VmHWM");  // the car still runs: its peak so far
  EXPECT_EQ(testing::WaitExit(serve, 30'000), 0) << testing::ReadAll(serve.output_path);
  ASSERT_EQ(testing::WaitExit(car, 15'000), 0) << testing::ReadAll(car.output_path);
  const std::string out = testing::ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  const auto spat_kv = KeyValues(testing::ReadAll(spat.output_path));
  const auto sur_kv = KeyValues(testing::ReadAll(sur.output_path));
  const auto flood_kv = KeyValues(testing::ReadAll(flood.output_path));
  const long flooded = Num(flood_kv, "published");
  std::printf("car VmHWM %ld kB before, %ld kB after a flood of %ld signal ids\n", hwm_before_kb,
              hwm_kb, flooded);
  ASSERT_GT(hwm_before_kb, 0);
  ASSERT_GT(hwm_kb, 0) << "the car was gone before its peak was read";
  EXPECT_GT(flooded, 10'000);
  EXPECT_LT(hwm_kb, kMaxCarHwmKb) << "the car's memory grew under the flood";

  EXPECT_EQ(Str(kv, "server_writer").rfind(server, 0), 0u) << out;
  EXPECT_GT(Num(kv, "spat_refused"), 10'000) << out;
  EXPECT_GT(Num(kv, "surroundings_refused"), 50) << out;
  for (const auto& [what, guid] : {std::pair<std::string, std::string>{"SPaT", spat_kv.at("guid")},
                                   {"SPaT", flood_kv.at("guid")},
                                   {"surroundings", sur_kv.at("guid")}}) {
    EXPECT_EQ(testing::Count(out, "ALARM: a writer claims the " + what + ": writer " + guid), 1u)
        << what << " " << guid << "\n"
        << out;
  }
  const nlohmann::json session = SessionJson(dir);
  const long ticks = session["ticks"].get<long>();
  EXPECT_GT(Num(kv, "spat_received"), 50) << out;
  EXPECT_LE(Num(kv, "spat_received"), 3 * ticks) << "the car took SPaT serve did not send\n" << out;
  ExpectNoCollisionNoRedViolation(session);
}

// The issue: a surroundings stamp one day ahead stopped the car's publishing for 5 s and a zero
// stamp spun its loop at 100 % CPU. Such stamps come from the participant the car believes (a
// server with a broken clock; here the rogue server the car is pinned to, reference 0 m/s, so the
// car stays at its start pose), 1.5 s each: a day ahead, 0, INT64_MAX, INT64_MIN, then good ones.
// serve is the real server and counts the car's samples.
TEST_F(VilCarSide, SurroundingsStampsFarFromNowNeitherStallNorSpinTheCar) {
  // The car's loop (5 ms model steps, 10 Hz samples) needs about 1 % of a core; a spinning loop
  // takes a whole one. A fifth leaves room for a loaded 2-core machine.
  constexpr double kMaxCpuShare = 0.2;
  constexpr double kCarS = 12.0;
  const int domain = bridge::testing::TestDomain(bridge::testing::kStandinDomains + 7);
  const std::string dir = Dir("vil_car_side_stamps");
  const Child serve = Serve(domain, 16.0, dir);
  ASSERT_GT(serve.pid, 0);
  ASSERT_FALSE(ServerPrefix(serve).empty()) << testing::ReadAll(serve.output_path);
  const Child rogue = Attacker(domain, "rogue-server",
                               {"--duration-s", "13", "--speed-mps", "0", "--accel-mps2", "0",
                                "--surroundings-stamps", "bad", "--bad-stamp-s", "1.5"},
                               dir);
  ASSERT_GT(rogue.pid, 0);
  const std::string rogue_guid = WaitForValue(rogue, "guid=");
  ASSERT_FALSE(rogue_guid.empty()) << testing::ReadAll(rogue.output_path);
  const auto t0 = std::chrono::steady_clock::now();
  const Child car = Car(domain, kCarS, dir, {"--server-writer", rogue_guid});
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_until(t0 +
                                std::chrono::milliseconds(static_cast<int>(kCarS * 1e3) - 500));
  const double window_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_s = CpuSeconds(car.pid);
  ASSERT_EQ(testing::WaitExit(car, 10'000), 0) << testing::ReadAll(car.output_path);
  EXPECT_EQ(testing::WaitExit(rogue, 10'000), 0) << testing::ReadAll(rogue.output_path);
  EXPECT_EQ(testing::WaitExit(serve, 30'000), 0) << testing::ReadAll(serve.output_path);
  const std::string out = testing::ReadAll(car.output_path);
  const auto kv = KeyValues(out);
  std::printf("car CPU %.2f s in %.1f s\n", cpu_s, window_s);
  ASSERT_GE(cpu_s, 0.0);
  EXPECT_LT(cpu_s, kMaxCpuShare * window_s) << "the car's loop spins";
  EXPECT_EQ(Str(kv, "server_writer").rfind(rogue_guid, 0), 0u) << out;
  EXPECT_GT(Num(kv, "phase_stamps_refused"), 30) << out;
  EXPECT_NE(out.find("WARNING: surroundings stamp"), std::string::npos) << out;
  // No stall: the stamp a day ahead stopped publishing for as long as it came (1.5 s here), so
  // no gap of more than kMaxGapNs between two samples. The phase-aligned car skips a period now
  // and then on a loaded machine (a surroundings sample that arrives after its measurement time:
  // gaps of 200-300 ms, also in a session without bad stamps), hence 85 % of the 10 Hz samples.
  constexpr std::int64_t kMaxGapNs = 500'000'000;
  const std::vector<CarRow> rows = ReadCarCsv(dir + "/car.csv");
  EXPECT_GE(Num(kv, "samples_published"), static_cast<long>(0.85 * kCarS * 10)) << out;
  std::int64_t max_gap_ns = 0;
  for (std::size_t i = 1; i < rows.size(); ++i)
    max_gap_ns = std::max(max_gap_ns, rows[i].stamp_ns - rows[i - 1].stamp_ns);
  std::printf("car: %zu samples, largest gap %.0f ms\n", rows.size(), max_gap_ns * 1e-6);
  EXPECT_LT(max_gap_ns, kMaxGapNs) << "publishing stalled";
  const nlohmann::json session = SessionJson(dir);
  EXPECT_GE(session["faults"]["samples_accepted"].get<double>(),
            0.95 * static_cast<double>(rows.size()) - 2.0)
      << "car samples " << rows.size();
  EXPECT_EQ(session["collisions"].get<int>(), 0);
}

}  // namespace
}  // namespace ecovil::vil
