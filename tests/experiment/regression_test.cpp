// Scenario regression goldens: the six cases (both routes x HV/AV/CAV ego, 13 HV downstream, range
// 300 m, seed 1) against tests/golden/<case>/summary.json, failing with the differing fields named.
// Re-bless with `ecovil regress --bless` after an intended change.

#include "experiment/regression.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

namespace fs = std::filesystem;

constexpr auto ReadText = &ecovil::testing::ReadText;

const std::string kGoldenDir = std::string(ECOVIL_SOURCE_DIR) + "/tests/golden";

TEST(RegressionCompare, NamesAFuelChangeBeyondTolerance) {
  const std::string golden = ReadText(kGoldenDir + "/peachtree_hv/summary.json");
  ASSERT_FALSE(golden.empty());
  auto j = nlohmann::ordered_json::parse(golden);
  CaseResult same;
  same.fields = CompareSummaries(golden, golden);
  EXPECT_TRUE(same.passed());
  const double fuel = j["ego"]["fuel_sumo_g"].get<double>();
  j["ego"]["fuel_sumo_g"] = fuel * 1.004;  // within 0.5%
  j["vehicles"][2]["stops"] = j["vehicles"][2]["stops"].get<int>() + 1;
  j["integrity"]["ok"] = false;
  const auto diffs = CompareSummaries(golden, j.dump());
  std::vector<std::string> failing;
  for (const auto& d : diffs) {
    if (!d.within) failing.push_back(d.field);
  }
  EXPECT_EQ(failing, (std::vector<std::string>{"integrity.ok", "vehicles[3].stops"}));
  j["ego"]["fuel_sumo_g"] = fuel * 1.006;
  j["ego"]["travel_time_s"] = j["ego"]["travel_time_s"].get<double>() + 0.6;
  failing.clear();
  for (const auto& d : CompareSummaries(golden, j.dump())) {
    if (!d.within) failing.push_back(d.field);
  }
  EXPECT_EQ(failing, (std::vector<std::string>{"ego.fuel_sumo_g", "ego.travel_time_s",
                                               "integrity.ok", "vehicles[3].stops"}));
}

TEST(RegressionCompare, AMissingVehicleIsADifference) {
  const std::string golden = ReadText(kGoldenDir + "/synthetic_cav/summary.json");
  ASSERT_FALSE(golden.empty());
  auto j = nlohmann::ordered_json::parse(golden);
  j["vehicles"].erase(j["vehicles"].size() - 1);
  bool count_differs = false;
  for (const auto& d : CompareSummaries(golden, j.dump()))
    count_differs |= d.field == "vehicles.count" && !d.within;
  EXPECT_TRUE(count_differs);
}

TEST(RegressionGoldens, AllSixCasesMatchTheirGoldens) {
  RegressionOptions opt;
  opt.source_dir = ECOVIL_SOURCE_DIR;
  opt.golden_dir = kGoldenDir;
  opt.out_dir = ecovil::testing::TestScratchPath("regression_test").string();
  const auto results = RunRegression(opt);
  ASSERT_EQ(results.size(), 6u);
  for (const auto& r : results) {
    EXPECT_TRUE(r.error.empty()) << r.golden_case.name << ": " << r.error;
    EXPECT_FALSE(r.fields.empty()) << r.golden_case.name;
    for (const auto& d : r.failures()) {
      ADD_FAILURE() << r.golden_case.name << ": " << d.field << " golden " << d.golden << " actual "
                    << d.actual << " (tolerance " << d.tolerance << ")";
    }
  }
}

}  // namespace
}  // namespace ecovil::experiment
