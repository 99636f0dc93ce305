// DDS tests of the bridge: two participants (server and car) in one process on loopback, each
// test on its own domain id.

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>

#include "bridge/ego_validator.h"
#include "bridge/vil_bridge.h"
#include "dds_test_util.h"
#include "testing/alloc_counter.h"

namespace ecovil::bridge {
namespace {

using testing::kBridgeDomains;
using testing::TestDomain;
using testing::WaitUntil;

class VilBridgeDds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { testing::UseLoopbackConfig(); }

  static BridgeOptions Options(int domain_offset) {
    BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(TestDomain(kBridgeDomains + domain_offset));
    o.ego_id = "ego";
    o.qos.ego_period_ns = 100'000'000;
    return o;
  }

  static EgoState Ego(int k, std::uint64_t publisher = 11, double speed_mps = 8.0) {
    EgoState s;
    s.vehicle_id = "ego";
    s.publisher_id = publisher;
    s.sequence_number = static_cast<std::uint32_t>(k);
    s.stamp_ns = NowNs();
    s.x_m = 100.0 + speed_mps * 0.1 * k;
    s.y_m = 0.0;
    s.heading_deg = 90.0;
    s.speed_mps = speed_mps;
    s.accel_mps2 = 0.1;
    s.has_route_position = true;
    s.route_position_m = s.x_m;
    return s;
  }

