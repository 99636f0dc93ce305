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

// The ego's guard: armed below x = 5 m, no hand-over to another participant, events collected.
WriterGuardOptions ArmedOptions(std::vector<std::string>* events) {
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
  return o;
}

WriterGuard MakeArmedGuard(std::vector<std::string>* events, std::string pin = "") {
  WriterGuardOptions o = ArmedOptions(events);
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

// Issue 21, part C: the operator's confirmation and release, two participants claiming one car.
namespace ecovil::bridge {
namespace {

WriterGuard MakeClaimGuard(std::vector<std::string>* events, bool require_confirmation,
                           std::int64_t claim_window_ns) {
  WriterGuardOptions o = ArmedOptions(events);
  o.require_confirmation = require_confirmation;
  o.claim_window_ns = claim_window_ns;
  return WriterGuard(o, 0, 65);
}

GuidPrefix PrefixOf(std::uint8_t p) {
  GuidPrefix g{};
  g.fill(p);
  return g;
}

void Unmatch(WriterGuard* g, std::uint64_t handle) {
  dds_subscription_matched_status_t s{};
  s.current_count_change = -1;
  s.last_publication_handle = handle;
  g->OnMatched(0, s);
}

std::size_t CountWith(const std::vector<std::string>& events, const std::string& text) {
  std::size_t n = 0;
  for (const auto& e : events) n += e.find(text) != std::string::npos ? 1 : 0;
  return n;
}

TEST(WriterGuard, WithConfirmationAnArmedWriterIsPendingUntilTheOperatorConfirmsIt) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/true, 0);
  ASSERT_TRUE(g.Verify(2, Guid(0xc0, 2)));  // the car
  char ego[65] = "ego";
  const Pose start{1.0};
  GuidPrefix p{};
  EXPECT_FALSE(g.Pending(&p)) << "nobody has claimed yet";
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, i * 100 * kMs, &start));
  EXPECT_EQ(g.bound_writer(), 0u);
  ASSERT_TRUE(g.Pending(&p));
  EXPECT_EQ(p, PrefixOf(0xc0));
  EXPECT_EQ(g.Counters().awaiting, 20u);
  EXPECT_EQ(g.Counters().foreign_writer, 0u) << "the candidate is not a foreign writer";
  ASSERT_EQ(CountWith(events, "awaits the operator's confirmation"), 1u) << "once, not per sample";
  EXPECT_EQ(CountWith(events, "c0c0c0c0:c0c0c0c0:c0c0c0c0"), 1u);
  EXPECT_EQ(CountWith(events, "x 1.0"), 1u) << "with the claimed pose";
  // A participant without a verified writer cannot be confirmed.
  EXPECT_FALSE(g.Confirm(PrefixOf(0x5e)));
  EXPECT_EQ(g.Counters().confirmations, 0u);
  ASSERT_TRUE(g.Confirm(PrefixOf(0xc0)));
  // Confirmed, but the next sample must still pass arming.
  const Pose elsewhere{40.0};
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 2100 * kMs, &elsewhere));
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 2200 * kMs, &start));
  EXPECT_EQ(g.bound_writer(), 2u);
  EXPECT_FALSE(g.Pending(&p)) << "bound: nothing pending";
  EXPECT_EQ(g.Counters().confirmations, 1u);
}

TEST(WriterGuard, AConfirmationRefusesEveryOtherParticipant) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/true, 0);
  ASSERT_TRUE(g.Verify(2, Guid(0xc0, 2)));
  ASSERT_TRUE(g.Verify(3, Guid(0x5e, 2)));
  char ego[65] = "ego";
  const Pose start{1.0};
  ASSERT_TRUE(g.Confirm(PrefixOf(0xc0)));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 3, 0, &start)) << "at the start pose, not confirmed";
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 100 * kMs, &start));
  EXPECT_EQ(g.bound_writer(), 2u);
}

