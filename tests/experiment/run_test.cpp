// Whole headless runs on real SUMO: outputs, determinism, integrity over seeds.

#include "experiment/run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

namespace fs = std::filesystem;

core::Scenario Load(const std::string& name) {
  return core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

std::string Dir(const std::string& name) { return ecovil::testing::FreshTestDir("run_test_" + name); }

constexpr auto Read = &ecovil::testing::ReadText;

// SUMO's XML outputs open with a comment holding the date and the options (with paths): the
// stated run-dependent fields. Everything after it must match.
constexpr auto WithoutSumoHeader = &ecovil::testing::WithoutXmlHeader;

TEST(RunScenario, WritesEveryOutputWithUnitsInTheColumnNames) {
  const auto sc = Load("peachtree");
  RunOptions opt;
  opt.run_dir = Dir("outputs");
  opt.plot = true;
  const auto r = RunScenario(sc, opt);
  for (const char* f : {"summary.json", "summary.txt", "trajectories.csv", "fcd.xml", "tripinfo.xml", "config.json"}) {
    EXPECT_TRUE(fs::exists(opt.run_dir + "/" + f)) << f;
  }
  const std::string csv = Read(opt.run_dir + "/trajectories.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "time_s,vehicle_id,kind,s_m,x_m,y_m,speed_mps,accel_mps2,fuel_midsuv_gps,fuel_sumo_gps,"
            "leader_id,gap_m,lane");
  const std::string cfg = Read(opt.run_dir + "/config.json");
  EXPECT_THAT(cfg, ::testing::HasSubstr("\"sumo\": \"SUMO 1.15"));
  EXPECT_THAT(cfg, ::testing::HasSubstr("\"ipopt\": \"3.11"));
  EXPECT_THAT(cfg, ::testing::HasSubstr("\"seed\": 1"));
  EXPECT_THAT(Read(opt.run_dir + "/tripinfo.xml"), ::testing::HasSubstr("<tripinfo id=\"ego\""));
  if (fs::exists("/usr/bin/python3")) {
    EXPECT_TRUE(fs::exists(opt.run_dir + "/timespace.png"));
  }
  EXPECT_TRUE(r.IntegrityOk());
  // Every hosted controller's steps by command source (issue 24: a driven plan is no failure).
  const auto summary = nlohmann::json::parse(Read(opt.run_dir + "/summary.json"));
  ASSERT_TRUE(summary.contains("controllers"));
  ASSERT_EQ(summary["controllers"].size(), r.controllers.size());
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const auto& c = summary["controllers"][i];
    EXPECT_EQ(c["id"], r.controllers[i].id);
    EXPECT_EQ(c["fallback_steps"], r.controllers[i].fallback_steps);
    EXPECT_EQ(c["best_effort_steps"], r.controllers[i].best_effort_steps);
    EXPECT_EQ(c["spat_exhausted_steps"], r.controllers[i].spat_exhausted_steps);
  }
  // The ego crosses every signal in route order.
  EXPECT_THAT(r.ego().signal_crossings, ::testing::ElementsAre("start", "s1", "s2", "s3", "s4"));
  EXPECT_GT(r.ego().fuel_midsuv_g, 50.0);
  EXPECT_GT(r.ego().fuel_sumo_g, 20.0);
  EXPECT_GT(r.ego().travel_time_s, (sc.WindowEndPosition() - sc.start_signal.position_m) / sc.speed_limit_mps);
}

// Issue 13: time_s was printed with %.1f, so at 20 Hz 0.05, 0.10 and 0.15 s all read "0.1".
TEST(TrajectoryTime, PrintsEveryStepDistinctlyWithTheDigitsTheStepNeeds) {
  EXPECT_EQ(FormatTrajectoryTime(100, 100), "0.1");
  EXPECT_EQ(FormatTrajectoryTime(123400, 100), "123.4");
  EXPECT_EQ(FormatTrajectoryTime(50, 50), "0.05");
  EXPECT_EQ(FormatTrajectoryTime(100, 50), "0.10");
  EXPECT_EQ(FormatTrajectoryTime(150, 50), "0.15");
  EXPECT_EQ(FormatTrajectoryTime(1025, 25), "1.025");
  EXPECT_EQ(FormatTrajectoryTime(0, 1), "0.000");
}

TEST(RunScenario, At20HzEveryTrajectoryRowOfTheEgoHasItsOwnTime) {
  auto sc = Load("peachtree");
  sc.step_ms = 50;
  sc.max_duration_s = 2.0;
  sc.output.fcd = false;
  sc.output.tripinfo = false;
  RunOptions opt;
  opt.run_dir = Dir("20hz");
  opt.plot = false;
  const auto r = RunScenario(sc, opt);
  EXPECT_EQ(r.steps, 40);
  // config.json's "scenario" is the resolved document: it loads back to this scenario.
  {
    const auto cfg = nlohmann::json::parse(Read(opt.run_dir + "/config.json"));
    const std::string doc = opt.run_dir + "/resolved.json";
    std::ofstream(doc) << cfg.at("scenario").dump(2);
    auto back = core::LoadScenario(doc);
    back.source_file = sc.source_file;
    EXPECT_TRUE(back == sc) << cfg.at("scenario").dump(2);
    EXPECT_EQ(cfg.at("derived").at("measurement_window").at("start_s").get<double>(),
              sc.StartGreenTime());
  }
  const std::string csv = Read(opt.run_dir + "/trajectories.csv");
  std::istringstream in(csv);
  std::string row;
  std::getline(in, row);  // header
  std::vector<std::string> times;
  while (std::getline(in, row)) {
    if (row.find(",ego,") == std::string::npos) continue;
    times.push_back(row.substr(0, row.find(',')));
  }
  ASSERT_GE(times.size(), 3u) << csv.substr(0, 2000);
  for (std::size_t i = 1; i < times.size(); ++i) {
    EXPECT_NEAR(std::stod(times[i]) - std::stod(times[i - 1]), 0.05, 1e-9)
        << times[i - 1] << " -> " << times[i];
  }
}

