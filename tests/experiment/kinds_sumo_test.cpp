// The glosa kind (W99 + SUMO's device.glosa) and the per-kind vTypes, in real SUMO.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/build_info.h"
#include "experiment/behaviours.h"
#include "experiment/run.h"
#include "sim/corridor.h"
#include "sim/network.h"
#include "test_dirs.h"

namespace ecovil::experiment {
namespace {

core::Scenario Load(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/" + name + ".yaml",
                            overrides);
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The ego's speed at every step of a corridor run (no outputs); the glosa device's parameters as
// libsumo reports them (device.glosa.minSpeed from the device, range from the ego's vType).
struct EgoRun {
  std::vector<double> speeds;
  std::string min_speed, range;
};
EgoRun DriveEgo(const core::Scenario& sc, const std::string& name) {
  sim::Corridor c(sc, {ecovil::testing::FreshTestDir("kinds_test_" + name), false, false});
  (void)AttachBehaviours(c, sc);
  EgoRun r;
  while (!c.AllArrived() && core::ToSeconds(c.now_ms()) < sc.max_duration_s) {
    c.Step();
    const auto& ego = c.vehicles().back();
    r.speeds.push_back(ego.present ? ego.speed_mps : -1.0);
    if (ego.present && r.range.empty() && sc.ego_kind == core::DriverKind::kGlosa) {
      r.min_speed = libsumo::Vehicle::getParameter(ego.id, "device.glosa.minSpeed");
      r.range = libsumo::VehicleType::getParameter(libsumo::Vehicle::getTypeID(ego.id),
                                                   "device.glosa.range");
    }
  }
  return r;
}

// The textbook slow-down case of SUMO's GLOSA documentation: a lone ego enters s1's approach
// (300 m, V2I range 300 m) when s1 has just turned red for 30 s; at full speed it would arrive
// ~9 s early, and the device's published rule asks for a slow-down to about 9.8 m/s. Measured
// (docs/controllers.md): SUMO 1.15's device is attached but evaluates only the first signal of
// the route (the start signal, where the ego departs standing), so the ego's speed is bit for bit
// the HV ego's. This test pins that finding: when a SUMO update makes the device act at later
// signals, it fails, and the glosa section of the report must be re-measured.
TEST(GlosaInSumo, TheDeviceIsAttachedWithTheV2iRangeButLeavesTheTextbookSlowDownUndone) {
  std::string yaml = Read(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml");
  const std::string s1 = "green_onset_s: 57}";
  ASSERT_NE(yaml.find(s1), std::string::npos);
  yaml.replace(yaml.find(s1), s1.size(), "green_onset_s: 31}");  // s1 red from t = 32 to 71 s
  const std::string dir = ecovil::testing::FreshTestDir("kinds_test_red");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/red.yaml";
  std::ofstream(path) << yaml;
  auto sc = core::LoadScenario(path);
  sc.virtual_vehicles = 0;
  sc.automated_ids.clear();
  sc.v2i_range_m = 300.0;
  const auto hv = DriveEgo(sc, "red_hv");
  sc.ego_kind = core::DriverKind::kGlosa;
  const auto glosa = DriveEgo(sc, "red_glosa");
  EXPECT_EQ(glosa.range, "300.000");
  EXPECT_EQ(std::stod(glosa.min_speed), 5.0);
  // The HV ego stops at s1 (it arrives during the red): there was something to advise.
  const auto stopped = std::count_if(hv.speeds.begin() + 450, hv.speeds.begin() + 700,
                                     [](double v) { return v == 0.0; });
  EXPECT_GT(stopped, 10);
  EXPECT_EQ(glosa.speeds, hv.speeds)
      << "device.glosa changed the ego's speed: SUMO's device now acts; "
         "re-measure the glosa section (docs/controllers.md)";
}

// Speeds of vehicle "probe" in a plain `sumo` run of routes file `routes` on `net` (FCD output).
std::vector<double> ProbeSpeeds(const std::string& dir, const std::string& net,
                                const std::string& routes) {
  const std::string fcd = dir + "/probe_fcd.xml";
  const std::string cmd = "SUMO_HOME=/usr/share/sumo sumo -n " + net + " -r " + routes +
                          " --step-length 0.1 --no-step-log --no-warnings --fcd-output " + fcd +
                          " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<double> v;
  const std::string xml = Read(fcd);
  const std::regex re("<vehicle id=\"probe\"[^>]* speed=\"([-0-9.]+)\"");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), re); it != std::sregex_iterator();
       ++it) {
    v.push_back(std::stod((*it)[1].str()));
  }
  return v;
}

