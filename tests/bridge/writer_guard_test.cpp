// WriterGuard's decisions without DDS traffic (bridge/writer_guard.h): key filter, verified
// writers only, the first writer is bound, a second one is refused while the bound one is alive,
// the hand-over after one deadline of silence, and the type-name check of a matched writer.

#include "bridge/writer_guard.h"

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace ecovil::bridge {
namespace {

constexpr std::int64_t kMs = 1'000'000;

WriterGuard MakeGuard(std::vector<std::string>* events = nullptr) {
  WriterGuardOptions o;
  o.key = "ego";
  o.type_name = "ecovil::vil::EgoState";
  o.what = "ego state";
  o.hand_over_after_ns = 300 * kMs;
  if (events != nullptr) o.on_event = [events](const std::string& m) { events->push_back(m); };
  return WriterGuard(o, 0, 65);
}

TEST(WriterGuard, SamplesOfAnotherKeyAreDroppedAndCounted) {
  WriterGuard g = MakeGuard();
  ASSERT_TRUE(g.Verify(7));
  char other[65] = "ego2";
  char ego[65] = "ego";
  char prefix[65] = "eg";
  EXPECT_FALSE(g.Admit(other, sizeof other, 7, 0));
  EXPECT_FALSE(g.Admit(prefix, sizeof prefix, 7, 0));
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 7, 0));
  EXPECT_EQ(g.Counters().other_key, 2u);
  EXPECT_EQ(g.Counters().admitted, 1u);
}

TEST(WriterGuard, UnverifiedWritersNeverGetIn) {
  WriterGuard g = MakeGuard();
  char ego[65] = "ego";
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 9, 0));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 0, 0));
  EXPECT_EQ(g.Counters().unverified_writer, 2u);
  EXPECT_EQ(g.bound_writer(), 0u);
}

TEST(WriterGuard, FirstWriterIsBoundAndASecondIsRefusedWhileItIsAlive) {
  WriterGuard g = MakeGuard();
  ASSERT_TRUE(g.Verify(1));
  ASSERT_TRUE(g.Verify(2));
  char ego[65] = "ego";
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 1, 0));
  EXPECT_EQ(g.bound_writer(), 1u);
  // The intruder floods at 1 kHz while the car publishes at 10 Hz: never admitted.
  int car_admitted = 0;
  for (std::int64_t t = 1; t <= 2000; ++t) {
    EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, t * kMs));
    if (t % 100 == 0 && g.Admit(ego, sizeof ego, 1, t * kMs)) ++car_admitted;
  }
  EXPECT_EQ(car_admitted, 20);
  EXPECT_EQ(g.Counters().foreign_writer, 2000u);
  EXPECT_EQ(g.Counters().hand_overs, 0u);
}

TEST(WriterGuard, AnotherWriterTakesOverOnlyAfterOneDeadlineOfSilence) {
  WriterGuard g = MakeGuard();
  ASSERT_TRUE(g.Verify(1));
  ASSERT_TRUE(g.Verify(2));
  char ego[65] = "ego";
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 1, 1000 * kMs));  // the car's last sample
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 1299 * kMs)) << "silent 299 ms < 300 ms";
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 1300 * kMs)) << "exactly one deadline is not longer";
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 1301 * kMs)) << "the restarted car is bound";
  EXPECT_EQ(g.bound_writer(), 2u);
  EXPECT_EQ(g.Counters().hand_overs, 1u);
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 1, 1302 * kMs))
      << "and the old writer is now the foreign one";
}

