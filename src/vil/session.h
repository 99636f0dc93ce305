#pragma once
// One VIL session's deterministic part (VIL.md "One tick", steps 1-5): the corridor in SUMO, the
// ego input (validate, extrapolate, transform, inject), the hosted behaviours, the step, the
// outputs built once per tick (surroundings, SPaT in V2I range, ego reference, status fields), the
// metrics and the run outputs of `ecovil run` (trajectories.csv, summary.json, FCD, tripinfo, plot).
//
// Everything a tick consumes is in its TickInput (tick number, the wall times of the tick, the
// ego samples taken): the live server (server.h) and the replay (replay.h) feed the same inputs and
// get the same outputs. No DDS and no real time in here.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bridge/ego_monitor.h"
#include "bridge/messages.h"
#include "core/scenario.h"
#include "experiment/controller_behaviour.h"
#include "experiment/corridor_run.h"
#include "experiment/run.h"
#include "sim/corridor.h"
#include "vil/frame.h"
#include "vil/recording.h"

namespace ecovil::vil {

// Who drives the ego: the car itself (the server only injects), or a controller in the server
// whose reference the car tracks. There is no "hv": SUMO's W99 cannot drive an injected vehicle.
enum class EgoControllerMode {
  kNone,
  kAv,
  kCav,
  kCavQueue,
  kCavFuel
};  // none, av, cav, cav-q, cav-fuel
[[nodiscard]] const char* ToString(EgoControllerMode m);
// "none" | "av" | "cav"; "hv" and anything else are std::invalid_argument with an explanation.
[[nodiscard]] EgoControllerMode ParseEgoControllerMode(const std::string& text);

struct SessionOptions {
  int rate_hz = 10;  // 10 or 20; the SUMO step is 1 / rate
  EgoControllerMode ego_controller = EgoControllerMode::kNone;
  std::string out_dir;  // run outputs (empty: the scenario's output.dir)
  bool write_outputs = true;
  bool plot = true;
  std::vector<std::string> command_line;  // recorded in config.json
  // Stale after about three periods (as the DDS deadline); see ApplyRate().
  bridge::EgoMonitorOptions monitor;
  double stopping_decel_mps2 = 2.0;     // stopping reference while the ego is stale / rejected
  int reference_points = 10;            // planned-trajectory points (one per step)
  // The ego pose is extrapolated to tick_time + this. 0 (default): the tick's deadline, so the
  // reference built from it is applied by the car from about the time the state is for, as the
  // headless ego's command (measured on Peachtree, CAV: MidSUV fuel +0.2% against the headless
  // run; extrapolating one step ahead, to the time the post-step state is labelled with, gave
  // +2.6%: the car then applied each command one step early). < 0: one step.
  std::int64_t extrapolate_ahead_ns = 0;
  // Live view in sumo-gui (`ecovil serve --gui`). The serve loop paces the steps itself, so its
  // delay_ms is 0; after a GUI session the process must end with std::_Exit (sim::GuiOptions).
  sim::GuiOptions gui{};

  // core/check.h's shape: rate_hz 10 or 20, stopping_decel_mps2 > 0, reference_points in
  // 1..kMaxTrajectoryPoints, and the monitor's options.
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

// Validates the options (core::ConfigError naming the field), then sets the scenario's step to
// 1/rate and the stale threshold to 3 periods. The scenario's ego kind becomes the controller's
// (none keeps the scenario's).
void ApplyRate(SessionOptions* options, core::Scenario* scenario);

// The corridor-run setup of a session (the ego injected; the run directory cleaned also when the
// outputs are deferred; no write check inside a tick).
[[nodiscard]] experiment::CorridorRunSetup CorridorRunSetupFor(const SessionOptions& options);

// Loads the scenario and resolves the session (the same for serve and replay).
struct ResolvedSession {
  core::Scenario scenario;
  SessionOptions options;
};
[[nodiscard]] ResolvedSession ResolveSession(const std::string& scenario_file, int rate_hz,
                                             EgoControllerMode mode, const std::string& out_dir,
                                             std::int64_t extrapolate_ahead_ns = 0);

struct TickInput {
  std::uint64_t tick = 0;
  std::int64_t now_ns = 0;        // wall time the samples were taken (staleness clock)
  std::int64_t tick_time_ns = 0;  // the tick's deadline; the post-step state is at tick_time + step
  std::span<const bridge::EgoSample> samples;  // oldest first
};

// What the ego did at a tick (recorded, and compared by the replay).
enum class EgoAction : std::uint8_t { kWaiting, kInjected, kStopping, kGone };

class Session {
 public:
  // The scenario as resolved (ApplyRate already applied). Throws on set-up errors.
  Session(const core::Scenario& scenario, const SessionOptions& options);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // One tick, steps 1-5. Never throws for bad input; SUMO errors of the ego injection are
  // counted. A SUMO error that Corridor::Step throws (e.g. a hosted vehicle's setSpeed) is caught,
  // counted as a hosted-vehicle error and the session goes on (the message is kept).
  void Tick(const TickInput& in);
  [[nodiscard]] std::uint64_t step_errors() const { return step_errors_; }
  [[nodiscard]] const std::string& first_step_error() const { return first_step_error_; }

