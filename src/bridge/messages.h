#pragma once
// C++ side of the VIL topics (VIL.md "Topics", idl/vil.idl): plain value types with units in
// every name and fixed capacity, converted to and from the generated C types in convert.h.
// Stamps (*_ns) are nanoseconds since the UNIX epoch; sim times (*_ms) are SUMO milliseconds.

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
};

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
  int lane_index = 0;
};

struct Surroundings {
  FixedId ego_id;
  std::uint64_t tick = 0;
  core::SimTimeMs sim_time_ms = 0;
  std::int64_t stamp_ns = 0;
  FixedVector<SurroundingVehicle, kMaxSurroundingVehicles> vehicles;
};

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

// [start_ms, end_ms): green onset to the end of the following amber (core/signal.h); its layout is
// checked against the IDL's GreenWindow in ros2_names.cpp.
using GreenWindow = core::GreenWindow;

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
  FixedVector<GreenWindow, kMaxGreenWindows> green_windows;
};

// ---- ego reference (server -> car)
// ---------------------------------------------------------------
enum class ReferenceMode : std::uint8_t { kFreeFlow, kCarFollowing, kStopping };

struct TrajectoryPoint {
  std::int32_t offset_ms = 0;  // after the reference's sim_time_ms
  double route_position_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

struct EgoReference {
  FixedId vehicle_id;
  std::uint64_t tick = 0;
  core::SimTimeMs sim_time_ms = 0;
  std::int64_t stamp_ns = 0;
  double accel_mps2 = 0.0;
  double speed_mps = 0.0;
  ReferenceMode mode = ReferenceMode::kFreeFlow;
  FixedVector<TrajectoryPoint, kMaxTrajectoryPoints> trajectory;
};

// ---- session status (server -> all)
// --------------------------------------------------------------
enum class EgoHealth : std::uint8_t { kNoData, kOk, kStale, kRejected };

struct FaultCounters {
  std::uint64_t samples_accepted = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_implausible_speed = 0;
  std::uint64_t rejected_implausible_accel = 0;
  std::uint64_t rejected_stamp_not_increasing = 0;
  std::uint64_t rejected_stamp_out_of_range = 0;
  std::uint64_t rejected_position_jump = 0;
  std::uint64_t rejected_speed_jump = 0;
  std::uint64_t rejected_off_road = 0;
  std::uint64_t rejected_foreign_publisher = 0;
  std::uint64_t rejected_unknown_vehicle = 0;
  std::uint64_t publisher_changes = 0;
  std::uint64_t deadline_missed = 0;
  std::uint64_t stale_episodes = 0;
  std::uint64_t hosted_vehicle_errors = 0;
  std::uint64_t rejected_foreign_writer = 0;
  std::uint64_t writer_hand_overs = 0;
  std::uint64_t refused_writers = 0;
  std::uint64_t security_refusals = 0;
};

struct TickStats {
  std::uint64_t samples = 0;
  std::int64_t compute_p50_ns = 0;
  std::int64_t compute_p99_ns = 0;
  std::int64_t compute_max_ns = 0;
  std::int64_t wake_late_p50_ns = 0;
  std::int64_t wake_late_p99_ns = 0;
  std::int64_t wake_late_max_ns = 0;
};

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
};

}  // namespace ecovil::bridge
