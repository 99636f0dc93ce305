#include "experiment/recorder.h"

#include <utility>

namespace ecovil::experiment {

RunRecorder::RunRecorder(const core::Scenario& scenario, std::string run_dir, bool write_outputs,
                         int check_write_every_steps)
    : scenario_(scenario),
      run_dir_(std::move(run_dir)),
      write_outputs_(write_outputs),
      check_every_(check_write_every_steps),
      metrics_(scenario) {
  if (write_outputs_ && scenario_.output.trajectories) {
    trajectories_ = std::make_unique<core::AtomicFileWriter>(run_dir_ + "/trajectories.csv");
    trajectories_->Write(kTrajectoryHeader);
  }
  line_.reserve(4096);
}

void RunRecorder::Observe(const sim::Corridor& corridor) {
  ++steps_;
  const double t_s = core::ToSeconds(corridor.now_ms());
  metrics_.Observe(t_s, corridor.vehicles(), corridor.spat(), corridor.colliding_ids());
  if (trajectories_ == nullptr) return;
  line_.clear();
  AppendTrajectoryRows(corridor.now_ms(), scenario_.step_ms, corridor.vehicles(), &line_);
  trajectories_->Write(line_);
  if (check_every_ > 0 && steps_ % check_every_ == 0) trajectories_->Check();
}

RunResult RunRecorder::Result(const sim::Corridor& corridor,
                              const std::vector<HostedVehicle>& hosted) const {
  RunResult r;
  r.run_dir = run_dir_;
  r.simulated_s = core::ToSeconds(corridor.now_ms());
  r.steps = steps_;
  r.vehicles = metrics_.metrics();
  r.collisions = metrics_.total_collisions();
  r.red_violations = metrics_.total_red_violations();
  r.ego_reached_end = r.ego().window_complete;
  r.sumo_version = sim::Corridor::SumoVersion();
  for (const auto& h : hosted) {
    const CommandCounts& c = h.behaviour->command_counts();
    r.controllers.push_back({h.id, h.kind, h.behaviour->step_wall_us(), c.fallback_steps,
                             c.best_effort_steps, c.spat_exhausted_steps});
  }
  return r;
}

void RunRecorder::Commit(const RunOptions& options, const RunResult& result) {
  if (!write_outputs_) return;
  if (trajectories_ != nullptr) {
    trajectories_->Commit();  // throws core::IoError (path and OS error) on a failed write
    trajectories_.reset();
  }
  WriteRunOutputs(scenario_, options, result);
}

}  // namespace ecovil::experiment
