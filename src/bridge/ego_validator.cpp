#include "bridge/ego_validator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/check.h"

namespace ecovil::bridge {

std::string_view ToString(EgoRejection r) {
  switch (r) {
    case EgoRejection::kNone:
      return "accepted";
    case EgoRejection::kNonFinite:
      return "non_finite";
    case EgoRejection::kImplausibleSpeed:
      return "implausible_speed";
    case EgoRejection::kImplausibleAccel:
      return "implausible_accel";
    case EgoRejection::kStampNotIncreasing:
      return "stamp_not_increasing";
    case EgoRejection::kStampOutOfRange:
      return "stamp_out_of_range";
    case EgoRejection::kPositionJump:
      return "position_jump";
    case EgoRejection::kSpeedJump:
      return "speed_jump";
    case EgoRejection::kOffRoad:
      return "off_road";
    case EgoRejection::kForeignPublisher:
      return "foreign_publisher";
    case EgoRejection::kCount:
      break;
  }
  return "unknown";
}

std::array<char, 24> BoundedNumber(double v) {
  std::array<char, 24> out{};
  std::snprintf(out.data(), out.size(), std::abs(v) < 1e9 ? "%.1f" : "%.3g", v);
  return out;
}

namespace {

// a - b without signed overflow: saturated at the int64 range (a stamp of INT64_MIN is then
// far out of range, as it is, instead of undefined behaviour).
std::int64_t SubSat(std::int64_t a, std::int64_t b) {
  std::int64_t r = 0;
  if (!__builtin_sub_overflow(a, b, &r)) return r;
  return b < 0 ? std::numeric_limits<std::int64_t>::max()
               : std::numeric_limits<std::int64_t>::min();
}

}  // namespace

bool EgoValidatorOptions::IsValid(std::string* why) const {
  using core::Invalid;
  if (!std::isfinite(min_speed_mps)) return Invalid(why, "min_speed_mps", "must be finite");
  if (!std::isfinite(max_speed_mps) || !(min_speed_mps < max_speed_mps))
    return Invalid(why, "max_speed_mps", "must be finite and > min_speed_mps");
  if (!std::isfinite(max_abs_accel_mps2) || !(max_abs_accel_mps2 > 0.0))
    return Invalid(why, "max_abs_accel_mps2", "must be > 0");
  if (!std::isfinite(jump_margin_m) || !(jump_margin_m >= 0.0))
    return Invalid(why, "jump_margin_m", "must be >= 0");
  if (!std::isfinite(speed_jump_margin_mps) || !(speed_jump_margin_mps >= 0.0))
    return Invalid(why, "speed_jump_margin_mps", "must be >= 0");
  if (continuity_window_ns <= 0) return Invalid(why, "continuity_window_ns", "must be > 0");
  if (owner_silence_ns <= 0) return Invalid(why, "owner_silence_ns", "must be > 0");
  if (!std::isfinite(max_distance_to_road_m) || !(max_distance_to_road_m >= 0.0))
    return Invalid(why, "max_distance_to_road_m", "must be >= 0");
  if (!std::isfinite(max_rebind_reach_m) || !(max_rebind_reach_m >= 0.0))
    return Invalid(why, "max_rebind_reach_m", "must be >= 0");
  return true;
}

EgoVerdict CheckEgoSample(const EgoState& s, std::int64_t arrival_ns, const EgoHistory& h,
                          std::optional<double> distance_to_road_m, const EgoValidatorOptions& o) {
  // Every numeric field first: a NaN would pass the range tests below (comparisons are false).
  const bool finite = std::isfinite(s.x_m) && std::isfinite(s.y_m) &&
                      std::isfinite(s.heading_deg) && std::isfinite(s.speed_mps) &&
                      std::isfinite(s.accel_mps2) &&
                      (!s.has_route_position || std::isfinite(s.route_position_m));
  if (!finite) return {EgoRejection::kNonFinite};
  if (s.speed_mps < o.min_speed_mps || s.speed_mps > o.max_speed_mps)
    return {EgoRejection::kImplausibleSpeed};
  if (std::abs(s.accel_mps2) > o.max_abs_accel_mps2) return {EgoRejection::kImplausibleAccel};
  if (o.max_stamp_age_ns > 0 && SubSat(arrival_ns, s.stamp_ns) > o.max_stamp_age_ns)
    return {EgoRejection::kStampOutOfRange};
  if (o.max_stamp_lead_ns > 0 && SubSat(s.stamp_ns, arrival_ns) > o.max_stamp_lead_ns)
    return {EgoRejection::kStampOutOfRange};
  if (distance_to_road_m.has_value() &&
      (!std::isfinite(*distance_to_road_m) || *distance_to_road_m > o.max_distance_to_road_m))
    return {EgoRejection::kOffRoad};
  if (!h.has_previous) return {};

  const EgoState& p = h.previous;
  // After a silence the first pose lies within the kinematic reach of the gap, capped at
  // max_rebind_reach_m (a stranger posing elsewhere, or far after a long silence, is not the ego).
  const auto within_rebind_reach = [&](std::int64_t gap_ns) {
    const double gap_s = static_cast<double>(std::max<std::int64_t>(gap_ns, 0)) * 1e-9;
    const double v_max_mps = std::max(std::abs(p.speed_mps), std::abs(s.speed_mps));
    const double reach_m = std::min(v_max_mps * gap_s + 0.5 * o.max_abs_accel_mps2 * gap_s * gap_s,
                                    o.max_rebind_reach_m) +
                           o.jump_margin_m;
    return std::hypot(s.x_m - p.x_m, s.y_m - p.y_m) <= reach_m;
  };
  const std::int64_t arrival_gap_ns = SubSat(arrival_ns, h.previous_arrival_ns);
  if (s.publisher_id != p.publisher_id) {
    // A different program claims the ego: only after the owner fell silent (e.g. the car
    // restarted).
    if (arrival_gap_ns < o.owner_silence_ns) return {EgoRejection::kForeignPublisher};
    if (!within_rebind_reach(std::max(SubSat(s.stamp_ns, p.stamp_ns), arrival_gap_ns)))
      return {EgoRejection::kPositionJump};
    return {EgoRejection::kNone, true};
  }
  if (s.stamp_ns <= p.stamp_ns) return {EgoRejection::kStampNotIncreasing};
  const std::int64_t dt_ns = SubSat(s.stamp_ns, p.stamp_ns);
  if (dt_ns > o.continuity_window_ns) {
    if (!within_rebind_reach(dt_ns)) return {EgoRejection::kPositionJump};
    return {};
  }
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  // Kinematic bound on the distance travelled in dt: the faster of the two speeds plus the
  // largest plausible acceleration over dt, plus the position noise margin.
  const double v_bound_mps = std::max(std::abs(p.speed_mps), std::abs(s.speed_mps));
  const double max_travel_m =
      v_bound_mps * dt_s + 0.5 * o.max_abs_accel_mps2 * dt_s * dt_s + o.jump_margin_m;
  if (std::hypot(s.x_m - p.x_m, s.y_m - p.y_m) > max_travel_m) return {EgoRejection::kPositionJump};
  if (std::abs(s.speed_mps - p.speed_mps) > o.max_abs_accel_mps2 * dt_s + o.speed_jump_margin_mps)
    return {EgoRejection::kSpeedJump};
  return {};
}

EgoValidator::EgoValidator(const EgoValidatorOptions& options) : options_(options) {
  core::RequireValid(options_, "EgoValidatorOptions");
}

EgoVerdict EgoValidator::Check(const EgoSample& sample, std::optional<double> distance_to_road_m) {
  const EgoVerdict v =
      CheckEgoSample(sample.state, sample.arrival_ns, history_, distance_to_road_m, options_);
  last_reason_ = v.reason;
  if (!v.accepted()) {
    ++rejected_[static_cast<std::size_t>(v.reason)];
    return v;
  }
  ++accepted_;
  if (v.publisher_change) ++publisher_changes_;
  history_.has_previous = true;
  history_.previous = sample.state;
  history_.previous_arrival_ns = sample.arrival_ns;
  return v;
}

std::uint64_t EgoValidator::rejected_total() const {
  std::uint64_t n = 0;
  for (std::uint64_t c : rejected_) n += c;
  return n;
}

void EgoValidator::FillFaults(FaultCounters* f) const {
  f->samples_accepted = accepted_;
  f->rejected_non_finite = rejected(EgoRejection::kNonFinite);
  f->rejected_implausible_speed = rejected(EgoRejection::kImplausibleSpeed);
  f->rejected_implausible_accel = rejected(EgoRejection::kImplausibleAccel);
  f->rejected_stamp_not_increasing = rejected(EgoRejection::kStampNotIncreasing);
  f->rejected_stamp_out_of_range = rejected(EgoRejection::kStampOutOfRange);
  f->rejected_position_jump = rejected(EgoRejection::kPositionJump);
  f->rejected_speed_jump = rejected(EgoRejection::kSpeedJump);
  f->rejected_off_road = rejected(EgoRejection::kOffRoad);
  f->rejected_foreign_publisher = rejected(EgoRejection::kForeignPublisher);
  f->publisher_changes = publisher_changes_;
}

}  // namespace ecovil::bridge