  // True when every vehicle arrived or the scenario's max duration is reached.
  [[nodiscard]] bool Done() const;

  // Outputs of the last tick.
  [[nodiscard]] const bridge::Surroundings& surroundings() const { return surroundings_; }
  [[nodiscard]] std::span<const bridge::SignalTiming> spat() const { return spat_.span(); }
  // Signals that left the V2I range at this tick (to dispose).
  [[nodiscard]] std::span<const bridge::FixedId> spat_left() const { return spat_left_.span(); }
  [[nodiscard]] bool has_reference() const { return has_reference_; }
  [[nodiscard]] const bridge::EgoReference& reference() const { return reference_; }
  [[nodiscard]] const bridge::EgoTick& ego_tick() const { return ego_tick_; }
  [[nodiscard]] EgoAction ego_action() const { return ego_action_; }
  [[nodiscard]] const Pose& injected_pose() const { return injected_; }  // network frame
  // The lane the car's lateral offset selected at the last injection (frame.h "Lanes"; 0 on a
  // one-lane road and before the first injection). SUMO's lane of the ego is ego().lane.
  [[nodiscard]] int selected_lane() const { return selected_lane_; }
  // Valid until Finish (which closes SUMO).
  [[nodiscard]] const sim::VehicleState& ego() const { return run_->corridor().ego(); }
  [[nodiscard]] const sim::Corridor& corridor() const { return run_->corridor(); }
  // The corridor run both drivers share: its resolved options, the hosted vehicles.
  [[nodiscard]] const experiment::CorridorRun& run() const { return *run_; }
  // The server's controller of the ego's reference; nullptr for --ego-controller none.
  [[nodiscard]] const experiment::ControllerBehaviour* ego_controller() const {
    return ego_controller_.get();
  }
  [[nodiscard]] std::uint64_t ticks() const { return ticks_; }
  // This tick's outputs in the recording's form.
  [[nodiscard]] TickOutputRecord OutputRecord(std::uint64_t tick) const;
  // Session fields of the status: tick, sim time, ego health, monitor and hosted fault counters.
  void FillStatus(bridge::SessionStatus* status) const;

  // Ends the session as `ecovil run` ends (experiment::CorridorRun::Finish): SUMO closed, its
  // files checked, then the run outputs (when enabled), summary.json last; returns the metrics.
  // After it only Finish (the same result again) and Done (true) may be called.
  experiment::RunResult Finish();

 private:
  void BuildOutputs(const TickInput& in);

  core::Scenario scenario_;
  SessionOptions options_;
  TrackTransform transform_;
  std::unique_ptr<experiment::CorridorRun> run_;  // SUMO, hosted vehicles, recorder, outputs
  std::unique_ptr<experiment::ControllerBehaviour> ego_controller_;  // null for kNone
  bridge::EgoMonitor monitor_;
  bridge::EgoTick ego_tick_;
  EgoAction ego_action_ = EgoAction::kWaiting;
  bool ever_ok_ = false;
  Pose injected_;
  int lanes_ = 1;  // scenario_.RoadLanes()
  int selected_lane_ = 0;
  std::uint64_t ticks_ = 0;

  bridge::Surroundings surroundings_;
  bridge::FixedVector<bridge::SignalTiming, 16> spat_;
  bridge::FixedVector<bridge::FixedId, 16> spat_left_;
  std::vector<bool> spat_in_range_;  // per corridor signal, sized once
  bridge::EgoReference reference_;
  bool has_reference_ = false;
  std::uint64_t step_errors_ = 0;
  std::string first_step_error_;
};

}  // namespace ecovil::vil
