// The full Peachtree session live (slow, ~4-5 min wall at 10 Hz): `ecovil serve --ego-controller cav`
// and the stand-in car tracking its reference as separate processes over loopback DDS, against the
// headless run with a simulated ego (`ecovil run ... --ego-controller cav`). Tolerances: ego fuel
// (MidSUV) within 2%, travel time within 2 s, the same signal crossing order, both runs complete
// without collisions or red-light violations.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/scenario.h"
#include "test_dirs.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

const nlohmann::json* FindVehicle(const nlohmann::json& summary, const std::string& id) {
  for (const auto& v : summary.at("vehicles")) {
    if (v.at("id") == id) return &v;
  }
  return nullptr;
}

TEST(VilPeachtree, LiveCavSessionWithTheStandinCarAgreesWithTheHeadlessRun) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 5);
  const std::string scenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml";
  const std::string dir = ecovil::testing::FreshTestDir("vil_peachtree");
  std::filesystem::create_directories(dir);

  const auto headless = testing::Spawn({ECOVIL_EXE, "run", scenario, "--ego-controller", "cav", "--out",
                                        dir + "/headless", "--no-plot", "--quiet"},
                                       dir + "/headless.out");
  ASSERT_EQ(testing::WaitExit(headless, 120000), 0) << testing::ReadAll(dir + "/headless.out");

  const auto server = testing::Spawn({ECOVIL_EXE, "serve", scenario, "--rate", "10", "--domain",
                                      std::to_string(domain), "--ego-controller", "cav", "--out", dir + "/live",
                                      "--no-plot"},
                                     dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::vector<std::string> car_args = {ECOVIL_STANDIN_EXE, "--domain-id", std::to_string(domain), "--rate-hz", "10",
                                       "--duration-s", "0"};
  const auto start = testing::StandinStartArgs(core::LoadScenario(scenario));
  car_args.insert(car_args.end(), start.begin(), start.end());
  const auto car = testing::Spawn(car_args, dir + "/standin.out");
  ASSERT_GT(car.pid, 0);
  const int rc = testing::WaitExit(server, 400000);
  ::kill(car.pid, SIGTERM);
  (void)testing::WaitExit(car, 5000);
  const std::string serve_log = testing::ReadAll(dir + "/serve.out");
  std::printf("%s", serve_log.c_str());
  ASSERT_EQ(rc, 0) << serve_log;

  const auto h = nlohmann::json::parse(testing::ReadAll(dir + "/headless/summary.json"));
  const auto l = nlohmann::json::parse(testing::ReadAll(dir + "/live/summary.json"));
  const auto* he = FindVehicle(h, "ego");
  const auto* le = FindVehicle(l, "ego");
  ASSERT_NE(he, nullptr);
  ASSERT_NE(le, nullptr);
  ASSERT_TRUE(he->at("window_complete").get<bool>());
  ASSERT_TRUE(le->at("window_complete").get<bool>()) << "the car did not drive the whole route";
  const double fuel_h = he->at("fuel_midsuv_g").get<double>();
  const double fuel_l = le->at("fuel_midsuv_g").get<double>();
  const double tt_h = he->at("travel_time_s").get<double>();
  const double tt_l = le->at("travel_time_s").get<double>();
  std::printf("ego fuel (MidSUV): headless %.3f g, live %.3f g (%+.2f%%); travel time: headless %.1f s, live %.1f s\n",
              fuel_h, fuel_l, 100.0 * (fuel_l - fuel_h) / fuel_h, tt_h, tt_l);
  EXPECT_NEAR(fuel_l, fuel_h, 0.02 * fuel_h);
  EXPECT_NEAR(tt_l, tt_h, 2.0);
  EXPECT_EQ(le->at("signal_crossings"), he->at("signal_crossings"));
  EXPECT_EQ(l.at("integrity").at("collisions").get<int>(), 0);
  EXPECT_EQ(l.at("integrity").at("red_violations").get<int>(), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ecovil::vil
