#pragma once
// Hosting a control::Controller (AV MPC, CAV) as a SUMO vehicle behaviour (experiment glue: the
// sim layer knows only the HostedBehaviour interface, not control/): builds the controller's
// input from the corridor (own state, leader, SPaT within the V2I range, stop sign), and returns
// the acceleration that Corridor applies as setSpeed(v + a dt) under speed mode 32.

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "control/controller.h"
#include "control/vehicle_model.h"
#include "planner/planner.h"
#include "sim/corridor.h"

namespace ecovil::control {
class CavController;
}

namespace ecovil::experiment {

struct HostedOptions {
  // SPaT (green windows) is received only for signals with s < position <= s + range; 0 = none.
  // Every signal's current state and time to change stay visible (the AV's reactive light rule).
  double v2i_range_m = 0.0;
  // Vehicles ahead within this distance reach the controller (ControllerInput::vehicles_ahead), as
  // the VIL car's surroundings (vil.surroundings_range_m); 0 = none.
  double surroundings_range_m = 0.0;
  // The simulated ego: the command goes through the first-order lag vehicle model (CONTROLLERS.md);
  // virtual vehicles realise the controller's acceleration directly.
  bool simulate_lag = false;
  control::VehicleModelParams vehicle;
  // All-way stop: after standing this long within stop_sign_release_m of the line the vehicle may
  // go. 0.5 s is what SUMO's own W99 humans stand at this all-way stop (measured in the synthetic
  // and Peachtree runs: v = 0 for one to five 0.1 s steps); 2 s made every hosted vehicle hold the
  // string behind it 1.5 s longer than a human would (issue 8, cause 5).
  double stop_sign_wait_s = 0.5;
  double stop_sign_release_m = 4.0;
  std::size_t timing_capacity = 20000;  // per-step controller wall times kept (preallocated)
};

// Builds the controller input for `in.self` (exposed for tests).
[[nodiscard]] control::ControllerInput MakeControllerInput(const sim::BehaviourInput& in,
                                                           double v2i_range_m,
                                                           bool stop_sign_released,
                                                           double surroundings_range_m = 0.0);

// Where a step's command came from, for the counters of a run (summary.json "controllers", the
// VIL status): the controller's solution, a plan the vehicle drives although its solve status is
// not usable - a best effort (the planner's least-violating trajectory: the speed guard,
// planner::PlanSource::kBestEffort, or the window bounds could not be met) or a stop at a line
// whose SPaT lists no green left (SPaT exhausted: a trajectory to rest there) - or the safe
// fallback (no usable output: brake). SUMO errors are counted apart, by the host.
enum class CommandSource : std::uint8_t { kSolution, kBestEffort, kSpatExhausted, kFallback };
[[nodiscard]] const char* ToString(CommandSource s);

// The source of `out`, an output a controller just returned; `plan`: the CAV's plan when the
// output is its planner's (PlanOf), nullptr otherwise (then the status alone decides).
[[nodiscard]] CommandSource ClassifyCommand(const control::ControllerOutput& out,
                                            const planner::PlanResult* plan);
// The plan behind the last output of `controller`: the CAV's, unless it stood in for its planner
// (no V2I range: the AV; non-finite input) or it is another controller: nullptr.
[[nodiscard]] const planner::PlanResult* PlanOf(const control::Controller& controller,
                                                const control::ControllerOutput& out);

// Steps per command source of one hosted controller.
struct CommandCounts {
  int best_effort_steps = 0;
  int spat_exhausted_steps = 0;
  int fallback_steps = 0;
};

class ControllerBehaviour final : public sim::HostedBehaviour {
 public:
  ControllerBehaviour(std::unique_ptr<control::Controller> controller, HostedOptions options);

  double CommandAccel(const sim::BehaviourInput& in) override;

  [[nodiscard]] const control::ControllerOutput& last_output() const { return last_; }
  // Steps on the safe fallback (the output not usable), and the driven best-effort / SPaT-exhausted
  // plans apart (CommandSource).
  [[nodiscard]] int fallback_steps() const { return counts_.fallback_steps; }
  [[nodiscard]] const CommandCounts& command_counts() const { return counts_; }
  [[nodiscard]] CommandSource last_source() const { return last_source_; }
  [[nodiscard]] const std::vector<double>& step_wall_us() const { return step_wall_us_; }
  [[nodiscard]] const control::Controller& controller() const { return *controller_; }
  [[nodiscard]] const HostedOptions& options() const { return options_; }

  // The CAV's planner replans (the plan log, plans.csv): how many so far, and the vehicle's state
  // and the command source at the last one; its plan is cav()->info().plan. Zero replans for a
  // controller without a planner (AV, and a CAV at V2I range 0: the AV drives it).
  [[nodiscard]] const control::CavController* cav() const { return cav_; }
  [[nodiscard]] int replans() const { return replans_; }
  struct ReplanState {
    core::SimTimeMs time_ms = 0;
    double s_m = 0.0;
    double speed_mps = 0.0;
    CommandSource source = CommandSource::kSolution;
  };
  [[nodiscard]] const ReplanState& last_replan() const { return last_replan_; }

 private:
  std::unique_ptr<control::Controller> controller_;
  HostedOptions options_;
  control::ControllerOutput last_;
  control::VehicleState model_;
  bool model_initialised_ = false;
  double stopped_at_sign_s_ = 0.0;
  bool stop_sign_released_ = false;
  CommandCounts counts_;
  CommandSource last_source_ = CommandSource::kSolution;
  std::vector<double> step_wall_us_;
  const control::CavController* cav_ = nullptr;  // controller_ when it is a CAV
  int replans_ = 0;
  ReplanState last_replan_;
};

}  // namespace ecovil::experiment
