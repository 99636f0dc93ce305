#pragma once
// Validation of incoming ego-state samples (VIL.md "Faults and bad input"): finite numbers,
// plausible speed and acceleration, stamps that increase and are close to the arrival time, no
// position or speed jumps, on or near the road, and no silent take-over by a second publisher.
// CheckEgoSample is a pure function; EgoValidator adds the history and the counters. No DDS, no
// allocation, no exceptions.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "bridge/messages.h"

namespace ecovil::bridge {

enum class EgoRejection : std::uint8_t {
  kNone,                // accepted
  kNonFinite,           // NaN or infinity in a numeric field
  kImplausibleSpeed,    // outside [min_speed_mps, max_speed_mps]
  kImplausibleAccel,    // |accel| > max_abs_accel_mps2
  kStampNotIncreasing,  // stamp <= the previous accepted stamp of the same publisher
  kStampOutOfRange,     // stamp too old or too far ahead of the arrival time
  kPositionJump,        // moved further than speed and acceleration allow since the previous sample
  kSpeedJump,           // speed changed more than max_abs_accel_mps2 allows
  kOffRoad,             // farther than max_distance_to_road_m from the road
  kForeignPublisher,    // another publisher claims the ego id while the owner is alive
  kCount,
};
inline constexpr std::size_t kEgoRejectionCount = static_cast<std::size_t>(EgoRejection::kCount);

[[nodiscard]] std::string_view ToString(EgoRejection r);

// A number for a log line, at most 23 characters whatever the value: "%.1f" below 1e9 in
// magnitude, else "%.3g" (x = 1e300 is "1e+300", not 300 digits); "nan", "inf".
[[nodiscard]] std::array<char, 24> BoundedNumber(double v);

struct EgoValidatorOptions {
  double min_speed_mps = -0.5;  // wheel-speed / GNSS noise at standstill
  double max_speed_mps = 60.0;
  double max_abs_accel_mps2 = 12.0;  // well above the model's -4.5 .. 4.83 (CONTROLLERS.md)
  std::int64_t max_stamp_age_ns = 1'000'000'000;  // arrival - stamp; <= 0 disables
  std::int64_t max_stamp_lead_ns = 200'000'000;   // stamp - arrival (clock offset); <= 0 disables
  double jump_margin_m = 2.0;          // position noise allowed on top of the kinematic bound
  double speed_jump_margin_mps = 1.0;  // speed noise allowed on top of the acceleration bound
  // The per-sample jump and speed-jump checks apply when the previous accepted sample is at most
  // this much older (stamp); after a longer gap the first pose is checked against the capped
  // rebind reach (max_rebind_reach_m) instead.
  std::int64_t continuity_window_ns = 1'000'000'000;
  // Another publisher_id takes over (counted as a publisher change) only after the current owner
  // has been silent this long (arrival time); before that its samples are kForeignPublisher.
  std::int64_t owner_silence_ns = 1'000'000'000;
  double max_distance_to_road_m = 5.0;
  // Issue 21: after a silence (a new publisher, or the same one beyond continuity_window_ns) the
  // first pose must lie within min(v gap + a/2 gap^2, max_rebind_reach_m) + jump_margin_m of the
  // last accepted one: the reach does not grow without limit with the silence (30 m: 2 s at
  // 15 m/s). A car that comes back farther away stays rejected (position_jump) until the
  // operator restarts the session.
  double max_rebind_reach_m = 30.0;

  // False (and *why = "field: problem") for inconsistent options; EgoValidator throws
  // core::ConfigError for them (set-up time).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

// The last accepted sample.
struct EgoHistory {
  bool has_previous = false;
  EgoState previous;
  std::int64_t previous_arrival_ns = 0;
};

struct EgoVerdict {
  EgoRejection reason = EgoRejection::kNone;
  bool publisher_change = false;  // accepted from a new publisher after the owner's silence
  [[nodiscard]] bool accepted() const { return reason == EgoRejection::kNone; }
};

// distance_to_road_m: the caller's map-matching result, nullopt when unknown (not checked).
[[nodiscard]] EgoVerdict CheckEgoSample(const EgoState& sample, std::int64_t arrival_ns,
                                        const EgoHistory& history,
                                        std::optional<double> distance_to_road_m,
                                        const EgoValidatorOptions& options);

class EgoValidator {
 public:
  explicit EgoValidator(const EgoValidatorOptions& options = {});

  // Checks the sample against the history; an accepted sample becomes the new history.
  EgoVerdict Check(const EgoSample& sample,
                   std::optional<double> distance_to_road_m = std::nullopt);

  [[nodiscard]] std::uint64_t accepted() const { return accepted_; }
  [[nodiscard]] std::uint64_t rejected(EgoRejection r) const {
    return rejected_[static_cast<std::size_t>(r)];
  }
  [[nodiscard]] std::uint64_t rejected_total() const;
  [[nodiscard]] std::uint64_t publisher_changes() const { return publisher_changes_; }
  [[nodiscard]] EgoRejection last_reason() const { return last_reason_; }
  [[nodiscard]] const EgoHistory& history() const { return history_; }
  // Writes the validator's counters into the status' fault counters (other fields untouched).
  void FillFaults(FaultCounters* faults) const;

 private:
  EgoValidatorOptions options_;
  EgoHistory history_;
  std::uint64_t accepted_ = 0;
  std::array<std::uint64_t, kEgoRejectionCount> rejected_{};
  std::uint64_t publisher_changes_ = 0;
  EgoRejection last_reason_ = EgoRejection::kNone;
};

}  // namespace ecovil::bridge
