#pragma once
// Piecewise-constant speed limit along the route (PLANNER.md §2: sub-segments j of segment i with
// limit v_max,i,j and length l_i,j). Fixed capacity, no allocation.

#include <array>

namespace ecovil::planner {

inline constexpr int kMaxSpeedZones = 8;

struct SpeedLimitZone {
  double start_m = 0.0;    // the zone holds on [start_m, next zone's start_m)
  double limit_mps = 0.0;  // > 0
};

struct SpeedLimitProfile {
  int num_zones = 0;  // 0: the default (constant) limit everywhere; before the first zone: the default
  std::array<SpeedLimitZone, kMaxSpeedZones> zones{};  // sorted by start_m
};

[[nodiscard]] double SpeedLimitAt(const SpeedLimitProfile& profile, double default_mps, double s_m);

// E1: xi_min = sum_j l_j / v_max,j over [from_m, to_m].
[[nodiscard]] double MinTravelTime(const SpeedLimitProfile& profile, double default_mps, double from_m,
                                   double to_m);

// Lowest limit met on [from_m, to_m] (the peak-speed guard's bound for that segment).
[[nodiscard]] double LowestLimit(const SpeedLimitProfile& profile, double default_mps, double from_m, double to_m);

}  // namespace ecovil::planner
