#include "planner/speed_limits.h"

#include <algorithm>
#include <cmath>

namespace ecovil::planner {

namespace {
// Limit of zone k (-1: before the first zone); non-positive or non-finite limits fall back to the
// default so no division by zero can follow.
double ZoneLimit(const SpeedLimitProfile& p, double default_mps, int k) {
  if (k < 0) return default_mps;
  const double v = p.zones[k].limit_mps;
  return std::isfinite(v) && v > 0.0 ? v : default_mps;
}
int ZoneCount(const SpeedLimitProfile& p) { return std::clamp(p.num_zones, 0, kMaxSpeedZones); }
}  // namespace

double SpeedLimitAt(const SpeedLimitProfile& p, double default_mps, double s_m) {
  int k = -1;
  for (int z = 0; z < ZoneCount(p); ++z)
    if (p.zones[z].start_m <= s_m) k = z;
  return ZoneLimit(p, default_mps, k);
}

double MinTravelTime(const SpeedLimitProfile& p, double default_mps, double from_m, double to_m) {
  if (!(to_m > from_m)) return 0.0;
  const int nz = ZoneCount(p);
  double t = 0.0, s = from_m;
  while (s < to_m) {
    int k = -1;
    for (int z = 0; z < nz; ++z)
      if (p.zones[z].start_m <= s) k = z;
    double end = to_m;
    for (int z = 0; z < nz; ++z)
      if (p.zones[z].start_m > s) {
        end = std::min(end, p.zones[z].start_m);
        break;
      }
    t += (end - s) / ZoneLimit(p, default_mps, k);
    s = end;
  }
  return t;
}

double LowestLimit(const SpeedLimitProfile& p, double default_mps, double from_m, double to_m) {
  double v = SpeedLimitAt(p, default_mps, from_m);
  for (int z = 0; z < ZoneCount(p); ++z)
    if (p.zones[z].start_m > from_m && p.zones[z].start_m < to_m) v = std::min(v, ZoneLimit(p, default_mps, z));
  return v;
}

}  // namespace ecovil::planner
