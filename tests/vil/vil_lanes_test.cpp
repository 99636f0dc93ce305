// Issue 20, VIL on a road with two lanes (src/vil/frame.h "Lanes"), `ecovil serve` end to end over
// loopback DDS: the car's lateral offset in its track frame selects the ego's lane, SUMO has the
// ego in that lane, the surroundings list every lane's vehicles with their lane index (and their
// pose in the car's lanes), the recording keeps the lanes and the replay reproduces the session
// exactly. The scenario is vil-short (rotated track frame) with road.lanes 2 and car lanes of 3.5 m
// (SUMO's are 3.2 m): once with poses the test publishes itself, once with the stand-in car's
// --lane-schedule.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/vil_bridge.h"
#include "core/scenario.h"
#include "test_dirs.h"
#include "vil/frame.h"
#include "vil/recording.h"
#include "vil/server.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

using namespace std::chrono_literals;

constexpr double kCarLaneWidth_m = 3.5;

// vil-short.yaml with two lanes and the car's lane width; written into dir.
std::string TwoLaneScenario(const std::string& dir) {
  std::string yaml = testing::ReadAll(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml");
  const auto insert_after = [&](const std::string& at, const std::string& what) {
    const auto p = yaml.find(at);
    EXPECT_NE(p, std::string::npos) << at;
    if (p != std::string::npos) yaml.insert(p + at.size(), what);
  };
  insert_after("\nroad:\n", "  lanes: 2\n");
  insert_after("  surroundings_range_m: 300", "\n  lane_width_m: 3.5");
  const std::string path = dir + "/vil-short-2lanes.yaml";
  std::ofstream(path) << yaml;
  return path;
}

// The lane a published pose lies in, in the car's lanes.
int LaneOfTrackPose(double x_m, double y_m, const core::Scenario& sc) {
  const Pose n = TrackToNetwork({x_m, y_m, 0.0}, TrackTransform::FromScenario(sc.vil));
  return LaneAtOffset(LateralOffsetM(n.y_m, sc.vil.lane_width_m), sc.vil.lane_width_m,
                      sc.RoadLanes())
      .value_or(-1);
}

// What both sessions must show: the ego in lane 0 first, then in lane 1 to the end (one change);
// every vehicle in lane 0 or 1 and published in that lane of the car's frame; the string in lane 0
// at the start (it departs there and waits for the start signal).
void ExpectEgoMovedToLaneOneAndSurroundingsCarryLanes(const testing::Observed& seen,
                                                      const core::Scenario& sc) {
  std::vector<int> ego_lanes;
  std::size_t vehicles_seen = 0;
  bool first_with_vehicles = true;
  for (const bridge::Surroundings& s : seen.surroundings) {
    if (ego_lanes.empty() || ego_lanes.back() != s.ego_lane_index)
      ego_lanes.push_back(s.ego_lane_index);
    for (const bridge::SurroundingVehicle& v : s.vehicles) {
      ++vehicles_seen;
      ASSERT_TRUE(v.lane_index == 0 || v.lane_index == 1)
          << v.vehicle_id.view() << " " << v.lane_index;
      EXPECT_EQ(LaneOfTrackPose(v.x_m, v.y_m, sc), v.lane_index)
          << "vehicle " << v.vehicle_id.view() << " at tick " << s.tick
          << " published off its lane";
      if (first_with_vehicles) {
        EXPECT_EQ(v.lane_index, 0) << v.vehicle_id.view();
      }
    }
    if (!s.vehicles.empty()) first_with_vehicles = false;
  }
  EXPECT_GT(vehicles_seen, 100u);
  EXPECT_EQ(ego_lanes, (std::vector<int>{0, 1}))
      << "the ego's lane in the surroundings, as it changed";
}

// The recording has the lanes on every tick, the ego's going 0 -> 1; the replay matches it tick
// for tick (exit 0) and writes the same run outputs.
void ExpectRecordingKeepsLanesAndReplaysExactly(const std::string& dir) {
  const Recording rec = ReadRecording(dir + "/live/session.vilrec");
  EXPECT_TRUE(rec.clean_end);
  ASSERT_GT(rec.ticks.size(), 50u);
  std::vector<int> ego_lanes;
  for (const RecordedTick& t : rec.ticks) {
    ASSERT_TRUE(t.has_output);
    ASSERT_TRUE(t.output.has_lanes) << "tick " << t.tick;
    if (ego_lanes.empty() || ego_lanes.back() != t.output.ego_lane)
      ego_lanes.push_back(t.output.ego_lane);
  }
  EXPECT_EQ(ego_lanes, (std::vector<int>{0, 1}));
  const auto replay = testing::Spawn(
      {ECOVIL_EXE, "replay", dir + "/live/session.vilrec", "--out", dir + "/replay", "--no-plot"},
      dir + "/replay.out");
  ASSERT_EQ(testing::WaitExit(replay, 60000), 0) << testing::ReadAll(replay.output_path);
  EXPECT_NE(testing::ReadAll(replay.output_path).find(" 0 mismatching"), std::string::npos)
      << testing::ReadAll(replay.output_path);
  for (const char* f : {"trajectories.csv", "summary.json"}) {
    const std::string live = testing::ReadAll(dir + "/live/" + f);
    ASSERT_FALSE(live.empty()) << f;
    EXPECT_TRUE(live == testing::ReadAll(dir + "/replay/" + f))
        << f << " differs between the session and its replay";
  }
}

// SUMO's own record of the ego's last step (fcd.xml): on lane 1 of its edge, on that lane's centre
// line (y = -1.6 on a two-lane edge, where lane 0 is at -4.8).
void ExpectSumoHasTheEgoOnLaneOne(const std::string& dir) {
  std::ifstream fcd(dir + "/live/fcd.xml");
  std::string line, last;
  while (std::getline(fcd, line)) {
    if (line.find("id=\"ego\"") != std::string::npos) last = line;
  }
  ASSERT_FALSE(last.empty());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(last, m, std::regex("lane=\"([^\"]*)\""))) << last;
  EXPECT_TRUE(m[1].str().size() > 2 && m[1].str().substr(m[1].str().size() - 2) == "_1") << last;
  ASSERT_TRUE(std::regex_search(last, m, std::regex(" y=\"([-0-9.]+)\""))) << last;
  EXPECT_NEAR(std::stod(m[1].str()), SumoLaneCentreY(1, 2), 0.01) << last;
}

