#include "bridge/ego_monitor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/check.h"

namespace ecovil::bridge {

bool EgoMonitorOptions::IsValid(std::string* why) const {
  if (!core::NestedValid(validator, "validator", why)) return false;
  if (stale_after_ns <= 0) return core::Invalid(why, "stale_after_ns", "must be > 0");
  if (max_extrapolation_ns < 0) return core::Invalid(why, "max_extrapolation_ns", "must be >= 0");
  return true;
}

EgoState ExtrapolateEgo(const EgoState& s, std::int64_t to_ns, std::int64_t max_extrapolation_ns) {
  const std::int64_t dt_ns = std::clamp<std::int64_t>(to_ns - s.stamp_ns, 0, max_extrapolation_ns);
  double dt_s = static_cast<double>(dt_ns) * 1e-9;
  // Braking to a stop within dt: integrate only up to the stop (v + a t = 0 at t = -v / a).
  if (s.accel_mps2 < 0.0 && s.speed_mps + s.accel_mps2 * dt_s < 0.0)
    dt_s = std::max(0.0, -s.speed_mps / s.accel_mps2);
  const double d_m = std::max(0.0, s.speed_mps * dt_s + 0.5 * s.accel_mps2 * dt_s * dt_s);
  const double h_rad = s.heading_deg * M_PI / 180.0;
  EgoState out = s;
  out.x_m += d_m * std::sin(h_rad);
  out.y_m += d_m * std::cos(h_rad);
  out.speed_mps = std::max(0.0, s.speed_mps + s.accel_mps2 * dt_s);
  if (out.has_route_position) out.route_position_m += d_m;
  out.stamp_ns = s.stamp_ns + dt_ns;
  return out;
}

EgoMonitor::EgoMonitor(const EgoMonitorOptions& options)
    : options_(options), validator_(options.validator) {
  core::RequireValid(options_, "EgoMonitorOptions");
}

EgoTick EgoMonitor::Finish(EgoTick t, std::int64_t now_ns) {
  EgoHealth h = EgoHealth::kNoData;
  if (has_state_ && now_ns - newest_.arrival_ns <= options_.stale_after_ns) {
    h = EgoHealth::kOk;  // an occasional rejected sample between good ones keeps the ego ok
  } else if (has_receipt_ && now_ns - last_receipt_ns_ <= options_.stale_after_ns) {
    h = EgoHealth::kRejected;  // samples arrive, none usable
  } else if (has_state_ || has_receipt_) {
    h = EgoHealth::kStale;
  }
  const bool bad = h == EgoHealth::kStale || h == EgoHealth::kRejected;
  const bool was_bad = health_ == EgoHealth::kStale || health_ == EgoHealth::kRejected;
  t.became_stale = bad && !was_bad;
  t.recovered = h == EgoHealth::kOk && was_bad;
  if (t.became_stale) ++stale_episodes_;
  health_ = h;
  t.health = h;
  t.has_state = has_state_;
  if (has_state_) t.newest = newest_;
  return t;
}

void EgoMonitor::FillFaults(FaultCounters* f) const {
  validator_.FillFaults(f);
  f->stale_episodes = stale_episodes_;
}

}  // namespace ecovil::bridge