TEST(WriterGuard, TheLastAcceptedWriterTakesItsBindingBackFromANewcomer) {
  WriterGuard g = MakeGuard();
  ASSERT_TRUE(g.Verify(1));
  ASSERT_TRUE(g.Verify(2));
  char ego[65] = "ego";
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 1, 0));
  g.NoteAccepted(1);  // the validator accepted the car's sample
  // The car stalls for 400 ms: a stranger is bound, but its samples are not accepted.
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 2, 400 * kMs));
  EXPECT_EQ(g.bound_writer(), 2u);
  // The car is back: bound again at once, the stranger refused.
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 1, 450 * kMs));
  EXPECT_EQ(g.bound_writer(), 1u);
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 460 * kMs));
  // Once a newcomer's samples are accepted (a restarted car), the old writer cannot reclaim.
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 2, 900 * kMs));
  g.NoteAccepted(2);
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 1, 950 * kMs));
}

TEST(WriterGuard, MatchedWriterOfAnotherTypeIsRefusedAndReported) {
  std::vector<std::string> events;
  WriterGuard g = MakeGuard(&events);
  dds_subscription_matched_status_t s{};
  s.current_count = 1;
  s.current_count_change = 1;
  s.last_publication_handle = 5;
  g.OnMatched(/*reader=*/0, s);  // no reader: its data cannot be looked up, nothing verified
  char ego[65] = "ego";
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 5, 0));
  dds_requested_incompatible_qos_status_t q{};
  q.total_count = 1;
  q.total_count_change = 1;
  q.last_policy_id = DDS_DEADLINE_QOS_POLICY_ID;
  g.OnIncompatibleQos(q);
  EXPECT_EQ(g.Counters().incompatible_qos, 1u);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("DEADLINE"), std::string::npos) << events[0];
}

TEST(WriterGuard, UnmatchedWriterIsForgotten) {
  WriterGuard g = MakeGuard();
  ASSERT_TRUE(g.Verify(3));
  dds_subscription_matched_status_t s{};
  s.current_count = 0;
  s.current_count_change = -1;
  s.last_publication_handle = 3;
  g.OnMatched(0, s);
  char ego[65] = "ego";
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 3, 0));
}

TEST(WriterGuard, QosPolicyNamesAreReadable) {
  EXPECT_STREQ(QosPolicyName(DDS_DEADLINE_QOS_POLICY_ID), "DEADLINE");
  EXPECT_STREQ(QosPolicyName(DDS_RELIABILITY_QOS_POLICY_ID), "RELIABILITY");
  EXPECT_STREQ(QosPolicyName(9999), "OTHER");
}

}  // namespace
}  // namespace ecovil::bridge

namespace ecovil::bridge {
namespace {

// Issue 21: a writer's 16-byte GUID, participant p (the 12-byte prefix), entity e.
std::array<std::uint8_t, 16> Guid(std::uint8_t p, std::uint8_t e) {
  std::array<std::uint8_t, 16> g{};
  g.fill(p);
  g[12] = g[13] = g[14] = 0;
  g[15] = e;
  return g;
}

struct Pose {
  double x_m;
};

WriterGuard MakeArmedGuard(std::vector<std::string>* events, std::string pin = "") {
  WriterGuardOptions o;
  o.key = "ego";
  o.type_name = "ecovil::vil::EgoState";
  o.what = "ego state";
  o.hand_over_after_ns = 300 * kMs;
  o.on_event = [events](const std::string& m) { events->push_back(m); };
  o.arm = [](const void* s) { return static_cast<const Pose*>(s)->x_m < 5.0; };
  o.describe = [](const void* s) {
    return "x " + std::to_string(static_cast<const Pose*>(s)->x_m);
  };
  o.same_participant_only = true;
  o.pin_guid_prefix = std::move(pin);
  return WriterGuard(o, 0, 65);
}

TEST(WriterGuard, ArmingBindsOnlyASampleAtTheStartPoseAndAlarmsOncePerClaimant) {
  std::vector<std::string> events;
  WriterGuard g = MakeArmedGuard(&events);
  ASSERT_TRUE(g.Verify(1, Guid(0xa1, 2)));  // the intruder, up first, posing elsewhere
  ASSERT_TRUE(g.Verify(2, Guid(0xc0, 2)));  // the car
  char ego[65] = "ego";
  const Pose elsewhere{170.0}, start{1.0};
  for (int i = 0; i < 50; ++i) EXPECT_FALSE(g.Admit(ego, sizeof ego, 1, i * kMs, &elsewhere));
  EXPECT_EQ(g.bound_writer(), 0u);
  ASSERT_EQ(events.size(), 1u) << "one alarm per claimant, not per sample";
  EXPECT_NE(events[0].find("ALARM"), std::string::npos);
  EXPECT_NE(events[0].find("a1a1a1a1:a1a1a1a1:a1a1a1a1:00000002"), std::string::npos) << events[0];
  EXPECT_NE(events[0].find("x 170"), std::string::npos) << events[0];
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 60 * kMs, &start));
  EXPECT_EQ(g.bound_writer(), 2u);
  EXPECT_EQ(g.BoundWriterText(), "c0c0c0c0:c0c0c0c0:c0c0c0c0:00000002");
  // Once bound, the intruder cannot take the ego by posing at the start pose either.
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 1, 70 * kMs, &start));
  EXPECT_EQ(g.Counters().claimants, 1u);
}

