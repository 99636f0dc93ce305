// Whole runs on imported SUMO networks (issue 19): the curved corridor built from tests/networks
// and SUMO's game corridor, with their own demand, hosted controllers and the actuated signal.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <libsumo/libsumo.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "experiment/run.h"
#include "networks/test_networks.h"
#include "sim/corridor.h"
#include "test_dirs.h"

namespace ecovil::experiment {
namespace {

std::string CurvedNet() {
  static const std::string net =
      ecovil::testing::BuildCurvedNet(ecovil::testing::MadeTestDir("imported_run_net"));
  return net;
}

core::Scenario Curved(std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), "network.sumo_net=" + CurvedNet());
  return core::LoadScenario(ecovil::testing::CurvedScenario(), overrides);
}

RunResult RunIn(const core::Scenario& sc, const std::string& tag) {
  RunOptions o;
  o.run_dir = ecovil::testing::MadeTestDir("imported_run_" + tag);
  o.plot = false;
  return RunScenario(sc, o);
}

class CurvedEgo : public ::testing::TestWithParam<const char*> {};

TEST_P(CurvedEgo, RunsWithPartialCavsAndTheNetworksDemandWithoutCollisionOrRedViolation) {
  const std::string ego = GetParam();
  const auto sc = Curved({"traffic.ego_controller=" + ego, "traffic.automated_ids=[1, 11]"});
  const RunResult r = RunIn(sc, ego);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.red_violations, 0);
  EXPECT_TRUE(r.ego_reached_end);
  EXPECT_EQ(r.background_collisions, 0);
  // The demand ran beside the string and is summarised apart from it; a seeded tenth is hosted.
  ASSERT_TRUE(r.network.has_value());
  EXPECT_GT(r.network->vehicles, 15);  // ~130 s of 520 veh/h, those still driving included
  EXPECT_GT(r.network->fuel_g, 0.0);
  EXPECT_GT(r.network->distance_m, 1000.0);
  EXPECT_GT(r.hosted_demand_ids.size(), 0u);
  EXPECT_EQ(r.vehicles.size(), 14u);
  // The window opened at the start signal's green (J1 red until t = 20 s, offset 20).
  EXPECT_NEAR(r.ego().window_start_s, 20.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Kinds, CurvedEgo, ::testing::Values("hv", "av", "cav", "cav-q"),
                         [](const auto& param_info) {  // gtest names: letters and digits only
                           std::string name = param_info.param;
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

TEST(ImportedRun, EgoPositionIsDistanceAlongTheRouteThroughTheJunctions) {
  const auto sc = Curved({"traffic.ego_controller=cav"});
  const RunResult r = RunIn(sc, "positions");
  std::ifstream in(r.run_dir + "/trajectories.csv");
  std::string line;
  std::getline(in, line);
  double prev = 0.0, last = 0.0;
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string t, id, kind, s;
    std::getline(ss, t, ',');
    std::getline(ss, id, ',');
    std::getline(ss, kind, ',');
    std::getline(ss, s, ',');
    if (id != "ego") continue;
    const double s_m = std::stod(s);
    if (rows > 0) {
      EXPECT_GE(s_m, prev - 1e-6) << "at t = " << t;  // never backwards, no jump at a junction
      EXPECT_LT(s_m - prev, 3.0) << "at t = " << t;   // at most ~17 m/s x 0.1 s
    }
    prev = s_m;
    last = s_m;
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_GE(last, sc.WindowEndPosition());
  EXPECT_LE(last, sc.corridor.end_m + 1.0);

  // The driven phases of every route signal are recorded at each switch (the time-space diagram
  // draws them): the start signal J1's route link turns green when the window opens (t = 20 s).
  std::ifstream sw(r.run_dir + "/tls_switches.xml");
  ASSERT_TRUE(sw) << "no tls_switches.xml";
  std::map<std::string, int> switches;
  double j1_green_s = -1.0;
  const auto attr = [](const std::string& l, const std::string& key) {
    const auto at = l.find(" " + key + "=\"");
    if (at == std::string::npos) return std::string();
    const auto from = at + key.size() + 3;
    return l.substr(from, l.find('"', from) - from);
  };
  while (std::getline(sw, line)) {
    const std::string id = attr(line, "id");
    if (id.empty()) continue;
    ++switches[id];
    const std::string state = attr(line, "state");
    const auto k = static_cast<std::size_t>(sc.corridor.signals[0].link_index);
    if (id == "J1" && j1_green_s < 0.0 && k < state.size() && (state[k] == 'G' || state[k] == 'g'))
      j1_green_s = std::stod(attr(line, "time"));
  }
  for (const auto& sig : sc.corridor.signals) EXPECT_GT(switches[sig.id], 2) << sig.id;
  EXPECT_NEAR(j1_green_s, r.ego().window_start_s, 1e-9);
}

TEST(ImportedRun, ActuatedSignalCarriesEarliestAndLatestEndsAndAProgramSwitchIsFollowed) {
  const auto sc = Curved();
  sim::CorridorOptions o;
  o.work_dir = ecovil::testing::MadeTestDir("imported_run_actuated");
  o.fcd_output = false;
  o.tripinfo_output = false;
  sim::Corridor corridor(sc, o);
  bool saw_bounds = false;
  for (int k = 0; k < 600; ++k) {
    corridor.Step();
    const auto& spat = corridor.spat();
    ASSERT_EQ(spat.size(), 3u);
    EXPECT_FALSE(spat[0].actuated);
    for (int w = 0; w < spat[0].num_windows; ++w) {
      EXPECT_EQ(spat[0].windows[w].latest_start_ms, spat[0].windows[w].start_ms);
      EXPECT_EQ(spat[0].windows[w].max_end_ms, spat[0].windows[w].end_ms);
    }
    EXPECT_TRUE(spat[2].actuated);
    for (int w = 0; w < spat[2].num_windows; ++w) {
      const auto& win = spat[2].windows[w];
      EXPECT_LE(win.start_ms, win.latest_start_ms);
      EXPECT_LE(win.end_ms, win.max_end_ms);
      if (win.max_end_ms > win.end_ms) saw_bounds = true;
    }
  }
  EXPECT_TRUE(saw_bounds);
  // A program switched during the run is followed: J1 to a program that is all red for link 0.
  libsumo::TraCILogic red("all_red", 0, 0);
  const std::string n(libsumo::TrafficLight::getRedYellowGreenState("J1").size(), 'r');
  red.phases.push_back(std::make_shared<libsumo::TraCIPhase>(1000.0, n));
  libsumo::TrafficLight::setProgramLogic("J1", red);
  corridor.Step();
  EXPECT_EQ(corridor.spat()[0].state, core::LightState::kRed);
  EXPECT_EQ(corridor.spat()[0].num_windows, 0);
}

TEST(ImportedRun, GameCorridorWithItsShippedDemandRunsHvAndCavEgos) {
  for (const char* ego : {"hv", "cav"}) {
    const auto sc = core::LoadScenario(
        ecovil::testing::GameCorridorScenario(),
        {std::string("traffic.ego_controller=") + ego, "traffic.automated_ids=[1, 11]"});
    const RunResult r = RunIn(sc, std::string("game_") + ego);
    EXPECT_TRUE(r.IntegrityOk()) << ego;
    ASSERT_TRUE(r.network.has_value()) << ego;
    EXPECT_GT(r.network->vehicles, 100) << ego;
    EXPECT_EQ(r.background_collisions, 0) << ego;
  }
}

}  // namespace
}  // namespace ecovil::experiment
