#pragma once
// Signal phase and timing (SPaT) from a fixed-time SUMO program: current state, time to the next
// change, and the upcoming green windows (green + amber), in the vocabulary of core/signal.h. Pure:
// no SUMO calls, so it is unit-testable; the SUMO adapter feeds it the program logic, the current
// phase and getNextSwitch(), all on SUMO's integer millisecond clock.

#include <string>
#include <vector>

#include "core/signal.h"
#include "core/sim_time.h"

namespace ecovil::sim {

// One phase of the movement's programme; state from core::LightStateFromSumo.
struct ProgramPhase {
  core::SimTimeMs duration_ms = 0;
  core::LightState state = core::LightState::kRed;
};

inline constexpr int kMaxSpatWindows = core::kMaxGreenWindows;

// core::SignalSpat plus the signal's SUMO id.
struct SignalSpat : core::SignalSpat {
  std::string id;
};

// Builds SPaT at `now_ms` for a program whose phase `current_phase` ends at `next_switch_ms`.
// Covers at least `min_cycles` full cycles ahead (bounded by kMaxSpatWindows windows).
[[nodiscard]] SignalSpat BuildSpat(const std::vector<ProgramPhase>& phases, int current_phase,
                                   core::SimTimeMs next_switch_ms, core::SimTimeMs now_ms,
                                   int min_cycles = 3);

}  // namespace ecovil::sim
