#pragma once
// Signal phase and timing (SPaT) from a SUMO program: current state, time to the next change, and
// the upcoming green windows (green + amber), in the vocabulary of core/signal.h. Pure: no SUMO
// calls, so it is unit-testable; the SUMO adapter feeds it the program logic, the current phase,
// getNextSwitch() and the current phase's start, all on SUMO's integer millisecond clock.
//
// Fixed time: every time is a single value. Actuated / delay-based programmes (phases with
// minDur != maxDur): after minDur the controller may end a phase at any step, up to maxDur, so each
// time is a range [earliest, latest] (J2735 minEndTime / maxEndTime): the current phase ends in
// [max(now, start + minDur), start + maxDur], and a later phase's earliest (latest) times add up
// the minDur (maxDur) of the phases before it.

#include <string>
#include <vector>

#include "core/signal.h"
#include "core/sim_time.h"

namespace ecovil::sim {

// One phase of the movement's programme; state from core::LightStateFromSumo. min/max duration:
// libsumo's TraCIPhase minDur / maxDur of an actuated or delay-based programme; -1 = duration_ms
// (fixed; a static programme's phases keep -1, SUMO ignores their minDur/maxDur). A phase whose
// min and max are equal is fixed and lasts duration_ms, as before.
struct ProgramPhase {
  core::SimTimeMs duration_ms = 0;
  core::LightState state = core::LightState::kRed;
  core::SimTimeMs min_duration_ms = -1;
  core::SimTimeMs max_duration_ms = -1;
};

// phase_start_ms of BuildSpat when the current phase's start is not known: next_switch_ms minus
// its duration is used (exact for fixed time).
inline constexpr core::SimTimeMs kUnknownPhaseStart = -1'000'000'000'000'000;

inline constexpr int kMaxSpatWindows = core::kMaxGreenWindows;

// core::SignalSpat plus the signal's SUMO id.
struct SignalSpat : core::SignalSpat {
  std::string id;
};

// Builds SPaT at `now_ms` for a program whose phase `current_phase` began at `phase_start_ms` and,
// if it is fixed, ends at `next_switch_ms` (an actuated phase's end follows from its start and its
// min/max duration). Covers at least `min_cycles` nominal cycles (sum of duration_ms) ahead,
// bounded by kMaxSpatWindows windows. A programme whose phases are all fixed gives exactly the
// fixed-time SPaT (every latest = earliest, actuated = false).
[[nodiscard]] SignalSpat BuildSpat(const std::vector<ProgramPhase>& phases, int current_phase,
                                   core::SimTimeMs next_switch_ms, core::SimTimeMs now_ms,
                                   int min_cycles = 3,
                                   core::SimTimeMs phase_start_ms = kUnknownPhaseStart);

}  // namespace ecovil::sim