// The car (this test) waits at the start pose in lane 0 and moves over 2 s to the centre of lane
// 1 (3.5 m to the left, 0.175 m per sample: no position jump), then stays there (it ignores the
// server's CAV reference).
TEST(VilLanes, TheCarsLateralOffsetPicksTheEgosLaneAndSurroundingsCarryEveryLane) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 8);
  const std::string dir = ecovil::testing::FreshTestDir("vil_lanes_pose");
  std::filesystem::create_directories(dir);
  const std::string scenario = TwoLaneScenario(dir);
  const core::Scenario sc = core::LoadScenario(scenario);
  ASSERT_EQ(sc.RoadLanes(), 2);
  ASSERT_EQ(sc.vil.lane_width_m, kCarLaneWidth_m);
  testing::SessionMonitor monitor(domain, "", true);
  const auto server = testing::Spawn(
      {ECOVIL_EXE, "serve", scenario, "--rate", "10", "--domain", std::to_string(domain),
       "--ego-controller", "cav", "--duration-s", "9", "--out", dir + "/live", "--no-plot"},
      dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::this_thread::sleep_for(1500ms);
  const TrackTransform t = TrackTransform::FromScenario(sc.vil);
  const double x0 = ScenarioStartPose(sc).route_position_m;
  {
    bridge::BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(domain);
    bridge::CarBridge car(o);
    bridge::EgoState s;
    s.vehicle_id = "ego";
    s.publisher_id = 20;
    for (int i = 0; i < 65; ++i) {
      const double left_m = kCarLaneWidth_m * std::clamp((i - 15) / 20.0, 0.0, 1.0);
      const Pose track = NetworkToTrack({x0, kLaneCentreY_m + left_m, 90.0}, t);
      s.sequence_number = static_cast<std::uint32_t>(i);
      s.stamp_ns = bridge::NowNs();
      s.x_m = track.x_m;
      s.y_m = track.y_m;
      s.heading_deg = track.heading_deg;
      s.speed_mps = 0.0;
      (void)car.PublishEgoState(s);
      std::this_thread::sleep_for(100ms);
    }
  }
  ASSERT_EQ(testing::WaitExit(server, 60000), 0) << testing::ReadAll(server.output_path);
  monitor.Stop();
  const testing::Observed seen = monitor.Take();
  ASSERT_FALSE(seen.status.empty());
  const auto& f = seen.status.back().faults;
  EXPECT_GE(f.samples_accepted, 40u) << testing::ReadAll(server.output_path);
  EXPECT_EQ(f.rejected_position_jump, 0u);
  EXPECT_EQ(f.rejected_off_road, 0u);
  ASSERT_GT(seen.surroundings.size(), 40u);
  ExpectEgoMovedToLaneOneAndSurroundingsCarryLanes(seen, sc);
  ExpectSumoHasTheEgoOnLaneOne(dir);
  ExpectRecordingKeepsLanesAndReplaysExactly(dir);
  std::filesystem::remove_all(dir);
}

