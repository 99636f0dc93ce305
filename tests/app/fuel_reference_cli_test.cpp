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
      table};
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
  // On the four planner-only cases the cav-fuel plan is never above the acceleration-optimal one
  // (measured: equal on 'upstream', where the departure rule keeps the analytic plan from rest,
  // 1.8 / 1.2 / 0.4 points below on the other three), and below it on at least one.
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
    if (cav_fuel < plan - 0.1) ++below;
    ++cases;
  }
  EXPECT_EQ(cases, 4);
  EXPECT_GE(below, 1);
}

}  // namespace
