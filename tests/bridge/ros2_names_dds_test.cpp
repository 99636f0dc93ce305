// ROS 2 naming (bridge/ros2_names.h): the names themselves, and the server (VilBridge with
// TopicNaming::kRos2) against a plain Cyclone participant that uses what a ROS 2 node on
// rmw_cyclonedds uses: topics rt/ecovil/..., types ecovil_msgs::msg::dds_::<Type>_ compiled from
// ros2/ecovil_msgs/msg/*.msg (tools/ros2_msg_to_idl.py + idlc, in ecovil_idl), plain CDR, no
// keys. The server fills its own structs (convert.cpp) and Cyclone serialises them with the ROS 2
// descriptors: wrong values here mean the .msg files and idl/vil.idl have drifted apart.

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <thread>

#include "bridge/ros2_names.h"
#include "bridge/vil_bridge.h"
#include "dds_test_util.h"
#include "ecovil_msgs_dds.h"

namespace ecovil::bridge {
namespace {

using testing::WaitUntil;
int Ros2Domain() {
  return testing::TestDomain(testing::kRos2Domains + 0);
}  // its own (dds_test_util.h)
int EcovilDomain() { return testing::TestDomain(testing::kRos2Domains + 1); }

TEST(Ros2Names, TopicsAndTypesFollowTheRmwCycloneddsConventions) {
  EXPECT_EQ(TopicName(kEgoStateTopic, TopicNaming::kRos2), "rt/ecovil/ego_state");
  EXPECT_EQ(TopicName(kSpatTopic, TopicNaming::kRos2), "rt/ecovil/spat");
  EXPECT_EQ(TopicName(kEgoStateTopic, TopicNaming::kEcovil), "ecovil_ego_state");
  EXPECT_EQ(TypeName("ecovil::vil::EgoState", TopicNaming::kRos2),
            "ecovil_msgs::msg::dds_::EgoState_");
  EXPECT_EQ(TypeName("ecovil::vil::EgoState", TopicNaming::kEcovil), "ecovil::vil::EgoState");
  for (const auto* idl : {&ecovil_vil_EgoState_desc, &ecovil_vil_Surroundings_desc,
                          &ecovil_vil_SignalPhaseTiming_desc, &ecovil_vil_EgoReference_desc,
                          &ecovil_vil_SessionStatus_desc}) {
    const auto* d = Descriptor(idl, TopicNaming::kRos2);
    EXPECT_EQ(d->m_typename, TypeName(idl->m_typename, TopicNaming::kRos2));
    EXPECT_EQ(d->m_size, idl->m_size) << d->m_typename;  // serialises the same C struct
    EXPECT_EQ(d->m_nkeys, 0u) << d->m_typename;          // ROS 2 types have no keys
    EXPECT_EQ(Descriptor(idl, TopicNaming::kEcovil), idl);
  }
}

class Ros2NamesDds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { testing::UseLoopbackConfig(); }
  static BridgeOptions Server(int domain, TopicNaming naming) {
    BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(domain);
    o.ego_id = "ego";
    o.qos.ego_deadline_periods = 0.0;  // a ROS 2 publisher with default QoS offers no deadline
    o.naming = naming;
    return o;
  }
};

// The ROS 2 side: default QoS except reliability / durability as the topics need.
Qos RosQos(bool reliable, bool transient_local = false) {
  Qos q;
  dds_qset_reliability(q.get(), reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 10);
  if (transient_local) dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  return q;
}

void Copy(char* dst, std::size_t n, const char* src) { std::snprintf(dst, n, "%s", src); }

TEST_F(Ros2NamesDds, AServerWithRos2NamesTalksToAPlainParticipantUsingTheMangledNames) {
  VilBridge server(Server(Ros2Domain(), TopicNaming::kRos2));
  Participant ros(static_cast<dds_domainid_t>(Ros2Domain()));
  Topic t_state(ros, &ecovil_msgs_msg_dds__EgoState__desc, "rt/ecovil/ego_state", RosQos(false));
  Topic t_ref(ros, &ecovil_msgs_msg_dds__EgoReference__desc, "rt/ecovil/ego_reference",
              RosQos(true));
  Topic t_spat(ros, &ecovil_msgs_msg_dds__SignalPhaseTiming__desc, "rt/ecovil/spat",
               RosQos(true, true));
  Writer<ecovil_msgs_msg_dds__EgoState_> state_writer(ros, t_state, RosQos(false));
  Reader<ecovil_msgs_msg_dds__EgoReference_> ref_reader(ros, t_ref, RosQos(true));
  Reader<ecovil_msgs_msg_dds__SignalPhaseTiming_> spat_reader(ros, t_spat, RosQos(true, true));
  ASSERT_TRUE(WaitUntil([&] {
    return server.EgoWriters().current == 1 && server.ReferenceReaders().current == 1 &&
           state_writer.Matched().current == 1 && ref_reader.Matched().current == 1 &&
           spat_reader.Matched().current == 1;
  })) << "the ROS 2 names did not match: ego writers "
      << server.EgoWriters().current << ", reference readers " << server.ReferenceReaders().current
      << ", SPaT writers " << spat_reader.Matched().current;

  // ROS 2 car -> server: the ego state arrives field for field.
  ecovil_msgs_msg_dds__EgoState_ s{};
  Copy(s.vehicle_id_, sizeof s.vehicle_id_, "ego");
  s.publisher_id_ = 77;
  s.sequence_number_ = 5;
  s.stamp_ns_ = 1'700'000'000'000'000'000LL;
  s.x_m_ = 12.5;
  s.y_m_ = -3.25;
  s.heading_deg_ = 90.0;
  s.speed_mps_ = 8.5;
  s.accel_mps2_ = -0.5;
  s.has_route_position_ = true;
  s.route_position_m_ = 250.0;
  std::array<EgoSample, 4> got{};
  std::size_t n = 0;
  ASSERT_TRUE(WaitUntil([&] {
    (void)state_writer.Write(s);
    n = server.TakeEgoSamples(got, 1);
    return n > 0;
  }));
  const EgoState& e = got[0].state;
  EXPECT_EQ(e.publisher_id, 77u);
  EXPECT_EQ(e.sequence_number, 5u);
  EXPECT_EQ(e.stamp_ns, s.stamp_ns_);
  EXPECT_DOUBLE_EQ(e.x_m, 12.5);
  EXPECT_DOUBLE_EQ(e.y_m, -3.25);
  EXPECT_DOUBLE_EQ(e.speed_mps, 8.5);
  EXPECT_DOUBLE_EQ(e.accel_mps2, -0.5);
  EXPECT_TRUE(e.has_route_position);
  EXPECT_DOUBLE_EQ(e.route_position_m, 250.0);

  // Server -> ROS 2 car: reference with its trajectory, and a SPaT with green windows.
  EgoReference r;
  r.vehicle_id = "ego";
  r.tick = 42;
  r.sim_time_ms = 12'300;
  r.accel_mps2 = 0.75;
  r.speed_mps = 9.0;
  r.mode = ReferenceMode::kCarFollowing;
  for (int k = 0; k < 3; ++k)
    r.trajectory.push_back({100 * (k + 1), 250.0 + k, 9.0 + 0.1 * k, 0.5});
  SignalTiming spat;
  spat.signal_id = "s1";
  spat.sim_time_ms = 12'300;
  spat.route_position_m = 460.0;
  spat.event_state = PhaseState::kProtectedMovementAllowed;
  spat.cycle_ms = 95'000;
  spat.green_windows.push_back({10'000, 39'000});
  spat.green_windows.push_back({105'000, 134'000});
  ASSERT_TRUE(server.PublishReference(r));
  ASSERT_TRUE(server.PublishSpat(spat));
  int refs = 0, spats = 0;
  ASSERT_TRUE(WaitUntil([&] {
    ref_reader.TakeEach([&](const ecovil_msgs_msg_dds__EgoReference_& m, const dds_sample_info_t&) {
      ++refs;
      EXPECT_STREQ(m.vehicle_id_, "ego");
      EXPECT_EQ(m.tick_, 42u);
      EXPECT_EQ(m.sim_time_ms_, 12'300);
      EXPECT_DOUBLE_EQ(m.accel_mps2_, 0.75);
      EXPECT_EQ(m.mode_, 1);  // MODE_CAR_FOLLOWING in EgoReference.msg
      ASSERT_EQ(m.trajectory_._length, 3u);
      EXPECT_EQ(m.trajectory_._buffer[2].offset_ms_, 300);
      EXPECT_DOUBLE_EQ(m.trajectory_._buffer[2].route_position_m_, 252.0);
    });
    spat_reader.TakeEach(
        [&](const ecovil_msgs_msg_dds__SignalPhaseTiming_& m, const dds_sample_info_t&) {
          ++spats;
          EXPECT_STREQ(m.signal_id_, "s1");
          EXPECT_EQ(m.event_state_, 6);  // PHASE_PROTECTED_MOVEMENT_ALLOWED
          EXPECT_EQ(m.cycle_ms_, 95'000);
          ASSERT_EQ(m.green_windows_._length, 2u);
          EXPECT_EQ(m.green_windows_._buffer[1].start_ms_, 105'000);
        });
    return refs > 0 && spats > 0;
  })) << "references "
      << refs << ", SPaT " << spats;
  EXPECT_EQ(refs, 1);
  EXPECT_EQ(spats, 1);
}

TEST_F(Ros2NamesDds, WithoutTheOptionTheRos2ParticipantIsNotMatched) {
  VilBridge server(Server(EcovilDomain(), TopicNaming::kEcovil));
  Participant ros(static_cast<dds_domainid_t>(EcovilDomain()));
  Topic t_state(ros, &ecovil_msgs_msg_dds__EgoState__desc, "rt/ecovil/ego_state", RosQos(false));
  Writer<ecovil_msgs_msg_dds__EgoState_> state_writer(ros, t_state, RosQos(false));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // discovery on loopback: < 0.1 s
  EXPECT_EQ(server.EgoWriters().total, 0u);
  EXPECT_EQ(state_writer.Matched().total, 0u);
}

}  // namespace
}  // namespace ecovil::bridge
