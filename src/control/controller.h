#pragma once
// Common interface of the hosted behaviours (AV MPC, CAV) called by the SUMO adapter and by the
// simulated ego each simulation step. Inputs and outputs are fixed-capacity value types: a step
// neither allocates nor throws.

#include <array>
#include <optional>
#include <string_view>

#include "core/signal.h"
#include "core/sim_time.h"
#include "core/status.h"
#include "planner/signal_preview.h"

namespace ecovil::control {

inline constexpr int kMaxSignalsAhead = planner::kMaxRouteSignals;

using core::LightState;

// One signal on the route: its SPaT as far as the host knows it (core/signal.h), absolute times on
// the sim clock. Beyond the V2I range only the position, state and next change are known
// (num_windows = 0).
using SignalAhead = core::SignalSpat;

// The preceding vehicle as the ego's sensors see it.
struct LeaderObservation {
  double gap_m = 0.0;        // ego front bumper to leader rear bumper
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

// The following vehicle as the ego's (rear) sensors or V2V see it: traffic "upstream" of the vehicle.
struct FollowerObservation {
  double gap_m = 0.0;        // follower front bumper to ego rear bumper
  double speed_mps = 0.0;
};

// A vehicle ahead on the route, as the VIL car's surroundings carry it (V2V / perception).
struct VehicleAhead {
  double position_m = 0.0;  // front bumper along the route
  double speed_mps = 0.0;
};
inline constexpr int kMaxVehiclesAhead = 32;

struct ControllerInput {
  core::SimTimeMs now_ms = 0;
  // Ego state along its route (front bumper).
  double position_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  std::optional<LeaderObservation> leader;
  std::optional<FollowerObservation> follower;  // nearest vehicle behind, if perceived
  // Signals ascending by position; passed ones may be listed (they are skipped).
  int num_signals = 0;
  std::array<SignalAhead, kMaxSignalsAhead> signals{};
  double speed_limit_mps = 17.8;
  std::optional<double> stop_sign_position_m;  // next stop sign along the route, if any
  // Vehicles ahead within the host's surroundings range, ascending position (only cav-q reads
  // them).
  int num_vehicles_ahead = 0;
  std::array<VehicleAhead, kMaxVehiclesAhead> vehicles_ahead{};
};

enum class DrivingMode { kFreeFlow, kCarFollowing, kStopping };

struct ControllerOutput {
  // Acceleration to realise over the next simulation step: for kinematic hosts (SUMO's
  // setSpeed(v + a dt)). Already clamped to the acceleration limits and so that v + a dt >= 0.
  double accel_mps2 = 0.0;
  // Input u for a plant with the first-order lag (the simulated ego / stand-in car), held over
  // the step; clamped to the acceleration limits.
  double command_mps2 = 0.0;
  DrivingMode mode = DrivingMode::kFreeFlow;
  // Status of the underlying solve; when !IsUsable(status) the outputs are the safe fallback.
  core::SolveStatus status = core::SolveStatus::kSolved;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // One simulation step of length step_ms starting at input.now_ms.
  [[nodiscard]] virtual ControllerOutput Step(const ControllerInput& input, core::SimTimeMs step_ms) = 0;
  // Forget any plan (e.g. after a teleport).
  virtual void Reset() = 0;
  [[nodiscard]] virtual std::string_view name() const = 0;
};

// Appends a signal to the input (keeps ascending order). Returns false when full.
bool AddSignal(ControllerInput& input, const SignalAhead& signal);
// Inserts a vehicle ahead (keeps ascending position). Returns false when full.
bool AddVehicleAhead(ControllerInput& input, const VehicleAhead& vehicle);

}  // namespace ecovil::control
