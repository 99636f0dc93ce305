#pragma once
// Per-tick handling of the ego input on the server (VIL.md "One tick", step 1, and "Faults and
// bad input"): validate every newly taken sample, keep the newest accepted one, classify the ego's
// health (ok / stale / rejected) and count stale episodes; extrapolate the pose to the tick time.
// Pure logic over EgoSamples: no DDS, no allocation, no exceptions after construction.

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "bridge/ego_validator.h"
#include "bridge/messages.h"

namespace ecovil::bridge {

struct EgoMonitorOptions {
  EgoValidatorOptions validator;
  // No accepted sample for this long (arrival time) = stale; about 3 periods, as the DDS deadline.
  std::int64_t stale_after_ns = 300'000'000;
  // Extrapolation never reaches further than this from the sample's stamp (a stale sample is
  // not flown forward indefinitely).
  std::int64_t max_extrapolation_ns = 500'000'000;

  // False (and *why = "field: problem"); EgoMonitor throws core::ConfigError (set-up time).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

struct EgoTick {
  EgoHealth health = EgoHealth::kNoData;
  bool has_state = false;      // newest accepted sample exists (possibly old: see health)
  EgoSample newest;            // newest accepted sample so far
  std::uint32_t accepted = 0;  // samples accepted this tick
  std::uint32_t rejected = 0;  // samples rejected this tick
  EgoRejection last_rejection = EgoRejection::kNone;  // of this tick, kNone when none
  EgoState last_rejected;     // the sample last_rejection is about (its own pose, for the log)
  bool became_stale = false;  // health turned kStale or kRejected at this tick
  bool recovered = false;     // health turned kOk again at this tick
};

// Pose and speed at to_ns from the sample's stamp with constant acceleration along the heading
// (navigational: dx = d sin h, dy = d cos h); the speed does not go below 0 (the car stops, it does
// not reverse), and dt is clamped to [0, max_extrapolation_ns].
[[nodiscard]] EgoState ExtrapolateEgo(const EgoState& s, std::int64_t to_ns,
                                      std::int64_t max_extrapolation_ns);

class EgoMonitor {
 public:
  explicit EgoMonitor(const EgoMonitorOptions& options = {});

  // samples: this tick's take (VilBridge::TakeEgoSamples), oldest first. distance_to_road(state)
  // returns std::optional<double> (nullopt: unknown, not checked).
  template <typename DistanceFn>
  EgoTick Update(std::span<const EgoSample> samples, std::int64_t now_ns,
                 DistanceFn&& distance_to_road) {
    EgoTick t;
    for (const EgoSample& s : samples) {
      last_receipt_ns_ = s.arrival_ns;
      has_receipt_ = true;
      const EgoVerdict v = validator_.Check(s, distance_to_road(s.state));
      if (v.accepted()) {
        ++t.accepted;
        newest_ = s;
        has_state_ = true;
      } else {
        ++t.rejected;
        t.last_rejection = v.reason;
        t.last_rejected = s.state;
      }
    }
    return Finish(t, now_ns);
  }
  EgoTick Update(std::span<const EgoSample> samples, std::int64_t now_ns) {
    return Update(samples, now_ns, [](const EgoState&) { return std::optional<double>(); });
  }

  [[nodiscard]] const EgoValidator& validator() const { return validator_; }
  [[nodiscard]] EgoHealth health() const { return health_; }
  [[nodiscard]] std::uint64_t stale_episodes() const { return stale_episodes_; }
  // Validator counters plus stale episodes; deadline_missed is the caller's (VilBridge).
  void FillFaults(FaultCounters* faults) const;

 private:
  EgoTick Finish(EgoTick t, std::int64_t now_ns);

  EgoMonitorOptions options_;
  EgoValidator validator_;
  EgoSample newest_;
  bool has_state_ = false;
  bool has_receipt_ = false;
  std::int64_t last_receipt_ns_ = 0;
  EgoHealth health_ = EgoHealth::kNoData;
  std::uint64_t stale_episodes_ = 0;
};

}  // namespace ecovil::bridge
