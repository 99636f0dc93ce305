// Issue 21, the server side: who may drive the ego. Separate processes on loopback DDS (PLAIN
// mode): `ecovil serve`, the stand-in car and vil_attacker (the Cyclone C API and the types
// generated from idl/vil.idl, no project code). One session, two attacks:
//
//   first come      a writer of the ego's key up before the car, posing 170 m down the road: it
//                   is never bound (not at the scenario's start pose); the car, at its start pose,
//                   is bound when it comes; the ego never jumps
//   hand-over       a stranger that copies the car's publisher_id and pose and speaks before,
//   during
//                   and after a 2 s dropout of the car (so within one deadline of the car going
//                   quiet): it does not take the ego (another participant), the returning car is
//                   accepted
//
// Done when: no collision, the ego's route position never moves more than kMaxStepM between two
// ticks, the car's samples are accepted >= 95 %, and each claim is an alarm in the log and in
// session.json.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/vil_bridge.h"
#include "core/scenario.h"
#include "test_dirs.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

using namespace std::chrono_literals;

const std::string kScenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml";
// The ego's largest plausible move in one 100 ms tick: 60 m/s (the validator's speed bound) is
// 6 m; the car drives at most the speed limit (about 1.5 m a tick). A teleport is 10s of metres.
constexpr double kMaxStepM = 6.0;

std::string Num(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  return o.str();
}

std::size_t CountLines(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) ++n;
  return n;
}

// Largest change of the ego's route position between two rows of trajectories.csv.
double MaxEgoStepM(const std::string& path, int* rows) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: time_s,vehicle_id,kind,s_m,...
  double prev = NAN, worst = 0.0;
  *rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (f.size() < 4 || f[1] != "ego" || f[3].empty()) continue;
    const double s = std::stod(f[3]);
    if (!std::isnan(prev)) worst = std::max(worst, std::abs(s - prev));
    prev = s;
    ++*rows;
  }
  return worst;
}

TEST(VilArming, OnlyTheCarAtItsStartPoseDrivesTheEgoAndAStrangerNeverTakesItOver) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 13);
  const std::string dir = ecovil::testing::FreshTestDir("vil_arming");
  std::filesystem::create_directories(dir);
  const core::Scenario sc = core::LoadScenario(kScenario);
  const TrackTransform tf = TrackTransform::FromScenario(sc.vil);
  const std::string d = std::to_string(domain);

  const auto server = testing::Spawn(
      {ECOVIL_EXE, "serve", kScenario, "--rate", "10", "--domain", d, "--ego-controller", "cav",
       "--duration-s", "26", "--out", dir + "/serve", "--no-plot"},
      dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::this_thread::sleep_for(1500ms);
  // First come: up before the car, 170 m down the road among the HVs.
  const Pose ahead = NetworkToTrack({300.0, kLaneCentreY_m, 90.0}, tf);
  const auto intruder = testing::Spawn(
      {VIL_ATTACKER_EXE, "same-key-flood", "--domain", d, "--rate-hz", "10", "--duration-s", "6",
       "--x-m", Num(ahead.x_m), "--y-m", Num(ahead.y_m), "--heading-deg", Num(ahead.heading_deg)},
      dir + "/intruder.out");
  ASSERT_GT(intruder.pid, 0);
  std::this_thread::sleep_for(2s);
  std::vector<std::string> car_args = {
      ECOVIL_STANDIN_EXE, "--domain-id",     d,   "--rate-hz", "10",  "--duration-s", "20", "--csv",
      dir + "/car.csv",   "--phase-lead-ms", "3", "--dropout", "12:2"};
  for (const auto& a : testing::StandinStartArgs(sc)) car_args.push_back(a);
  const auto car = testing::Spawn(car_args, dir + "/car.out");
  ASSERT_GT(car.pid, 0);
  // Hand-over: the stranger reads the car's publisher_id and pose 1 s before the dropout and
  // replays them until 3 s after it.
  std::this_thread::sleep_for(11s);
  const auto stranger =
      testing::Spawn({VIL_ATTACKER_EXE, "spoof-publisher", "--domain", d, "--rate-hz", "10",
                      "--duration-s", "6", "--lead-ms", "0", "--jump-m", "0"},
                     dir + "/stranger.out");
  ASSERT_GT(stranger.pid, 0);
  EXPECT_EQ(testing::WaitExit(intruder, 15000), 0);
  EXPECT_EQ(testing::WaitExit(stranger, 15000), 0);
  EXPECT_EQ(testing::WaitExit(car, 30000), 0) << testing::ReadAll(car.output_path);
  EXPECT_EQ(testing::WaitExit(server, 30000), 0) << testing::ReadAll(server.output_path);
  const std::string log = testing::ReadAll(server.output_path);
  std::printf("%s\n", log.c_str());
  const std::string stranger_out = testing::ReadAll(stranger.output_path);
  EXPECT_EQ(stranger_out.find("car_publisher_id=0\n"), std::string::npos) << stranger_out;

  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));
  EXPECT_EQ(summary["collisions"].get<int>(), 0);
  int rows = 0;
  const double step_m = MaxEgoStepM(dir + "/serve/trajectories.csv", &rows);
  EXPECT_GT(rows, 150);
  EXPECT_LT(step_m, kMaxStepM) << "the ego jumped";
  // The car's samples accepted (every published one counts: the car is bound at its first).
  const std::size_t published = CountLines(dir + "/car.csv") - 1;
  ASSERT_GT(published, 150u);
  const double accepted = summary["faults"]["samples_accepted"].get<double>();
  EXPECT_GE(accepted, 0.95 * static_cast<double>(published)) << "car samples " << published;
  EXPECT_EQ(summary["faults"]["writer_hand_overs"].get<int>(), 0);
  // Each claimant is an alarm: in the log (its identity and claimed pose) and in session.json.
  EXPECT_GE(testing::Count(log, "ALARM: a writer claims the ego state"), 2u) << log;
  ASSERT_TRUE(summary.contains("ego_alarms"));
  EXPECT_GE(summary["ego_alarms"].size(), 2u);
  EXPECT_GE(summary["ego_claimants"].get<int>(), 2);
  // The status line names the bound writer and counts the claimants.
  EXPECT_NE(log.find("bound "), std::string::npos);
  EXPECT_NE(log.find("claimants 2"), std::string::npos);
}

}  // namespace
}  // namespace ecovil::vil
