#include "experiment/controller_behaviour.h"

#include <algorithm>

#include "control/cav_controller.h"

namespace ecovil::experiment {

control::ControllerInput MakeControllerInput(const sim::BehaviourInput& in, double v2i_range_m,
                                             bool stop_sign_released, double surroundings_range_m) {
  control::ControllerInput c;
  const sim::VehicleState& self = *in.self;
  c.now_ms = in.now_ms;
  c.position_m = self.s_m;
  c.speed_mps = self.speed_mps;
  c.accel_mps2 = self.accel_mps2;
  c.speed_limit_mps = in.speed_limit_mps;
  if (in.leader != nullptr && self.gap_m >= 0.0) {
    c.leader = control::LeaderObservation{self.gap_m, in.leader->speed_mps, in.leader->accel_mps2};
  }
  if (in.follower != nullptr && in.follower->gap_m >= 0.0) {
    c.follower = control::FollowerObservation{in.follower->gap_m, in.follower->speed_mps};
  }
  if (in.signals != nullptr) {
    for (const auto& sp : *in.signals) {
      if (sp.position_m <= self.s_m) continue;  // passed
      control::SignalAhead a = sp;              // the SPaT as the corridor built it
      if (!(v2i_range_m > 0.0 && sp.position_m <= self.s_m + v2i_range_m)) a.num_windows = 0;
      if (!control::AddSignal(c, a)) break;
    }
  }
  if (!stop_sign_released && self.s_m < in.stop_sign_m) c.stop_sign_position_m = in.stop_sign_m;
  if (in.vehicles != nullptr && surroundings_range_m > 0.0) {
    for (const auto& o : *in.vehicles) {
      if (!o.present || &o == &self || o.s_m <= self.s_m || o.s_m > self.s_m + surroundings_range_m)
        continue;
      // Several lanes: only its own lane's queue (a vehicle on the same edge in another lane
      // does not queue ahead of it; on another edge its lane index says nothing).
      if (o.lane != self.lane && o.route_index == self.route_index) continue;
      if (!control::AddVehicleAhead(c, {o.s_m, o.speed_mps})) break;
    }
  }
  return c;
}

const char* ToString(CommandSource s) {
  switch (s) {
    case CommandSource::kSolution:
      return "solution";
    case CommandSource::kBestEffort:
      return "best_effort";
    case CommandSource::kSpatExhausted:
      return "spat_exhausted";
    case CommandSource::kFallback:
      return "fallback";
  }
  return "fallback";
}

const planner::PlanResult* PlanOf(const control::Controller& controller,
                                  const control::ControllerOutput& out) {
  // The CAV's output carries the status of the plan it drives, unless it stood in for it (no
  // V2I range: the AV's status; non-finite input: kInvalidInput without a new plan). A stale
  // plan with the same status is harmless: kInvalidInput comes only from a fallback plan.
  const auto* cav = dynamic_cast<const control::CavController*>(&controller);
  if (cav == nullptr || cav->info().used_av || out.status != cav->info().plan.status)
    return nullptr;
  return &cav->info().plan;
}

CommandSource ClassifyCommand(const control::ControllerOutput& out,
                              const planner::PlanResult* plan) {
  if (core::IsUsable(out.status)) return CommandSource::kSolution;
  if (plan == nullptr || plan->source == planner::PlanSource::kFallback)
    return CommandSource::kFallback;
  // The horizon ends at rest on a signal's line, not at the stop sign: that signal's SPaT lists
  // no usable green left (window_selector.h). Otherwise the trajectory is the least violating
  // one: the speed guard (PlanSource::kBestEffort) or the E3/E4 bounds could not be met.
  const bool exhausted =
      plan->selection.problem.fixed_final_speed && !plan->selection.ends_at_stop_sign;
  return exhausted ? CommandSource::kSpatExhausted : CommandSource::kBestEffort;
}

ControllerBehaviour::ControllerBehaviour(std::unique_ptr<control::Controller> controller,
                                         HostedOptions options)
    : controller_(std::move(controller)), options_(options) {
  step_wall_us_.reserve(options_.timing_capacity);
  cav_ = dynamic_cast<const control::CavController*>(controller_.get());
}

double ControllerBehaviour::CommandAccel(const sim::BehaviourInput& in) {
  const sim::VehicleState& self = *in.self;
  const double dt = in.step_s;
  // All-way stop: once the vehicle has stood at the line long enough it may proceed.
  if (!stop_sign_released_ && self.s_m > in.stop_sign_m - options_.stop_sign_release_m &&
      self.speed_mps < 0.1) {
    stopped_at_sign_s_ += dt;
    if (stopped_at_sign_s_ >= options_.stop_sign_wait_s) stop_sign_released_ = true;
  }
  const control::ControllerInput input = MakeControllerInput(
      in, options_.v2i_range_m, stop_sign_released_, options_.surroundings_range_m);
  const auto t0 = std::chrono::steady_clock::now();
  last_ = controller_->Step(input, core::FromSeconds(dt));
  const auto t1 = std::chrono::steady_clock::now();
  if (step_wall_us_.size() < step_wall_us_.capacity()) {
    step_wall_us_.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  last_source_ = ClassifyCommand(last_, PlanOf(*controller_, last_));
  switch (last_source_) {
    case CommandSource::kSolution:
      break;
    case CommandSource::kBestEffort:
      ++counts_.best_effort_steps;
      break;
    case CommandSource::kSpatExhausted:
      ++counts_.spat_exhausted_steps;
      break;
    case CommandSource::kFallback:
      ++counts_.fallback_steps;
      break;
  }
  // A replan this step: the planner ran at this step's time (between replans a_ref is held).
  if (cav_ != nullptr && !cav_->info().used_av && cav_->has_plan() &&
      cav_->plan_time_ms() == input.now_ms) {
    ++replans_;
    last_replan_ = {input.now_ms, input.position_m, input.speed_mps, last_source_};
  }
  if (!options_.simulate_lag) return last_.accel_mps2;
  // Simulated ego: SUMO realises speed exactly; the lag state (actual acceleration) is ours.
  if (!model_initialised_) {
    model_ = {self.s_m, self.speed_mps, self.accel_mps2};
    model_initialised_ = true;
  }
  model_.position_m = self.s_m;
  model_.speed_mps = self.speed_mps;
  model_ =
      control::PropagateLag(model_, last_.command_mps2, dt, options_.vehicle.lag_time_constant_s);
  model_.speed_mps = std::max(0.0, model_.speed_mps);
  return (model_.speed_mps - self.speed_mps) / dt;
}

}  // namespace ecovil::experiment
