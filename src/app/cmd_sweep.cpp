// `ecovil sweep <matrix.yaml> --jobs N [--out DIR]`: the experiment matrix as parallel worker
// processes (this executable's `run`), resumable, then runs.csv / vehicles.csv / sweep.json and the
// report (tools/report.py). `--list` prints the run ids; `--shard i/n` runs every n-th run only
// (a Slurm array task, tools/slurm_sweep.sh), guarded by claim files (experiment/shard.h).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

#include "app/cli_checks.h"
#include "app/command.h"
#include "experiment/shard.h"
#include "experiment/sweep.h"

namespace ecovil::app {
namespace {

int CmdSweep(int argc, char** argv) {
  CLI::App cli{
      "Run an experiment matrix (SCENARIOS.md) in parallel worker processes and build the report.\n"
      "Resumable: a complete run is skipped only when its fingerprint (runs/<id>/"
      "sweep_fingerprint.json: binary revision, worker arguments, hashes of the scenario and the "
      "files it names) matches; a changed run is rerun (default), refused with --refuse-changed, "
      "and --force reruns all."};
  std::string matrix_file;
  std::string out_dir;
  int jobs = 1;
  bool no_report = false;
  bool list = false;
  bool force = false;
  bool refuse_changed = false;
  std::string shard_text;
  double stale_after_s = 120.0;
  cli.add_option("matrix", matrix_file, "matrix YAML (e.g. scenarios/matrix.yaml)")->required();
  cli.add_option("--jobs,-j", jobs, "worker processes at once")->check(CLI::Range(1, 256));
  cli.add_option("--out", out_dir, "sweep directory (default: the matrix's output_dir)")
      ->check(OutputDir());
  cli.add_flag("--no-report", no_report, "write runs.csv / vehicles.csv / sweep.json only");
  cli.add_flag("--force", force,
               "rerun every run, even complete ones whose scenario, binary and arguments are "
               "unchanged");
  cli.add_flag("--refuse-changed", refuse_changed,
               "refuse (exit 2, listing them) when complete runs were produced by a different "
               "scenario file, net/demand file, binary revision or arguments; without it such runs "
               "are rerun");
  cli.add_flag("--list", list,
               "print the run ids (of the shard, with --shard), one per line, and exit");
  cli.add_option("--shard", shard_text,
                 "i/n: run only every n-th run starting at the i-th (1 <= i <= n); writes "
                 "shards/*.json, no tables (a final sweep without --shard merges and reports)");
  cli.add_option("--claim-stale-after-s", stale_after_s,
                 "a run's claim whose holder has not touched it for this long is taken over")
      ->check(Finite())
      ->check(CLI::Range(20.0, 86400.0));
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  const auto matrix = experiment::LoadSweepMatrix(matrix_file);
  std::optional<experiment::Shard> shard;
  if (!shard_text.empty()) shard = experiment::ParseShard(shard_text);
  if (list) {
    auto runs = experiment::ExpandMatrix(matrix);
    if (shard) runs = experiment::ShardRuns(runs, *shard);
    for (const auto& r : runs) std::printf("%s\n", r.Id().c_str());
    return 0;
  }
  experiment::SweepOptions opt;
  opt.jobs = jobs;
  opt.out_dir = out_dir;
  opt.report = !no_report;
  opt.force = force;
  opt.refuse_changed = refuse_changed;
  if (shard) {
    opt.shard_index = shard->index;
    opt.shard_count = shard->count;
  }
  opt.claim_stale_after_s = stale_after_s;
  for (int i = 0; i < argc; ++i) opt.command_line.emplace_back(argv[i]);
  if (force && refuse_changed) {
    std::fprintf(stderr, "sweep: --force and --refuse-changed contradict each other\n");
    return 2;
  }
  experiment::SweepResult r;
  try {
    r = experiment::RunSweep(matrix, opt);
  } catch (const experiment::ChangedRunsError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  if (shard) {
    std::printf("sweep shard %s of %s done (%d executed, %d skipped, %d held elsewhere)\n",
                shard_text.c_str(), r.out_dir.c_str(), r.executed, r.skipped, r.held_elsewhere);
    return r.worker_failures > 0 ? 1 : 0;
  }
  std::printf(
      "sweep written to %s (runs.csv, vehicles.csv, sweep.json%s)\n", r.out_dir.c_str(),
      opt.report ? (r.report_ok ? ", report/report.md" : "; report FAILED, see report.log") : "");
  return r.ExitCode();
}

const CommandRegistrar kRegistrar{
    "sweep", "run an experiment matrix in parallel workers, resumable; build the report",
    &CmdSweep};

}  // namespace
}  // namespace ecovil::app
