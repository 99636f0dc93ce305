// `ecovil run <scenario.yaml>`: one headless corridor run; prints the summary table.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <vector>

#include "app/cli_checks.h"
#include "app/command.h"
#include "app/compare.h"
#include "core/config_error.h"
#include "core/run_overrides.h"
#include "core/scenario.h"
#include "experiment/run.h"

namespace ecovil::app {
namespace {

int CmdRun(int argc, char** argv) {
  CLI::App cli{"Run a corridor scenario headless through SUMO and write its run directory."};
  std::string scenario_file;
  std::string out_dir;
  long long seed = -1;
  std::string ego;
  bool no_plot = false;
  bool quiet = false;
  double v2i_range_m = -1.0;
  std::vector<int> automated_ids;
  bool no_automated = false;
  std::vector<std::string> overrides;
  std::string baseline_dir;
  cli.add_option("scenario", scenario_file, "scenario YAML (e.g. scenarios/peachtree.yaml)")->required();
  cli.add_option("--out", out_dir, "run directory (default: the scenario's output.dir)")
      ->check(OutputDir());
  cli.add_option("--seed", seed, "override the scenario's seed (0 .. 2147483647)")
      ->check(CLI::Range(0LL, static_cast<long long>(core::kMaxSeed)));
  cli.add_option("--ego-controller", ego, "override the ego controller")
      ->check(CLI::IsMember({"hv", "av", "cav", "cav-q", "cav-fuel", "glosa"}));
  auto* v2i_opt = cli.add_option("--v2i-range", v2i_range_m,
                                 "override the V2I range of every connected vehicle [m]")
                      ->check(Finite())
                      ->check(CLI::Range(0.0, core::kMaxV2iRange_m));
  auto* ids_opt =
      cli.add_option("--automated-ids", automated_ids, "virtual vehicles run as AV (range 0) or CAV, e.g. 1 11");
  cli.add_flag("--no-automated", no_automated, "every virtual vehicle is human (overrides the scenario)")
      ->excludes(ids_opt);
  cli.add_option("--set", overrides,
                 "override a scenario key before loading, e.g. --set controllers.av.time_headway_s=0 (repeatable)");
  cli.add_flag("--no-plot", no_plot, "skip the plots (timespace.png, run_panels.png / .svg)");
  cli.add_option(
      "--baseline", baseline_dir,
      "after the run, print its comparison with this run directory (as ecovil compare DIR RUN)");
  cli.add_flag("--quiet", quiet, "print nothing on success (batch workers)");
  sim::GuiOptions gui;
  cli.add_flag("--gui", gui.enabled, "watch the run live in sumo-gui (needs a display; docs/watching-and-reopening.md)");
  cli.add_option("--gui-delay-ms", gui.delay_ms,
                 "wall time per step in the live view [ms] (default 100: real time at 0.1 s steps; 0: fastest)")
      ->check(CLI::Range(0, 10000));
  cli.add_option("--gui-screenshot", gui.screenshot_file, "with --gui: save a screenshot of the view (PNG)");
  cli.add_option("--gui-screenshot-at", gui.screenshot_s,
                 "time of that screenshot [s] (default 60)")
      ->check(Finite())
      ->check(CLI::Range(0.0, 1e6));
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  // One place checks and applies the overrides (CLI11's Range lets nan through): cmd_bench, the
  // Python module and, through this command, the sweep workers share it.
  core::RunOverrides ov;
  if (seed >= 0) ov.seed = seed;
  if (!ego.empty()) ov.ego_controller = ego;
  if (v2i_opt->count() > 0) ov.v2i_range_m = v2i_range_m;
  if (!automated_ids.empty()) ov.automated_ids = automated_ids;
  ov.no_automated = no_automated;
  ov.set = overrides;
  try {
    core::CheckRunOverrides(ov, "ecovil run");
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "ecovil run: error: %s: %s\n", e.key().c_str(), e.problem().c_str());
    return 2;
  }
  const core::Scenario sc = core::LoadScenarioWithOverrides(scenario_file, ov, "ecovil run");
  try {  // before the run, not after it
    if (!baseline_dir.empty())
      CheckComparableRunDir(baseline_dir, out_dir.empty() ? sc.output.dir : out_dir);
  } catch (const CompareError& e) {
    return ErrorExit("run", e);
  }
  experiment::RunOptions opt;
  opt.run_dir = out_dir;
  opt.plot = !no_plot;
  if (!gui.screenshot_file.empty() && !gui.enabled) {
    std::fprintf(stderr, "error: --gui-screenshot needs --gui\n");
    return 2;
  }
  opt.gui = gui;
  for (int i = 0; i < argc; ++i) opt.command_line.emplace_back(argv[i]);
  const auto r = experiment::RunScenario(sc, opt);
  int rc = r.IntegrityOk() ? 0 : 3;
  if (!quiet) {
    std::fflush(stderr);
    std::fputs(experiment::FormatSummaryTable(sc, r).c_str(), stdout);
    // The files this run wrote, as they are on disk (--no-plot, output.fcd, fcd_gzip ...).
    std::string written;
    for (const char* name : experiment::kRunOutputFiles) {
      if (std::string_view(name).find(".log") != std::string_view::npos) continue;
      if (std::filesystem::exists(r.run_dir + "/" + name))
        written += (written.empty() ? "" : ", ") + std::string(name);
    }
    std::printf("outputs in %s (%s)\n", r.run_dir.c_str(), written.c_str());
  }
  if (!baseline_dir.empty() && PrintComparison("run", baseline_dir, r.run_dir, false) != 0)
    rc = kBadInputExitCode;
  if (gui.enabled) {
    // After libsumo's GUI mode, SUMO 1.15's static destructors abort at exit (a double free in
    // libproj's finaliser). Every output is closed by now: leave without running them.
    std::fflush(nullptr);
    std::_Exit(rc);
  }
  return rc;
}

const CommandRegistrar kRegistrar{"run", "run a corridor scenario headless (SUMO), print the result table", &CmdRun};

}  // namespace
}  // namespace ecovil::app
