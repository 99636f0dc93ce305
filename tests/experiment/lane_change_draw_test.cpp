// The humans' lane-changing terms (issue 20): drawn per driver after the car-following terms from
// the same seeded stream, bounded, and listed in config.json on a road with several lanes only.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "core/scenario.h"
#include "experiment/run.h"

namespace ecovil::experiment {
namespace {

core::Scenario Peachtree(const std::vector<std::string>& overrides = {}) {
  return core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml",
                            overrides);
}

TEST(LaneChangeDraw, TermsAreBoundedSeededAndLeaveTheCarFollowingTermsAsTheyWere) {
  const auto one = core::DrawHumanDrivers(Peachtree());
  const auto two =
      core::DrawHumanDrivers(Peachtree({"road.lanes=2", "traffic.lane_change.speed_gain=3",
                                        "traffic.human_heterogeneity.lc_speed_gain_sd=1"}));
  ASSERT_EQ(one.size(), two.size());
  ASSERT_EQ(one.size(), 14u);
  std::set<double> gains;
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].speed_factor, two[i].speed_factor);
    EXPECT_EQ(one[i].cc0_m, two[i].cc0_m);
    EXPECT_EQ(one[i].cc1_s, two[i].cc1_s);
    // Defaults: mean 1, sd 0.3 / 0.3 / 0.15 truncated at 2 sd; cooperative at most 1.
    EXPECT_GE(one[i].lc_speed_gain, 0.4);
    EXPECT_LE(one[i].lc_speed_gain, 1.6);
    EXPECT_GE(one[i].lc_keep_right, 0.4);
    EXPECT_LE(one[i].lc_keep_right, 1.6);
    EXPECT_GE(one[i].lc_cooperative, 0.7);
    EXPECT_LE(one[i].lc_cooperative, 1.0);
    // Mean 3, sd 1: within [1, 5].
    EXPECT_GE(two[i].lc_speed_gain, 1.0);
    EXPECT_LE(two[i].lc_speed_gain, 5.0);
    gains.insert(two[i].lc_speed_gain);
  }
  EXPECT_GT(gains.size(), 10u) << "the drivers do not differ";
  // Another seed, other drivers; the same seed, the same ones.
  const auto other = core::DrawHumanDrivers(Peachtree({"seed=2"}));
  EXPECT_NE(other[0].lc_speed_gain, one[0].lc_speed_gain);
  EXPECT_EQ(core::DrawHumanDrivers(Peachtree())[0].lc_speed_gain, one[0].lc_speed_gain);
}

TEST(LaneChangeDraw, ConfigJsonListsTheTermsOnlyOnSeveralLanes) {
  const auto drivers = [](const core::Scenario& sc) {
    return nlohmann::json::parse(ResolvedConfigJson(sc, RunOptions{}, "test", std::nullopt))
        .at("derived")
        .at("human_drivers");
  };
  const auto one = drivers(Peachtree());
  EXPECT_FALSE(one.at(0).contains("lc_speed_gain"));
  const core::Scenario sc = Peachtree({"road.lanes=2"});
  const auto two = drivers(sc);
  ASSERT_TRUE(two.at(0).contains("lc_speed_gain"));
  EXPECT_DOUBLE_EQ(two.at(0).at("lc_keep_right").get<double>(),
                   core::DrawHumanDrivers(sc).at(0).lc_keep_right);
  EXPECT_TRUE(two.at(0).contains("lc_cooperative"));
}

}  // namespace
}  // namespace ecovil::experiment
