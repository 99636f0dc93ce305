// `ecovil serve` end to end over loopback DDS, the server and the stand-in car as separate
// processes (VIL.md "Faults and bad input", "Recording and replay"): stale ego, NaN and jumping
// samples, a car restart and a second publisher claiming the ego id, with the server ticking
// through all of them and reporting each in the status topic; bad stamps and off-road samples from
// a car in the test process; the recording surviving kill -9; the replay reproducing the session
// byte for byte.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/vil_bridge.h"
#include "core/scenario.h"
#include "networks/test_networks.h"
#include "test_dirs.h"
#include "vil/recording.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

using bridge::EgoHealth;
using namespace std::chrono_literals;

const std::string kShortScenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml";

std::vector<std::string> ServeArgs(int domain, double duration_s, const std::string& out, const std::string& ego) {
  return {ECOVIL_EXE,      "serve",       kShortScenario, "--rate", "10",         "--domain", std::to_string(domain),
          "--ego-controller", ego, "--duration-s",   std::to_string(duration_s), "--out",    out,
          "--no-plot"};
}

std::vector<std::string> StandinArgs(int domain, double duration_s, std::vector<std::string> extra) {
  const core::Scenario sc = core::LoadScenario(kShortScenario);
  std::vector<std::string> a = {ECOVIL_STANDIN_EXE, "--domain-id", std::to_string(domain), "--rate-hz", "10",
                                "--duration-s", std::to_string(duration_s)};
  const auto start = testing::StandinStartArgs(sc);
  a.insert(a.end(), start.begin(), start.end());
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

bool SawHealth(const testing::Observed& o, EgoHealth h) {
  return std::any_of(o.status.begin(), o.status.end(), [h](const auto& s) { return s.ego_health == h; });
}

// Ticks reported in the status only ever increase, and keep coming through the faults: the
// largest gap between two received statuses stays small.
void ExpectTickingThroughout(const testing::Observed& o, std::uint64_t min_ticks) {
  ASSERT_FALSE(o.status.empty());
  std::uint64_t max_gap = 0;
  for (std::size_t i = 1; i < o.status.size(); ++i) {
    ASSERT_GT(o.status[i].tick, o.status[i - 1].tick);
    max_gap = std::max(max_gap, o.status[i].tick - o.status[i - 1].tick);
  }
  EXPECT_LE(max_gap, 5u) << "status stopped coming for a while";
  EXPECT_GE(o.status.back().tick, min_ticks);
}

// One session with the stand-in car: NaN at 3 s, a 30 m jump at 4 s, a 2 s dropout from 6 s, a
// restart (a new DDS participant and publisher id) at 11 s, and a second publisher in the test
// claiming the ego id from 14 s to 16 s. Then the same session replayed from its recording.
// Issue 21: the restarted car is another participant: never bound again automatically, it is
// refused and alarmed (the ego stays stale to the end, the operator restarts the session).
TEST(VilServe, ServerTicksThroughCarFaultsReportsEachAndItsReplayIsByteIdentical) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 0);
  const std::string dir = ecovil::testing::FreshTestDir("vil_faults");
  std::filesystem::create_directories(dir);
  testing::SessionMonitor monitor(domain);
  const auto server = testing::Spawn(ServeArgs(domain, 20.0, dir + "/live", "cav"), dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::this_thread::sleep_for(1500ms);  // SUMO start-up; the ego waits at its start meanwhile
  const auto car = testing::Spawn(
      StandinArgs(domain, 24.0,
                  {"--nan-at-s", "3", "--jump-at", "4:30", "--dropout", "6:2", "--restart-at-s", "11"}),
      dir + "/standin.out");
  ASSERT_GT(car.pid, 0);
  {
    // The intruder: same ego id, its own publisher id, a plausible pose next to the car.
    std::this_thread::sleep_for(14s);
    bridge::BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(domain);
    bridge::CarBridge intruder(o);
    bridge::EgoState s;
    s.vehicle_id = "ego";
    s.publisher_id = 0xBADC0FFEEULL;
    const core::Scenario sc = core::LoadScenario(kShortScenario);
    const Pose p = NetworkToTrack({140.0, kLaneCentreY_m, 90.0}, TrackTransform::FromScenario(sc.vil));
    for (int i = 0; i < 20; ++i) {
      s.sequence_number = static_cast<std::uint32_t>(i);
      s.stamp_ns = bridge::NowNs();
      s.x_m = p.x_m;
      s.y_m = p.y_m;
      s.heading_deg = p.heading_deg;
      (void)intruder.PublishEgoState(s);
      std::this_thread::sleep_for(100ms);
    }
  }
  EXPECT_EQ(testing::WaitExit(server, 30000), 0) << testing::ReadAll(server.output_path);
  EXPECT_EQ(testing::WaitExit(car, 20000), 0) << testing::ReadAll(car.output_path);
  monitor.Stop();
  const testing::Observed seen = monitor.Take();
  const std::string serve_log = testing::ReadAll(server.output_path);
  std::printf("%s", serve_log.c_str());

  ExpectTickingThroughout(seen, 190);
  const auto& last = seen.status.back();
  EXPECT_GE(last.faults.rejected_non_finite, 1u);
  EXPECT_GE(last.faults.rejected_position_jump, 1u);
  EXPECT_GE(last.faults.stale_episodes, 1u);  // the dropout (and the restart's silence)
  EXPECT_EQ(last.faults.publisher_changes, 0u);  // the restarted car did not take over
  // Neither the restarted car (another participant) nor the intruder (another DDS writer) took
  // over: their samples were dropped by the writer binding before the validator, each alarmed.
  EXPECT_GE(last.faults.rejected_foreign_writer, 10u);
  EXPECT_EQ(last.faults.writer_hand_overs, 0u);
  EXPECT_GT(last.faults.samples_accepted, 70u);
  EXPECT_EQ(last.ego_health, EgoHealth::kStale);
  EXPECT_GE(testing::Count(serve_log, "ALARM: a writer claims the ego state"), 2u) << serve_log;
  EXPECT_TRUE(SawHealth(seen, EgoHealth::kStale));
  // While stale the server published a stopping reference, and normal references afterwards.
  const bool stopping = std::any_of(seen.references.begin(), seen.references.end(),
                                    [](const auto& r) { return r.mode == bridge::ReferenceMode::kStopping; });
  EXPECT_TRUE(stopping);
  // Health went ok -> stale -> ok: the car's samples were used again after the dropout.
  std::size_t first_stale = seen.status.size();
  for (std::size_t i = 0; i < seen.status.size(); ++i) {
    if (seen.status[i].ego_health == EgoHealth::kStale) {
      first_stale = i;
      break;
    }
  }
  ASSERT_LT(first_stale, seen.status.size());
  EXPECT_TRUE(std::any_of(seen.status.begin() + static_cast<long>(first_stale), seen.status.end(),
                          [](const auto& s) { return s.ego_health == EgoHealth::kOk; }));

  // The recording is complete and replays to the same outputs, byte for byte.
  const Recording rec = ReadRecording(dir + "/live/session.vilrec");
  EXPECT_TRUE(rec.clean_end);
  EXPECT_EQ(rec.ticks.size(), 200u);
  const auto replay =
      testing::Spawn({ECOVIL_EXE, "replay", dir + "/live/session.vilrec", "--out", dir + "/replay", "--no-plot"},
                     dir + "/replay.out");
  ASSERT_EQ(testing::WaitExit(replay, 60000), 0) << testing::ReadAll(replay.output_path);
  for (const char* f : {"trajectories.csv", "summary.json"}) {
    const std::string live = testing::ReadAll(dir + "/live/" + f);
    ASSERT_FALSE(live.empty()) << f;
    EXPECT_TRUE(live == testing::ReadAll(dir + "/replay/" + f)) << f << " differs between the session and its replay";
  }
  std::filesystem::remove_all(dir);
}