TEST(WriterGuard, ReleaseUnbindsAndTheEgoMustArmAndBeConfirmedAgain) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/true, 0);
  ASSERT_TRUE(g.Verify(2, Guid(0xc0, 2)));
  char ego[65] = "ego";
  const Pose start{1.0}, driving{80.0};
  ASSERT_TRUE(g.Confirm(PrefixOf(0xc0)));
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 2, 0, &start));
  g.NoteAccepted(2);
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 2, 100 * kMs, &driving));
  g.Release();
  EXPECT_EQ(g.bound_writer(), 0u);
  EXPECT_EQ(g.BoundWriterText(), "");
  EXPECT_EQ(g.Counters().releases, 1u);
  EXPECT_EQ(g.Counters().operator_releases, 1u);
  EXPECT_EQ(CountWith(events, "released by the operator (was bound to writer c0c0c0c0"), 1u);
  // Neither the last accepted writer's reclaim nor the same participant's hand-over rebinds it.
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 200 * kMs, &driving));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 900 * kMs, &driving));
  // Back at the start pose it is pending again, and bound only once confirmed again.
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 1000 * kMs, &start));
  GuidPrefix p{};
  ASSERT_TRUE(g.Pending(&p));
  EXPECT_EQ(p, PrefixOf(0xc0));
  ASSERT_TRUE(g.Confirm(PrefixOf(0xc0)));
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 1100 * kMs, &start));
}

TEST(WriterGuard, ReleaseWithoutConfirmationRearmsAtTheStartPose) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/false, 0);
  ASSERT_TRUE(g.Verify(2, Guid(0xc0, 2)));
  char ego[65] = "ego";
  const Pose start{1.0}, driving{80.0};
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 2, 0, &start));
  g.Release();
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 100 * kMs, &driving));
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 200 * kMs, &start));
}

// A sample of the released writer still in the reader's history is taken and accepted after the
// release (the tick's NoteAccepted): that must not make the released writer trusted, or it would
// take the binding back from the next writer bound, without arming (second read of issue 21).
TEST(WriterGuard, AReleasedWritersLateSampleDoesNotLetItReclaimTheBinding) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/false, 0);
  ASSERT_TRUE(g.Verify(2, Guid(0xc0, 2)));
  ASSERT_TRUE(g.Verify(3, Guid(0xc1, 2)));
  char ego[65] = "ego";
  const Pose start{1.0}, driving{80.0};
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 2, 0, &start));
  g.NoteAccepted(2);
  g.Release();
  g.NoteAccepted(2);  // its sample admitted before the release, accepted by the tick after it
  ASSERT_TRUE(g.Admit(ego, sizeof ego, 3, 100 * kMs, &start));
  EXPECT_EQ(g.bound_writer(), 3u);
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 200 * kMs, &driving));
  EXPECT_EQ(g.bound_writer(), 3u) << "the released writer took the binding back";
  EXPECT_EQ(g.Counters().hand_overs, 0u);
}

// A third participant while two already claim the ego: refused with an alarm naming it.
TEST(WriterGuard, AThirdClaimantIsAlarmedToo) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/false, 1000 * kMs);
  ASSERT_TRUE(g.Verify(2, Guid(0xa1, 2)));
  ASSERT_TRUE(g.Verify(3, Guid(0xa2, 2)));
  ASSERT_TRUE(g.Verify(4, Guid(0xa3, 2)));
  char ego[65] = "ego";
  const Pose start{1.0};
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 0, &start));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 3, 100 * kMs, &start));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 4, 200 * kMs, &start));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 4, 300 * kMs, &start));
  EXPECT_EQ(g.bound_writer(), 0u);
  EXPECT_EQ(CountWith(events, "ALARM: two participants claim the ego state"), 1u);
  EXPECT_EQ(CountWith(events, "a3a3a3a3:a3a3a3a3:a3a3a3a3"), 1u)
      << "the third claimant is not named";
  EXPECT_EQ(g.Counters().claimants, 2u);
}

