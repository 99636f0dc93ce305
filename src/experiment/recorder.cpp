#include "experiment/recorder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

#include "control/cav_controller.h"

namespace ecovil::experiment {

RunRecorder::RunRecorder(const core::Scenario& scenario, std::string run_dir, bool write_outputs,
                         int check_write_every_steps, const std::vector<HostedVehicle>* hosted)
    : scenario_(scenario),
      run_dir_(std::move(run_dir)),
      write_outputs_(write_outputs),
      check_every_(check_write_every_steps),
      metrics_(scenario),
      hosted_(hosted) {
  if (write_outputs_ && scenario_.output.trajectories) {
    trajectories_ = std::make_unique<core::AtomicFileWriter>(run_dir_ + "/trajectories.csv");
    trajectories_->Write(kTrajectoryHeader);
  }
  line_.reserve(4096);
  if (write_outputs_ && scenario_.output.plans && hosted_ != nullptr) {
    plans_ = std::make_unique<core::AtomicFileWriter>(run_dir_ + "/plans.csv");
    plans_->Write(kPlansHeader);
    replans_seen_.assign(hosted_->size(), 0);
    plan_line_.reserve(4096);
  }
}

namespace {

// Appends `x` with `decimals` places, or nothing when it is not finite (an empty CSV field).
void AppendFixed(std::string& out, double x, int decimals) {
  if (!std::isfinite(x)) return;
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  if (n >= static_cast<int>(sizeof buf)) n = std::snprintf(buf, sizeof buf, "%.9g", x);  // huge |x|
  if (n > 0) out.append(buf, static_cast<std::size_t>(std::min<int>(n, sizeof buf - 1)));
}

// The id of the corridor signal whose stop line is at `position_m` (the planner keeps the
// corridor's positions unchanged), or "" when none is.
std::string_view SignalIdAt(const sim::Corridor& corridor, double position_m) {
  for (const auto& s : corridor.spat()) {
    if (std::abs(s.position_m - position_m) < 1e-6) return s.id;
  }
  return {};
}

}  // namespace

void RunRecorder::AppendPlanRows(const sim::Corridor& corridor, const HostedVehicle& vehicle) {
  const ControllerBehaviour& b = *vehicle.behaviour;
  const control::CavStepInfo& info = b.cav()->info();
  const planner::PlanResult& plan = info.plan;
  const planner::WindowSelection& sel = plan.selection;
  const planner::TimingProblem& p = sel.problem;
  const ControllerBehaviour::ReplanState& at = b.last_replan();
  const int n = std::clamp(sel.num_signals, 0, planner::kMaxSignals);
  const bool has_times = at.source != CommandSource::kFallback;
  const bool exhausted = p.fixed_final_speed && !sel.ends_at_stop_sign;
  const double t_f = has_times ? plan.timing.t_enter_s[n] : p.t_final_s;
  // What the car drives: cav-fuel's refined entering times and speeds when it tracks them (the end
  // point's entering time is then its arrival, E25: at most t_f), else the planner's plan.
  const planner::TimingSolution& driven = info.fuel_tracked ? info.fuel.timing : plan.timing;
  for (int i = 0; i <= n; ++i) {
    std::string& l = plan_line_;
    AppendFixed(l, core::ToSeconds(at.time_ms), 3);
    l += ',';
    l += vehicle.id;
    l += ',';
    l += core::ToString(vehicle.kind);
    l += ',';
    AppendFixed(l, at.s_m, 3);
    l += ',';
    AppendFixed(l, at.speed_mps, 4);
    l += ',';
    l += control::ToString(info.situation);
    l += ',';
    AppendFixed(l, info.tuning.r_des, 3);
    l += ',';
    AppendFixed(l, info.tuning.dt_des_s, 3);
    l += ',';
    AppendFixed(l, info.tuning.dt_fea_s, 3);
    l += ',';
    l += ToString(at.source);
    l += ',';
    AppendFixed(l, i + 1, 0);
    l += ',';
    const bool signal = i < n;
    l += signal                  ? "signal"
         : exhausted             ? "stop_line"
         : sel.ends_at_stop_sign ? "stop_sign"
                                 : "virtual_point";
    l += ',';
    if (signal || exhausted) l += SignalIdAt(corridor, p.position_m[i]);
    l += ',';
    AppendFixed(l, p.position_m[i], 3);
    l += ',';
    if (signal) AppendFixed(l, sel.selected[i].start_s, 3);
    l += ',';
    if (signal) AppendFixed(l, sel.selected[i].end_s, 3);
    l += ',';
    if (has_times) AppendFixed(l, driven.t_enter_s[i], 3);
    l += ',';
    if (has_times) AppendFixed(l, driven.v_enter_mps[i], 4);
    l += ',';
    AppendFixed(l, t_f, 3);
    l += '\n';
  }
}

void RunRecorder::Observe(const sim::Corridor& corridor) {
  ++steps_;
  const double t_s = core::ToSeconds(corridor.now_ms());
  metrics_.Observe(t_s, corridor.vehicles(), corridor.spat(), corridor.colliding_ids());
  if (plans_ != nullptr) {
    plan_line_.clear();
    // A controller counted after the start (CorridorRun::CountController: the VIL ego's reference
    // controller) joins the log; the list grows once.
    if (replans_seen_.size() < hosted_->size()) replans_seen_.resize(hosted_->size(), 0);
    for (std::size_t i = 0; i < hosted_->size(); ++i) {
      const HostedVehicle& h = (*hosted_)[i];
      if (h.behaviour == nullptr || h.behaviour->replans() == replans_seen_[i]) continue;
      replans_seen_[i] = h.behaviour->replans();
      AppendPlanRows(corridor, h);
    }
    if (!plan_line_.empty()) plans_->Write(plan_line_);
  }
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
  r.lane_change_conflicts = metrics_.lane_change_conflicts();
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
  if (plans_ != nullptr) {
    plans_->Commit();
    plans_.reset();
  }
  WriteRunOutputs(scenario_, options, result);
}

}  // namespace ecovil::experiment
