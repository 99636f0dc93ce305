// `ecovil reference --fuel` end to end on Peachtree (issue 14): the headless CAV run, the recorded
// replans and the Ipopt fuel optimum of every one of them, with the fuel-gap table it writes; and
// (issue 22) the cav-fuel plan of every case next to the acceleration-optimal one, over the
// replans of a cav run and of a cav-fuel run.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "core/process.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(FuelReferenceCli, EveryPeachtreeReplanHasAFuelOptimumAndTheTableSaysSo) {
  const std::string dir = ecovil::testing::FreshTestDir("fuel_reference_cli");
  std::filesystem::create_directories(dir);
  const std::string table = dir + "/fuel_gap.json";
  ecovil::core::ProcessOptions po;
  po.log_path = dir + "/log.txt";
  const std::vector<std::string> args = {
      ECOVIL_EXE,
      "reference",
      "--fuel",
      "--fuel-period",
      "10",
      "--fuel-scenario",
      std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml",
      "--fuel-out",
      dir + "/runs",
      "--fuel-table",
      table,
      "--fuel-profiles",
      dir + "/profiles"};
  const auto r = ecovil::core::RunProcess(args, po);
  ASSERT_TRUE(r.started) << r.error;
  const std::string log = ecovil::testing::ReadText(po.log_path);
  // Before the clip of the polynomial at 0 was smoothed, the replan at t = 120 s (it brakes through
  // -0.43 m/s^2 above v_c, then waits at v = 0) ended Restoration_Failed and the command exited 1.
  EXPECT_EQ(r.exit_code, 0) << log;
  EXPECT_THAT(log, HasSubstr("peachtree t=120.1 s"));
  EXPECT_THAT(log, HasSubstr("(0 Ipopt failures)"));
  EXPECT_THAT(log, Not(HasSubstr("Restoration_Failed")));
  // Where the fuel goes: Peachtree's last replans end at the stop sign, the others free.
  EXPECT_THAT(log, HasSubstr("where the fuel goes"));
  EXPECT_THAT(log, HasSubstr("  stop-ending, "));
  EXPECT_THAT(log, HasSubstr("  free-ending, "));
  const std::string json = ecovil::testing::ReadText(table);
  EXPECT_THAT(json, HasSubstr("\"route\": \"peachtree\""));
  EXPECT_THAT(json, HasSubstr("\"ok\": true"));
  EXPECT_THAT(json, Not(HasSubstr("\"ok\": false")));
  EXPECT_THAT(json, HasSubstr("\"plan_accel_g\": "));
  EXPECT_THAT(json, HasSubstr("\"optimum_fuel_cut_s\": "));

  // cav-fuel (issue 22): a column of its own, the replans of a cav-fuel run beside the cav run's,
  // and the controller's refinement of every cav-fuel replan equal to the replay.
  EXPECT_THAT(log, HasSubstr("cavfuel[g]"));
  EXPECT_THAT(log, HasSubstr("headless cav-fuel run"));
  EXPECT_THAT(log, HasSubstr("peachtree[cav-fuel] t=120.1 s"));
  EXPECT_THAT(log, HasSubstr("summary cav-fuel: planner-only cases (4)"));
  EXPECT_THAT(log, HasSubstr("summary cav-fuel: replans of cav-fuel runs"));
  EXPECT_THAT(log, Not(HasSubstr("differs from the controller's")));
  EXPECT_THAT(json, HasSubstr("\"kind\": \"cav-fuel\""));
  EXPECT_THAT(json, HasSubstr("\"kind\": \"cav\""));
  // --fuel-profiles: one profile per case (the first is planner-only 'upstream', from rest).
  const std::string profile = ecovil::testing::ReadText(dir + "/profiles/case00.csv");
  EXPECT_THAT(profile, HasSubstr("# planner-only upstream\nt_s,plan_v_mps,plan_a_mps2,plan_gps,"
                                 "opt_v_mps,opt_a_mps2,opt_gps,cf_v_mps,cf_a_mps2,cf_gps\n"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/profiles/case04.csv"));
  // On the four planner-only cases the cav-fuel plan is below the acceleration-optimal one and
  // within 5 % of the optimum (measured with E28-E30, docs/planner-fuel.md: +1.94 / +1.61 / -0.20 /
  // +0.07 %; before them 'upstream' drove the analytic plan from rest, +7.08 %).
  const std::size_t begin = json.find("\"planner_only\"");
  const std::size_t end = json.find("\"routes\"");
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const std::string planner_only = json.substr(begin, end - begin);
  const std::regex gaps(R"re("gap_pct": (-?[0-9.]+).*?"cav_fuel_gap_pct": (-?[0-9.]+))re");
  int cases = 0, below = 0;
  for (auto it = std::sregex_iterator(planner_only.begin(), planner_only.end(), gaps);
       it != std::sregex_iterator(); ++it) {
    const double plan = std::strtod((*it)[1].str().c_str(), nullptr);
    const double cav_fuel = std::strtod((*it)[2].str().c_str(), nullptr);
    EXPECT_LE(cav_fuel, plan + 1e-4) << (*it)[0].str();
    EXPECT_LT(cav_fuel, 5.0) << (*it)[0].str();
    if (cav_fuel < plan - 0.1) ++below;
    ++cases;
  }
  EXPECT_EQ(cases, 4);
  EXPECT_EQ(below, 4);
}

}  // namespace
