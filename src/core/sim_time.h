#pragma once
// Simulation time is an integer count of milliseconds, as SUMO's SUMOTime.

#include <cstdint>

namespace ecovil::core {

using SimTimeMs = std::int64_t;

[[nodiscard]] constexpr double ToSeconds(SimTimeMs t_ms) { return static_cast<double>(t_ms) * 1e-3; }

// Rounds to the nearest millisecond.
[[nodiscard]] constexpr SimTimeMs FromSeconds(double t_s) {
  return static_cast<SimTimeMs>(t_s * 1e3 + (t_s >= 0 ? 0.5 : -0.5));
}

}  // namespace ecovil::core
