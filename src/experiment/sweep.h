#pragma once
// The experiment matrix (SCENARIOS.md "Experiment matrix"): route x downstream traffic x ego
// controller x V2I range x seed, run as parallel worker processes (`ecovil run ... --quiet`),
// resumable, with every run's integrity checked and reported. Writes runs.csv, vehicles.csv and
// sweep.json in the sweep directory; tools/report.py turns them into the report.

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario.h"

namespace ecovil::experiment {

struct SweepRoute {
  std::string name;           // "synthetic", "peachtree" (letters, digits, '-')
  std::string scenario_file;  // resolved against the matrix file's folder
  core::Scenario scenario;    // loaded and validated at matrix load time
};

// A downstream traffic level: which virtual vehicles are automated (AV at range 0, CAV above).
struct TrafficLevel {
  std::string name;                // "none", "partial"
  std::vector<int> automated_ids;  // empty: all virtual vehicles human
  // Map form `name: {vehicles: [..], controller: cav-q}`: what they run
  // (traffic.automated_controller); nullopt: "auto" (the list form).
  std::optional<core::DriverKind> controller;
};

// A named set of controller options (a matrix axis): "dotted.key: value" overrides of the route
// scenarios' `controllers:` section, e.g. th0: {av.time_headway_s: 0}.
struct ControllerVariant {
  std::string name;                    // letters, digits and '-'
  std::vector<std::string> overrides;  // "controllers.<key>=<value>", as `ecovil run --set` takes
};

struct SweepMatrix {
  std::string name;
  std::string source_file;
  std::vector<SweepRoute> routes;
  std::vector<TrafficLevel> traffic;
  std::vector<core::DriverKind> ego_controllers;
  std::vector<double> v2i_ranges_m;
  std::vector<std::uint32_t> seeds;
  // Optional axis; empty: one implicit variant, the scenarios' own controllers (run ids unchanged).
  // A variant matters only when an automated vehicle is present (AV/CAV ego or automated traffic);
  // otherwise the combination runs once, under the first variant's name.
  std::vector<ControllerVariant> controller_variants;
  std::vector<std::uint32_t>
      plot_seeds;  // runs with these seeds also draw their time-space diagram
  std::string output_dir = "runs/matrix";
};

// Loads a matrix strictly (core::StrictMap): unknown keys, duplicate keys (a route named twice),
// missing fields and bad values throw core::ConfigError "file: key: problem". Every route's scenario
// is loaded and validated here. Seeds 0 .. 2147483647, ranges 0 .. 10000 m, at most kMaxMatrixRuns.
inline constexpr int kMaxMatrixRuns = 100000;
[[nodiscard]] SweepMatrix LoadSweepMatrix(const std::string& path);

// One run of the matrix. Identity = (route, traffic, ego, range, seed); range is empty ("n/a")
// when it changes nothing.
struct RunSpec {
  std::string route;
  std::string scenario_file;
  std::string traffic;
  std::vector<int> automated_ids;
  std::optional<core::DriverKind> automated_controller;  // TrafficLevel::controller
  core::DriverKind ego = core::DriverKind::kHuman;
  std::optional<double> v2i_range_m;
  std::uint32_t seed = 1;
  bool plot = false;
  std::string variant;                 // controller variant name; empty: none defined
  std::vector<std::string> overrides;  // its --set arguments

  // "<route>_<traffic>_<ego>_r<range|na>_s<seed>[_<variant>]", e.g. "peachtree_partial_cav_r300_s2".
  [[nodiscard]] std::string Id() const;
  // "300", "n/a"
  [[nodiscard]] std::string RangeText() const;
  // Arguments after the executable: run <scenario> --out <dir> --seed .. --ego-controller ..
  [[nodiscard]] std::vector<std::string> WorkerArgs(const std::string& run_dir) const;
};

// The V2I range matters only if a connected vehicle can be present: the ego is a CAV, or some
// virtual vehicle is automated (CAV at range > 0, AV at 0).
[[nodiscard]] bool RangeMatters(core::DriverKind ego, const TrafficLevel& traffic);

// Every run of the matrix in a fixed order (route, traffic, ego, range, seed); range-independent
// combinations appear once with an empty range.
[[nodiscard]] std::vector<RunSpec> ExpandMatrix(const SweepMatrix& matrix);

// A run directory is complete when its summary.json exists, parses and holds every field runs.csv
// needs with the right type (RunScenario writes it last, atomically).
[[nodiscard]] bool IsRunComplete(const std::string& run_dir);

enum class RunStatus {
  kOk,               // summary present, integrity ok
  kIntegrityFailed,  // summary present, a collision / red violation / ego did not reach the end
  kError,            // worker exited with an error and left no summary
  kCrashed,          // worker killed by a signal
};
[[nodiscard]] const char* ToString(RunStatus s);  // "ok", "integrity_failed", "error", "crashed"

struct RunOutcome {
  RunSpec spec;
  std::string run_dir;
  std::string log_path;
  RunStatus status = RunStatus::kError;
  bool skipped = false;        // already complete when the sweep started
  bool held_elsewhere = false;  // sharded: another live sweep holds its claim (experiment/shard.h)
  int exit_code = 0;           // worker exit code, or the signal number when crashed
  double wall_s = 0.0;         // stepping loop, from run_info.json (NaN when missing)
  double worker_wall_s = 0.0;  // whole worker process as the sweep saw it (NaN when skipped)
  double simulated_s = 0.0;
  std::string problem;  // why a run with a summary is still an error (e.g. a badly typed summary.json)
};

struct SweepOptions {
  int jobs = 1;
  std::string out_dir;  // empty: the matrix's output_dir
  std::string executable = "/proc/self/exe";
  bool report = true;                     // call tools/report.py at the end
  std::FILE* progress = stderr;           // nullptr: silent
  std::vector<std::string> command_line;  // recorded in sweep.json
  // Distributed sweeps (experiment/shard.h). shard_count > 0: run only shard shard_index of
  // shard_count (1-based), skip runs another live sweep has claimed, and write
  // shards/<shard>-<host>-<pid>.json instead of the tables and the report (the final, unsharded
  // sweep merges). Claim files guard every sweep, sharded or not; an unsharded sweep waits for
  // runs claimed elsewhere.
  int shard_index = 0;
  int shard_count = 0;
  double claim_stale_after_s = 120.0;
  double claim_heartbeat_s = 10.0;
};

struct SweepResult {
  std::string out_dir;
  std::vector<RunOutcome> runs;  // in ExpandMatrix order
  int executed = 0;
  int skipped = 0;
  int integrity_failures = 0;
  int worker_failures = 0;  // kError + kCrashed
  int held_elsewhere = 0;   // sharded: runs left to the sweep holding their claim
  bool report_ok = true;
  double wall_s = 0.0;
  // 0: every run ok and the report written; 3: only integrity failures; 1: a worker or the report
  // failed.
  [[nodiscard]] int ExitCode() const;
};

// Runs the matrix with at most `jobs` worker processes at once, skipping complete runs, then writes
// runs.csv, vehicles.csv, sweep.json (each atomically) and (if asked) the report. Holds an exclusive
// lock on <out>/sweep.lock: a second sweep into the same directory throws std::runtime_error.
// Workers are killed if the sweep process dies.
[[nodiscard]] SweepResult RunSweep(const SweepMatrix& matrix, const SweepOptions& options);

}  // namespace ecovil::experiment
