#pragma once
// The experiment matrix (SCENARIOS.md "Experiment matrix"): route x downstream traffic x ego
// controller x V2I range x seed, run as parallel worker processes (`ecovil run ... --quiet`),
// resumable, with every run's integrity checked and reported. Writes runs.csv, vehicles.csv and
// sweep.json in the sweep directory; tools/report.py turns them into the report.

#include <array>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <stdexcept>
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
  // A level of the matrix's `automated_share` axis ("pen<share>"): the automated ids are chosen
  // per route by PenetrationIds(share, virtual vehicles); automated_ids is then empty here.
  std::optional<double> automated_share;
};

// The virtual vehicles automated at penetration `share` of `virtual_vehicles` (ids 1..N from the
// front): k = round(share * N) ids, evenly spaced over the string, id_i = floor((i + 0.5) N / k) +
// 1 for i = 0..k-1 (0.1 of 13: 7; 0.3 of 13: 2, 5, 9, 12). A fixed choice, not drawn per seed: a
// seed is a set of human drivers, and paired comparisons over seeds must differ in the drivers
// only.
[[nodiscard]] std::vector<int> PenetrationIds(double share, int virtual_vehicles);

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
  // Optional axis (imported corridors only): network.demand_automated.share of each run, passed as
  // `--set network.demand_automated.share=<share>`; empty: the scenarios' own share (ids
  // unchanged).
  std::vector<double> demand_automated_shares;
  // Optional axis: penetration, the share of the virtual vehicles that are automated (AV at range
  // 0, CAV above), expanded into traffic levels "pen<share>" after the listed ones.
  std::vector<double> automated_shares;
  // Optional axis (generated corridors only): road.lanes of each run, 1..4, passed as
  // `--set road.lanes=<n>`; empty: the scenarios' own lanes (run ids, run key and runs.csv
  // unchanged). An imported corridor's lanes come from its network: the axis is refused there.
  std::vector<int> lanes;
  std::vector<std::uint32_t>
      plot_seeds;  // runs with these seeds also draw their time-space diagram
  // `outputs: compact` (the default): one trajectory record per run. Runs outside plot_seeds write
  // fcd.xml.gz and no trajectories.csv / plans.csv; plot_seeds runs write trajectories.csv and
  // plans.csv (their figures read them) and no FCD. summary.json, config.json, tripinfo.xml and
  // the rest stay in every run: all that the tables, the report, --list and resume need.
  // `outputs: full`: the route scenarios' own output settings.
  bool compact_outputs = true;
  std::string output_dir = "runs/matrix";
};

// Loads a matrix strictly (core::StrictMap): unknown keys, duplicate keys (a route named twice),
// missing fields and bad values throw core::ConfigError "file: key: problem". Every route's
// scenario is loaded and validated here. Seeds 0 .. 2147483647, ranges 0 .. 10000 m, shares 0 .. 1,
// lanes 1 .. 4, at most kMaxMatrixRuns (counted over every axis, variants, shares and lanes
// included).
inline constexpr int kMaxMatrixRuns = 100000;
[[nodiscard]] SweepMatrix LoadSweepMatrix(const std::string& path);

// The run key: the columns of runs.csv that identify a run, in this order. RunSpec::Id() is a
// one-to-one spelling of the same values; sweep.json records the list as `run_key` and
// tools/report.py groups by exactly these columns (and refuses a runs.csv where two rows share
// one). "lanes" is a key column only in a matrix with the lanes axis (RunKeyColumns): a matrix
// without it keeps its key, its run ids and its runs.csv columns.
inline constexpr std::array<const char*, 8> kRunKeyColumns = {"route",
                                                              "traffic",
                                                              "ego_controller",
                                                              "v2i_range_m",
                                                              "controller_variant",
                                                              "demand_automated_share",
                                                              "lanes",
                                                              "seed"};

// kRunKeyColumns of a matrix: without "lanes" when it has no lanes axis.
[[nodiscard]] std::vector<std::string> RunKeyColumns(const SweepMatrix& matrix);

// A range or share as it appears in run ids, runs.csv and the worker's arguments: the shortest
// fixed-point text that reads back as exactly the same double ("300", "1234.5678", "300.0001").
[[nodiscard]] std::string ExactLabel(double v);

// One run of the matrix, identified by kRunKeyColumns; range is empty ("n/a") when it changes
// nothing, variant and share are empty when the matrix has no such axis.
struct RunSpec {
  std::string route;
  std::string scenario_file;
  std::string traffic;
  std::vector<int> automated_ids;
  std::optional<core::DriverKind> automated_controller;  // TrafficLevel::controller
  std::optional<double> automated_share;  // TrafficLevel::automated_share; nullopt: listed ids
  int virtual_vehicles = 0;               // of the route's scenario (runs.csv automated_share)
  bool compact_outputs = false;           // SweepMatrix::compact_outputs
  core::DriverKind ego = core::DriverKind::kHuman;
  std::optional<double> v2i_range_m;
  std::uint32_t seed = 1;
  bool plot = false;
  std::string variant;                 // controller variant name; empty: none defined
  std::vector<std::string> overrides;  // its --set arguments
  std::optional<double> demand_automated_share;  // the matrix's share axis; nullopt: none
  // What the hosted share runs: the route scenario's network.demand_automated.controller (its
  // default, cav, when the scenario has no demand_automated section), passed with the share.
  core::DriverKind demand_automated_controller = core::DriverKind::kConnectedAutomated;
  std::optional<int> lanes;  // the matrix's lanes axis (road.lanes of this run); nullopt: none

