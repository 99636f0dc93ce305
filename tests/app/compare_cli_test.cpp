// `ecovil compare` and `ecovil run --baseline` (issue 23) on two real short runs of
// scenarios/synthetic.yaml (hv and cav ego, about 1 s each): the printed numbers are the
// summaries' (fuel_saving_pct, fuel_economy_gain_pct, travel time change, stops) and runs of
// another route, measurement window or virtual vehicle count are refused with exit code 2.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "ecovil_exe.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;
using ecovil::testing::Ecovil;
using ecovil::testing::Outcome;
using ecovil::testing::Read;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kSynthetic = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml";
constexpr double kPctTol = 1e-3;  // the JSON's percentages are rounded to 1e-4

json ReadJson(const std::string& path) { return json::parse(Read(path)); }
void WriteJson(const std::string& path, const json& j) { std::ofstream(path) << j.dump(2); }

class CompareCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(ecovil::testing::FreshTestDir("compare_cli"));
    fs::create_directories(*dir_);
    Run("hv", {"--ego-controller", "hv"});
    Run("cav", {"--ego-controller", "cav"});
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static Outcome Run(const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args{"run",       kSynthetic, "--out", *dir_ + "/" + name,
                                  "--no-plot", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    Outcome o = Ecovil(args, *dir_ + "/" + name + ".log");
    EXPECT_EQ(o.exit_code, 0) << o.output;
    return o;
  }
  static Outcome Compare(const std::string& a, const std::string& b, bool as_json) {
    std::vector<std::string> args{"compare", *dir_ + "/" + a, *dir_ + "/" + b};
    if (as_json) args.emplace_back("--json");
    return Ecovil(args, *dir_ + "/compare_" + a + "_" + b + ".log");
  }
  // A copy of the cav run whose config.json / summary.json `edit` changes.
  static std::string EditedCopy(const std::string& name,
                                const std::function<void(json& config, json& summary)>& edit) {
    const std::string to = *dir_ + "/" + name;
    fs::remove_all(to);
    fs::create_directories(to);
    for (const char* f : {"config.json", "summary.json"})
      fs::copy_file(*dir_ + "/cav/" + f, to + "/" + f);
    json config = ReadJson(to + "/config.json");
    json summary = ReadJson(to + "/summary.json");
    edit(config, summary);
    WriteJson(to + "/config.json", config);
    WriteJson(to + "/summary.json", summary);
    return name;
  }
  static std::string* dir_;
};
std::string* CompareCli::dir_ = nullptr;