// VIL on an imported network (issue 19): the curved corridor with its demand. The stand-in car
// drives its straight track; the server places it on the route at the track distance (the
// route frame), accepts its samples, and the session replays byte for byte.
TEST(VilServe, ImportedCorridorSessionAcceptsTheCarAndReplaysByteIdentical) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 7);
  const std::string dir = ecovil::testing::FreshTestDir("vil_imported");
  std::filesystem::create_directories(dir);
  const std::string net = ecovil::testing::BuildCurvedNet(dir + "/net");
  std::ifstream in(ecovil::testing::CurvedScenario());
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const auto replace = [&](const std::string& a, const std::string& b) {
    const auto at = yaml.find(a);
    ASSERT_NE(at, std::string::npos) << a;
    yaml.replace(at, a.size(), b);
  };
  replace("sumo_net: curved.net.xml", "sumo_net: " + net);
  replace("demand: [curved_cross.rou.xml]",
          "demand: [" + ecovil::testing::NetworksDir() + "/curved/curved_cross.rou.xml]");
  const std::string scenario = dir + "/curved.yaml";
  std::ofstream(scenario) << yaml;
  const core::Scenario sc = core::LoadScenario(scenario);

  testing::SessionMonitor monitor(domain);
  const auto server = testing::Spawn(
      {ECOVIL_EXE, "serve", scenario, "--rate", "10", "--domain", std::to_string(domain),
       "--ego-controller", "cav", "--duration-s", "40", "--out", dir + "/live", "--no-plot"},
      dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::vector<std::string> car_args = {
      ECOVIL_STANDIN_EXE, "--domain-id", std::to_string(domain), "--rate-hz", "10",
      "--duration-s",     "44"};
  const auto start = testing::StandinStartArgs(sc);
  car_args.insert(car_args.end(), start.begin(), start.end());
  const auto car = testing::Spawn(car_args, dir + "/standin.out");
  ASSERT_GT(car.pid, 0);
  EXPECT_EQ(testing::WaitExit(server, 90000), 0) << testing::ReadAll(server.output_path);
  (void)testing::WaitExit(car, 30000);
  monitor.Stop();
  const testing::Observed seen = monitor.Take();
  ASSERT_FALSE(seen.status.empty()) << testing::ReadAll(server.output_path);
  const auto& last = seen.status.back();
  EXPECT_GT(last.faults.samples_accepted, 300u) << testing::ReadAll(server.output_path);
  EXPECT_EQ(last.faults.rejected_off_road, 0u);
  EXPECT_EQ(last.faults.rejected_position_jump, 0u);
  // Every placement on the route was taken by SUMO, on the edges and on the junction lanes (no
  // hosted virtual vehicles here: the count is the ego's input errors and step errors).
  EXPECT_EQ(last.faults.hosted_vehicle_errors, 0u);
  // The ego moved along the route: its last route position is past the start signal.
  std::ifstream traj(dir + "/live/trajectories.csv");
  std::string line, last_ego;
  while (std::getline(traj, line)) {
    if (line.find(",ego,") != std::string::npos) last_ego = line;
  }
  ASSERT_FALSE(last_ego.empty());
  std::stringstream row(last_ego);
  std::string cell;
  for (int k = 0; k < 4; ++k) std::getline(row, cell, ',');
  EXPECT_GT(std::stod(cell), sc.corridor.signals.front().position_m) << last_ego;

  const auto replay = testing::Spawn(
      {ECOVIL_EXE, "replay", dir + "/live/session.vilrec", "--out", dir + "/replay", "--no-plot"},
      dir + "/replay.out");
  ASSERT_EQ(testing::WaitExit(replay, 60000), 0) << testing::ReadAll(replay.output_path);
  for (const char* f : {"trajectories.csv", "summary.json"}) {
    const std::string live = testing::ReadAll(dir + "/live/" + f);
    ASSERT_FALSE(live.empty()) << f;
    EXPECT_TRUE(live == testing::ReadAll(dir + "/replay/" + f))
        << f << " differs between the session and its replay";
  }
  std::filesystem::remove_all(dir);
}

