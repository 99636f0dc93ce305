// Unit tests of the C++ <-> generated-IDL conversions (no DDS traffic).

#include "bridge/convert.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace ecovil::bridge {
namespace {

TEST(FixedId, TruncatesLongIdsAndFlagsThem) {
  const std::string long_id(kMaxIdLength + 10, 'a');
  FixedId id(long_id);
  EXPECT_EQ(id.view().size(), kMaxIdLength);
  EXPECT_TRUE(id.truncated());
  EXPECT_FALSE(FixedId("ego").truncated());
  EXPECT_EQ(FixedId("ego"), std::string_view("ego"));
}

TEST(FixedVector, DropsElementsBeyondCapacity) {
  FixedVector<int, 2> v;
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_FALSE(v.push_back(3));
  EXPECT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1], 2);
}

TEST(Convert, EgoStateRoundTripsEveryField) {
  EgoState in;
  in.vehicle_id = "car-1";
  in.publisher_id = 0xDEADBEEFCAFEull;
  in.sequence_number = 42;
  in.stamp_ns = 1'700'000'000'123'456'789;
  in.x_m = 1.5;
  in.y_m = -2.25;
  in.heading_deg = 91.0;
  in.speed_mps = 12.5;
  in.accel_mps2 = -0.75;
  in.has_route_position = true;
  in.route_position_m = 333.0;
  ecovil_vil_EgoState idl{};
  ToIdl(in, &idl);
  EgoState out;
  FromIdl(idl, &out);
  EXPECT_EQ(out.vehicle_id, in.vehicle_id);
  EXPECT_EQ(out.publisher_id, in.publisher_id);
  EXPECT_EQ(out.sequence_number, in.sequence_number);
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.x_m, in.x_m);
  EXPECT_EQ(out.y_m, in.y_m);
  EXPECT_EQ(out.heading_deg, in.heading_deg);
  EXPECT_EQ(out.speed_mps, in.speed_mps);
  EXPECT_EQ(out.accel_mps2, in.accel_mps2);
  EXPECT_EQ(out.has_route_position, in.has_route_position);
  EXPECT_EQ(out.route_position_m, in.route_position_m);
}

TEST(Convert, SurroundingsKeepsVehiclesInOrderAndUsesInlineStorage) {
  Surroundings in;
  in.ego_id = "ego";
  in.tick = 9;
  in.sim_time_ms = 900;
  for (int i = 0; i < 3; ++i) {
    SurroundingVehicle v;
    v.vehicle_id = FixedId("v" + std::to_string(i));
    v.kind = static_cast<VehicleKind>(i);
    v.gap_to_ego_m = 10.0 * (i - 1);
    v.lane_index = i;
    ASSERT_TRUE(in.vehicles.push_back(v));
  }
  IdlSurroundingsBuffer buf;
  ToIdl(in, &buf);
  EXPECT_EQ(buf.msg.vehicles._buffer, buf.storage.data());
  EXPECT_EQ(buf.msg.vehicles._length, 3u);
  Surroundings out;
  FromIdl(buf.msg, &out);
  ASSERT_EQ(out.vehicles.size(), 3u);
  EXPECT_EQ(out.tick, 9u);
  EXPECT_EQ(out.sim_time_ms, 900);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(out.vehicles[i].vehicle_id, in.vehicles[i].vehicle_id);
    EXPECT_EQ(out.vehicles[i].kind, in.vehicles[i].kind);
    EXPECT_EQ(out.vehicles[i].gap_to_ego_m, in.vehicles[i].gap_to_ego_m);
    EXPECT_EQ(out.vehicles[i].lane_index, i);
  }
}

// Issue 20: the lanes of a multi-lane road cross the wire (the IDL's shorts) and back unchanged:
// the ego's lane and each vehicle's, in the vehicles' order.
TEST(Convert, SurroundingsCarryTheEgoLaneAndEveryVehiclesLane) {
  Surroundings in;
  in.ego_id = "ego";
  in.ego_lane_index = 1;
  const int lanes[] = {0, 1, 1, 0, 3};
  for (int i = 0; i < 5; ++i) {
    SurroundingVehicle v;
    v.vehicle_id = FixedId(std::to_string(i + 1));
    v.lane_index = lanes[i];
    ASSERT_TRUE(in.vehicles.push_back(v));
  }
  IdlSurroundingsBuffer buf;
  ToIdl(in, &buf);
  EXPECT_EQ(buf.msg.ego_lane_index, 1);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(buf.msg.vehicles._buffer[i].lane_index, lanes[i]);
  Surroundings out;
  FromIdl(buf.msg, &out);
  EXPECT_EQ(out, in);
  EXPECT_EQ(out.ego_lane_index, 1);
  ASSERT_EQ(out.vehicles.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out.vehicles[i].lane_index, lanes[i]) << i;
  // A foreign writer's lane arrives as written (the IDL's short), even a negative one.
  buf.msg.ego_lane_index = -2;
  FromIdl(buf.msg, &out);
  EXPECT_EQ(out.ego_lane_index, -2);
}

