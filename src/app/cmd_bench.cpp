// `ecovil bench <scenario.yaml>`: step-time statistics and real-time factor of a headless run,
// all measured in one run.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli_checks.h"
#include "app/command.h"
#include "core/config_error.h"
#include "core/run_overrides.h"
#include "core/scenario.h"
#include "experiment/run.h"

namespace ecovil::app {
namespace {

// A fresh directory under $TMPDIR (or /tmp), made with mkdtemp, removed with its contents.
struct BenchDir {
  std::string path;
  BenchDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ecovil-bench-XXXXXX";
    if (::mkdtemp(templ.data()) == nullptr) {
      throw std::runtime_error(templ +
                               ": cannot create the bench directory: " + std::strerror(errno));
    }
    path = templ;
  }
  ~BenchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  BenchDir(const BenchDir&) = delete;
  BenchDir& operator=(const BenchDir&) = delete;
};

int CmdBench(int argc, char** argv) {
  CLI::App cli{"Benchmark a headless corridor run: mean and p99 step time, real-time factor."};
  std::string scenario_file;
  int repeats = 3;
  std::string ego;
  std::vector<int> automated_ids;
  double v2i_range_m = -1.0;
  cli.add_option("scenario", scenario_file, "scenario YAML")->required();
  cli.add_option("--repeats", repeats, "runs (each in a fresh SUMO)")->check(CLI::Range(1, 50));
  cli.add_option("--ego-controller", ego, "override the ego controller")
      ->check(CLI::IsMember({"hv", "av", "cav", "cav-q", "cav-fuel", "glosa"}));
  long long seed = -1;
  bool no_automated = false;
  std::vector<std::string> overrides;
  cli.add_option("--seed", seed, "override the scenario's seed (0 .. 2147483647)")
      ->check(CLI::Range(0LL, static_cast<long long>(core::kMaxSeed)));
  auto* ids_opt = cli.add_option("--automated-ids", automated_ids,
                                 "virtual vehicles run as AV (range 0) or CAV");
  cli.add_flag("--no-automated", no_automated,
               "every virtual vehicle is human (overrides the scenario)")
      ->excludes(ids_opt);
  cli.add_option("--set", overrides,
                 "override a scenario key before loading, as `ecovil run --set` (repeatable)");
  auto* v2i_opt = cli.add_option("--v2i-range", v2i_range_m, "override the V2I range [m]")
                      ->check(Finite())
                      ->check(CLI::Range(0.0, core::kMaxV2iRange_m));
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  // The overrides of `ecovil run`, checked (NaN refused) and applied by the same function.
  core::RunOverrides ov;
  if (seed >= 0) ov.seed = seed;
  if (!ego.empty()) ov.ego_controller = ego;
  if (!automated_ids.empty()) ov.automated_ids = automated_ids;
  ov.no_automated = no_automated;
  if (v2i_opt->count() > 0) ov.v2i_range_m = v2i_range_m;
  ov.set = overrides;
  try {
    core::CheckRunOverrides(ov, "ecovil bench");
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "ecovil bench: error: %s: %s\n", e.key().c_str(), e.problem().c_str());
    return 2;
  }
  const core::Scenario sc = core::LoadScenarioWithOverrides(scenario_file, ov, "ecovil bench");
  // SUMO's network and configuration files go to a directory of this invocation alone (two benches
  // of one scenario at once must not share one), removed at the end.
  const BenchDir work;
  std::vector<double> steps;
  std::map<std::string, std::vector<double>> controller_us;  // per controller kind
  double sim_s = 0.0, wall_s = 0.0;
  for (int i = 0; i < repeats; ++i) {
    experiment::RunOptions opt;
    opt.write_outputs = false;
    opt.run_dir = work.path;
    const auto r = experiment::RunScenario(sc, opt);
    steps.insert(steps.end(), r.step_wall_us.begin(), r.step_wall_us.end());
    sim_s += r.simulated_s;
    for (const auto& c : r.controllers) {
      auto& v = controller_us[core::ToString(c.kind)];
      v.insert(v.end(), c.step_wall_us.begin(), c.step_wall_us.end());
    }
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
  for (auto& [kind, us] : controller_us) {
    if (us.empty()) continue;
    std::sort(us.begin(), us.end());
    std::printf("  %s controller per step (inside the simulation, %zu steps): median %.2f us, p99 %.2f us, max %.1f us\n",
                kind.c_str(), us.size(), us[us.size() / 2],
                us[std::min(us.size() - 1, static_cast<std::size_t>(0.99 * us.size()))], us.back());
  }
  return 0;
}

const CommandRegistrar kRegistrar{"bench", "step time (mean, p99) and real-time factor of a headless run", &CmdBench};

}  // namespace
}  // namespace ecovil::app
