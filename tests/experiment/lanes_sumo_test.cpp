// The lane outputs of a real run (issue 20): Peachtree on two lanes with six humans ahead of an HV
// ego for 70 s (the queue at the start signal and 35 s of discharge). SUMO's humans change lanes;
// summary.json carries each vehicle's lane changes, time per lane and overtakers, and the run's
// lane-change conflicts; trajectories.csv's lane column agrees with the counts. Then lane changes
// forced through libsumo (lane-change mode 0: no regard for others): a cut-in 1 m ahead of a
// standing follower is one conflict, and a change onto a vehicle beside is a collision SUMO reports
// (it checks again after the lane changes of a step) and the metrics count.

#include <gtest/gtest.h>
#include <libsumo/libsumo.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "experiment/metrics.h"
#include "experiment/run.h"
#include "sim/corridor.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

// Per vehicle id, its lane in each row of trajectories.csv (found by the header's names).
std::map<std::string, std::vector<int>> LanesByVehicle(const std::string& path,
                                                       std::string* header) {
  std::ifstream in(path);
  std::getline(in, *header);
  std::vector<std::string> names;
  {
    std::stringstream hs(*header);
    std::string n;
    while (std::getline(hs, n, ',')) names.push_back(n);
  }
  std::size_t id_col = names.size(), lane_col = names.size();
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == "vehicle_id") id_col = k;
    if (names[k] == "lane") lane_col = k;
  }
  std::map<std::string, std::vector<int>> lanes;
  if (id_col == names.size() || lane_col == names.size()) return lanes;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (line.back() == ',') f.emplace_back();
    if (f.size() != names.size()) continue;
    lanes[f[id_col]].push_back(std::stoi(f[lane_col]));
  }
  return lanes;
}

TEST(LanesSumo, HumansChangeLanesAndTheSummaryCarriesConsistentLaneFields) {
  const core::Scenario sc =
      core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml",
                         {"road.lanes=2", "traffic.virtual_vehicles=6", "max_duration_s=70"});
  ASSERT_EQ(sc.RoadLanes(), 2);
  RunOptions opt;
  opt.run_dir = ecovil::testing::FreshTestDir("lanes_sumo_test");
  opt.plot = false;
  const RunResult r = RunScenario(sc, opt);
  ASSERT_EQ(r.vehicles.size(), 7u);

  int human_changes = 0;
  for (const auto& m : r.vehicles) {
    if (core::IsHumanDriven(m.kind)) human_changes += m.lane_changes;
  }
  EXPECT_GT(human_changes, 0) << "no human changed lane on two lanes";

  const auto summary =
      nlohmann::json::parse(ecovil::testing::ReadText(opt.run_dir + "/summary.json"));
  const auto& integrity = summary.at("integrity");
  ASSERT_TRUE(integrity.at("lane_change_conflicts").is_number_integer());
  EXPECT_EQ(integrity.at("lane_change_conflicts").get<int>(), r.lane_change_conflicts);
  // The verdict is collisions, red-light violations and the ego's arrival only.
  EXPECT_EQ(integrity.at("ok").get<bool>(), integrity.at("collisions").get<int>() == 0 &&
                                                integrity.at("red_violations").get<int>() == 0 &&
                                                integrity.at("ego_reached_end").get<bool>());

  const double step_s = core::ToSeconds(sc.step_ms);
  const double window_start_s = sc.StartGreenTime();
  std::string header;
  const auto lanes = LanesByVehicle(opt.run_dir + "/trajectories.csv", &header);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "lane");
  bool any_left = false;
  const auto& vehicles = summary.at("vehicles");
  ASSERT_EQ(vehicles.size(), r.vehicles.size());
  for (const auto& v : vehicles) {
    const std::string id = v.at("id").get<std::string>();
    const auto& times = v.at("time_in_lane_s");
    ASSERT_EQ(times.size(), 2u) << id;
    ASSERT_TRUE(v.at("overtaken_by").is_number_integer()) << id;
    // Every vehicle is in the network from t = 0 to the end here: its window time is the run's
    // time after the start green (or its travel time, had it reached the window end).
    const double window_s = v.at("window_complete").get<bool>()
                                ? v.at("travel_time_s").get<double>()
                                : summary.at("simulated_s").get<double>() - window_start_s;
    EXPECT_NEAR(times[0].get<double>() + times[1].get<double>(), window_s, step_s + 1e-3) << id;
    // The lane column row by row: its changes are the summary's count (generated road).
    const auto it = lanes.find(id);
    ASSERT_NE(it, lanes.end()) << id;
    int changes = 0;
    for (std::size_t k = 1; k < it->second.size(); ++k)
      changes += it->second[k] != it->second[k - 1];
    EXPECT_EQ(v.at("lane_changes").get<int>(), changes) << id;
    any_left = any_left || times[1].get<double>() > 0.0;
  }
  EXPECT_TRUE(any_left) << "no vehicle spent time in the left lane";
  const auto& ego = summary.at("ego");
  EXPECT_EQ(ego.at("lane_changes").get<int>(), r.ego().lane_changes);
  EXPECT_EQ(ego.at("time_in_lane_s").size(), 2u);
  EXPECT_EQ(ego.at("overtaken_by").get<int>(), r.ego().overtaken_by);
  // summary.txt shows the lane columns and the conflicts line on a road with several lanes.
  const std::string txt = ecovil::testing::ReadText(opt.run_dir + "/summary.txt");
  EXPECT_NE(txt.find("lane_changes"), std::string::npos) << txt;
  EXPECT_NE(txt.find("lane changes into a gap below 2.0 m"), std::string::npos) << txt;
}

