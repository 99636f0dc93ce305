#pragma once
// What a corridor run records while it steps, shared by the headless run (RunScenario) and the VIL
// session (vil::Session): the metrics of every step, the trajectory rows (trajectories.csv), the
// step count, the hosted CAVs' replans (plans.csv); at the end the RunResult and the run outputs
// (config, summary, plots).

#include <memory>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "core/scenario.h"
#include "experiment/behaviours.h"
#include "experiment/metrics.h"
#include "experiment/run.h"
#include "sim/corridor.h"

namespace ecovil::experiment {

// plans.csv (docs/watching-and-reopening.md "The replan log"): one row per point of the plan's
// horizon at every replan of a hosted CAV - each connected signal with its selected window (the
// usable part) and the planned entering time and speed, then the end point (stop sign, virtual
// point, or the stop line where the SPaT is exhausted) - so a replan with N signals is N + 1 rows
// sharing time_s and vehicle_id. Entering times are empty for a fallback (no usable trajectory).
// They are the plan the car drives: for cav-fuel the refined one when it tracks it (CavStepInfo::
// fuel_tracked; the end point's t_enter_s is then its arrival, at most final_time_s).
inline constexpr const char* kPlansHeader =
    "time_s,vehicle_id,kind,s_m,speed_mps,situation,r_des,dt_des_s,dt_fea_s,source,point,"
    "point_kind,signal_id,point_m,window_start_s,window_end_s,t_enter_s,v_enter_mps,"
    "final_time_s\n";

class RunRecorder {
 public:
  // `scenario` must outlive the recorder. With `write_outputs` (and the scenario's
  // output.trajectories) trajectories.csv is written in `run_dir` (as <file>.tmp until Commit).
  // `check_write_every_steps` > 0: a failed trajectory write throws core::IoError at the next
  // multiple of that step count (a full disk stops a headless run early); 0: only at Commit.
  // With `hosted` (must outlive the recorder; it may grow) and output.plans, every replan of their
  // planners is a row group of plans.csv (kPlansHeader), committed with trajectories.csv.
  RunRecorder(const core::Scenario& scenario, std::string run_dir, bool write_outputs,
              int check_write_every_steps = 0, const std::vector<HostedVehicle>* hosted = nullptr);

  // After each Corridor::Step(): the post-step state, and the plans of the hosted vehicles that
  // replanned in it. Does not allocate once the line buffers have grown to a step's rows.
  void Observe(const sim::Corridor& corridor);

  // The run's result so far; the controllers' statistics come from `hosted`.
  [[nodiscard]] RunResult Result(const sim::Corridor& corridor,
                                 const std::vector<HostedVehicle>& hosted) const;

  // Commits trajectories.csv and writes the run outputs of `result` (WriteRunOutputs); nothing when
  // outputs are off. Throws core::IoError.
  void Commit(const RunOptions& options, const RunResult& result);

  [[nodiscard]] int steps() const { return steps_; }
  [[nodiscard]] const std::string& run_dir() const { return run_dir_; }

 private:
  const core::Scenario& scenario_;
  std::string run_dir_;
  bool write_outputs_;
  int check_every_;
  MetricsAccumulator metrics_;
  void AppendPlanRows(const sim::Corridor& corridor, const HostedVehicle& vehicle);

  std::unique_ptr<core::AtomicFileWriter> trajectories_;
  std::string line_;
  const std::vector<HostedVehicle>* hosted_;
  std::unique_ptr<core::AtomicFileWriter> plans_;
  std::vector<int> replans_seen_;  // per hosted vehicle
  std::string plan_line_;
  int steps_ = 0;
};

}  // namespace ecovil::experiment
