// The one function that checks and applies a run's overrides (`ecovil run` / `bench`, the Python
// run_scenario, the sweep workers through `ecovil run`).

#include "core/run_overrides.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/config_error.h"

namespace ecovil::core {
namespace {

using ::testing::HasSubstr;

const std::string kSynthetic = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml";

std::string ErrorOf(const RunOverrides& o, OverrideNaming naming = OverrideNaming::kCommandLine) {
  try {
    CheckRunOverrides(o, "ecovil bench", naming);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RunOverrides, RefusesNanAndOutOfRangeV2iRangeNamingTheOption) {
  RunOverrides o;
  o.v2i_range_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorOf(o), "ecovil bench: --v2i-range: nan is not a number in 0 .. 10000");
  o.v2i_range_m = -1.0;
  EXPECT_THAT(ErrorOf(o), HasSubstr("--v2i-range: -1 is not"));
  o.v2i_range_m = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf(o), HasSubstr("--v2i-range: inf is not"));
  EXPECT_THAT(ErrorOf(o, OverrideNaming::kPython), HasSubstr("ecovil bench: v2i_range_m: inf"));
  o.v2i_range_m = 10000.0;
  EXPECT_EQ(ErrorOf(o), "");
}

TEST(RunOverrides, RefusesSeedsOutsideSumosRangeUnknownControllersAndBothAutomatedOptions) {
  RunOverrides seed;
  seed.seed = static_cast<long long>(kMaxSeed) + 1;
  EXPECT_THAT(ErrorOf(seed), HasSubstr("--seed: 2147483648 is not in 0 .. 2147483647"));
  seed.seed = -1;
  EXPECT_THAT(ErrorOf(seed, OverrideNaming::kPython), HasSubstr("seed: -1 is not"));
  RunOverrides ego;
  ego.ego_controller = "pilot";
  EXPECT_THAT(ErrorOf(ego), HasSubstr("--ego-controller: unknown controller 'pilot'"));
  RunOverrides both;
  both.no_automated = true;
  both.automated_ids = std::vector<int>{1};
  EXPECT_THAT(ErrorOf(both), HasSubstr("--no-automated: excludes --automated-ids"));
}

TEST(RunOverrides, AppliesEveryOverrideAndTheSetListThenValidates) {
  RunOverrides o;
  o.seed = 7;
  o.ego_controller = "cav-q";
  o.v2i_range_m = 250.0;
  o.automated_ids = std::vector<int>{1, 11};
  o.set = {"controllers.stop_sign_wait_s=1.5"};
  const Scenario sc = LoadScenarioWithOverrides(kSynthetic, o, "test");
  EXPECT_EQ(sc.seed, 7u);
  EXPECT_EQ(sc.ego_kind, DriverKind::kConnectedAutomatedQueue);
  EXPECT_EQ(sc.v2i_range_m, 250.0);
  EXPECT_EQ(sc.automated_ids, (std::vector<int>{1, 11}));
  EXPECT_EQ(sc.controllers.stop_sign_wait_s, 1.5);
  RunOverrides none;
  none.no_automated = true;
  EXPECT_TRUE(LoadScenarioWithOverrides(kSynthetic, none, "test").automated_ids.empty());
  // An id that is not a virtual vehicle: the scenario's own check after the overrides.
  RunOverrides bad_id;
  bad_id.automated_ids = std::vector<int>{99};
  EXPECT_THROW((void)LoadScenarioWithOverrides(kSynthetic, bad_id, "test"), ConfigError);
  // A --set value the loader refuses (NaN) names the key.
  RunOverrides set_nan;
  set_nan.set = {"controllers.v2i_range_m=nan"};
  EXPECT_THROW((void)LoadScenarioWithOverrides(kSynthetic, set_nan, "test"), ConfigError);
}

}  // namespace
}  // namespace ecovil::core
