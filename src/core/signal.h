#pragma once
// The one signal vocabulary of every layer (issue 13): a light's state, its green windows on the
// sim clock in integer milliseconds (SUMO's SUMOTime and the IDL's start_ms/end_ms), and the SPaT
// of one signal. sim builds it from SUMO's programme (sim/spat.h), the hosted controllers read it
// as their signal input (control::SignalAhead), the VIL bridge publishes it (bridge::SignalTiming),
// the metrics compare its states and the planner takes its seconds view (planner::ToPlannerSpat).

#include <array>
#include <cstdint>
#include <string_view>

#include "core/sim_time.h"

namespace ecovil::core {

enum class LightState : std::uint8_t { kRed, kAmber, kGreen };

// The one mapping from SUMO's signal state characters (a libsumo TrafficLight state string has one
// per controlled link): 'G'/'g' green (priority / permissive), 'y'/'Y' amber; everything else
// ('r', 'u' red-amber, 's' stop, 'o'/'O' off) is treated as red.
[[nodiscard]] constexpr LightState LightStateFromSumo(char c) {
  if (c == 'G' || c == 'g') return LightState::kGreen;
  if (c == 'y' || c == 'Y') return LightState::kAmber;
  return LightState::kRed;
}

[[nodiscard]] constexpr std::string_view ToString(LightState s) {
  switch (s) {
    case LightState::kRed:
      return "red";
    case LightState::kAmber:
      return "amber";
    case LightState::kGreen:
      return "green";
  }
  return "unknown";
}

// [start_ms, end_ms) on the sim clock: green onset to the end of the amber that follows. For an
// actuated (or delay-based) programme the onset and the end are ranges, J2735's minEndTime /
// maxEndTime style: the onset lies in [start_ms, latest_start_ms], the end in [end_ms, max_end_ms].
// A fixed-time window has latest_start_ms == start_ms and max_end_ms == end_ms, which the default
// member initialisers give every two-value GreenWindow{start, end}.
struct GreenWindow {
  SimTimeMs start_ms = 0;                // earliest possible green onset (fixed time: the onset)
  SimTimeMs end_ms = 0;                  // earliest end of green + amber (J2735 minEndTime)
  SimTimeMs latest_start_ms = start_ms;  // latest possible onset (fixed time: = start_ms)
  SimTimeMs max_end_ms = end_ms;         // latest possible end (J2735 maxEndTime; fixed: = end_ms)

  // Green or amber whatever the controller decides: [latest_start_ms, end_ms). Empty when the
  // latest onset is not before the earliest end; nothing may then be planned on the window.
  [[nodiscard]] constexpr bool HasGuaranteedPart() const { return latest_start_ms < end_ms; }
  // Fixed time: the onset and the end are single values.
  [[nodiscard]] constexpr bool IsFixed() const {
    return latest_start_ms == start_ms && max_end_ms == end_ms;
  }
  friend bool operator==(const GreenWindow&, const GreenWindow&) = default;
};

// Windows kept per signal (>= 3 cycles of the programmes).
inline constexpr int kMaxGreenWindows = 6;

// next_change_ms of a signal whose change time is unknown: 1e9 s ahead.
inline constexpr SimTimeMs kUnknownChangeMs = 1'000'000'000'000;

// The SPaT of one signal as far as the receiver knows it.
struct SignalSpat {
  double position_m = 0.0;  // stop line along the route
  LightState state = LightState::kGreen;
  SimTimeMs state_start_ms = 0;  // when the current state began
  // Earliest end of the current state (J2735 minEndTime; min = likely = max end for fixed time).
  SimTimeMs next_change_ms = kUnknownChangeMs;
  // Latest end of the current state (J2735 maxEndTime; = next_change_ms for fixed time).
  SimTimeMs next_change_max_ms = kUnknownChangeMs;
  // Some phase of the programme has minDur != maxDur (actuated / delay-based): the windows' and
  // the change's bounds may differ. False for fixed time.
  bool actuated = false;
  SimTimeMs cycle_ms = 0;  // programme cycle; 0 when actuated (not periodic)
  int num_windows = 0;     // windows ending after now, ascending, the current one first
  std::array<GreenWindow, kMaxGreenWindows> windows{};

  // Seconds until the current state ends. Written as the difference of the two seconds values (not
  // the seconds of the difference) so that it equals what the layers computed before issue 13.
  [[nodiscard]] double TimeToChangeS(SimTimeMs now_ms) const {
    return ToSeconds(next_change_ms) - ToSeconds(now_ms);
  }
};

}  // namespace ecovil::core
