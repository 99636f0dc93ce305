#pragma once
// One headless corridor run: SUMO through the adapter, metrics over the measurement window, and
// the run directory (summary table and JSON, trajectories CSV, SUMO FCD and tripinfo, resolved
// config with versions and seed, time-space diagram).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario.h"
#include "core/sumo_net.h"
#include "experiment/behaviours.h"
#include "experiment/metrics.h"
#include "sim/corridor.h"

namespace ecovil::experiment {

struct RunOptions {
  std::string run_dir;           // empty: the scenario's output.dir
  bool write_outputs = true;     // false: metrics only (benchmarks)
  bool plot = true;              // also needs scenario.output.plot
  std::vector<std::string> command_line;  // recorded in config.json
  sim::GuiOptions gui;           // live view in sumo-gui (`ecovil run --gui`)
  // Wraps the behaviour built for each hosted vehicle (AttachBehaviours), e.g. to record what its
  // controller planned; empty: the built behaviours run as they are.
  BehaviourWrapper wrap_behaviour;
};

// Per-step cost of one hosted controller inside the simulation.
struct ControllerStats {
  std::string id;
  core::DriverKind kind;
  std::vector<double> step_wall_us;
  // Steps per command source (CommandSource): the safe fallback (the output not usable), and the
  // plans the vehicle drove although their status is not usable - best effort, SPaT exhausted.
  int fallback_steps = 0;
  int best_effort_steps = 0;
  int spat_exhausted_steps = 0;
};

struct RunResult {
  std::string run_dir;
  double simulated_s = 0.0;
  int steps = 0;
  std::vector<VehicleMetrics> vehicles;  // 1..N then the ego
  int collisions = 0;
  int red_violations = 0;
  // Lane changes into a gap below traffic.lane_change.min_gap_m (MetricsAccumulator): reported in
  // summary.json "integrity", not part of IntegrityOk().
  int lane_change_conflicts = 0;
  bool ego_reached_end = false;
  std::vector<double> step_wall_us;  // wall time of each Corridor::Step()
  double wall_s = 0.0;               // whole loop
  std::string sumo_version;
  std::vector<ControllerStats> controllers;
  // Imported networks: the network's own traffic (from tripinfo.xml; none without it).
  std::optional<core::TripTotals> network;
  std::vector<std::string> hosted_demand_ids;
  int background_collisions = 0;

  // The metrics hold every vehicle from construction on, so ego() is valid even after zero steps.
  [[nodiscard]] const VehicleMetrics& ego() const { return vehicles.back(); }
  [[nodiscard]] bool IntegrityOk() const { return collisions == 0 && red_violations == 0 && ego_reached_end; }
};

// Runs the scenario to completion (every vehicle arrived, or max_duration_s).
[[nodiscard]] RunResult RunScenario(const core::Scenario& scenario, const RunOptions& options = {});

// Trajectory CSV (trajectories.csv): the header, and one row per present vehicle at sim time now_ms
// appended to *out. Written by the RunRecorder (`ecovil run`, `ecovil serve` / `replay`). `lane`:
// VehicleState::lane (0 = rightmost; always 0 on a one-lane road), last so that readers by position
// of the columns before it keep working.
inline constexpr const char* kTrajectoryHeader =
    "time_s,vehicle_id,kind,s_m,x_m,y_m,speed_mps,accel_mps2,fuel_midsuv_gps,fuel_sumo_gps,"
    "leader_id,gap_m,lane\n";
void AppendTrajectoryRows(core::SimTimeMs now_ms, core::SimTimeMs step_ms,
                          const std::vector<sim::VehicleState>& vehicles, std::string* out);
// time_s of a row: exact, with as many decimals as the step needs (100 ms: "12.3", 50 ms: "12.35",
// 25 ms: "12.325"); from the integer clock, so no two steps print alike.
[[nodiscard]] std::string FormatTrajectoryTime(core::SimTimeMs now_ms, core::SimTimeMs step_ms);

// The files a run (or a VIL session) writes into its directory, summary.json first. A reused run
// directory is cleaned of exactly these before the run starts (README "Run directories"); nothing
// else in the directory is touched.
inline constexpr const char* kRunOutputFiles[] = {
    "summary.json",    "summary.txt",   "trajectories.csv", "fcd.xml",          "tripinfo.xml",
    "config.json",     "run_info.json", "timespace.png",    "plot.log",         "sumo.log",
    "session.json",    "fcd.xml.gz",    "run.sumocfg",      "run_panels.png",   "run_panels.svg",
    "run_panels.json", "plot_run.log",  "collisions.csv",   "tls_switches.xml", "plans.csv",
    "timespace.svg",   "timespace.json"};
// Removes the files above (and their .tmp) from `run_dir`; throws core::IoError.
void RemoveStaleRunOutputs(const std::string& run_dir);

// Writes config.json, summary.json, summary.txt, run_info.json into r.run_dir and, when enabled,
// the time-space diagram (tools/plot_timespace.py over trajectories.csv).
void WriteRunOutputs(const core::Scenario& scenario, const RunOptions& options, const RunResult& result);

// The summary table printed to stdout and written as summary.txt.
[[nodiscard]] std::string FormatSummaryTable(const core::Scenario& scenario, const RunResult& result);

// Resolved config with versions, as written to config.json. `window_start_s`: the measurement
// window's start the run found (an imported network's is known only once SUMO runs; null without).
[[nodiscard]] std::string ResolvedConfigJson(const core::Scenario& scenario,
                                             const RunOptions& options,
                                             const std::string& sumo_version,
                                             std::optional<double> window_start_s = std::nullopt);

// Versions written beside every output: ecovil, git revision, build type, SUMO, Cyclone DDS, Ipopt.
[[nodiscard]] nlohmann::ordered_json VersionsJson(const std::string& sumo_version);

// Git revision of the source tree at run time (falls back to the configure-time revision).
[[nodiscard]] std::string GitRevision();

}  // namespace ecovil::experiment