// A car in the test process: stamps that go backwards and samples off the road are rejected and
// counted while the good samples keep the ego ok.
TEST(VilServe, BackwardStampsAndOffRoadSamplesAreRejectedAndCounted) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 1);
  const std::string dir = ecovil::testing::FreshTestDir("vil_badstamps");
  std::filesystem::create_directories(dir);
  testing::SessionMonitor monitor(domain);
  const auto server = testing::Spawn(ServeArgs(domain, 9.0, dir + "/live", "none"), dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::this_thread::sleep_for(1500ms);
  const core::Scenario sc = core::LoadScenario(kShortScenario);
  const TrackTransform t = TrackTransform::FromScenario(sc.vil);
  const double x0 = sc.start_signal.position_m - 5.0 - sc.virtual_vehicles * sc.queue_spacing_m;
  int backwards = 0, off_road = 0;
  {
    bridge::BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(domain);
    bridge::CarBridge car(o);
    bridge::EgoState s;
    s.vehicle_id = "ego";
    s.publisher_id = 42;
    std::int64_t last_stamp = 0;
    for (int i = 0; i < 60; ++i) {  // 6 s at 10 Hz, standing at the start
      const bool back = i % 10 == 5;
      const bool off = i % 10 == 8;
      const Pose track = NetworkToTrack({x0, kLaneCentreY_m + (off ? 25.0 : 0.0), 90.0}, t);
      s.sequence_number = static_cast<std::uint32_t>(i);
      s.stamp_ns = back ? last_stamp - 50'000'000 : bridge::NowNs();
      if (!back) last_stamp = s.stamp_ns;
      s.x_m = track.x_m;
      s.y_m = track.y_m;
      s.heading_deg = track.heading_deg;
      s.speed_mps = 0.0;
      (void)car.PublishEgoState(s);
      backwards += back ? 1 : 0;
      off_road += off ? 1 : 0;
      std::this_thread::sleep_for(100ms);
    }
  }
  EXPECT_EQ(testing::WaitExit(server, 30000), 0) << testing::ReadAll(server.output_path);
  monitor.Stop();
  const testing::Observed seen = monitor.Take();
  ExpectTickingThroughout(seen, 85);
  const auto& f = seen.status.back().faults;
  // Best effort over loopback: allow a lost sample or two.
  EXPECT_GE(f.rejected_stamp_not_increasing, static_cast<std::uint64_t>(backwards - 1));
  EXPECT_LE(f.rejected_stamp_not_increasing, static_cast<std::uint64_t>(backwards));
  EXPECT_GE(f.rejected_off_road, static_cast<std::uint64_t>(off_road - 1));
  EXPECT_LE(f.rejected_off_road, static_cast<std::uint64_t>(off_road));
  EXPECT_GE(f.samples_accepted, 40u);
  EXPECT_TRUE(SawHealth(seen, EgoHealth::kOk));
  // The operator is told at once, with the reason and a pointer to the car's expected pose.
  const std::string log = testing::ReadAll(server.output_path);
  EXPECT_NE(log.find("ego sample rejected: off_road"), std::string::npos) << log;
  EXPECT_NE(log.find("ego sample rejected: stamp_not_increasing"), std::string::npos) << log;
  EXPECT_NE(log.find("ecovil pose"), std::string::npos);
  EXPECT_TRUE(log.find("last reject off_road") != std::string::npos ||
              log.find("last reject stamp_not_increasing") != std::string::npos)
      << "the status line names the last reason";
  std::filesystem::remove_all(dir);
}

