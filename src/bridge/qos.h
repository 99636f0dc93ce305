#pragma once
// Topic names and the QoS of each VIL topic (VIL.md "Topics"). Writer and reader use the same
// QoS, so every offered/requested pair is compatible (deadline: offered <= requested).

#include <cstdint>
#include <string>

#include "bridge/dds.h"

namespace ecovil::bridge {

inline constexpr const char* kEgoStateTopic = "ecovil_ego_state";
inline constexpr const char* kSurroundingsTopic = "ecovil_surroundings";
inline constexpr const char* kSpatTopic = "ecovil_spat";
inline constexpr const char* kEgoReferenceTopic = "ecovil_ego_reference";
inline constexpr const char* kSessionStatusTopic = "ecovil_session_status";

struct QosOptions {
  std::int64_t ego_period_ns = 100'000'000;  // the car's publishing period (10 Hz)
  // deadline = periods x period ("about 3 periods"). A reader's deadline only matches writers
  // that offer one at least as short: a car that offers none is not matched at all (see
  // VilBridge::EgoIncompatibleQos). 0 = no deadline QoS on either side, for such a car; the
  // server then relies on EgoMonitor's arrival-time staleness alone.
  double ego_deadline_periods = 3.0;
  // The car's writer keeps last 1 (VIL.md); the server's reader keeps the last few so that a car
  // publishing faster than the tick rate is still seen sample by sample. (A second writer of the
  // ego id never reaches this history: the writer binding drops it, bridge/writer_guard.h.)
  std::int32_t ego_reader_depth = 4;
  std::int64_t reliable_max_blocking_ns = 0;  // a reliable write never blocks the tick

  // False (and *why = "field: problem") for a non-positive period, deadline or depth; the QoS
  // builders and VilBridge throw core::ConfigError for it.
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

// DDS_INFINITY when ego_deadline_periods is 0.
[[nodiscard]] std::int64_t EgoDeadlineNs(const QosOptions& options);

// Best effort, keep last 1 (reader: ego_reader_depth, and resource limits of one instance of
// ego_reader_depth samples), deadline about 3 periods.
[[nodiscard]] Qos EgoStateQos(const QosOptions& options, bool for_reader);
// Best effort, keep last 1.
[[nodiscard]] Qos SurroundingsQos();
// Reliable, transient local, keep last 1 (per signal instance): a late joiner gets the SPaT.
[[nodiscard]] Qos SpatQos(const QosOptions& options);
// Reliable, keep last 1.
[[nodiscard]] Qos EgoReferenceQos(const QosOptions& options);
// The car's reader of it: also resource limits of one instance, one sample.
[[nodiscard]] Qos EgoReferenceReaderQos(const QosOptions& options);
// Reliable, keep last 1, transient local so a monitor that joins late sees the latest status.
[[nodiscard]] Qos SessionStatusQos(const QosOptions& options);

}  // namespace ecovil::bridge