// Issue 10: a reused run directory kept the previous run's files beside the new summary. The
// decision (README "Run directories"): a run removes exactly the files a run writes, nothing else.
TEST(RunScenario, AReusedRunDirectoryLosesThePreviousRunsOutputsAndNothingElse) {
  auto sc = Load("peachtree");
  sc.max_duration_s = 5.0;
  sc.output.fcd = false;
  sc.output.tripinfo = false;
  RunOptions opt;
  opt.run_dir = Dir("reused");
  opt.plot = false;
  fs::create_directories(opt.run_dir);
  for (const char* stale : {"fcd.xml", "tripinfo.xml", "timespace.png", "summary.json", "session.json",
                            "trajectories.csv.tmp"}) {
    std::ofstream(opt.run_dir + "/" + stale) << "stale";
  }
  std::ofstream(opt.run_dir + "/notes.txt") << "mine";
  (void)RunScenario(sc, opt);
  for (const char* stale : {"fcd.xml", "tripinfo.xml", "timespace.png", "session.json", "trajectories.csv.tmp"}) {
    EXPECT_FALSE(fs::exists(opt.run_dir + "/" + stale)) << stale;
  }
  EXPECT_NE(Read(opt.run_dir + "/summary.json"), "stale");
  EXPECT_EQ(Read(opt.run_dir + "/notes.txt"), "mine");
}

// Issue 10: the plot ran through system() with the run directory in single quotes.
TEST(RunScenario, ARunDirectoryWithShellMetacharactersRunsNoShell) {
  auto sc = Load("peachtree");
  sc.max_duration_s = 40.0;
  const std::string scratch = Dir("inject");
  RunOptions opt;
  opt.run_dir = scratch + "/x'; touch " + scratch + "/PWNED; '";
  opt.plot = true;
  (void)RunScenario(sc, opt);
  EXPECT_TRUE(fs::exists(opt.run_dir + "/summary.json"));
  EXPECT_TRUE(fs::exists(opt.run_dir + "/plot.log"));  // the plot script ran, with its log in place
  EXPECT_FALSE(fs::exists(scratch + "/PWNED"));
}

TEST(RunScenario, SameSeedGivesByteIdenticalOutputs) {
  const auto sc = Load("peachtree");
  RunOptions a, b;
  a.run_dir = Dir("det_a");
  b.run_dir = Dir("det_b");
  a.plot = b.plot = false;
  (void)RunScenario(sc, a);
  (void)RunScenario(sc, b);
  for (const char* f : {"trajectories.csv", "summary.json"}) {
    const std::string x = Read(a.run_dir + "/" + f);
    ASSERT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == Read(b.run_dir + "/" + f)) << f << " differs between identical runs";
  }
  for (const char* f : {"fcd.xml", "tripinfo.xml"}) {
    const std::string x = WithoutSumoHeader(Read(a.run_dir + "/" + f));
    EXPECT_GT(x.size(), 100u) << f;
    EXPECT_TRUE(x == WithoutSumoHeader(Read(b.run_dir + "/" + f))) << f << " differs between identical runs";
  }
}

TEST(RunScenario, DifferentSeedsGiveDifferentHumanTrajectories) {
  auto sc = Load("synthetic");
  RunOptions a, b;
  a.run_dir = Dir("seed_a");
  b.run_dir = Dir("seed_b");
  a.plot = b.plot = false;
  (void)RunScenario(sc, a);
  sc.seed = 2;
  (void)RunScenario(sc, b);
  EXPECT_FALSE(Read(a.run_dir + "/trajectories.csv") == Read(b.run_dir + "/trajectories.csv"));
}

class RouteSeeds : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(RouteSeeds, NoCollisionsNoRedRunsAndTheEgoArrives) {
  auto sc = Load(std::get<0>(GetParam()));
  sc.seed = static_cast<std::uint32_t>(std::get<1>(GetParam()));
  RunOptions opt;
  opt.write_outputs = false;
  opt.run_dir = Dir("seeds");
  const auto r = RunScenario(sc, opt);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.red_violations, 0);
  EXPECT_TRUE(r.ego_reached_end);
  for (const auto& v : r.vehicles) EXPECT_TRUE(v.window_complete) << v.id;
}

INSTANTIATE_TEST_SUITE_P(BothRoutes, RouteSeeds,
                         ::testing::Combine(::testing::Values("peachtree", "synthetic"), ::testing::Range(1, 6)));

}  // namespace
}  // namespace ecovil::experiment
