// `ecovil bench <scenario.yaml>`: step-time statistics and real-time factor of a headless run,
// all measured in one run.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <numeric>

#include "app/command.h"
#include "core/scenario.h"
#include "experiment/run.h"

namespace ecovil::app {
namespace {

int CmdBench(int argc, char** argv) {
  CLI::App cli{"Benchmark a headless corridor run: mean and p99 step time, real-time factor."};
  std::string scenario_file;
  int repeats = 3;
  cli.add_option("scenario", scenario_file, "scenario YAML")->required();
  cli.add_option("--repeats", repeats, "runs (each in a fresh SUMO)")->check(CLI::Range(1, 50));
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e);
  }
  const core::Scenario sc = core::LoadScenario(scenario_file);
  std::vector<double> steps;
  double sim_s = 0.0, wall_s = 0.0;
  for (int i = 0; i < repeats; ++i) {
    experiment::RunOptions opt;
    opt.write_outputs = false;
    opt.run_dir = "/tmp/ecovil-bench-" + sc.name;
    const auto r = experiment::RunScenario(sc, opt);
    steps.insert(steps.end(), r.step_wall_us.begin(), r.step_wall_us.end());
    sim_s += r.simulated_s;
    wall_s += r.wall_s;
  }
  std::sort(steps.begin(), steps.end());
  const double mean = std::accumulate(steps.begin(), steps.end(), 0.0) / steps.size();
  const double p50 = steps[steps.size() / 2];
  const double p99 = steps[std::min(steps.size() - 1, static_cast<std::size_t>(0.99 * steps.size()))];
  std::printf("bench %s: %d runs, %zu steps of %lld ms\n", sc.name.c_str(), repeats, steps.size(),
              static_cast<long long>(sc.step_ms));
  std::printf("  step time: mean %.1f us, p50 %.1f us, p99 %.1f us, max %.1f us\n", mean, p50, p99, steps.back());
  std::printf("  real-time factor (simulated s / wall s of the whole loop): %.0f\n", sim_s / wall_s);
  return 0;
}

const CommandRegistrar kRegistrar{"bench", "step time (mean, p99) and real-time factor of a headless run", &CmdBench};

}  // namespace
}  // namespace ecovil::app
