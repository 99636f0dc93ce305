// The replan log (plans.csv, experiment/recorder.h): a CAV run records every replan of its
// planner with the selected windows and the planned entering times, and the log changes nothing.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "experiment/recorder.h"
#include "experiment/run.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

namespace fs = std::filesystem;

core::Scenario CavPeachtree() {
  core::Scenario sc =
      core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml");
  sc.ego_kind = core::DriverKind::kConnectedAutomated;
  return sc;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// plans.csv as rows of column -> value.
std::vector<std::map<std::string, std::string>> ReadPlans(const std::string& path) {
  std::istringstream in(ecovil::testing::ReadText(path));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = Split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = Split(line);
    EXPECT_EQ(f.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

TEST(PlansLog, ACavRunRecordsEveryReplanWithItsWindowsAndEnteringTimes) {
  const core::Scenario sc = CavPeachtree();
  RunOptions opt;
  opt.run_dir = ecovil::testing::FreshTestDir("plans_log_cav");
  opt.plot = false;
  const RunResult r = RunScenario(sc, opt);
  ASSERT_TRUE(r.IntegrityOk());
  const std::string path = opt.run_dir + "/plans.csv";
  ASSERT_TRUE(fs::exists(path));
  const std::string text = ecovil::testing::ReadText(path);
  EXPECT_EQ(text.substr(0, text.find('\n') + 1), kPlansHeader);

  const auto rows = ReadPlans(path);
  std::set<std::string> replan_times, signals;
  int windows = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    ASSERT_EQ(row.at("vehicle_id"), "ego");  // the only hosted vehicle
    EXPECT_EQ(row.at("kind"), "cav");
    replan_times.insert(row.at("time_s"));
    const bool last_of_replan =
        i + 1 == rows.size() || rows[i + 1].at("time_s") != row.at("time_s");
    if (row.at("point_kind") == "signal") {
      ASSERT_FALSE(last_of_replan) << "a replan ends with its end point, row " << i;
      signals.insert(row.at("signal_id"));
      const double start = std::stod(row.at("window_start_s"));
      const double end = std::stod(row.at("window_end_s"));
      EXPECT_LT(start, end);
      if (row.at("source") == "solution") {
        // A solved plan enters each signal within its selected (usable) window.
        const double t = std::stod(row.at("t_enter_s"));
        EXPECT_GE(t, start - 1e-3) << "row " << i;
        EXPECT_LE(t, end + 1e-3) << "row " << i;
        EXPECT_GE(t, std::stod(row.at("time_s")));
        ++windows;
      }
    } else {
      EXPECT_TRUE(last_of_replan) << "row " << i;
      EXPECT_THAT(row.at("point_kind"),
                  ::testing::AnyOf("stop_sign", "virtual_point", "stop_line"));
      if (!row.at("t_enter_s").empty()) {
        EXPECT_EQ(row.at("t_enter_s"), row.at("final_time_s"));
      }
    }
  }
  // A replan every control step (100 ms) while the ego drives with its planner.
  EXPECT_GT(replan_times.size(), 500u);
  EXPECT_GT(windows, 100);
  EXPECT_THAT(signals, ::testing::IsSupersetOf({"s1", "s2", "s3", "s4"}));
}

TEST(PlansLog, ACavFuelRunLogsTheRefinedPlanItDrives) {
  // The same start state: cav's and cav-fuel's first replans share the analytic plan, which
  // cav-fuel refines (docs/planner-fuel.md E27) and tracks, so its logged entering times differ.
  std::map<std::string, std::vector<std::map<std::string, std::string>>> first;
  for (const core::DriverKind kind :
       {core::DriverKind::kConnectedAutomated, core::DriverKind::kConnectedAutomatedFuel}) {
    core::Scenario sc = CavPeachtree();
    sc.ego_kind = kind;
    sc.max_duration_s = 5.0;
    RunOptions opt;
    opt.run_dir = ecovil::testing::FreshTestDir(std::string("plans_log_") + core::ToString(kind));
    opt.plot = false;
    (void)RunScenario(sc, opt);  // cut short: the ego does not arrive (no integrity verdict)
    const auto rows = ReadPlans(opt.run_dir + "/plans.csv");
    ASSERT_FALSE(rows.empty());
    for (const auto& row : rows) {
      if (row.at("time_s") != rows.front().at("time_s")) break;
      first[core::ToString(kind)].push_back(row);
    }
  }
  const auto& cav = first.at("cav");
  const auto& fuel = first.at("cav-fuel");
  ASSERT_EQ(cav.size(), fuel.size());
  double max_diff_s = 0.0, max_diff_mps = 0.0;
  for (std::size_t i = 0; i < cav.size(); ++i) {
    EXPECT_EQ(cav[i].at("point_m"), fuel[i].at("point_m"));
    EXPECT_EQ(cav[i].at("final_time_s"), fuel[i].at("final_time_s"));
    max_diff_s = std::max(max_diff_s, std::abs(std::stod(cav[i].at("t_enter_s")) -
                                               std::stod(fuel[i].at("t_enter_s"))));
    max_diff_mps = std::max(max_diff_mps, std::abs(std::stod(cav[i].at("v_enter_mps")) -
                                                   std::stod(fuel[i].at("v_enter_mps"))));
  }
  EXPECT_GT(std::max(max_diff_s, max_diff_mps), 0.01) << max_diff_s << " s, " << max_diff_mps;
}

TEST(PlansLog, TurningItOffWritesNoPlansAndTheSameResults) {
  const core::Scenario on = CavPeachtree();
  core::Scenario off = on;
  off.output.plans = false;
  RunOptions a, b;
  a.run_dir = ecovil::testing::FreshTestDir("plans_log_on");
  b.run_dir = ecovil::testing::FreshTestDir("plans_log_off");
  a.plot = b.plot = false;
  (void)RunScenario(on, a);
  (void)RunScenario(off, b);
  EXPECT_TRUE(fs::exists(a.run_dir + "/plans.csv"));
  EXPECT_FALSE(fs::exists(b.run_dir + "/plans.csv"));
  EXPECT_EQ(ecovil::testing::ReadText(a.run_dir + "/trajectories.csv"),
            ecovil::testing::ReadText(b.run_dir + "/trajectories.csv"));
}

// The figures of `ecovil run` draw what the CAV ego planned: timespace.json (what
// tools/plot_timespace.py drew) lists the selected windows, planned entering times and V2I onsets
// of every signal, run_panels.json the planned against the driven entering speeds.
TEST(PlansLog, TheFiguresOfACavRunShowItsWindowsAndEnteringTimes) {
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const core::Scenario sc = CavPeachtree();
  RunOptions opt;
  opt.run_dir = ecovil::testing::FreshTestDir("plans_log_plots");
  opt.plot = true;
  (void)RunScenario(sc, opt);
  const auto read = [&](const std::string& name) {
    return ecovil::testing::ReadText(opt.run_dir + "/" + name);
  };
  ASSERT_TRUE(fs::exists(opt.run_dir + "/timespace.json")) << read("plot.log");
  EXPECT_THAT(read("timespace.svg"), ::testing::EndsWith("</svg>\n"));
  EXPECT_TRUE(fs::exists(opt.run_dir + "/timespace.png"));
  const auto drawn = nlohmann::json::parse(read("timespace.json"));
  EXPECT_EQ(drawn["ego_kind"], "cav");
  std::set<std::string> with_window, with_entry, with_onset;
  for (const auto& w : drawn["windows"]) {
    EXPECT_LT(w["start_s"].get<double>(), w["end_s"].get<double>());
    with_window.insert(w["signal"].get<std::string>());
  }
  for (const auto& e : drawn["entering_times"]) with_entry.insert(e["signal"].get<std::string>());
  for (const auto& o : drawn["v2i_onsets"]) {
    // Seen first within the V2I range (300 m) of its stop line.
    EXPECT_LE(o["signal_position_m"].get<double>() - o["ego_s_m"].get<double>(),
              sc.v2i_range_m + 1e-6);
    with_onset.insert(o["signal"].get<std::string>());
  }
  const std::set<std::string> all{"start", "s1", "s2", "s3", "s4"};
  EXPECT_EQ(with_window, all);
  EXPECT_EQ(with_entry, all);
  EXPECT_EQ(with_onset, all);
  EXPECT_FALSE(drawn["planned_paths"].empty());
  EXPECT_GT(drawn["measurement_window"]["ego_end_s"].get<double>(),
            drawn["measurement_window"]["start_s"].get<double>());
  const auto panels = nlohmann::json::parse(read("run_panels.json"));
  ASSERT_EQ(panels["ego"]["planned_vs_driven"].size(), all.size()) << read("plot_run.log");
  for (const auto& p : panels["ego"]["planned_vs_driven"]) {
    EXPECT_TRUE(p["planned_at_onset_mps"].is_number()) << p.dump();
    EXPECT_TRUE(p["driven_mps"].is_number()) << p.dump();
  }
}

}  // namespace
}  // namespace ecovil::experiment