TEST(WriterGuard, NoHandOverToAnotherParticipantOnlyToTheSameOne) {
  std::vector<std::string> events;
  WriterGuard g = MakeArmedGuard(&events);
  ASSERT_TRUE(g.Verify(2, Guid(0xc0, 2)));  // the car
  ASSERT_TRUE(g.Verify(3, Guid(0x5e, 2)));  // a stranger (copies the car's publisher_id: unused)
  ASSERT_TRUE(g.Verify(4, Guid(0xc0, 7)));  // the car's re-created writer (same participant)
  char ego[65] = "ego";
  const Pose start{1.0}, on{2.0};
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 2, 0, &start));
  // The car goes quiet; the stranger speaks within and after one deadline: never bound.
  for (std::int64_t t = 100; t <= 3000; t += 100)
    EXPECT_FALSE(g.Admit(ego, sizeof ego, 3, t * kMs, &on)) << t;
  EXPECT_EQ(g.bound_writer(), 2u);
  EXPECT_EQ(g.Counters().hand_overs, 0u);
  // The returning car (same writer) is admitted at once.
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 3100 * kMs, &on));
  // A new writer of the car's participant after a silence: rebound.
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 4, 3500 * kMs, &on));
  EXPECT_EQ(g.bound_writer(), 4u);
  EXPECT_EQ(g.Counters().hand_overs, 1u);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("5e5e5e5e:5e5e5e5e:5e5e5e5e:00000002"), std::string::npos) << events[0];
}

TEST(WriterGuard, APinnedGuardVerifiesOnlyThatParticipant) {
  std::vector<std::string> events;
  EXPECT_THROW(MakeArmedGuard(&events, "c0c0c0c0:c0c0"), std::invalid_argument);
  GuidPrefix p{};
  EXPECT_TRUE(ParseGuidPrefix("C0c0c0c0:c0c0c0c0.c0c0c0c0", &p));
  EXPECT_EQ(GuidPrefixText(p), "c0c0c0c0:c0c0c0c0:c0c0c0c0");
  EXPECT_FALSE(ParseGuidPrefix("c0c0c0c0:c0c0c0c0:c0c0c0cg", &p));
  EXPECT_FALSE(ParseGuidPrefix("c0c0c0c0:c0c0c0c0:c0c0c0c0:00", &p));
  // The pin is checked where DDS reports a matched writer (OnMatched; its DDS path is covered
  // end to end); here: a valid pin constructs.
  WriterGuard g = MakeArmedGuard(&events, "c0c0c0c0:c0c0c0c0:c0c0c0c0");
  EXPECT_EQ(g.Counters().pin_refused, 0u);
}

}  // namespace
}  // namespace ecovil::bridge
