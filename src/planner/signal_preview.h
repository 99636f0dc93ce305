#pragma once
// SPaT-like signal input of the planner (PLANNER.md §1-2): per signal its stop-line position and a
// fixed-capacity list of upcoming green windows [onset, onset + green + amber) in absolute seconds.

#include <array>

namespace ecovil::planner {

inline constexpr int kMaxWindows = 6;        // green windows kept per signal (>= 3 cycles)
inline constexpr int kMaxRouteSignals = 16;  // signals a preview may list (only kMaxSignals are used)

struct GreenWindow {
  double start_s = 0.0;  // green onset g
  double end_s = 0.0;    // g + Delta_t_grn (green + amber), exclusive
};

struct SignalSpat {
  double position_m = 0.0;  // stop line s_i
  int num_windows = 0;      // windows sorted by start, non-overlapping
  std::array<GreenWindow, kMaxWindows> windows{};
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

// Appends a signal (keeps the preview sorted by position). Returns false when full.
bool AddSignal(SignalPreview& preview, const SignalSpat& signal);

}  // namespace ecovil::planner