// kill -9 mid-session: the recording opens and lacks at most about a second of ticks; the cut
// recording still replays without a mismatch.
TEST(VilServe, RecordingSurvivesKill9WithAtMostASecondMissing) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 2);
  const std::string dir = ecovil::testing::FreshTestDir("vil_kill9");
  std::filesystem::create_directories(dir);
  testing::SessionMonitor monitor(domain);
  const auto server = testing::Spawn(ServeArgs(domain, 60.0, dir + "/live", "cav"), dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  const auto car = testing::Spawn(StandinArgs(domain, 30.0, {}), dir + "/standin.out");
  ASSERT_GT(car.pid, 0);
  // Wait for the ticking to run a while, then kill the server without warning.
  ASSERT_TRUE(bridge::testing::WaitUntil(
      [&] {
        const auto o = monitor.Take();
        return !o.status.empty() && o.status.back().tick >= 60;
      },
      20000));
  ::kill(server.pid, SIGKILL);
  const auto o = monitor.Take();
  const std::uint64_t last_seen_tick = o.status.back().tick;
  EXPECT_EQ(testing::WaitExit(server, 5000), 128 + SIGKILL);
  ::kill(car.pid, SIGTERM);
  (void)testing::WaitExit(car, 5000);
  monitor.Stop();

  const Recording rec = ReadRecording(dir + "/live/session.vilrec");
  EXPECT_FALSE(rec.clean_end);
  ASSERT_FALSE(rec.ticks.empty());
  // status.tick counts completed ticks; the recording holds at least all but the last second.
  EXPECT_GE(rec.ticks.size() + 10, last_seen_tick);
  for (std::size_t i = 0; i < rec.ticks.size(); ++i) ASSERT_EQ(rec.ticks[i].tick, i);
  const auto replay =
      testing::Spawn({ECOVIL_EXE, "replay", dir + "/live/session.vilrec", "--out", dir + "/replay", "--no-plot"},
                     dir + "/replay.out");
  EXPECT_EQ(testing::WaitExit(replay, 60000), 0) << testing::ReadAll(replay.output_path);
  std::filesystem::remove_all(dir);
}

