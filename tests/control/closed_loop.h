#pragma once
// Closed-loop harness for controller tests: the controller drives the lag vehicle model (no SUMO).

#include <cmath>
#include <functional>
#include <optional>

#include "control/controller.h"
#include "control/vehicle_model.h"
#include "planner/signal_preview.h"

namespace ecovil::test {

struct LeaderTrack {  // kinematic leader (rear bumper position)
  double position_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

struct ClosedLoopLog {
  double min_gap_m = 1e9;
  double max_position_m = -1e9;
  double min_accel_mps2 = 1e9;
  double max_accel_mps2 = -1e9;
  double max_speed_mps = 0.0;
  int steps = 0;
};

// Per-step hook: fills signals / leader in `input` given the time (s); returns nothing.
using InputHook = std::function<void(double t_s, control::ControllerInput& input)>;
// Per-step leader update: given t_s and dt, advance the leader.
using LeaderHook = std::function<void(double t_s, double dt_s, LeaderTrack& leader)>;

inline ClosedLoopLog RunClosedLoop(control::Controller& controller, control::VehicleModel& ego,
                                   double duration_s, core::SimTimeMs step_ms,
                                   const InputHook& signals, std::optional<LeaderTrack> leader = {},
                                   const LeaderHook& move_leader = {}, double speed_limit_mps = 15.0) {
  ClosedLoopLog log;
  const double dt_s = core::ToSeconds(step_ms);
  const int steps = static_cast<int>(duration_s / dt_s + 0.5);
  for (int i = 0; i < steps; ++i) {
    const double t_s = i * dt_s;
    control::ControllerInput in;
    in.now_ms = i * step_ms;
    in.position_m = ego.state().position_m;
    in.speed_mps = ego.state().speed_mps;
    in.accel_mps2 = ego.state().accel_mps2;
    in.speed_limit_mps = speed_limit_mps;
    if (leader) {
      const double gap_m = leader->position_m - ego.state().position_m;
      log.min_gap_m = std::min(log.min_gap_m, gap_m);
      in.leader = control::LeaderObservation{gap_m, leader->speed_mps, leader->accel_mps2};
    }
    if (signals) signals(t_s, in);
    const control::ControllerOutput out = controller.Step(in, step_ms);
    (void)ego.Step(out.command_mps2, step_ms);
    if (leader && move_leader) move_leader(t_s, dt_s, *leader);
    log.max_position_m = std::max(log.max_position_m, ego.state().position_m);
    log.min_accel_mps2 = std::min(log.min_accel_mps2, ego.state().accel_mps2);
    log.max_accel_mps2 = std::max(log.max_accel_mps2, ego.state().accel_mps2);
    log.max_speed_mps = std::max(log.max_speed_mps, ego.state().speed_mps);
    ++log.steps;
  }
  if (leader) log.min_gap_m = std::min(log.min_gap_m, leader->position_m - ego.state().position_m);
  return log;
}

// Kinematic leader with a commanded acceleration, speed kept >= 0.
inline void MoveLeader(LeaderTrack& l, double accel_mps2, double dt_s) {
  double a = accel_mps2;
  if (l.speed_mps + a * dt_s < 0.0) a = -l.speed_mps / dt_s;
  l.position_m += l.speed_mps * dt_s + 0.5 * a * dt_s * dt_s;
  l.speed_mps += a * dt_s;
  l.accel_mps2 = a;
}

// A signal seen at now_ms whose current state ends time_to_change_s later (no SPaT windows).
inline control::SignalAhead Signal(core::SimTimeMs now_ms, double position_m,
                                   control::LightState state, double time_to_change_s) {
  control::SignalAhead s;
  s.position_m = position_m;
  s.state = state;
  s.next_change_ms = now_ms + core::FromSeconds(time_to_change_s);
  return s;
}

// The SPaT windows of a planner-side (seconds) signal on the sim clock.
inline void SetWindows(control::SignalAhead& s, const planner::SignalSpat& spat) {
  s.num_windows = spat.num_windows;
  for (int w = 0; w < spat.num_windows; ++w) {
    s.windows[w] = {core::FromSeconds(spat.windows[w].start_s),
                    core::FromSeconds(spat.windows[w].end_s)};
  }
}

// A fixed-time signal seen at time t: current state, time to change and (with_spat) its windows.
inline control::SignalAhead PeriodicSignal(const planner::PeriodicTiming& p, double t_s,
                                           bool with_spat = true) {
  control::SignalAhead s;
  s.position_m = p.position_m;
  double phase = std::fmod(t_s - p.green_onset_s, p.cycle_s);
  if (phase < 0.0) phase += p.cycle_s;
  if (phase < p.green_s) {
    s.state = core::LightState::kGreen;
    s.next_change_ms = core::FromSeconds(t_s + p.green_s - phase);
  } else if (phase < p.green_s + p.amber_s) {
    s.state = core::LightState::kAmber;
    s.next_change_ms = core::FromSeconds(t_s + p.green_s + p.amber_s - phase);
  } else {
    s.state = core::LightState::kRed;
    s.next_change_ms = core::FromSeconds(t_s + p.cycle_s - phase);
  }
  if (with_spat) SetWindows(s, planner::MakePeriodicSpat(p, t_s));
  return s;
}

}  // namespace ecovil::test
