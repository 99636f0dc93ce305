// The lane outputs of a real run (issue 20): Peachtree on two lanes with six humans ahead of an HV
// ego for 70 s (the queue at the start signal and 35 s of discharge). SUMO's humans change lanes;
// summary.json carries each vehicle's lane changes, time per lane and overtakers, and the run's
// lane-change conflicts; trajectories.csv's lane column agrees with the counts.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "experiment/run.h"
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

}  // namespace
}  // namespace ecovil::experiment
