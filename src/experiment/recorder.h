#pragma once
// What a corridor run records while it steps, shared by the headless run (RunScenario) and the VIL
// session (vil::Session): the metrics of every step, the trajectory rows (trajectories.csv), the
// step count; at the end the RunResult and the run outputs (config, summary, plots).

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

class RunRecorder {
 public:
  // `scenario` must outlive the recorder. With `write_outputs` (and the scenario's
  // output.trajectories) trajectories.csv is written in `run_dir` (as <file>.tmp until Commit).
  // `check_write_every_steps` > 0: a failed trajectory write throws core::IoError at the next
  // multiple of that step count (a full disk stops a headless run early); 0: only at Commit.
  RunRecorder(const core::Scenario& scenario, std::string run_dir, bool write_outputs,
              int check_write_every_steps = 0);

  // After each Corridor::Step(): the post-step state. Does not allocate once the line buffer has
  // grown to a step's rows.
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
  std::unique_ptr<core::AtomicFileWriter> trajectories_;
  std::string line_;
  int steps_ = 0;
};

}  // namespace ecovil::experiment
