// Imported corridors (issue 19): the corridor description read from a user's SUMO files, and the
// loader's errors for bad input, named `<file>: <key>: <problem>` before SUMO starts.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/config_error.h"
#include "core/corridor.h"
#include "core/scenario.h"
#include "networks/test_networks.h"
#include "test_dirs.h"

namespace ecovil::core {
namespace {

using ::testing::HasSubstr;

std::string CurvedNet() {
  static const std::string net =
      ecovil::testing::BuildCurvedNet(ecovil::testing::MadeTestDir("corridor_import_net"));
  return net;
}

Scenario LoadCurved(std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), "network.sumo_net=" + CurvedNet());
  return LoadScenario(ecovil::testing::CurvedScenario(), overrides);
}

std::string LoadError(const std::string& path, const std::vector<std::string>& overrides) {
  try {
    (void)LoadScenario(path, overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(loaded)";
}

std::string CurvedError(std::vector<std::string> overrides) {
  overrides.insert(overrides.begin(), "network.sumo_net=" + CurvedNet());
  return LoadError(ecovil::testing::CurvedScenario(), overrides);
}

TEST(ImportedCorridor, CurvedRouteHasItsEdgesSignalsAndJunctionLanes) {
  const Scenario s = LoadCurved();
  ASSERT_TRUE(s.imported);
  const CorridorDescription& c = s.corridor;
  ASSERT_EQ(c.edges.size(), 4u);
  EXPECT_EQ(c.edges[0].id, "W_J1");
  EXPECT_EQ(c.edges[3].id, "J3_E");
  EXPECT_EQ(c.edges[0].lanes, 2);
  ASSERT_EQ(c.signals.size(), 3u);
  EXPECT_EQ(c.signals[0].id, "J1");
  EXPECT_EQ(c.signals[2].id, "J3");
  // Stop lines at the end of each approach edge; the next edge starts after the junction lanes.
  EXPECT_NEAR(c.signals[0].position_m, c.edges[0].length_m, 1e-9);
  EXPECT_GT(c.edges[1].start_m, c.signals[0].position_m + 5.0);
  EXPECT_NEAR(c.signals[1].position_m, c.edges[1].start_m + c.edges[1].length_m, 1e-9);
  EXPECT_NEAR(c.end_m, 1592.7, 1.0);
  EXPECT_FALSE(c.internal_lanes.empty());
  // The actuated third signal, the static first two; the link of the string's lane (0).
  EXPECT_FALSE(c.signals[0].actuated);
  EXPECT_FALSE(c.signals[1].actuated);
  EXPECT_TRUE(c.signals[2].actuated);
  EXPECT_EQ(c.string_lane, 0);
  EXPECT_EQ(c.signals[0].link_index, c.signals[0].lane_link_index[0]);
  EXPECT_LT(c.stop_sign_m, 0.0);  // no all-way stop on this route
  EXPECT_NEAR(s.WindowEndPosition(),
              c.signals[0].position_m + 0.99 * (c.end_m - c.signals[0].position_m), 1e-9);
  // Route positions: on an edge from its start, on a junction lane from the chain's start.
  EXPECT_NEAR(c.RoutePosition("J1_J2_0", 1, 10.0), c.edges[1].start_m + 10.0, 1e-9);
  EXPECT_NEAR(c.RoutePosition(c.internal_lanes.front().lane_id, 0, 1.0),
              c.internal_lanes.front().start_m + 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(c.RoutePosition(":nowhere_0_0", 0, 1.0)));
}

// curved.yaml with its `route:` line replaced, written beside nothing (absolute paths by
// overrides).
std::string CurvedWithRoute(const std::string& tag, const std::string& route_line) {
  std::ifstream in(ecovil::testing::CurvedScenario());
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string old = "  route: {from_edge: W_J1, to_edge: J3_E}";
  const auto at = yaml.find(old);
  if (at == std::string::npos) throw std::runtime_error("curved.yaml has no route line");
  yaml.replace(at, old.size(), route_line);
  const std::string path = ecovil::testing::MadeTestDir("corridor_import_" + tag) + "/curved.yaml";
  std::ofstream(path) << yaml;
  return path;
}

std::vector<std::string> AbsoluteCurvedFiles() {
  return {"network.sumo_net=" + CurvedNet(),
          "network.demand=[" + ecovil::testing::NetworksDir() + "/curved/curved_cross.rou.xml]"};
}

TEST(ImportedCorridor, ExplicitRouteEdgesGiveTheSameCorridorAsTheFastestPath) {
  const Scenario a = LoadCurved();
  const Scenario b = LoadScenario(
      CurvedWithRoute("edges", "  route_edges: [W_J1, J1_J2, J2_J3, J3_E]"), AbsoluteCurvedFiles());
  EXPECT_EQ(a.corridor, b.corridor);
  EXPECT_THAT(
      LoadError(CurvedWithRoute("gap", "  route_edges: [W_J1, J2_J3]"), AbsoluteCurvedFiles()),
      HasSubstr("network.route_edges[1]: the route does not connect"));
  EXPECT_THAT(LoadError(CurvedWithRoute("none", ""), AbsoluteCurvedFiles()),
              HasSubstr("network.route: missing"));
}

TEST(ImportedCorridor, GameCorridorWithItsStudyProgram) {
  const Scenario s = LoadScenario(ecovil::testing::GameCorridorScenario());
  const CorridorDescription& c = s.corridor;
  ASSERT_EQ(c.signals.size(), 3u);
  for (const auto& g : c.signals) {
    EXPECT_EQ(g.program_id, "study");
    EXPECT_EQ(g.link_index, 10);  // the W-E through link at each of the three lights
    EXPECT_FALSE(g.actuated);
  }
  EXPECT_NEAR(c.signals[0].position_m, 192.8, 0.1);
  EXPECT_NEAR(c.end_m, 800.0, 0.5);
}

TEST(ImportedCorridor, ScenarioRoundTripsThroughItsJson) {
  const Scenario s = LoadCurved();
  const std::string dir = ecovil::testing::MadeTestDir("corridor_import_json");
  const std::string path = dir + "/resolved.yaml";
  std::ofstream(path) << ScenarioToJson(s);
  Scenario back = LoadScenario(path);
  back.source_file = s.source_file;
  EXPECT_EQ(back.network, s.network);
  EXPECT_EQ(back.corridor, s.corridor);
}

TEST(ImportedCorridorErrors, NameTheFileTheKeyAndTheProblem) {
  const std::string scen = ecovil::testing::CurvedScenario();
  EXPECT_THAT(CurvedError({"network.route.from_edge=nope"}),
              HasSubstr(scen + ": network.route.from_edge: unknown edge 'nope'"));
  EXPECT_THAT(CurvedError({"network.route_edges=[W_J1, J1_J2]"}),
              HasSubstr("network.route: given twice"));
  EXPECT_THAT(CurvedError({"network.tls_program={J9: study}"}),
              HasSubstr("network.tls_program.J9: unknown traffic light 'J9'"));
  EXPECT_THAT(CurvedError({"network.tls_program={J1: nope}"}),
              HasSubstr("network.tls_program.J1: no program 'nope' for traffic light 'J1'"));
  // A route on the last edge alone has no signal.
  EXPECT_THAT(CurvedError({"network.route={from_edge: J3_E, to_edge: J3_E}"}),
              HasSubstr("network.route: the route has no traffic light"));
  // The game corridor's demand on the curved network: edges it does not have.
  EXPECT_THAT(
      CurvedError({"network.demand=[/usr/share/sumo/tools/game/corridor/corridor.rou.xml]"}),
      HasSubstr(
          "network.demand[0]: /usr/share/sumo/tools/game/corridor/corridor.rou.xml: edge 'gneE"));
  EXPECT_THAT(CurvedError({"network.demand=[missing.rou.xml]"}),
              HasSubstr("demand file does not exist"));
  EXPECT_THAT(CurvedError({"network.demand_automated={share: 0.1, controller: hv}"}),
              HasSubstr("network.demand_automated.controller: 'hv' is not a hosted kind"));
  EXPECT_THAT(CurvedError({"network.demand_automated={share: 1.5, controller: cav}"}),
              HasSubstr("network.demand_automated.share: 1.5 outside"));
  EXPECT_THAT(CurvedError({"network.colour=red"}), HasSubstr("network.colour: unknown key"));
  EXPECT_THAT(CurvedError({"road={speed_limit_mps: 10, network_start_m: 0, stop_sign_m: 100}"}),
              HasSubstr(": road: not used with network:"));
  EXPECT_THAT(CurvedError({"traffic.virtual_vehicles=40"}),
              HasSubstr("network.route: the route's first edge 'W_J1' is"));
}

TEST(ImportedCorridorErrors, MissingOrForeignNetworkFiles) {
  const std::string scen = ecovil::testing::CurvedScenario();
  EXPECT_THAT(LoadError(scen, {"network.sumo_net=/nonexistent/x.net.xml"}),
              HasSubstr("/nonexistent/x.net.xml: network file does not exist"));
  // Issue 24 item 17: a symbolic link loop is one, not "does not exist".
  const std::string loop = ecovil::testing::MadeTestDir("corridor_import_loop");
  std::filesystem::create_symlink(loop + "/b.net.xml", loop + "/a.net.xml");
  std::filesystem::create_symlink(loop + "/a.net.xml", loop + "/b.net.xml");
  EXPECT_THAT(LoadError(scen, {"network.sumo_net=" + loop + "/a.net.xml"}),
              HasSubstr(loop + "/a.net.xml: network file: a symbolic link loop"));
  // A routes file is not a network.
  EXPECT_THAT(LoadError(scen, {"network.sumo_net=curved_cross.rou.xml"}),
              HasSubstr("not a SUMO network"));
  const std::string dir = ecovil::testing::MadeTestDir("corridor_import_broken");
  std::ofstream(dir + "/broken.net.xml")
      << "<net><edge id='a'><lane id='a_0' index='0' length='10'/></edge";
  EXPECT_THAT(LoadError(scen, {"network.sumo_net=" + dir + "/broken.net.xml"}),
              HasSubstr("broken.net.xml: not a well-formed XML file"));
  EXPECT_THAT(CurvedError({"network.additional=[nothere.add.xml]"}),
              HasSubstr("additional file does not exist"));
}

TEST(GeneratedCorridor, DescribesTheGeneratedRoadAlongX) {
  const Scenario s = LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml");
  const CorridorDescription& c = s.corridor;
  EXPECT_FALSE(c.imported);
  ASSERT_EQ(c.signals.size(), s.signals.size() + 1);
  EXPECT_EQ(c.signals[0].position_m, s.start_signal.position_m);
  EXPECT_EQ(c.signals.back().position_m, s.signals.back().position_m);
  EXPECT_EQ(c.stop_sign_m, s.stop_sign_m);
  EXPECT_EQ(c.edges.front().start_m, s.network_start_m);
  EXPECT_EQ(c.edges.front().id, "e_road_start_" + s.start_signal.id);
}

}  // namespace
}  // namespace ecovil::core
