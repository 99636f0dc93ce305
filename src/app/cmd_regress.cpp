// `ecovil regress [--bless] [--out DIR]`: the six scenario regression cases (both routes x
// HV/AV/CAV ego, 13 HV downstream, V2I range 300 m, seed 1), compared with
// tests/golden/<case>/summary.json.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/cli_checks.h"
#include "app/command.h"
#include "core/build_info.h"
#include "experiment/regression.h"

namespace ecovil::app {
namespace {

int CmdRegress(int argc, char** argv) {
  CLI::App cli{
      "Run the scenario regression cases and compare them with the goldens (tests/golden)."};
  experiment::RegressionOptions opt;
  opt.source_dir = core::build::kSourceDir;
  opt.golden_dir = std::string(core::build::kSourceDir) + "/tests/golden";
  opt.out_dir = "runs/regress";
  bool verbose = false;
  cli.add_flag("--bless", opt.bless, "rewrite the goldens from this build's results");
  cli.add_option("--out", opt.out_dir, "where the case run directories go (default runs/regress)")
      ->check(OutputDir());
  cli.add_option("--golden-dir", opt.golden_dir, "golden folder (default <source>/tests/golden)");
  cli.add_option("--case", opt.only, "run only these cases (e.g. peachtree_cav)");
  cli.add_option("--fuel-rel-tol", opt.tolerances.fuel_rel,
                 "relative fuel tolerance (default 0.005)")
      ->check(Finite())
      ->check(CLI::Range(0.0, 1.0));
  cli.add_option("--travel-time-tol", opt.tolerances.travel_time_s,
                 "travel time tolerance [s] (default 0.5)")
      ->check(Finite())
      ->check(CLI::Range(0.0, 100.0));
  cli.add_flag("--verbose,-v", verbose, "also list fields that changed within tolerance");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  const auto results = experiment::RunRegression(opt);
  std::fflush(stderr);
  std::fputs(experiment::FormatRegressionTable(results, verbose).c_str(), stdout);
  bool ok = !results.empty();
  for (const auto& r : results) ok = ok && r.passed();
  if (opt.bless) {
    std::printf("%s goldens in %s\n", ok ? "blessed" : "FAILED to bless some",
                opt.golden_dir.c_str());
  } else {
    std::printf("%s (tolerances: fuel %.2g%% rel, travel time %.2g s, stops and integrity exact)\n",
                ok ? "regression PASSED" : "regression FAILED", opt.tolerances.fuel_rel * 100.0,
                opt.tolerances.travel_time_s);
  }
  return ok ? 0 : 1;
}

const CommandRegistrar kRegistrar{
    "regress", "run the scenario regression cases against tests/golden (--bless)", &CmdRegress};

}  // namespace
}  // namespace ecovil::app
