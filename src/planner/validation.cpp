// IsValid of the planner's option structs (core/check.h: one validation shape).

#include <cmath>
#include <string>

#include "core/check.h"
#include "planner/planner.h"
#include "planner/timing_solver.h"

namespace ecovil::planner {

namespace {
bool Finite(double x) { return std::isfinite(x); }
}  // namespace

using core::Invalid;

bool TimingOptions::IsValid(std::string* why) const {
  if (max_iterations < 1) return Invalid(why, "max_iterations", "must be >= 1");
  if (bounded_max_iterations < 1) return Invalid(why, "bounded_max_iterations", "must be >= 1");
  if (inner_max_iterations < 1) return Invalid(why, "inner_max_iterations", "must be >= 1");
  const std::pair<const char*, double> tolerances[] = {{"step_tol_s", step_tol_s},
                                                       {"multiplier_tol", multiplier_tol},
                                                       {"decrease_tol", decrease_tol},
                                                       {"speed_tol_mps", speed_tol_mps},
                                                       {"bounded_stall_rel", bounded_stall_rel},
                                                       {"inner_step_tol_mps", inner_step_tol_mps}};
  for (const auto& [name, value] : tolerances) {
    if (!Finite(value) || value < 0.0) return Invalid(why, name, "must be finite and >= 0");
  }
  return true;
}

bool Tuning::IsValid(std::string* why) const {
  if (!(r_des > 0.0 && r_des <= 1.0)) return Invalid(why, "r_des", "must be in (0, 1]");
  if (!Finite(dt_des_s) || dt_des_s < 0.0)
    return Invalid(why, "dt_des_s", "must be finite and >= 0");
  if (!Finite(dt_fea_s) || dt_fea_s < 0.0)
    return Invalid(why, "dt_fea_s", "must be finite and >= 0");
  return true;
}

bool PlannerOptions::IsValid(std::string* why) const {
  const auto bad = [](double x) { return !Finite(x); };
  if (bad(v2i_range_m) || v2i_range_m < 0.0)
    return Invalid(why, "v2i_range_m", "must be finite and >= 0");
  if (bad(speed_limit_mps) || speed_limit_mps <= 0.0)
    return Invalid(why, "speed_limit_mps", "must be > 0");
  if (!core::NestedValid(Tuning{r_des, dt_des_s, dt_fea_s}, "", why)) return false;
  if (bad(dt_grn0_s) || dt_grn0_s < 0.0)
    return Invalid(why, "dt_grn0_s", "must be finite and >= 0");
  if (bad(dt_grnf_s) || dt_grnf_s < 0.0)
    return Invalid(why, "dt_grnf_s", "must be finite and >= 0");
  if (bad(virtual_point_m) || virtual_point_m <= 0.0)
    return Invalid(why, "virtual_point_m", "must be > 0");
  if (bad(stop_time_factor) || stop_time_factor < 1.0)
    return Invalid(why, "stop_time_factor", "must be >= 1");
  if (bad(stop_comfort_decel_mps2) || stop_comfort_decel_mps2 <= 0.0)
    return Invalid(why, "stop_comfort_decel_mps2", "must be > 0");
  if (bad(cf_horizon_s) || cf_horizon_s <= 0.0) return Invalid(why, "cf_horizon_s", "must be > 0");
  if (bad(time_gap_s) || time_gap_s < 0.0)
    return Invalid(why, "time_gap_s", "must be finite and >= 0");
  if (bad(standstill_gap_m) || standstill_gap_m < 0.0)
    return Invalid(why, "standstill_gap_m", "must be finite and >= 0");
  if (bad(accel_min_mps2) || accel_min_mps2 >= 0.0)
    return Invalid(why, "accel_min_mps2", "must be < 0");
  if (bad(accel_max_mps2) || accel_max_mps2 <= 0.0)
    return Invalid(why, "accel_max_mps2", "must be > 0");
  if (bad(step_s) || step_s <= 0.0) return Invalid(why, "step_s", "must be > 0");
  if (bad(fallback_decel_mps2) || fallback_decel_mps2 <= 0.0)
    return Invalid(why, "fallback_decel_mps2", "must be > 0");
  if (bad(min_segment_time_s) || min_segment_time_s <= 0.0)
    return Invalid(why, "min_segment_time_s", "must be > 0");
  if (speed_limits.num_zones < 0 || speed_limits.num_zones > kMaxSpeedZones)
    return Invalid(why, "speed_limits", "at most " + std::to_string(kMaxSpeedZones) + " zones");
  for (int z = 0; z < speed_limits.num_zones; ++z) {
    const SpeedLimitZone& zone = speed_limits.zones[z];
    const std::string key = "speed_limits.zones[" + std::to_string(z) + "]";
    if (bad(zone.start_m) || bad(zone.limit_mps) || zone.limit_mps <= 0.0)
      return Invalid(why, key, "needs a finite start_m and limit_mps > 0");
    if (z > 0 && zone.start_m <= speed_limits.zones[z - 1].start_m)
      return Invalid(why, key, "zones must be sorted by start_m");
  }
  return core::NestedValid(timing, "timing", why);
}

}  // namespace ecovil::planner