// SIGTERM (as SIGINT): the loop stops at once, the run outputs and the session summary are
// written, and the recording ends cleanly.
TEST(VilServe, SigtermStopsCleanlyWithOutputsAndSummary) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 4);
  const std::string dir = ecovil::testing::FreshTestDir("vil_sigterm");
  std::filesystem::create_directories(dir);
  testing::SessionMonitor monitor(domain);
  const auto server = testing::Spawn(ServeArgs(domain, 0.0, dir + "/live", "cav"), dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  ASSERT_TRUE(bridge::testing::WaitUntil(
      [&] {
        const auto o = monitor.Take();
        return !o.status.empty() && o.status.back().tick >= 20;
      },
      20000));
  ::kill(server.pid, SIGTERM);
  EXPECT_EQ(testing::WaitExit(server, 20000), 0);
  monitor.Stop();
  const std::string log = testing::ReadAll(server.output_path);
  EXPECT_NE(log.find("stopped by signal"), std::string::npos) << log;
  EXPECT_TRUE(std::filesystem::exists(dir + "/live/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/live/trajectories.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/live/session.json"));
  const Recording rec = ReadRecording(dir + "/live/session.vilrec");
  EXPECT_TRUE(rec.clean_end);
  EXPECT_GE(rec.ticks.size(), 20u);
  std::filesystem::remove_all(dir);
}

TEST(VilServe, UnsupportedEgoControllerAndBadRateAreClearErrors) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_opts");
  std::filesystem::create_directories(dir);
  auto run = [&](std::vector<std::string> args) {
    const auto c = testing::Spawn(args, dir + "/out.txt");
    const int rc = testing::WaitExit(c, 20000);
    return std::make_pair(rc, testing::ReadAll(dir + "/out.txt"));
  };
  auto [rc_hv, out_hv] =
      run({ECOVIL_EXE, "serve", kShortScenario, "--ego-controller", "hv", "--domain",
           std::to_string(bridge::testing::TestDomain(bridge::testing::kVilDomains + 3))});
  EXPECT_NE(rc_hv, 0);
  EXPECT_NE(out_hv.find("hv is not supported"), std::string::npos) << out_hv;
  auto [rc_rate, out_rate] = run({ECOVIL_EXE, "serve", kShortScenario, "--rate", "15"});
  EXPECT_NE(rc_rate, 0);
  EXPECT_NE(out_rate.find("--rate"), std::string::npos) << out_rate;
  auto [rc_opt, out_opt] = run({ECOVIL_EXE, "serve", kShortScenario, "--no-such-option"});
  EXPECT_NE(rc_opt, 0);
  EXPECT_NE(out_opt.find("no-such-option"), std::string::npos) << out_opt;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ecovil::vil

namespace ecovil::vil {
namespace {

// `ecovil pose` prints the pose the stand-in (and a real car) must report at its start, in the
// track frame: the same numbers the tests compute from the scenario's transform.
TEST(VilPose, PrintsTheStartPoseInTheTrackFrameAndRefusesAPositionOffTheRoad) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_pose");
  std::filesystem::create_directories(dir);
  const auto p = testing::Spawn({ECOVIL_EXE, "pose", kShortScenario}, dir + "/pose.out");
  ASSERT_EQ(testing::WaitExit(p, 10000), 0);
  const std::string out = testing::ReadAll(p.output_path);
  const core::Scenario sc = core::LoadScenario(kShortScenario);
  const auto args = testing::StandinStartArgs(sc);  // --origin-x-m X --origin-y-m Y --heading-deg H
  auto value = [&](const std::string& key) {
    const auto at = out.find(key + "=");
    EXPECT_NE(at, std::string::npos) << key << "\n" << out;
    return at == std::string::npos ? 0.0 : std::stod(out.substr(at + key.size() + 1));
  };
  EXPECT_NEAR(value("track_x_m"), std::stod(args[1]), 1e-3);
  EXPECT_NEAR(value("track_y_m"), std::stod(args[3]), 1e-3);
  EXPECT_NEAR(value("track_heading_deg"), std::stod(args[5]), 1e-3);
  // At another route position: 100 m further along the road's heading.
  const auto q = testing::Spawn({ECOVIL_EXE, "pose", kShortScenario, "--at-m", std::to_string(value("route_position_m") + 100.0)},
                                dir + "/pose2.out");
  ASSERT_EQ(testing::WaitExit(q, 10000), 0);
  const std::string out2 = testing::ReadAll(q.output_path);
  const double x2 = std::stod(out2.substr(out2.find("track_x_m=") + 10));
  const double y2 = std::stod(out2.substr(out2.find("track_y_m=") + 10));
  EXPECT_NEAR(std::hypot(x2 - value("track_x_m"), y2 - value("track_y_m")), 100.0, 1e-3);
  const auto bad = testing::Spawn({ECOVIL_EXE, "pose", kShortScenario, "--at-m", "100000"}, dir + "/bad.out");
  EXPECT_EQ(testing::WaitExit(bad, 10000), 2);
  EXPECT_NE(testing::ReadAll(bad.output_path).find("off the corridor's road"), std::string::npos);
}

}  // namespace
}  // namespace ecovil::vil
