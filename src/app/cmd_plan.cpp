// `ecovil plan --out DIR`: the planner-only regression case (SCENARIOS.md). From rest at s = 0,
// t = 0 on the synthetic route's four signals with the stop sign at 1500 m, for the four reference
// tunings of PLANNER.md: prints a table, writes plan.csv / plan.json (entering times, entering
// speeds, windows, arrival time, cost per tuning), plan_trajectory.csv, and two PNGs through
// tools/plot_plan.py (skipped with a warning if python3 / matplotlib is missing).

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli_checks.h"
#include "app/command.h"
#include "core/build_info.h"
#include "core/file_io.h"
#include "core/install_paths.h"
#include "core/process.h"
#include "planner/planner.h"

namespace ecovil::app {
namespace {

namespace fs = std::filesystem;
using planner::PeriodicTiming;

// Built-in defaults: the synthetic route (SCENARIOS.md) and the reference tunings (PLANNER.md).
struct PlanCase {
  std::vector<PeriodicTiming> signals = {{300.0, 90.0, 57.0, 46.0, 5.0},
                                         {600.0, 90.0, 47.0, 46.0, 5.0},
                                         {900.0, 90.0, 73.0, 46.0, 5.0},
                                         {1200.0, 90.0, 59.0, 46.0, 5.0}};
  double stop_sign_m = 1500.0;
  double speed_limit_mps = 17.8;
  double v2i_range_m = 1500.0;  // all four signals connected
  struct Tuning {
    double r_des, dt_des_s, dt_fea_s;
    const char* label;
  };
  std::vector<Tuning> tunings = {{0.9, 5.0, 2.0, "upstream traffic"},
                                 {0.9, 1.0, 2.0, "upstream and downstream traffic"},
                                 {0.9, 5.0, 20.0, "no traffic"},
                                 {0.7, 5.0, 20.0, "low speed, no traffic"}};
};

int CmdPlan(int argc, char** argv) {
  CLI::App cli{
      "Planner-only regression case: plan from rest on the synthetic route for the four reference "
      "tunings."};
  std::string out_dir;
  bool no_plot = false;
  double sample_s = 0.25;
  PlanCase pc;
  cli.add_option("--out", out_dir, "output directory (created)")->required()->check(OutputDir());
  cli.add_option("--v2i-range-m", pc.v2i_range_m, "V2I range [m]")
      ->check(Finite())
      ->check(CLI::Range(0.0, 1e5));
  cli.add_option("--speed-limit-mps", pc.speed_limit_mps, "speed limit [m/s]")
      ->check(Finite())
      ->check(CLI::Range(1.0, 60.0));
  cli.add_option("--stop-sign-m", pc.stop_sign_m, "stop sign position [m]")
      ->check(Finite())
      ->check(CLI::Range(1.0, 1e5));
  cli.add_option("--sample-s", sample_s, "trajectory sampling period [s]")
      ->check(Finite())
      ->check(CLI::Range(0.01, 10.0));
  cli.add_flag("--no-plot", no_plot, "do not call tools/plot_plan.py");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  fs::create_directories(out_dir);

  planner::SignalPreview preview;
  for (const auto& s : pc.signals)
    (void)planner::AddSignal(preview, planner::MakePeriodicSpat(s, 0.0));

  nlohmann::json doc;
  doc["case"] = "planner-only regression (SCENARIOS.md): from rest at s = 0, t = 0";
  doc["ecovil_version"] = core::build::kVersion;
  doc["git_revision"] = core::BuildRevisionText();
  nlohmann::json route;
  route["stop_sign_m"] = pc.stop_sign_m;
  route["speed_limit_mps"] = pc.speed_limit_mps;
  route["v2i_range_m"] = pc.v2i_range_m;
  for (const auto& s : pc.signals)
    route["signals"].push_back({{"position_m", s.position_m},
                                {"cycle_s", s.cycle_s},
                                {"green_onset_s", s.green_onset_s},
                                {"green_s", s.green_s},
                                {"amber_s", s.amber_s}});
  doc["route"] = route;

  std::ostringstream csv;  // each output written whole at the end (core::WriteFileAtomic)
  csv << "tuning,r_des,dt_des_s,dt_fea_s,point,position_m,t_des_s,selected_lo_s,selected_hi_s,t_"
         "min_n_s,"
         "t_max_n_s,t_enter_s,v_enter_mps,v_segment_min_mps,v_segment_peak_mps,arrival_time_s,cost_"
         "m2ps3,"
         "status,source\n";
  std::ostringstream traj;
  traj << "tuning,t_s,s_m,v_mps,a_mps2\n";

  std::printf("%-2s %-5s %-6s %-6s | %-13s %-11s | %-33s | %-27s | %-8s %-8s %-5s\n", "#", "r_des",
              "dt_des", "dt_fea", "status", "source", "t_enter,1..4 [s]", "v_enter,1..4 [m/s]",
              "t_f [s]", "cost", "iter");
  int index = 0;
  bool all_usable = true;
  for (const auto& tu : pc.tunings) {
    planner::PlannerOptions o;
    o.v2i_range_m = pc.v2i_range_m;
    o.speed_limit_mps = pc.speed_limit_mps;
    o.r_des = tu.r_des;
    o.dt_des_s = tu.dt_des_s;
    o.dt_fea_s = tu.dt_fea_s;
    planner::Planner pl(o);
    const planner::PlanResult r = pl.Plan({0.0, 0.0, 0.0}, preview, pc.stop_sign_m, std::nullopt);
    const int n = r.selection.num_signals;
    const double t_f = r.timing.t_enter_s[n];
    all_usable = all_usable && r.num_segments > 0;

    nlohmann::json jt;
    jt["tuning"] = index;
    jt["label"] = tu.label;
    jt["r_des"] = tu.r_des;
    jt["dt_des_s"] = tu.dt_des_s;
    jt["dt_fea_s"] = tu.dt_fea_s;
    jt["status"] = std::string(core::ToString(r.status));
    jt["timing_status"] = std::string(core::ToString(r.timing_status));
    jt["source"] = planner::ToString(r.source);
    jt["cost_m2ps3"] = r.timing.cost;
    jt["arrival_time_s"] = t_f;
    jt["newton_iterations"] = r.timing.iterations;
    jt["speed_violation_mps"] = r.timing.speed_violation_mps;
    jt["speed_guard_active"] = r.timing.speed_guard_active;
    jt["a_ref_mps2"] = r.a_ref_mps2;
    for (int i = 0; i <= n; ++i) {
      const bool signal = i < n;
      nlohmann::json e;
      e["position_m"] = r.selection.problem.position_m[i];
      e["t_des_s"] = r.selection.t_des_s[i];
      e["t_enter_s"] = r.timing.t_enter_s[i];
      e["v_enter_mps"] = r.timing.v_enter_mps[i];
      e["v_segment_min_mps"] = r.timing.v_min_mps[i];
      e["v_segment_peak_mps"] = r.timing.v_peak_mps[i];
      if (signal) {
        e["selected_window_s"] = {r.selection.selected[i].start_s, r.selection.selected[i].end_s};
        e["feasible_window_s"] = {r.selection.problem.t_min_s[i], r.selection.problem.t_max_s[i]};
        e["e3_window_s"] = {r.selection.t_min_s[i], r.selection.t_max_s[i]};
      }
      jt[signal ? "signals" : "end_point"].push_back(e);
      char line[512];
      std::snprintf(
          line, sizeof line,
          "%d,%.2f,%.1f,%.1f,%s,%.3f,%.4f,%s,%s,%s,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f,%s,%s\n", index,
          tu.r_des, tu.dt_des_s, tu.dt_fea_s, signal ? std::to_string(i + 1).c_str() : "end",
          r.selection.problem.position_m[i], r.selection.t_des_s[i],
          signal ? std::to_string(r.selection.selected[i].start_s).c_str() : "",
          signal ? std::to_string(r.selection.selected[i].end_s).c_str() : "",
          signal ? std::to_string(r.selection.problem.t_min_s[i]).c_str() : "",
          signal ? std::to_string(r.selection.problem.t_max_s[i]).c_str() : "",
          r.timing.t_enter_s[i], r.timing.v_enter_mps[i], r.timing.v_min_mps[i],
          r.timing.v_peak_mps[i], t_f, r.timing.cost, std::string(core::ToString(r.status)).c_str(),
          planner::ToString(r.source));
      csv << line;
    }
    doc["tunings"].push_back(jt);
    for (int k = 0; r.num_segments > 0; ++k) {
      const double t = std::min(k * sample_s, t_f);
      const planner::TrajectoryPoint p = planner::EvaluateTrajectory(r, t);
      char line[160];
      std::snprintf(line, sizeof line, "%d,%.3f,%.4f,%.4f,%.5f\n", index, t, p.s_m, p.v_mps,
                    p.a_mps2);
      traj << line;
      if (t >= t_f) break;
    }

    std::string times, speeds;
    for (int i = 0; i < n; ++i) {
      char b[32];
      std::snprintf(b, sizeof b, "%7.2f ", r.timing.t_enter_s[i]);
      times += b;
      std::snprintf(b, sizeof b, "%6.2f ", r.timing.v_enter_mps[i]);
      speeds += b;
    }
    std::printf("%-2d %-5.2f %-6.1f %-6.1f | %-13s %-11s | %-33s | %-27s | %-8.2f %-8.4f %-5d\n",
                index, tu.r_des, tu.dt_des_s, tu.dt_fea_s,
                std::string(core::ToString(r.status)).c_str(), planner::ToString(r.source),
                times.c_str(), speeds.c_str(), t_f, r.timing.cost, r.timing.iterations);
    if (r.status != core::SolveStatus::kSolved)
      std::printf(
          "   note: tuning %d: %s (speed bound violated by %.3f m/s; commanded speed is clamped)\n",
          index, std::string(core::ToString(r.status)).c_str(), r.timing.speed_violation_mps);
    ++index;
  }
  core::WriteFileAtomic((fs::path(out_dir) / "plan.csv").string(), csv.str());
  core::WriteFileAtomic((fs::path(out_dir) / "plan_trajectory.csv").string(), traj.str());
  core::WriteFileAtomic((fs::path(out_dir) / "plan.json").string(), doc.dump(2) + "\n");
  std::printf("wrote %s/plan.csv, plan.json, plan_trajectory.csv\n", out_dir.c_str());

  if (!no_plot) {
    const fs::path script = core::ToolScript("plot_plan.py");
    std::fflush(stdout);
    const core::ProcessResult pr =
        fs::exists(script)
            ? core::RunProcess({core::build::kPython, script.string(), "--dir", out_dir})
            : core::ProcessResult{};
    if (!pr.ok())
      std::fprintf(stderr,
                   "ecovil plan: warning: plots not written (%s exited with %d%s; needs python3 "
                   "with matplotlib)\n",
                   script.string().c_str(), pr.exit_code,
                   pr.error.empty() ? "" : (", " + pr.error).c_str());
  }
  return all_usable ? 0 : 1;
}

const CommandRegistrar kRegistrar{
    "plan", "planner-only regression case (entering times, speeds, cost, plots)", &CmdPlan};

}  // namespace
}  // namespace ecovil::app