// Where it does act: a vehicle whose FIRST signal is s1 (it departs on s1's approach, at t = 41 s
// at full speed, s1 red until 71 s). The same driver without the device stops at s1; with it the
// device slows it down early and it crosses s1 without stopping. So SUMO 1.15's device evaluates
// only the first signal of a vehicle's route; on the corridors that is the start signal, where
// every vehicle waits standing in the queue (docs/controllers.md).
TEST(GlosaInSumo, ActsOnlyTowardsTheFirstSignalOfARoute) {
  std::string yaml = Read(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml");
  const std::string s1 = "green_onset_s: 57}";
  ASSERT_NE(yaml.find(s1), std::string::npos);
  yaml.replace(yaml.find(s1), s1.size(), "green_onset_s: 31}");
  const std::string dir = ecovil::testing::FreshTestDir("kinds_test_probe");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/red.yaml") << yaml;
  auto sc = core::LoadScenario(dir + "/red.yaml");
  sc.virtual_vehicles = 0;
  sc.automated_ids.clear();
  sc.ego_kind = core::DriverKind::kGlosa;
  const auto net = sim::BuildNetwork(sc, dir + "/net");
  std::string routes = Read(net.routes_file);
  // Only the probe: the ego's glosa driver type, on the route without its first edge.
  routes = std::regex_replace(routes, std::regex("  <vehicle [^\n]*\n"), "");
  const std::string edges = "edges=\"";
  const auto e0 = routes.find(edges) + edges.size();
  const auto e1 = routes.find(' ', e0);
  routes.erase(e0, e1 + 1 - e0);
  const std::string probe =
      "  <vehicle id=\"probe\" type=\"glosa_ego\" route=\"corridor\" depart=\"41\" departPos=\"0\" "
      "departSpeed=\"max\"/>\n</routes>";
  routes.replace(routes.find("</routes>"), 9, probe);
  std::ofstream(dir + "/on.rou.xml") << routes;
  std::ofstream(dir + "/off.rou.xml") << std::regex_replace(
      routes, std::regex("has.glosa.device\" value=\"true"), "has.glosa.device\" value=\"false");
  const auto on = ProbeSpeeds(dir, net.net_file, dir + "/on.rou.xml");
  const auto off = ProbeSpeeds(dir, net.net_file, dir + "/off.rou.xml");
  ASSERT_GT(on.size(), 100u);
  ASSERT_GT(off.size(), 100u);
  auto stops_before = [](const std::vector<double>& v, std::size_t steps) {
    return std::any_of(v.begin(), v.begin() + std::min(steps, v.size()),
                       [](double x) { return x < 0.1; });
  };
  EXPECT_TRUE(stops_before(off, 400)) << "without the device the probe should stop at s1's red";
  EXPECT_FALSE(stops_before(on, 400))
      << "with device.glosa the probe should cross s1 without stopping";
}

TEST(GlosaScenario, AutomatedControllerGlosaMakesTheAutomatedIdsGlosaAndIsParsed) {
  const auto sc =
      Load("synthetic", {"traffic.automated_ids=[2, 5]", "traffic.automated_controller=glosa"});
  EXPECT_EQ(sc.VirtualKind(2), core::DriverKind::kGlosa);
  EXPECT_EQ(sc.VirtualKind(3), core::DriverKind::kHuman);
  EXPECT_EQ(core::ParseDriverKind("glosa"), core::DriverKind::kGlosa);
  EXPECT_STREQ(core::ToString(core::DriverKind::kGlosa), "glosa");
  try {
    (void)Load("synthetic", {"traffic.automated_controller=hv"});
    ADD_FAILURE() << "automated_controller: hv accepted";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("automated_controller"));
  }
}

// SUMO's tools/output/tripinfoByType.py splits tripinfo by vType: with drivers equal to the
// parameter set, one row per kind; with heterogeneity on, the automated kinds still one row each.
TEST(KindVTypes, TripinfoByTypeSplitsAnAllKindsRunByKind) {
  const std::string tool = "/usr/share/sumo/tools/output/tripinfoByType.py";
  if (!std::filesystem::exists(tool)) GTEST_SKIP() << tool << " not installed";
  auto rows_of = [&](const core::Scenario& sc, const std::string& name) {
    RunOptions o;
    o.run_dir = ecovil::testing::FreshTestDir("kinds_test_" + name);
    o.plot = false;
    const auto r = RunScenario(sc, o);
    EXPECT_TRUE(r.IntegrityOk()) << name;
    const std::string out = o.run_dir + "/by_type.xml";
    const std::string cmd = "SUMO_HOME=/usr/share/sumo " + std::string(ECOVIL_PYTHON) + " " + tool +
                            " -t " + o.run_dir + "/tripinfo.xml -o " + out + " > /dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::multiset<std::string> types;
    const std::string xml = Read(out);
    const std::regex re("<typeInfo vType=\"([^\"]+)\" count=\"([0-9]+)\"");
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), re); it != std::sregex_iterator();
         ++it) {
      types.insert((*it)[1].str() + ":" + (*it)[2].str());
    }
    return types;
  };
  const std::vector<std::string> same_drivers = {"traffic.human_heterogeneity.speed_factor_sd=0",
                                                 "traffic.human_heterogeneity.cc0_sd_m=0",
                                                 "traffic.human_heterogeneity.cc1_sd_s=0"};
  // hv x 10, av ego, glosa x 3
  auto sc = Load("synthetic", same_drivers);
  sc.ego_kind = core::DriverKind::kAutomated;
  sc.automated_ids = {2, 6, 9};
  sc.automated_controller = core::DriverKind::kGlosa;
  EXPECT_EQ(rows_of(sc, "av_glosa"), (std::multiset<std::string>{"av:1", "glosa:3", "hv:10"}));
  // hv x 11, glosa ego, cav x 2 (auto at range 300)
  sc.ego_kind = core::DriverKind::kGlosa;
  sc.automated_ids = {1, 11};
  sc.automated_controller.reset();
  EXPECT_EQ(rows_of(sc, "glosa_cav"), (std::multiset<std::string>{"cav:2", "glosa:1", "hv:11"}));
  // Heterogeneous drivers (the default) keep their own vTypes: hv_<id>, glosa_<id>.
  auto het = Load("synthetic");
  het.ego_kind = core::DriverKind::kConnectedAutomated;
  het.automated_ids = {3};
  het.automated_controller = core::DriverKind::kGlosa;
  const auto rows = rows_of(het, "heterogeneous");
  EXPECT_EQ(rows.count("cav:1"), 1u);
  EXPECT_EQ(rows.count("glosa_3:1"), 1u);
  EXPECT_EQ(rows.count("hv_1:1"), 1u);
  EXPECT_EQ(rows.size(), 14u);
}

}  // namespace
}  // namespace ecovil::experiment
