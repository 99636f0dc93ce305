#pragma once
// Queue-aware entering times (the `cav-q` controller; docs/queue-aware.md, equations Q1-Q4).
// From SPaT and the vehicles the CAV perceives ahead (ControllerInput::vehicles_ahead, the VIL
// car's surroundings) it predicts when each vehicle ahead crosses each connected stop line, with a
// saturation-flow queue model, and from that the earliest time the CAV itself should enter each
// green window: after the queue in front of it has discharged, instead of the green onset plus the
// fixed margins dt_des / dt_fea of PLANNER.md E4. Allocation-free; never throws in Estimate.

#include <array>
#include <string>

#include "control/controller.h"
#include "planner/signal_preview.h"

namespace ecovil::control {

// Queue model (Q1-Q3): the k-th vehicle of a standing queue (k = 1, 2, ..) crosses the stop line at
// g + L + k h_s. Defaults calibrated on SUMO's W99 humans (vissim set, heterogeneous) at the start
// signal and the corridor signals of both routes (docs/queue-aware.md "Calibration"): least squares
// over 14-vehicle queues gives h_s = 1.49..1.56 s and L = -0.37..-0.52 s (the first crosses 0.61 s
// after the onset: W99 drivers start at once and accelerate at 3.5 m/s^2; the textbook values are
// h_s = 2 s, L = 2 s).
struct QueueModel {
  double saturation_headway_s = 1.5;  // h_s: stop-line headway of a discharging queue
  double startup_lost_time_s = -0.4;  // L: onset to first crossing, minus h_s (may be < 0)
  double jam_spacing_m = 7.5;       // front-to-front spacing in a standing queue (queue_spacing_m)
  double queued_speed_mps = 2.0;    // a vehicle ahead slower than this is standing in the queue
  double perception_m = 300.0;      // vehicles further ahead than this are ignored
  double green_end_margin_s = 2.0;  // nobody crosses in the last seconds of a window (dt_grnf)
  double delay_threshold_s = 0.5;   // held this much beyond its free arrival: it was queued

  [[nodiscard]] bool IsValid(std::string* why) const;  // core/check.h's shape
};

// Per connected signal ahead (index into ControllerInput::signals) and green window.
struct QueueEstimate {
  int num_signals = 0;  // = the input's num_signals (clamped)
  // Predicted crossing of the last vehicle ahead that the light or the queue held in that window
  // (Q3); -1e9 when none: no queue to wait for.
  std::array<std::array<double, planner::kMaxWindows>, kMaxSignalsAhead> discharge_s{};
  // Earliest entering time for the CAV (Q4): max(window start, discharge + h_s).
  std::array<std::array<double, planner::kMaxWindows>, kMaxSignalsAhead> enter_s{};
  std::array<int, kMaxSignalsAhead>
      vehicles_considered{};  // vehicles ahead in the signal's stretch
  std::array<std::array<int, planner::kMaxWindows>, kMaxSignalsAhead> queued{};  // held, per window
  // The ego stands in the queue of this signal itself (it is slower than queued_speed_mps and the
  // signal is the first ahead): its entering time is then set by the vehicles in front of it
  // through the car-following level, and Q4 leaves that signal's windows as SPaT gives them.
  // Shifting them as well made a standing cav-q plan a slower launch than its leaders' and fall
  // behind the discharging queue (peachtree, partial-q, 300 m: the string behind it missed s2).
  std::array<bool, kMaxSignalsAhead> ego_in_queue{};
};

inline constexpr double kNoQueue = -1e9;

// Q1-Q4 for every connected signal of `in` (signals with green windows). The vehicles considered
// for signal i are those ahead of the ego and after the previous signal (or the ego), before the
// stop line, within perception_m of the ego.
void EstimateQueues(const ControllerInput& in, const QueueModel& model, QueueEstimate& out);

// Q4 applied to the planner's preview of signal `signal_index` (its windows copied from the input
// in order): each window's start becomes max(g, enter - dt_grn0), so that the usable part the
// selector forms (PLANNER.md §2, [g + dt_grn0, ...]) begins at the queue-aware entering time; a
// window left with less than `min_usable_s` of usable green is dropped (the queue takes it all),
// unless it is the last one.
void ApplyQueueEstimate(const QueueEstimate& estimate, int signal_index, double dt_grn0_s,
                        double dt_grnf_s, double min_usable_s, planner::SignalSpat& spat);

}  // namespace ecovil::control