TEST(Convert, OutOfRangeEnumsFromAForeignWriterMapToTheUnknownMember) {
  IdlSpatBuffer buf;
  const int foreign = 77;  // as received from a foreign writer; memcpy: a cast would be UB
  std::memcpy(&buf.msg.event_state, &foreign, sizeof(foreign));
  IdlSurroundingsBuffer sb;
  std::memcpy(&sb.msg.vehicles._buffer[0].kind, &foreign, sizeof(foreign));
  sb.msg.vehicles._length = 1;
  Surroundings sur;
  FromIdl(sb.msg, &sur);
  ASSERT_EQ(sur.vehicles.size(), 1u);
  EXPECT_EQ(sur.vehicles[0].kind, VehicleKind::kHv);
  SignalTiming out;
  out.event_state = PhaseState::kStopAndRemain;
  FromIdl(buf.msg, &out);
  EXPECT_EQ(out.event_state, PhaseState::kUnavailable);
}

TEST(Convert, SpatAndReferenceRoundTrip) {
  SignalTiming s;
  s.signal_id = "J3";
  s.event_state = PhaseState::kPermissiveClearance;
  s.likely_end_time_ms = 12'300;
  s.time_to_change_ms = 2'300;
  s.cycle_ms = 60'000;
  ASSERT_TRUE(s.green_windows.push_back({70'000, 100'000}));
  ASSERT_TRUE(s.green_windows.push_back({130'000, 160'000}));
  IdlSpatBuffer sb;
  ToIdl(s, &sb);
  SignalTiming s2;
  FromIdl(sb.msg, &s2);
  EXPECT_EQ(s2.signal_id, s.signal_id);
  EXPECT_EQ(s2.event_state, s.event_state);
  EXPECT_EQ(s2.likely_end_time_ms, s.likely_end_time_ms);
  EXPECT_EQ(s2.cycle_ms, s.cycle_ms);
  ASSERT_EQ(s2.green_windows.size(), 2u);
  EXPECT_EQ(s2.green_windows[1].start_ms, 130'000);

  EgoReference r;
  r.vehicle_id = "ego";
  r.mode = ReferenceMode::kStopping;
  r.accel_mps2 = -2.0;
  ASSERT_TRUE(r.trajectory.push_back({100, 5.0, 4.8, -2.0}));
  IdlReferenceBuffer rb;
  ToIdl(r, &rb);
  EgoReference r2;
  FromIdl(rb.msg, &r2);
  EXPECT_EQ(r2.mode, ReferenceMode::kStopping);
  EXPECT_EQ(r2.accel_mps2, -2.0);
  ASSERT_EQ(r2.trajectory.size(), 1u);
  EXPECT_EQ(r2.trajectory[0].offset_ms, 100);
  EXPECT_EQ(r2.trajectory[0].speed_mps, 4.8);
}

TEST(Convert, ActuatedSpatCarriesTheEarliestAndLatestTimes) {
  SignalTiming s;
  s.signal_id = "J5";
  s.event_state = PhaseState::kPermissiveMovementAllowed;
  s.min_end_time_ms = s.likely_end_time_ms = 110'000;
  s.max_end_time_ms = 140'000;
  s.actuated = true;
  ASSERT_TRUE(s.green_windows.push_back({100'000, 113'000, 100'000, 143'000}));
  ASSERT_TRUE(s.green_windows.push_back({163'000, 176'000, 193'000, 236'000}));
  IdlSpatBuffer sb;
  ToIdl(s, &sb);
  EXPECT_TRUE(sb.msg.actuated);
  EXPECT_EQ(sb.msg.max_end_time_ms, 140'000);
  EXPECT_EQ(sb.msg.green_windows._buffer[1].latest_start_ms, 193'000);
  EXPECT_EQ(sb.msg.green_windows._buffer[1].max_end_ms, 236'000);
  SignalTiming s2;
  FromIdl(sb.msg, &s2);
  EXPECT_EQ(s2, s);
  EXPECT_FALSE(s2.green_windows[1].HasGuaranteedPart());
}

TEST(Convert, FixedTimeWindowCrossesWithEqualBounds) {
  SignalTiming s;
  ASSERT_TRUE(s.green_windows.push_back({70'000, 100'000}));
  IdlSpatBuffer sb;
  ToIdl(s, &sb);
  EXPECT_FALSE(sb.msg.actuated);
  EXPECT_EQ(sb.msg.green_windows._buffer[0].latest_start_ms, 70'000);
  EXPECT_EQ(sb.msg.green_windows._buffer[0].max_end_ms, 100'000);
}

}  // namespace
}  // namespace ecovil::bridge
