#pragma once
// Signal phase and timing (SPaT) from a fixed-time SUMO program: current state, time to the next
// change, and the upcoming green windows (green + amber). Pure: no SUMO calls, so it is unit-testable;
// the SUMO adapter feeds it the program logic, the current phase and getNextSwitch().

#include <array>
#include <string>
#include <vector>

namespace ecovil::sim {

// One movement's light: 'G' (green), 'y' (amber), 'r' (red).
struct ProgramPhase {
  double duration_s = 0.0;
  char state = 'r';
};

// [start, end) on the scenario clock: green onset to end of the following amber.
struct GreenWindow {
  double start_s = 0.0;
  double end_s = 0.0;
};

inline constexpr int kMaxSpatWindows = 6;

struct SignalSpat {
  std::string id;
  double position_m = 0.0;      // stop line along the route
  char state = 'r';             // current state
  double state_start_s = 0.0;   // when the current state began
  double next_change_s = 0.0;   // when it ends (J2735 min = likely = max end time for fixed time)
  double cycle_s = 0.0;
  int num_windows = 0;          // windows ending after now, the current one first if in G/y
  std::array<GreenWindow, kMaxSpatWindows> windows{};

  [[nodiscard]] double TimeToChange(double now_s) const { return next_change_s - now_s; }
};

// Normalises SUMO's state characters ('G'/'g' green, 'y'/'Y' amber, else red).
[[nodiscard]] char NormaliseState(char c);

// Builds SPaT at `now_s` for a program whose phase `current_phase` ends at `next_switch_s`.
// Covers at least `min_cycles` full cycles ahead (bounded by kMaxSpatWindows windows).
[[nodiscard]] SignalSpat BuildSpat(const std::vector<ProgramPhase>& phases, int current_phase,
                                   double next_switch_s, double now_s, int min_cycles = 3);

}  // namespace ecovil::sim
