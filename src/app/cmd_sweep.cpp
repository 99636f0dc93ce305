// `ecovil sweep <matrix.yaml> --jobs N [--out DIR]`: the experiment matrix as parallel worker
// processes (this executable's `run`), resumable, then runs.csv / vehicles.csv / sweep.json and the
// report (tools/report.py).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/command.h"
#include "experiment/sweep.h"

namespace ecovil::app {
namespace {

int CmdSweep(int argc, char** argv) {
  CLI::App cli{
      "Run an experiment matrix (SCENARIOS.md) in parallel worker processes and build the report."};
  std::string matrix_file;
  std::string out_dir;
  int jobs = 1;
  bool no_report = false;
  cli.add_option("matrix", matrix_file, "matrix YAML (e.g. scenarios/matrix.yaml)")->required();
  cli.add_option("--jobs,-j", jobs, "worker processes at once")->check(CLI::Range(1, 256));
  cli.add_option("--out", out_dir, "sweep directory (default: the matrix's output_dir)");
  cli.add_flag("--no-report", no_report, "write runs.csv / vehicles.csv / sweep.json only");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e);
  }
  const auto matrix = experiment::LoadSweepMatrix(matrix_file);
  experiment::SweepOptions opt;
  opt.jobs = jobs;
  opt.out_dir = out_dir;
  opt.report = !no_report;
  for (int i = 0; i < argc; ++i) opt.command_line.emplace_back(argv[i]);
  const auto r = experiment::RunSweep(matrix, opt);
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
