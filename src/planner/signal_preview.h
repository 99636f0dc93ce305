#pragma once
// SPaT-like signal input of the planner (PLANNER.md §1-2): per signal its stop-line position and a
// fixed-capacity list of upcoming green windows [onset, onset + green + amber) in absolute seconds.
// This is the planner's seconds view of core::SignalSpat (core/signal.h, integer ms): the planner's
// equations are in seconds, and its own test problems (MakePeriodicSpat, the regression cases) have
// onsets that are not whole milliseconds, so the view is kept rather than rounding them. It is
// made from the sim clock's SPaT in one place, ToPlannerSpat.

#include <array>

#include "core/signal.h"

namespace ecovil::planner {

inline constexpr int kMaxWindows = core::kMaxGreenWindows;  // green windows kept per signal
inline constexpr int kMaxRouteSignals = 16;  // signals a preview may list (only kMaxSignals are used)

// [start_s, end_s) in absolute seconds: a green window, or the usable part of one.
struct TimeWindow {
  double start_s = 0.0;  // green onset g
  double end_s = 0.0;    // g + Delta_t_grn (green + amber), exclusive
};

struct SignalSpat {
  double position_m = 0.0;  // stop line s_i
  int num_windows = 0;      // windows sorted by start, non-overlapping
  std::array<TimeWindow, kMaxWindows> windows{};
};

struct SignalPreview {
  int num_signals = 0;  // sorted by position
  std::array<SignalSpat, kMaxRouteSignals> signals{};
};

// Periodic fixed-time programme of one signal.
struct PeriodicTiming {
  double position_m = 0.0;
  double cycle_s = 90.0;
  double green_onset_s = 0.0;  // any green onset of the programme (absolute time)
  double green_s = 46.0;
  double amber_s = 5.0;
};

// The `num_windows` (<= kMaxWindows) windows of `timing` that have not ended at `now_s`, the first
// possibly in progress. Invalid timing (cycle <= 0, green + amber <= 0) gives no windows.
[[nodiscard]] SignalSpat MakePeriodicSpat(const PeriodicTiming& timing, double now_s,
                                          int num_windows = kMaxWindows);

// The planner's view of a signal's SPaT: position and windows, ms -> s by core::ToSeconds (exact
// for whole seconds; the same doubles the SUMO adapter produced before the ms vocabulary). Each
// window becomes its guaranteed part [latest_start_ms, end_ms) (core::GreenWindow), green or amber
// whatever an actuated controller decides; an actuated window without one becomes empty
// [end_ms, end_ms) (kept in place, never selected), so the planner never plans an entry the signal
// does not promise. Fixed time: [start_ms, end_ms), all windows kept, as before.
[[nodiscard]] SignalSpat ToPlannerSpat(const core::SignalSpat& spat);

// Appends a signal (keeps the preview sorted by position). Returns false when full.
bool AddSignal(SignalPreview& preview, const SignalSpat& signal);

}  // namespace ecovil::planner