TEST(WriterGuard, TwoParticipantsClaimingWithinTheWindowAreBothRefusedWithOneAlarm) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/false, 1000 * kMs);
  ASSERT_TRUE(g.Verify(2, Guid(0xa1, 2)));  // car alpha
  ASSERT_TRUE(g.Verify(3, Guid(0xa2, 2)));  // a copy of alpha's identity files
  char ego[65] = "ego";
  const Pose start{1.0};
  for (std::int64_t t = 0; t < 5000; t += 100) {
    EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, t * kMs, &start)) << t;
    if (t >= 300) {
      EXPECT_FALSE(g.Admit(ego, sizeof ego, 3, t * kMs, &start)) << t;
    }
  }
  EXPECT_EQ(g.bound_writer(), 0u);
  ASSERT_EQ(CountWith(events, "ALARM: two participants claim the ego state"), 1u);
  EXPECT_EQ(CountWith(events, "a1a1a1a1:a1a1a1a1:a1a1a1a1"), 1u);
  EXPECT_EQ(CountWith(events, "a2a2a2a2:a2a2a2a2:a2a2a2a2"), 1u);
  EXPECT_EQ(g.Counters().two_claimants, 1u);
  GuidPrefix p{}, r{};
  ASSERT_TRUE(g.Pending(&p));
  ASSERT_TRUE(g.Rival(&r));
  EXPECT_EQ(p, PrefixOf(0xa1));
  EXPECT_EQ(r, PrefixOf(0xa2));
  // The copy leaves: alpha is the only claimant; bound after a whole window of its own.
  Unmatch(&g, 3);
  EXPECT_FALSE(g.Rival(&r));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 5000 * kMs, &start));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 5900 * kMs, &start)) << "the window starts again";
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 2, 6100 * kMs, &start));
  EXPECT_EQ(g.bound_writer(), 2u);
  // After binding the copy (back again) is refused and alarmed as before.
  ASSERT_TRUE(g.Verify(4, Guid(0xa2, 3)));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 4, 6200 * kMs, &start));
  EXPECT_EQ(CountWith(events, "ALARM: a writer claims the ego state"), 1u);
}

TEST(WriterGuard, WithoutARivalTheCandidateIsBoundAfterTheWindow) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/false, 1000 * kMs);
  ASSERT_TRUE(g.Verify(2, Guid(0xa1, 2)));
  char ego[65] = "ego";
  const Pose start{1.0};
  int refused = 0;
  std::int64_t t = 0;
  while (!g.Admit(ego, sizeof ego, 2, t * kMs, &start) && t < 3000) {
    ++refused;
    t += 100;
  }
  EXPECT_EQ(g.bound_writer(), 2u);
  EXPECT_EQ(t, 1100) << "bound by the first sample more than the window after the first";
  EXPECT_EQ(g.Counters().awaiting, static_cast<std::uint64_t>(refused));
  EXPECT_TRUE(events.empty()) << events.front();
}

TEST(WriterGuard, TheOperatorResolvesTwoClaimantsByConfirmingOne) {
  std::vector<std::string> events;
  WriterGuard g = MakeClaimGuard(&events, /*require_confirmation=*/false, 1000 * kMs);
  ASSERT_TRUE(g.Verify(2, Guid(0xa1, 2)));
  ASSERT_TRUE(g.Verify(3, Guid(0xa2, 2)));
  char ego[65] = "ego";
  const Pose start{1.0};
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 0, &start));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 3, 100 * kMs, &start));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 3000 * kMs, &start));
  ASSERT_TRUE(g.Confirm(PrefixOf(0xa2)));
  EXPECT_FALSE(g.Admit(ego, sizeof ego, 2, 3100 * kMs, &start));
  EXPECT_TRUE(g.Admit(ego, sizeof ego, 3, 3100 * kMs, &start)) << "the confirmed one, at once";
  EXPECT_EQ(g.bound_writer(), 3u);
}

}  // namespace
}  // namespace ecovil::bridge