// The stand-in car (tools/standin) drives in lane 0 and, 3 s after it starts, changes to lane 1
// (--lane-schedule 3:1 --lane-width 3.5; its --origin is then the right border of lane 0, half a
// lane right of the start pose), tracking the server's CAV reference.
TEST(VilLanes, TheStandinsLaneScheduleMovesTheEgoToLaneOne) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 9);
  const std::string dir = ecovil::testing::FreshTestDir("vil_lanes_standin");
  std::filesystem::create_directories(dir);
  const auto help = testing::Spawn({ECOVIL_STANDIN_EXE, "--help"}, dir + "/help.out");
  ASSERT_EQ(testing::WaitExit(help, 10000), 0);
  if (testing::ReadAll(help.output_path).find("--lane-schedule") == std::string::npos)
    GTEST_SKIP() << "this ecovil_standin has no --lane-schedule";
  const std::string scenario = TwoLaneScenario(dir);
  const core::Scenario sc = core::LoadScenario(scenario);
  testing::SessionMonitor monitor(domain, "", true);
  const auto server = testing::Spawn(
      {ECOVIL_EXE, "serve", scenario, "--rate", "10", "--domain", std::to_string(domain),
       "--ego-controller", "cav", "--duration-s", "10", "--out", dir + "/live", "--no-plot"},
      dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  const Pose border = NetworkToTrack(
      {ScenarioStartPose(sc).route_position_m, kLaneCentreY_m - 0.5 * kCarLaneWidth_m, 90.0},
      TrackTransform::FromScenario(sc.vil));
  const auto num = [](double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
  };
  const auto car = testing::Spawn(
      {ECOVIL_STANDIN_EXE, "--domain-id", std::to_string(domain), "--rate-hz", "10", "--duration-s",
       "14", "--origin-x-m", num(border.x_m), "--origin-y-m", num(border.y_m), "--heading-deg",
       num(border.heading_deg), "--lane-width", "3.5", "--lane-schedule", "3:1"},
      dir + "/standin.out");
  ASSERT_GT(car.pid, 0);
  ASSERT_EQ(testing::WaitExit(server, 60000), 0) << testing::ReadAll(server.output_path);
  (void)testing::WaitExit(car, 30000);
  monitor.Stop();
  const testing::Observed seen = monitor.Take();
  ASSERT_FALSE(seen.status.empty());
  const auto& f = seen.status.back().faults;
  EXPECT_GE(f.samples_accepted, 60u)
      << testing::ReadAll(server.output_path) << testing::ReadAll(car.output_path);
  EXPECT_EQ(f.rejected_position_jump, 0u);
  EXPECT_EQ(f.rejected_off_road, 0u);
  ExpectEgoMovedToLaneOneAndSurroundingsCarryLanes(seen, sc);
  ExpectSumoHasTheEgoOnLaneOne(dir);
  ExpectRecordingKeepsLanesAndReplaysExactly(dir);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ecovil::vil
