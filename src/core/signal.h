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

// [start_ms, end_ms) on the sim clock: green onset to the end of the amber that follows.
struct GreenWindow {
  SimTimeMs start_ms = 0;
  SimTimeMs end_ms = 0;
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
  // When the current state ends (J2735 min = likely = max end time for fixed time).
  SimTimeMs next_change_ms = kUnknownChangeMs;
  SimTimeMs cycle_ms = 0;
  int num_windows = 0;  // windows ending after now, ascending, the current one first
  std::array<GreenWindow, kMaxGreenWindows> windows{};

  // Seconds until the current state ends. Written as the difference of the two seconds values (not
  // the seconds of the difference) so that it equals what the layers computed before issue 13.
  [[nodiscard]] double TimeToChangeS(SimTimeMs now_ms) const {
    return ToSeconds(next_change_ms) - ToSeconds(now_ms);
  }
};

}  // namespace ecovil::core
