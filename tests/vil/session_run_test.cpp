// The VIL session and the headless run share one corridor-run harness (issue 24, item 4): the
// options they resolve, and each drift the two copies had - the ego's stop-sign wait,
// output.fcd_gzip, summary.json written only after SUMO closed its files, and a deferred
// session's run directory cleaned of a previous run's outputs.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "experiment/corridor_run.h"
#include "test_dirs.h"
#include "vil/session.h"

namespace ecovil::vil {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// vil-short with a CAV ego, a stop-sign wait and outputs that differ from the defaults.
ResolvedSession Resolve(const std::string& dir, EgoControllerMode mode = EgoControllerMode::kCav) {
  ResolvedSession rs =
      ResolveSession(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml", 10, mode, dir);
  rs.scenario.controllers.stop_sign_wait_s = 2.5;
  rs.options.plot = false;
  return rs;
}

// Ticks without a car: the ego waits at its start, the virtual vehicles drive.
void TickWithoutCar(Session& s, int ticks) {
  for (int k = 0; k < ticks; ++k) {
    const std::int64_t now = 1'000'000'000LL + k * 100'000'000LL;
    s.Tick({static_cast<std::uint64_t>(k), now, now, {}});
  }
}

void ExpectSameHosting(const experiment::HostedOptions& a, const experiment::HostedOptions& b) {
  EXPECT_EQ(a.v2i_range_m, b.v2i_range_m);
  EXPECT_EQ(a.surroundings_range_m, b.surroundings_range_m);
  EXPECT_EQ(a.stop_sign_wait_s, b.stop_sign_wait_s);
  EXPECT_EQ(a.stop_sign_release_m, b.stop_sign_release_m);
  EXPECT_EQ(a.vehicle.lag_time_constant_s, b.vehicle.lag_time_constant_s);
}

TEST(CorridorRunSetup, HeadlessAndVilResolveTheSameControllerAndOutputOptions) {
  for (const bool gzip : {false, true}) {
    ResolvedSession rs = Resolve("/tmp/unused-run-dir");
    rs.scenario.output.fcd_gzip = gzip;
    rs.scenario.output.tripinfo = !gzip;
    experiment::RunOptions ro;
    ro.run_dir = rs.options.out_dir;
    const auto headless =
        experiment::ResolveCorridorRun(rs.scenario, experiment::HeadlessSetup(ro));
    const auto vil = experiment::ResolveCorridorRun(rs.scenario, CorridorRunSetupFor(rs.options));
    EXPECT_EQ(headless.run_dir, vil.run_dir);
    EXPECT_EQ(headless.corridor.work_dir, vil.corridor.work_dir);
    EXPECT_EQ(headless.corridor.fcd_output, vil.corridor.fcd_output);
    EXPECT_EQ(headless.corridor.fcd_gzip, vil.corridor.fcd_gzip);
    EXPECT_EQ(vil.corridor.fcd_gzip, gzip);
    EXPECT_EQ(headless.corridor.tripinfo_output, vil.corridor.tripinfo_output);
    EXPECT_EQ(headless.corridor.write_sumocfg, vil.corridor.write_sumocfg);
    EXPECT_EQ(headless.corridor.leader_lookahead_m, vil.corridor.leader_lookahead_m);
    EXPECT_EQ(static_cast<bool>(headless.corridor.demand_behaviour),
              static_cast<bool>(vil.corridor.demand_behaviour));
    ASSERT_TRUE(headless.ego_controller.has_value());
    ASSERT_TRUE(vil.ego_controller.has_value());
    ExpectSameHosting(*headless.ego_controller, *vil.ego_controller);
    EXPECT_EQ(vil.ego_controller->stop_sign_wait_s, 2.5);
    // The one intended difference: the headless ego has no car, so it runs the lag model.
    EXPECT_TRUE(headless.ego_controller->simulate_lag);
    EXPECT_FALSE(vil.ego_controller->simulate_lag);
  }
}

TEST(SessionRun, TheEgoControllerTakesTheScenariosStopSignWait) {
  const std::string dir = ecovil::testing::FreshTestDir("session_run_wait");
  ResolvedSession rs = Resolve(dir);
  rs.options.write_outputs = false;
  Session session(rs.scenario, rs.options);
  ASSERT_NE(session.ego_controller(), nullptr);
  EXPECT_EQ(session.ego_controller()->options().stop_sign_wait_s, 2.5);
  ExpectSameHosting(session.ego_controller()->options(), *session.run().resolved().ego_controller);
}

// `ecovil serve --ego-controller cav-q / cav-fuel` (issue 22): the session hosts the ego with that
// controller (its name), hosted as the headless run hosts that kind (cav-q reads the vehicles
// ahead).
TEST(SessionRun, HostsACavQAndACavFuelEgo) {
  const std::pair<const char*, core::DriverKind> kinds[] = {
      {"cav", core::DriverKind::kConnectedAutomated},
      {"cav-q", core::DriverKind::kConnectedAutomatedQueue},
      {"cav-fuel", core::DriverKind::kConnectedAutomatedFuel}};
  for (const auto& [text, kind] : kinds) {
    const EgoControllerMode mode = ParseEgoControllerMode(text);
    EXPECT_STREQ(ToString(mode), text);
    ResolvedSession rs = Resolve(ecovil::testing::FreshTestDir("session_run_kind"), mode);
    rs.options.write_outputs = false;
    EXPECT_EQ(rs.scenario.ego_kind, kind) << text;
    Session session(rs.scenario, rs.options);
    ASSERT_NE(session.ego_controller(), nullptr) << text;
    EXPECT_EQ(session.ego_controller()->controller().name(), text);
    ExpectSameHosting(session.ego_controller()->options(),
                      *session.run().resolved().ego_controller);
  }
  EXPECT_THROW((void)ParseEgoControllerMode("cav-x"), std::invalid_argument);
}

// Before the first accepted sample (no car bound yet, or the operator's confirmation pending) the
// reference tells the car to stand, also once the start signal is green (vil-short: at 4 s): a car
// that followed the plan before its binding would roll off the start pose it must arm at
// (issue 21).
TEST(SessionRun, TheReferenceHoldsTheCarUntilItsFirstSampleIsAccepted) {
  ResolvedSession rs = Resolve(ecovil::testing::FreshTestDir("session_run_hold"));
  rs.options.write_outputs = false;
  Session session(rs.scenario, rs.options);
  int references = 0;
  for (int k = 0; k < 80; ++k) {  // 8 s at 10 Hz: the start signal turns green at 4 s
    const std::int64_t now = 1'000'000'000LL + k * 100'000'000LL;
    session.Tick({static_cast<std::uint64_t>(k), now, now, {}});
    EXPECT_EQ(session.ego_action(), EgoAction::kWaiting) << k;
    if (!session.has_reference()) continue;
    ++references;
    const bridge::EgoReference& r = session.reference();
    EXPECT_EQ(r.mode, bridge::ReferenceMode::kStopping) << k;
    EXPECT_EQ(r.speed_mps, 0.0) << k;
    EXPECT_LE(r.accel_mps2, 0.0) << k;
    for (const bridge::TrajectoryPoint& p : r.trajectory) EXPECT_EQ(p.speed_mps, 0.0) << k;
  }
  EXPECT_GT(references, 40) << "the session published no reference to hold the car with";
}

TEST(SessionRun, WritesTheGzippedFcdTheScenarioAsksFor) {
  const std::string dir = ecovil::testing::FreshTestDir("session_run_gzip");
  ResolvedSession rs = Resolve(dir);
  rs.scenario.output.fcd_gzip = true;
  Session session(rs.scenario, rs.options);
  TickWithoutCar(session, 20);
  (void)session.Finish();
  EXPECT_TRUE(fs::exists(dir + "/fcd.xml.gz"));
  EXPECT_FALSE(fs::exists(dir + "/fcd.xml"));
  EXPECT_TRUE(fs::exists(dir + "/summary.json"));
}

TEST(SessionRun, WritesSummaryJsonOnlyAfterSumoClosedItsFiles) {
  const std::string dir = ecovil::testing::FreshTestDir("session_run_order");
  ResolvedSession rs = Resolve(dir);
  Session session(rs.scenario, rs.options);
  TickWithoutCar(session, 20);
  const experiment::RunResult r = session.Finish();
  // The session still exists: SUMO must have closed its outputs in Finish, before summary.json.
  ASSERT_TRUE(fs::exists(dir + "/summary.json"));
  EXPECT_THAT(Read(dir + "/fcd.xml"), ::testing::HasSubstr("</fcd-export>"));
  EXPECT_THAT(Read(dir + "/tripinfo.xml"), ::testing::HasSubstr("</tripinfos>"));
  EXPECT_EQ(r.steps, 20);
  EXPECT_TRUE(session.Done());
  EXPECT_EQ(session.Finish().steps, 20);  // a second Finish: the same result, nothing rewritten
  // The ego's reference controller is counted with the run's controllers (summary.json).
  const std::string summary = Read(dir + "/summary.json");
  EXPECT_THAT(summary, ::testing::HasSubstr("\"controllers\""));
  EXPECT_THAT(summary, ::testing::HasSubstr("\"spat_exhausted_steps\""));
}

TEST(SessionRun, ADeferredSessionRemovesAPreviousRunsOutputs) {
  const std::string dir = ecovil::testing::FreshTestDir("session_run_defer");
  fs::create_directories(dir);
  for (const char* f : {"summary.json", "summary.txt", "trajectories.csv", "config.json"})
    std::ofstream(dir + "/" + f) << "from an earlier run\n";
  std::ofstream(dir + "/notes.txt") << "the user's\n";
  ResolvedSession rs = Resolve(dir);
  rs.options.write_outputs = false;  // `serve --defer-run-outputs`
  Session session(rs.scenario, rs.options);
  for (const char* f : {"summary.json", "summary.txt", "trajectories.csv", "config.json"})
    EXPECT_FALSE(fs::exists(dir + "/" + f)) << f << " would sit beside the new recording";
  EXPECT_TRUE(fs::exists(dir + "/notes.txt"));
  TickWithoutCar(session, 5);
  (void)session.Finish();
  EXPECT_FALSE(fs::exists(dir + "/summary.json"));
}

}  // namespace
}  // namespace ecovil::vil