  static void WaitForMatch(const VilBridge& server, const CarBridge& car) {
    ASSERT_TRUE(WaitUntil([&] {
      return server.EgoWriters().current >= 1 && car.ReferenceWriters().current >= 1 &&
             car.EgoStateReaders().current >= 1 && server.ReferenceReaders().current >= 1;
    })) << "no discovery on loopback";
  }
};

TEST_F(VilBridgeDds, EveryTopicRoundTripsBetweenServerAndCar) {
  VilBridge server(Options(0));
  CarBridge car(Options(0));
  WaitForMatch(server, car);

  // ego state: car -> server
  const EgoState sent = Ego(3);
  ASSERT_TRUE(car.PublishEgoState(sent));
  std::array<EgoSample, 4> samples;
  std::size_t n = 0;
  ASSERT_TRUE(WaitUntil([&] { return (n = server.TakeEgoSamples(samples, NowNs())) > 0; }));
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(samples[0].state.vehicle_id, std::string_view("ego"));
  EXPECT_EQ(samples[0].state.publisher_id, sent.publisher_id);
  EXPECT_EQ(samples[0].state.sequence_number, sent.sequence_number);
  EXPECT_EQ(samples[0].state.stamp_ns, sent.stamp_ns);
  EXPECT_EQ(samples[0].state.x_m, sent.x_m);
  EXPECT_EQ(samples[0].state.speed_mps, sent.speed_mps);
  EXPECT_EQ(samples[0].state.route_position_m, sent.route_position_m);
  EXPECT_GT(samples[0].source_stamp_ns, 0);

  // surroundings, SPaT, reference, status: server -> car
  Surroundings sur;
  sur.ego_id = "ego";
  sur.tick = 5;
  sur.sim_time_ms = 500;
  SurroundingVehicle hv;
  hv.vehicle_id = "hv.0";
  hv.kind = VehicleKind::kCav;
  hv.gap_to_ego_m = 23.5;
  hv.speed_mps = 9.0;
  hv.length_m = 4.8;
  ASSERT_TRUE(sur.vehicles.push_back(hv));
  ASSERT_TRUE(server.PublishSurroundings(sur));

  SignalTiming spat;
  spat.signal_id = "J1";
  spat.sim_time_ms = 500;
  spat.event_state = PhaseState::kStopAndRemain;
  spat.likely_end_time_ms = 4'500;
  spat.time_to_change_ms = 4'000;
  spat.distance_from_ego_m = 120.0;
  ASSERT_TRUE(spat.green_windows.push_back({4'500, 34'500}));
  ASSERT_TRUE(server.PublishSpat(spat));

  EgoReference ref;
  ref.vehicle_id = "ego";
  ref.tick = 5;
  ref.accel_mps2 = 0.8;
  ref.speed_mps = 9.5;
  ref.mode = ReferenceMode::kCarFollowing;
  ASSERT_TRUE(ref.trajectory.push_back({100, 101.0, 9.6, 0.8}));
  ASSERT_TRUE(server.PublishReference(ref));

  SessionStatus st;
  st.session_id = "s1";
  st.ego_id = "ego";
  st.tick = 5;
  st.overruns = 2;
  st.ego_health = EgoHealth::kStale;
  st.faults.rejected_position_jump = 4;
  st.tick_stats.compute_p99_ns = 12'345;
  ASSERT_TRUE(server.PublishStatus(st));

  Surroundings sur_in;
  EgoReference ref_in;
  SessionStatus st_in;
  std::array<SignalTiming, 4> spat_in;
  bool got_sur = false, got_ref = false, got_st = false;
  std::size_t n_spat = 0;
  ASSERT_TRUE(WaitUntil([&] {
    got_sur = got_sur || car.TakeSurroundings(&sur_in);
    got_ref = got_ref || car.TakeReference(&ref_in);
    got_st = got_st || car.TakeStatus(&st_in);
    n_spat += car.TakeSpat(std::span(spat_in).subspan(n_spat));
    return got_sur && got_ref && got_st && n_spat >= 1;
  }));
  ASSERT_EQ(sur_in.vehicles.size(), 1u);
  EXPECT_EQ(sur_in.tick, 5u);
  EXPECT_EQ(sur_in.vehicles[0].vehicle_id, std::string_view("hv.0"));
  EXPECT_EQ(sur_in.vehicles[0].kind, VehicleKind::kCav);
  EXPECT_EQ(sur_in.vehicles[0].gap_to_ego_m, 23.5);
  EXPECT_EQ(sur_in.vehicles[0].length_m, 4.8);
  EXPECT_EQ(spat_in[0].signal_id, std::string_view("J1"));
  EXPECT_EQ(spat_in[0].event_state, PhaseState::kStopAndRemain);
  EXPECT_EQ(spat_in[0].time_to_change_ms, 4'000);
  ASSERT_EQ(spat_in[0].green_windows.size(), 1u);
  EXPECT_EQ(spat_in[0].green_windows[0].end_ms, 34'500);
  EXPECT_EQ(ref_in.mode, ReferenceMode::kCarFollowing);
  EXPECT_EQ(ref_in.speed_mps, 9.5);
  ASSERT_EQ(ref_in.trajectory.size(), 1u);
  EXPECT_EQ(ref_in.trajectory[0].route_position_m, 101.0);
  EXPECT_EQ(st_in.ego_health, EgoHealth::kStale);
  EXPECT_EQ(st_in.overruns, 2u);
  EXPECT_EQ(st_in.faults.rejected_position_jump, 4u);
  EXPECT_EQ(st_in.tick_stats.compute_p99_ns, 12'345);
}

TEST_F(VilBridgeDds, ReliableKeepLastOneDeliversOnlyTheNewestReference) {
  const BridgeOptions o = Options(1);
  Participant p_server(o.domain_id);
  Participant p_car(o.domain_id);
  Topic t_server(p_server, &ecovil_vil_EgoReference_desc, kEgoReferenceTopic,
                 EgoReferenceQos(o.qos));
  Topic t_car(p_car, &ecovil_vil_EgoReference_desc, kEgoReferenceTopic, EgoReferenceQos(o.qos));
  Writer<ecovil_vil_EgoReference> writer(p_server, t_server, EgoReferenceQos(o.qos));
  Reader<ecovil_vil_EgoReference> reader(p_car, t_car, EgoReferenceQos(o.qos));
  ASSERT_TRUE(WaitUntil([&] { return writer.Matched().current == 1; }));

  IdlReferenceBuffer buf;
  for (int tick = 1; tick <= 5; ++tick) {
    EgoReference r;
    r.vehicle_id = "ego";
    r.tick = static_cast<std::uint64_t>(tick);
    ToIdl(r, &buf);
    ASSERT_TRUE(writer.Write(buf.msg));
  }
  // Every reliable reader has acknowledged everything: the reader's history is final.
  ASSERT_EQ(dds_wait_for_acks(writer.handle(), DDS_SECS(5)), DDS_RETCODE_OK);
  int count = 0;
  std::uint64_t last_tick = 0;
  reader.TakeEach([&](const ecovil_vil_EgoReference& s, const dds_sample_info_t&) {
    ++count;
    last_tick = s.tick;
  });
  EXPECT_EQ(count, 1);
  EXPECT_EQ(last_tick, 5u);
}

TEST_F(VilBridgeDds, LateJoiningCarGetsTheLatestSpatOfEverySignalInRange) {
  VilBridge server(Options(2));
  for (int update = 0; update < 3; ++update) {
    for (const char* id : {"J1", "J2", "J3"}) {
      SignalTiming s;
      s.signal_id = id;
      s.sim_time_ms = 100 * update;
      s.time_to_change_ms = 1000 - 100 * update;
      ASSERT_TRUE(server.PublishSpat(s));
    }
  }
  ASSERT_TRUE(server.DisposeSpat("J3"));  // left the V2I range

  CarBridge car(Options(2));  // joins after every SPaT was published
  std::array<SignalTiming, 8> in;
  std::size_t n = 0;
  ASSERT_TRUE(WaitUntil([&] {
    n += car.TakeSpat(std::span(in).subspan(n));
    return n >= 2;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let anything else arrive
  n += car.TakeSpat(std::span(in).subspan(n));
  ASSERT_EQ(n, 2u);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(in[i].signal_id == std::string_view("J1") ||
                in[i].signal_id == std::string_view("J2"));
    EXPECT_EQ(in[i].sim_time_ms, 200);  // keep last 1: the newest update only
    EXPECT_EQ(in[i].time_to_change_ms, 800);
  }
  EXPECT_NE(in[0].signal_id, in[1].signal_id);
}

TEST_F(VilBridgeDds, DetectsAMissedEgoDeadlineAndItsRecovery) {
  VilBridge server(Options(3));
  CarBridge car(Options(3));
  WaitForMatch(server, car);
  std::array<EgoSample, 4> buf;
  auto publish_for = [&](int periods) {
    for (int k = 0; k < periods; ++k) {
      ASSERT_TRUE(car.PublishEgoState(Ego(k)));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      (void)server.TakeEgoSamples(buf, NowNs());
    }
  };
  publish_for(10);
  const DeadlineMissed while_publishing = server.EgoDeadlineMissed();
  EXPECT_EQ(while_publishing.total, 0u) << "deadline 300 ms, publishing every 100 ms";

  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the car goes silent
  const DeadlineMissed after_silence = server.EgoDeadlineMissed();
  EXPECT_GE(after_silence.total, 2u);
  EXPECT_GT(after_silence.change, 0);

  publish_for(10);  // samples return
  const DeadlineMissed recovered = server.EgoDeadlineMissed();
  EXPECT_LE(recovered.total, after_silence.total + 1) << "no further misses once samples return";
}

TEST_F(VilBridgeDds, ValidatorRejectsMalformedSamplesReceivedOverDds) {
  VilBridge server(Options(4));
  CarBridge car(Options(4));
  WaitForMatch(server, car);
  EgoValidator validator;
  std::array<EgoSample, 4> buf;
  auto send_and_check = [&](const EgoState& s) {
    EXPECT_TRUE(car.PublishEgoState(s));
    std::size_t n = 0;
    EXPECT_TRUE(WaitUntil([&] { return (n = server.TakeEgoSamples(buf, NowNs())) > 0; }));
    return n == 1 ? validator.Check(buf[0]).reason : EgoRejection::kCount;
  };
  EXPECT_EQ(send_and_check(Ego(0)), EgoRejection::kNone);
  EgoState nan = Ego(1);
  nan.speed_mps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(send_and_check(nan), EgoRejection::kNonFinite);
  EgoState jump = Ego(2);
  jump.x_m += 50.0;
  EXPECT_EQ(send_and_check(jump), EgoRejection::kPositionJump);
  EgoState backwards = Ego(3);
  backwards.stamp_ns = validator.history().previous.stamp_ns - 1'000'000;
  EXPECT_EQ(send_and_check(backwards), EgoRejection::kStampNotIncreasing);
  EXPECT_EQ(send_and_check(Ego(0)), EgoRejection::kNone);  // same place, newer stamp
  EXPECT_EQ(validator.accepted(), 2u);
  EXPECT_EQ(validator.rejected_total(), 3u);
}

TEST_F(VilBridgeDds, SecondWriterClaimingTheEgoIdNeverGetsInNorCrowdsOutTheBoundOne) {
  VilBridge server(Options(5));
  CarBridge car(Options(5));
  CarBridge impostor(Options(5));
  WaitForMatch(server, car);
  ASSERT_TRUE(WaitUntil([&] { return server.EgoWriters().current == 2; }));
  EgoValidator validator;
  std::array<EgoSample, 8> buf;
  // The car is heard first and bound; then the impostor floods the same key, reusing the car's
  // publisher_id (not a credential), 50 samples per car sample.
  ASSERT_TRUE(car.PublishEgoState(Ego(0, /*publisher=*/1)));
  ASSERT_TRUE(WaitUntil([&] { return server.EgoWriterCounters().bound_writer != 0; }));
  int car_samples = 1, car_taken = 0;
  for (int k = 1; k <= 10; ++k) {
    for (int j = 0; j < 50; ++j) ASSERT_TRUE(impostor.PublishEgoState(Ego(k, /*publisher=*/1, 20.0)));
    ASSERT_TRUE(car.PublishEgoState(Ego(k, /*publisher=*/1)));
    ++car_samples;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const std::size_t n = server.TakeEgoSamples(buf, NowNs());
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(buf[i].state.speed_mps, 8.0) << "an impostor sample got through";
      (void)validator.Check(buf[i]);
      ++car_taken;
    }
  }
  car_taken += static_cast<int>(server.TakeEgoSamples(buf, NowNs()));
  EXPECT_GE(car_taken, car_samples - 1) << "the flood crowded out the car's samples";
  EXPECT_EQ(validator.rejected_total(), 0u);
  const WriterGuardCounters g = server.EgoWriterCounters();
  EXPECT_GE(g.foreign_writer, 400u);
  EXPECT_EQ(g.hand_overs, 0u);
  FaultCounters f;
  server.FillFaults(&f);
  EXPECT_EQ(f.rejected_foreign_writer, g.foreign_writer + g.unverified_writer);
  EXPECT_EQ(f.deadline_missed, 0u);
}

TEST_F(VilBridgeDds, AFloodOfUnknownIdsCreatesNoInstanceAndNoDeadlineMisses) {
  VilBridge server(Options(9));
  BridgeOptions other = Options(9);
  other.ego_id = "x";
  CarBridge stranger(other);
  ASSERT_TRUE(WaitUntil([&] { return server.EgoWriters().current == 1; }));
  for (int i = 0; i < 500; ++i) {
    EgoState s = Ego(i);
    const std::string id = "v" + std::to_string(i);
    s.vehicle_id = FixedId(id);
    ASSERT_TRUE(stranger.PublishEgoState(s));
  }
  ASSERT_TRUE(WaitUntil([&] { return server.unknown_vehicle_samples() >= 450; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // > one deadline (300 ms)
  EXPECT_EQ(server.EgoDeadlineMissed().total, 0u) << "deadline misses counted for ids other than the ego";
  std::array<EgoSample, 4> buf;
  EXPECT_EQ(server.TakeEgoSamples(buf, NowNs()), 0u);
}

TEST_F(VilBridgeDds, SamplesOfOtherVehicleIdsAreDroppedAndCounted) {
  VilBridge server(Options(6));
  BridgeOptions other = Options(6);
  other.ego_id = "not-the-ego";
  CarBridge stranger(other);
  ASSERT_TRUE(WaitUntil([&] { return server.EgoWriters().current == 1; }));
  EgoState s = Ego(0);
  s.vehicle_id = "not-the-ego";
  ASSERT_TRUE(stranger.PublishEgoState(s));
  std::array<EgoSample, 4> buf;
  ASSERT_TRUE(WaitUntil([&] {
    (void)server.TakeEgoSamples(buf, NowNs());
    return server.unknown_vehicle_samples() == 1;
  }));
  FaultCounters f;
  f.hosted_vehicle_errors = 5;
  server.FillFaults(&f);
  EXPECT_EQ(f.rejected_unknown_vehicle, 1u);
  EXPECT_EQ(f.hosted_vehicle_errors, 5u);
}

TEST_F(VilBridgeDds, CarWriterWithoutDeadlineIsReportedAsIncompatible) {
  VilBridge server(Options(7));
  Participant p(static_cast<dds_domainid_t>(TestDomain(kBridgeDomains + 7)));
  Qos no_deadline;
  dds_qset_reliability(no_deadline.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  Topic t(p, &ecovil_vil_EgoState_desc, kEgoStateTopic, no_deadline);
  Writer<ecovil_vil_EgoState> w(p, t, no_deadline);
  EXPECT_TRUE(WaitUntil([&] { return server.EgoIncompatibleQos() >= 1; }));
  EXPECT_EQ(server.EgoWriters().current, 0u);
}

TEST_F(VilBridgeDds, PerTickPublishAndTakeDoNotAllocate) {
  VilBridge server(Options(8));
  CarBridge car(Options(8));
  WaitForMatch(server, car);
  Surroundings sur;
  sur.ego_id = "ego";
  for (int i = 0; i < 40; ++i) (void)sur.vehicles.push_back(SurroundingVehicle{});
  SignalTiming spat;
  spat.signal_id = "J1";
  EgoReference ref;
  ref.vehicle_id = "ego";
  for (int i = 0; i < 30; ++i) (void)ref.trajectory.push_back(TrajectoryPoint{});
  SessionStatus status;
  std::array<EgoSample, 8> buf;
  ASSERT_TRUE(car.PublishEgoState(Ego(0)));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  const long before = ecovil::testing::AllocationCount();
  std::size_t taken = 0;
  for (int tick = 0; tick < 20; ++tick) {
    taken += server.TakeEgoSamples(buf, NowNs());
    sur.tick = ref.tick = status.tick = static_cast<std::uint64_t>(tick);
    EXPECT_TRUE(server.PublishSurroundings(sur));
    EXPECT_TRUE(server.PublishSpat(spat));
    EXPECT_TRUE(server.PublishReference(ref));
    server.FillFaults(&status.faults);  // the writer binding's counters: atomics, no allocation
    (void)server.EgoWriterCounters();
    EXPECT_TRUE(server.PublishStatus(status));
  }
  EXPECT_EQ(ecovil::testing::AllocationCount() - before, 0)
      << "C++ heap allocations in the tick's bridge calls";
  EXPECT_EQ(taken, 1u);
}

}  // namespace
}  // namespace ecovil::bridge

namespace ecovil::bridge {
namespace {

TEST_F(VilBridgeDds, WithoutDeadlineOnBothSidesTheCarStillMatches) {
  BridgeOptions o = Options(10);  // its own (it shared 9 with the flood of unknown ids)
  o.qos.ego_deadline_periods = 0.0;
  EXPECT_EQ(EgoDeadlineNs(o.qos), DDS_INFINITY);
  VilBridge server(o);
  CarBridge car(o);
  WaitForMatch(server, car);
  EXPECT_EQ(server.EgoIncompatibleQos(), 0u);
  ASSERT_TRUE(car.PublishEgoState(Ego(0)));
  std::array<EgoSample, 2> buf;
  EXPECT_TRUE(WaitUntil([&] { return server.TakeEgoSamples(buf, NowNs()) == 1; }));
}

}  // namespace
}  // namespace ecovil::bridge