  // "<route>_<traffic>_<ego>_r<range|na>_s<seed>[_<variant>][_share<share>][_lanes<n>]", e.g.
  // "peachtree_partial_cav_r300_s2", "peachtree_none_hv_rna_s1_lanes2"; names use letters, digits
  // and '-', so the id is one-to-one within a matrix.
  [[nodiscard]] std::string Id() const;
  // The values of the run key, in kRunKeyColumns order ("" for an absent variant or share); the
  // lanes value only when the run has one (the columns of RunKeyColumns of its matrix).
  [[nodiscard]] std::vector<std::string> Key() const;
  // "300", "n/a"
  [[nodiscard]] std::string RangeText() const;
  // The penetration: automated_share's label, else automated ids / virtual vehicles ("0.1538").
  [[nodiscard]] std::string PenetrationText() const;
  // Arguments after the executable: run <scenario> --out <dir> --seed .. --ego-controller ..
  [[nodiscard]] std::vector<std::string> WorkerArgs(const std::string& run_dir) const;
};

// The V2I range matters only if a connected vehicle can be present: the ego is a CAV, or some
// virtual vehicle is automated (CAV at range > 0, AV at 0).
[[nodiscard]] bool RangeMatters(core::DriverKind ego, const TrafficLevel& traffic);

// Every run of the matrix in a fixed order (route, lanes, traffic, ego, range, seed);
// range-independent combinations appear once with an empty range.
[[nodiscard]] std::vector<RunSpec> ExpandMatrix(const SweepMatrix& matrix);

// What produced a run, as sweep_fingerprint.json beside its results records it: the binary's
// revision (BinaryRevision) and build-time library versions, the worker's arguments (the run
// directory masked) and the content hash of every input file (the scenario file, and an imported
// corridor's net, additional and demand files). These determine config.json and the results, so a
// run is reused only when its stored fingerprint equals the one computed for it now. `inputs` is
// RouteInputsJson of the run's route.
[[nodiscard]] std::string RunFingerprint(const RunSpec& spec, const std::string& inputs_json,
                                         const std::string& binary_revision);
// The revision a fingerprint records for the worker `executable`: the build's git revision, and
// for a build from a modified tree ("-dirty", where the revision does not pin the code) also the
// content hash of the executable, so that a rebuild with other uncommitted code is seen as a
// change.
[[nodiscard]] std::string BinaryRevision(const std::string& executable);
// {"<file>": "<fnv1a-64 hex>", ...} of a route's scenario and the files it names.
[[nodiscard]] std::string RouteInputsJson(const SweepRoute& route);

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
  bool skipped = false;  // already complete (and unchanged) when the sweep started
  // Complete, but what produced it changed since (RunFingerprint differs or is missing): rerun.
  // `changed_why` says what ("scenario file", "revision", "arguments", "no fingerprint").
  bool changed = false;
  std::string changed_why;
  bool held_elsewhere = false;  // sharded: another live sweep holds its claim (experiment/shard.h)
  int exit_code = 0;           // worker exit code, or the signal number when crashed
  double wall_s = 0.0;         // stepping loop, from run_info.json (NaN when missing)
  double worker_wall_s = 0.0;  // whole worker process as the sweep saw it (NaN when skipped)
  double simulated_s = 0.0;
  std::string problem;  // why a run with a summary is still an error (e.g. a badly typed summary.json)
};

// Thrown by RunSweep under SweepOptions::refuse_changed, naming the changed runs and why.
class ChangedRunsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SweepOptions {
  int jobs = 1;
  // A complete run is skipped only when its fingerprint (RunFingerprint) matches. A run whose
  // fingerprint differs is rerun, unless refuse_changed: then RunSweep throws ChangedRunsError
  // naming the changed runs before anything runs. force: rerun every run, complete or not.
  bool refuse_changed = false;
  bool force = false;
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
  int rerun_changed = 0;  // complete runs rerun because their fingerprint changed
  int integrity_failures = 0;
  int worker_failures = 0;  // kError + kCrashed
  int held_elsewhere = 0;   // sharded: runs left to the sweep holding their claim
  bool report_ok = true;
  double wall_s = 0.0;
  // 0: every run ok and the report written; 3: only integrity failures; 1: a worker or the report
  // failed.
  [[nodiscard]] int ExitCode() const;
};

// Runs the matrix with at most `jobs` worker processes at once, skipping complete runs whose
// fingerprint matches (see SweepOptions::refuse_changed / force), then writes
// runs.csv, vehicles.csv, sweep.json (each atomically) and (if asked) the report. Holds an
// exclusive lock on <out>/sweep.lock: a second sweep into the same directory throws
// std::runtime_error. Workers are killed if the sweep process dies.
[[nodiscard]] SweepResult RunSweep(const SweepMatrix& matrix, const SweepOptions& options);

}  // namespace ecovil::experiment