// Peachtree on two lanes, humans "1", "2" and the ego standing in lane 0 before the red start
// signal (3 m gaps, 4.5 m long), held at a standstill and changing no lane by themselves.
struct Forced {
  core::Scenario sc =
      core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml",
                         {"road.lanes=2", "traffic.virtual_vehicles=2", "max_duration_s=20"});
  sim::Corridor c;
  MetricsAccumulator m{sc};
  std::string edge;
  static sim::CorridorOptions Options(const std::string& tag) {
    sim::CorridorOptions o;
    o.work_dir = ecovil::testing::FreshTestDir(tag);
    o.fcd_output = false;
    o.tripinfo_output = false;
    return o;
  }
  explicit Forced(const std::string& tag) : c(sc, Options(tag)) {
    Step();  // the string departs
    for (const char* id : {"1", "2", "ego"}) {
      libsumo::Vehicle::setLaneChangeMode(id, 0);
      libsumo::Vehicle::setSpeed(id, 0.0);
    }
    const std::string lane = libsumo::Vehicle::getLaneID("2");
    edge = lane.substr(0, lane.rfind('_'));
  }
  void Step() {
    c.Step();
    m.Observe(core::ToSeconds(c.now_ms()), c.vehicles(), c.spat(), c.colliding_ids());
  }
  // "2" into lane 1 with its front `ahead_m` ahead of the front of vehicle `of`, then a step.
  void MoveTwoToLaneOne(const std::string& of, double ahead_m) {
    libsumo::Vehicle::moveTo("2", edge + "_1", libsumo::Vehicle::getLanePosition(of) + ahead_m);
    Step();
  }
  void ChangeTwoToLaneZero() {
    libsumo::Vehicle::changeLane("2", 0, 5.0);
    for (int k = 0; k < 5; ++k) Step();
  }
};

TEST(LanesSumo, AForcedCutInOneMetreAheadIsAConflictAndThreeMetresIsNot) {
  {
    Forced f("lanes_forced_cut_in");
    ASSERT_EQ(f.c.ego().lane, 0);
    f.MoveTwoToLaneOne("ego", 1.0 + 4.5);  // its rear 1 m ahead of the ego's front
    ASSERT_EQ(f.c.vehicles()[1].lane, 1);
    for (const char* id : {"2", "ego"}) libsumo::Vehicle::setSpeed(id, 2.0);  // at speed
    for (int k = 0; k < 8; ++k) f.Step();
    f.ChangeTwoToLaneZero();
    EXPECT_EQ(f.c.vehicles()[1].lane, 0);
    EXPECT_EQ(f.c.ego().leader_id, "2");
    EXPECT_GT(f.c.ego().speed_mps, 1.0);
    EXPECT_LT(f.c.ego().gap_m, 2.0);
    EXPECT_EQ(f.m.Find("2")->lane_changes, 2);  // out and back
    EXPECT_EQ(f.m.lane_change_conflicts(), 1);  // back, 1 m ahead of the moving ego
    EXPECT_EQ(f.m.total_collisions(), 0);
  }
  {
    // The same 1 m inside a standing queue: SUMO's queueing, no conflict.
    Forced f("lanes_forced_standing");
    f.MoveTwoToLaneOne("ego", 1.0 + 4.5);
    f.ChangeTwoToLaneZero();
    EXPECT_EQ(f.c.ego().leader_id, "2");
    EXPECT_NEAR(f.c.ego().gap_m, 1.0, 0.05);
    EXPECT_EQ(f.m.Find("2")->lane_changes, 2);
    EXPECT_EQ(f.m.lane_change_conflicts(), 0);
  }
  {
    Forced f("lanes_forced_no_conflict");
    f.MoveTwoToLaneOne("2", 0.0);  // beside its old place: 3 m gaps when it returns
    f.ChangeTwoToLaneZero();
    EXPECT_EQ(f.c.vehicles()[1].lane, 0);
    EXPECT_NEAR(f.c.ego().gap_m, 3.0, 0.05);
    EXPECT_EQ(f.m.Find("2")->lane_changes, 2);
    EXPECT_EQ(f.m.lane_change_conflicts(), 0);
  }
}

TEST(LanesSumo, AForcedLaneChangeOntoAVehicleIsACollision) {
  Forced f("lanes_forced_collision");
  f.MoveTwoToLaneOne("1", 0.0);  // beside "1"
  f.ChangeTwoToLaneZero();       // onto it
  bool reported = false;
  for (const auto& e : f.c.collision_events()) {
    reported = reported ||
               ((e.collider == "2" && e.victim == "1") || (e.collider == "1" && e.victim == "2"));
  }
  EXPECT_TRUE(reported) << "SUMO reported no collision of 1 and 2";
  EXPECT_GT(f.m.Find("2")->collisions, 0);
  EXPECT_GT(f.m.Find("1")->collisions, 0);
}

}  // namespace
}  // namespace ecovil::experiment