std::string Fixed(const char* fmt, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

TEST_F(CompareCli, PrintsEachVehiclesSavingAndTravelTimeFromTheSummaries) {
  const Outcome o = Compare("hv", "cav", true);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const json c = json::parse(o.output);
  const json a = ReadJson(*dir_ + "/hv/summary.json");
  const json b = ReadJson(*dir_ + "/cav/summary.json");
  ASSERT_EQ(c["vehicles"].size(), a["vehicles"].size());
  ASSERT_EQ(a["vehicles"].size(), 14u);  // 13 virtual vehicles and the ego
  for (std::size_t i = 0; i < a["vehicles"].size(); ++i) {
    const json& va = a["vehicles"][i];
    const json& vb = b["vehicles"][i];
    const json& row = c["vehicles"][i];
    SCOPED_TRACE(va["id"].get<std::string>());
    EXPECT_EQ(row["id"], va["id"]);
    EXPECT_EQ(row["kind_baseline"], va["kind"]);
    EXPECT_EQ(row["kind_run"], vb["kind"]);
    for (const auto& [model, key] :
         {std::pair{"midsuv", "fuel_midsuv_g"}, std::pair{"sumo", "fuel_sumo_g"}}) {
      const double fa = va[key].get<double>();
      const double fb = vb[key].get<double>();
      EXPECT_DOUBLE_EQ(row[model]["baseline_g"].get<double>(), fa);
      EXPECT_DOUBLE_EQ(row[model]["run_g"].get<double>(), fb);
      EXPECT_NEAR(row[model]["fuel_saving_pct"].get<double>(), (fa - fb) / fa * 100.0, kPctTol);
      EXPECT_NEAR(row[model]["fuel_economy_gain_pct"].get<double>(), (fa / fb - 1.0) * 100.0,
                  kPctTol);
    }
    EXPECT_NEAR(row["travel_time_change_s"].get<double>(),
                vb["travel_time_s"].get<double>() - va["travel_time_s"].get<double>(), 1e-6);
    EXPECT_EQ(row["stops_baseline"], va["stops"]);
    EXPECT_EQ(row["stops_run"], vb["stops"]);
  }
  EXPECT_EQ(c["ego"], c["vehicles"].back());
  EXPECT_EQ(c["ego"]["kind_baseline"], "hv");
  EXPECT_EQ(c["ego"]["kind_run"], "cav");
  EXPECT_TRUE(c["warnings"].empty());

  // The text's headline holds the same numbers.
  const Outcome t = Compare("hv", "cav", false);
  ASSERT_EQ(t.exit_code, 0) << t.output;
  const double ea = a["ego"]["fuel_midsuv_g"].get<double>();
  const double eb = b["ego"]["fuel_midsuv_g"].get<double>();
  EXPECT_THAT(
      t.output,
      HasSubstr("ego (hv -> cav): MidSUV " + Fixed("%.2f", ea) + " -> " + Fixed("%.2f", eb) +
                " g (fuel_saving_pct " + Fixed("%+.2f", (ea - eb) / ea * 100.0) +
                " %, fuel_economy_gain_pct " + Fixed("%+.2f", (ea / eb - 1.0) * 100.0) + " %)"));
  const double ta = a["ego"]["travel_time_s"].get<double>();
  const double tb = b["ego"]["travel_time_s"].get<double>();
  EXPECT_THAT(t.output, HasSubstr("travel time " + Fixed("%.1f", ta) + " -> " + Fixed("%.1f", tb) +
                                  " s (" + Fixed("%+.1f", tb - ta) + " s); stops " +
                                  std::to_string(a["ego"]["stops"].get<int>()) + " -> " +
                                  std::to_string(b["ego"]["stops"].get<int>())));
}

TEST_F(CompareCli, FlagsASavingBoughtByDrivingMuchSlower) {
  const std::string slow = EditedCopy("cav_slow", [](json&, json& s) {
    for (json& v : s["vehicles"])
      if (v["id"] == "ego") v["travel_time_s"] = v["travel_time_s"].get<double>() + 6.0;
  });
  const Outcome o = Compare("hv", slow, true);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const json c = json::parse(o.output);
  ASSERT_GT(c["ego"]["midsuv"]["fuel_saving_pct"].get<double>(), 0.0);
  EXPECT_TRUE(c["ego"]["saving_bought_by_driving_slower"].get<bool>());
  EXPECT_FALSE(c["vehicles"][0]["saving_bought_by_driving_slower"].get<bool>());
  EXPECT_THAT(Compare("hv", slow, false).output,
              HasSubstr("FLAG: the ego's saving is bought by driving slower"));
  // The real cav run is not flagged.
  EXPECT_THAT(Compare("hv", "cav", false).output, Not(HasSubstr("FLAG")));
}

TEST_F(CompareCli, RefusesAnotherMeasurementWindowOrRoute) {
  const std::string window = EditedCopy("cav_window", [](json& c, json&) {
    c["derived"]["measurement_window"]["end_position_m"] = 1400.0;
  });
  Outcome o = Compare("hv", window, false);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_THAT(o.output,
              HasSubstr(window + "/config.json: derived.measurement_window.end_position_m: 1400"));
  EXPECT_THAT(o.output, HasSubstr("another measurement window"));

  const std::string route = EditedCopy("cav_route", [](json& c, json&) {
    c["derived"]["corridor"]["edges"][2]["length_m"] = 350.0;
  });
  o = Compare("hv", route, false);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_THAT(
      o.output,
      HasSubstr(route + "/config.json: derived.corridor: another route than the baseline's"));
  EXPECT_THAT(o.output, HasSubstr("edges[2].length_m 350"));
}

TEST_F(CompareCli, RefusesAnotherVirtualVehicleCount) {
  Run("cav5", {"--ego-controller", "cav", "--set", "traffic.virtual_vehicles=5"});
  const Outcome o = Compare("hv", "cav5", false);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_THAT(o.output, HasSubstr("scenario.traffic.virtual_vehicles: 5 vs 13"));
  EXPECT_THAT(o.output, HasSubstr("another virtual vehicle count"));
}

TEST_F(CompareCli, WarnsOnAnotherSeed) {
  Run("cav_seed2", {"--ego-controller", "cav", "--seed", "2"});
  const Outcome o = Compare("hv", "cav_seed2", false);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("ecovil compare: warning: another seed (2 vs the baseline's 1)"));
  EXPECT_THAT(o.output, HasSubstr("ego (hv -> cav)"));
}

TEST_F(CompareCli, RunWithBaselinePrintsTheComparisonAfterTheRun) {
  const Outcome o = Run("cav_b", {"--ego-controller", "cav", "--baseline", *dir_ + "/hv"});
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr("baseline (A): " + *dir_ + "/hv (synthetic, ego hv, seed 1)"));
  EXPECT_THAT(o.output, HasSubstr("ego (hv -> cav): MidSUV"));
  // The same numbers as ecovil compare of the two directories.
  const Outcome c = Compare("hv", "cav_b", false);
  const std::string head = c.output.substr(c.output.find("ego (hv"));
  EXPECT_THAT(o.output, HasSubstr(head.substr(0, head.find('\n'))));

  // A baseline that is no run directory, or the run's own, is refused before the run.
  const Outcome missing = Ecovil(
      {"run", kSynthetic, "--out", *dir_ + "/never", "--no-plot", "--baseline", *dir_ + "/nothing"},
      *dir_ + "/never.log");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_THAT(missing.output, HasSubstr(*dir_ + "/nothing/summary.json: cannot read"));
  EXPECT_FALSE(fs::exists(*dir_ + "/never/summary.json"));
  const Outcome own =
      Ecovil({"run", kSynthetic, "--out", *dir_ + "/hv", "--no-plot", "--baseline", *dir_ + "/hv"},
             *dir_ + "/own.log");
  EXPECT_EQ(own.exit_code, 2) << own.output;
  EXPECT_THAT(own.output, HasSubstr("the run's own output directory"));
}

}  // namespace
