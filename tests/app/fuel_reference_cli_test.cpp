// `ecovil reference --fuel` end to end on Peachtree (issue 14): the headless CAV run, the recorded
// replans and the Ipopt fuel optimum of every one of them, with the fuel-gap table it writes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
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
}

}  // namespace
