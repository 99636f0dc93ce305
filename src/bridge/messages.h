#pragma once
// C++ side of the VIL topics (VIL.md "Topics", idl/vil.idl): plain value types with units in
// every name and fixed capacity, converted to and from the generated C types in convert.h.
// Stamps (*_ns) are nanoseconds since the UNIX epoch; sim times (*_ms) are SUMO milliseconds.
//
// Every message has one field list, ECOVIL_<MESSAGE>_FIELDS(X, C), expanding X(C, member) once per
// member in declaration order, which is the IDL's order (idl/vil.idl; checked by
// tests/bridge/message_fields_test.cpp). The conversions (convert.cpp), the ROS 2 layout checks
// (ros2_names.cpp) and the status outputs (vil/server.cpp) are generated from these lists; C is
// passed through untouched for the caller's use. A member added to a struct must be added to its
// list (convert.cpp checks the counts).

#include <cstdint>

#include "bridge/fixed.h"
#include "core/signal.h"
#include "core/sim_time.h"

namespace ecovil::bridge {

// Capacities of the IDL's bounded sequences (checked against the generated header in convert.cpp).
inline constexpr std::size_t kMaxSurroundingVehicles = 64;
inline constexpr std::size_t kMaxGreenWindows = 8;
inline constexpr std::size_t kMaxTrajectoryPoints = 64;

// ---- ego state (car -> server) ----------------------------------------------------------------
struct EgoState {
  FixedId vehicle_id;
  std::uint64_t publisher_id = 0;  // random per start of the publishing program
  std::uint32_t sequence_number = 0;
  std::int64_t stamp_ns = 0;  // measurement time
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_deg = 0.0;  // navigational: north = 0, clockwise
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  bool has_route_position = false;
  double route_position_m = 0.0;
  friend bool operator==(const EgoState&, const EgoState&) = default;
};
// clang-format off
#define ECOVIL_EGO_STATE_FIELDS(X, C) \
  X(C, vehicle_id)                    \
  X(C, publisher_id)                  \
  X(C, sequence_number)               \
  X(C, stamp_ns)                      \
  X(C, x_m)                           \
  X(C, y_m)                           \
  X(C, heading_deg)                   \
  X(C, speed_mps)                     \
  X(C, accel_mps2)                    \
  X(C, has_route_position)            \
  X(C, route_position_m)
// clang-format on

// An ego state as the server received it.
struct EgoSample {
  EgoState state;
  std::int64_t arrival_ns = 0;           // when the bridge took it
  std::int64_t source_stamp_ns = 0;      // DDS source timestamp (publication time)
  std::uint64_t publication_handle = 0;  // DDS writer instance that sent it
};

// ---- surroundings (server -> car) ---------------------------------------------------------------
enum class VehicleKind : std::uint8_t { kHv, kAv, kCav };

struct SurroundingVehicle {
  FixedId vehicle_id;
  VehicleKind kind = VehicleKind::kHv;
  double route_position_m = 0.0;
  double gap_to_ego_m = 0.0;  // signed bumper-to-bumper: > 0 ahead of the ego, < 0 behind
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double length_m = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_deg = 0.0;
  int lane_index = 0;  // SUMO's lane index on its edge (0 = rightmost)
  friend bool operator==(const SurroundingVehicle&, const SurroundingVehicle&) = default;
};
// clang-format off
#define ECOVIL_SURROUNDING_VEHICLE_FIELDS(X, C) \
  X(C, vehicle_id)                              \
  X(C, kind)                                    \
  X(C, route_position_m)                        \
  X(C, gap_to_ego_m)                            \
  X(C, speed_mps)                               \
  X(C, accel_mps2)                              \
  X(C, length_m)                                \
  X(C, x_m)                                     \
  X(C, y_m)                                     \
  X(C, heading_deg)                             \
  X(C, lane_index)
// clang-format on

struct Surroundings {
  FixedId ego_id;
  std::uint64_t tick = 0;
  core::SimTimeMs sim_time_ms = 0;
  std::int64_t stamp_ns = 0;
  int ego_lane_index = 0;  // the ego's lane after the step (0 = rightmost)
  FixedVector<SurroundingVehicle, kMaxSurroundingVehicles> vehicles;
  friend bool operator==(const Surroundings&, const Surroundings&) = default;
};
// clang-format off
#define ECOVIL_SURROUNDINGS_FIELDS(X, C) \
  X(C, ego_id)                           \
  X(C, tick)                             \
  X(C, sim_time_ms)                      \
  X(C, stamp_ns)                         \
  X(C, ego_lane_index)                   \
  X(C, vehicles)
// clang-format on

// ---- SPaT (server -> car), one per signal ------------------------------------------------------
// SAE J2735 MovementPhaseState.
enum class PhaseState : std::uint8_t {
  kUnavailable,
  kDark,
  kStopThenProceed,
  kStopAndRemain,
  kPreMovement,
  kPermissiveMovementAllowed,
  kProtectedMovementAllowed,
  kPermissiveClearance,
  kProtectedClearance,
  kCautionConflictingTraffic,
};

// [start_ms, end_ms): green onset to the end of the following amber (core/signal.h: the green a
// vehicle may still enter, as sim/spat.cpp publishes it); for an actuated signal the earliest
// onset and end, with the latest ones in latest_start_ms / max_end_ms (J2735 minEndTime /
// maxEndTime; equal for fixed time). Its layout is checked against the IDL's GreenWindow in
// ros2_names.cpp.
using GreenWindow = core::GreenWindow;
// clang-format off
#define ECOVIL_GREEN_WINDOW_FIELDS(X, C) \
  X(C, start_ms)                         \
  X(C, end_ms)                           \
  X(C, latest_start_ms)                  \
  X(C, max_end_ms)
// clang-format on

struct SignalTiming {
  FixedId signal_id;
  core::SimTimeMs sim_time_ms = 0;
  std::int64_t stamp_ns = 0;
  double route_position_m = 0.0;
  double distance_from_ego_m = 0.0;
  PhaseState event_state = PhaseState::kUnavailable;
  core::SimTimeMs min_end_time_ms = 0;
  core::SimTimeMs max_end_time_ms = 0;
  core::SimTimeMs likely_end_time_ms = 0;
  core::SimTimeMs time_to_change_ms = 0;
  std::int32_t cycle_ms = 0;
  bool actuated = false;  // min and max end times (of the state and the windows) may differ
  FixedVector<GreenWindow, kMaxGreenWindows> green_windows;
  friend bool operator==(const SignalTiming&, const SignalTiming&) = default;
};
// clang-format off
#define ECOVIL_SIGNAL_TIMING_FIELDS(X, C) \
  X(C, signal_id)                         \
  X(C, sim_time_ms)                       \
  X(C, stamp_ns)                          \
  X(C, route_position_m)                  \
  X(C, distance_from_ego_m)               \
  X(C, event_state)                       \
  X(C, min_end_time_ms)                   \
  X(C, max_end_time_ms)                   \
  X(C, likely_end_time_ms)                \
  X(C, time_to_change_ms)                 \
  X(C, cycle_ms)                          \
  X(C, actuated)                          \
  X(C, green_windows)
// clang-format on

// ---- ego reference (server -> car) ------------------------------------------------------------
enum class ReferenceMode : std::uint8_t { kFreeFlow, kCarFollowing, kStopping };

struct TrajectoryPoint {
  std::int32_t offset_ms = 0;  // after the reference's sim_time_ms
  double route_position_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  friend bool operator==(const TrajectoryPoint&, const TrajectoryPoint&) = default;
};
// clang-format off
#define ECOVIL_TRAJECTORY_POINT_FIELDS(X, C) \
  X(C, offset_ms)                            \
  X(C, route_position_m)                     \
  X(C, speed_mps)                            \
  X(C, accel_mps2)
// clang-format on

struct EgoReference {
  FixedId vehicle_id;
  std::uint64_t tick = 0;
  core::SimTimeMs sim_time_ms = 0;
  std::int64_t stamp_ns = 0;
  double accel_mps2 = 0.0;
  double speed_mps = 0.0;
  ReferenceMode mode = ReferenceMode::kFreeFlow;
  FixedVector<TrajectoryPoint, kMaxTrajectoryPoints> trajectory;
  friend bool operator==(const EgoReference&, const EgoReference&) = default;
};
// clang-format off
#define ECOVIL_EGO_REFERENCE_FIELDS(X, C) \
  X(C, vehicle_id)                        \
  X(C, tick)                              \
  X(C, sim_time_ms)                       \
  X(C, stamp_ns)                          \
  X(C, accel_mps2)                        \
  X(C, speed_mps)                         \
  X(C, mode)                              \
  X(C, trajectory)
// clang-format on

// ---- session status (server -> all) -----------------------------------------------------------
enum class EgoHealth : std::uint8_t { kNoData, kOk, kStale, kRejected };

// The fault counters, in the IDL's order (comments: idl/vil.idl). Declared from the list, so the
// struct, the conversions, the session.json "faults" object and the text summary cannot differ.
// clang-format off
#define ECOVIL_FAULT_COUNTERS_FIELDS(X, C) \
  X(C, samples_accepted)                   \
  X(C, rejected_non_finite)                \
  X(C, rejected_implausible_speed)         \
  X(C, rejected_implausible_accel)         \
  X(C, rejected_stamp_not_increasing)      \
  X(C, rejected_stamp_out_of_range)        \
  X(C, rejected_position_jump)             \
  X(C, rejected_speed_jump)                \
  X(C, rejected_off_road)                  \
  X(C, rejected_foreign_publisher)         \
  X(C, rejected_unknown_vehicle)           \
  X(C, publisher_changes)                  \
  X(C, deadline_missed)                    \
  X(C, stale_episodes)                     \
  X(C, hosted_vehicle_errors)              \
  X(C, rejected_foreign_writer)            \
  X(C, writer_hand_overs)                  \
  X(C, refused_writers)                    \
  X(C, security_refusals)
// clang-format on

struct FaultCounters {
#define ECOVIL_DECLARE_COUNTER(C, name) std::uint64_t name = 0;
  ECOVIL_FAULT_COUNTERS_FIELDS(ECOVIL_DECLARE_COUNTER, )
#undef ECOVIL_DECLARE_COUNTER
  friend bool operator==(const FaultCounters&, const FaultCounters&) = default;
};

// Calls fn(name, value) for every fault counter, in the list's order ("samples_accepted", ...).
template <typename Fn>
void ForEachFaultCounter(const FaultCounters& f, Fn&& fn) {
#define ECOVIL_VISIT_COUNTER(C, name) fn(#name, f.name);
  ECOVIL_FAULT_COUNTERS_FIELDS(ECOVIL_VISIT_COUNTER, )
#undef ECOVIL_VISIT_COUNTER
}
#define ECOVIL_COUNT_FIELD(C, name) +1
inline constexpr int kFaultCounterCount = 0 ECOVIL_FAULT_COUNTERS_FIELDS(ECOVIL_COUNT_FIELD, );
#undef ECOVIL_COUNT_FIELD

struct TickStats {
  std::uint64_t samples = 0;
  std::int64_t compute_p50_ns = 0;
  std::int64_t compute_p99_ns = 0;
  std::int64_t compute_max_ns = 0;
  std::int64_t wake_late_p50_ns = 0;
  std::int64_t wake_late_p99_ns = 0;
  std::int64_t wake_late_max_ns = 0;
  friend bool operator==(const TickStats&, const TickStats&) = default;
};
// clang-format off
#define ECOVIL_TICK_STATS_FIELDS(X, C) \
  X(C, samples)                        \
  X(C, compute_p50_ns)                 \
  X(C, compute_p99_ns)                 \
  X(C, compute_max_ns)                 \
  X(C, wake_late_p50_ns)               \
  X(C, wake_late_p99_ns)               \
  X(C, wake_late_max_ns)
// clang-format on

struct SessionStatus {
  FixedId session_id;
  FixedId ego_id;
  std::uint64_t tick = 0;
  core::SimTimeMs sim_time_ms = 0;
  std::int64_t stamp_ns = 0;
  std::int64_t realtime_lag_ns = 0;
  std::uint64_t overruns = 0;
  EgoHealth ego_health = EgoHealth::kNoData;
  FaultCounters faults;
  TickStats tick_stats;
  friend bool operator==(const SessionStatus&, const SessionStatus&) = default;
};
// clang-format off
#define ECOVIL_SESSION_STATUS_FIELDS(X, C) \
  X(C, session_id)                         \
  X(C, ego_id)                             \
  X(C, tick)                               \
  X(C, sim_time_ms)                        \
  X(C, stamp_ns)                           \
  X(C, realtime_lag_ns)                    \
  X(C, overruns)                           \
  X(C, ego_health)                         \
  X(C, faults)                             \
  X(C, tick_stats)
// clang-format on

}  // namespace ecovil::bridge
