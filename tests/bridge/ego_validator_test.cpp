// Unit tests of the ego-sample validator (no DDS).

#include "bridge/ego_validator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "testing/alloc_counter.h"

namespace ecovil::bridge {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;  // an epoch stamp

// A car driving east at speed_mps, sampled every 100 ms, arriving 5 ms after the stamp.
EgoSample Driving(int k, double speed_mps = 10.0, std::uint64_t publisher = 7) {
  EgoSample s;
  s.state.vehicle_id = "ego";
  s.state.publisher_id = publisher;
  s.state.sequence_number = static_cast<std::uint32_t>(k);
  s.state.stamp_ns = kT0 + k * 100 * kMs;
  s.state.x_m = speed_mps * 0.1 * k;
  s.state.y_m = 3.0;
  s.state.heading_deg = 90.0;
  s.state.speed_mps = speed_mps;
  s.arrival_ns = s.state.stamp_ns + 5 * kMs;
  return s;
}

TEST(EgoValidator, AcceptsASteadyDrive) {
  EgoValidator v;
  for (int k = 0; k < 50; ++k) EXPECT_TRUE(v.Check(Driving(k)).accepted()) << k;
  EXPECT_EQ(v.accepted(), 50u);
  EXPECT_EQ(v.rejected_total(), 0u);
}

TEST(EgoValidator, RejectsNanInAnyNumericField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double EgoState::*fields[] = {&EgoState::x_m, &EgoState::y_m, &EgoState::heading_deg,
                                &EgoState::speed_mps, &EgoState::accel_mps2};
  for (auto field : fields) {
    EgoValidator v;
    ASSERT_TRUE(v.Check(Driving(0)).accepted());
    EgoSample bad = Driving(1);
    bad.state.*field = nan;
    EXPECT_EQ(v.Check(bad).reason, EgoRejection::kNonFinite);
    EXPECT_EQ(v.rejected(EgoRejection::kNonFinite), 1u);
    // The history is untouched: the next good sample is accepted.
    EXPECT_TRUE(v.Check(Driving(2)).accepted());
  }
}

TEST(EgoValidator, RejectsInfiniteRoutePositionOnlyWhenPresent) {
  EgoSample s = Driving(0);
  s.state.route_position_m = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, {}).accepted());
  s.state.has_route_position = true;
  EXPECT_EQ(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, {}).reason,
            EgoRejection::kNonFinite);
}

TEST(EgoValidator, RejectsImplausibleSpeedAndAccel) {
  EgoValidatorOptions o;
  EgoSample s = Driving(0);
  s.state.speed_mps = o.max_speed_mps + 1.0;
  EXPECT_EQ(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, o).reason,
            EgoRejection::kImplausibleSpeed);
  s.state.speed_mps = o.min_speed_mps - 1.0;
  EXPECT_EQ(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, o).reason,
            EgoRejection::kImplausibleSpeed);
  s = Driving(0);
  s.state.accel_mps2 = -(o.max_abs_accel_mps2 + 0.5);
  EXPECT_EQ(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, o).reason,
            EgoRejection::kImplausibleAccel);
}

TEST(EgoValidator, RejectsStampsGoingBackwardsOrRepeating) {
  EgoValidator v;
  ASSERT_TRUE(v.Check(Driving(5)).accepted());
  EgoSample older = Driving(4);
  older.arrival_ns = Driving(5).arrival_ns + kMs;
  EXPECT_EQ(v.Check(older).reason, EgoRejection::kStampNotIncreasing);
  EgoSample same = Driving(5);
  EXPECT_EQ(v.Check(same).reason, EgoRejection::kStampNotIncreasing);
  EXPECT_EQ(v.rejected(EgoRejection::kStampNotIncreasing), 2u);
}

TEST(EgoValidator, RejectsStampsFarFromTheArrivalTime) {
  EgoValidatorOptions o;
  EgoSample s = Driving(0);
  s.arrival_ns = s.state.stamp_ns + o.max_stamp_age_ns + kMs;
  EXPECT_EQ(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, o).reason,
            EgoRejection::kStampOutOfRange);
  s.arrival_ns = s.state.stamp_ns - o.max_stamp_lead_ns - kMs;
  EXPECT_EQ(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, o).reason,
            EgoRejection::kStampOutOfRange);
  o.max_stamp_age_ns = 0;
  o.max_stamp_lead_ns = 0;
  EXPECT_TRUE(CheckEgoSample(s.state, s.arrival_ns, {}, std::nullopt, o).accepted());
}

TEST(EgoValidator, RejectsAPositionJumpBeyondTheKinematicBound) {
  EgoValidatorOptions o;
  EgoValidator v(o);
  ASSERT_TRUE(v.Check(Driving(0)).accepted());
  // In 0.1 s at 10 m/s the bound is 1 m + 0.5*12*0.01 m + 2 m margin = 3.06 m.
  EgoSample near = Driving(1);
  near.state.x_m += 1.9;
  EXPECT_TRUE(v.Check(near).accepted());
  EgoSample far = Driving(2);
  far.state.y_m += 4.0;
  EXPECT_EQ(v.Check(far).reason, EgoRejection::kPositionJump);
}

TEST(EgoValidator, RejectsASpeedJump) {
  EgoValidator v;
  ASSERT_TRUE(v.Check(Driving(0)).accepted());
  EgoSample s = Driving(1);
  s.state.speed_mps = 14.0;  // +4 m/s in 0.1 s, bound 12*0.1 + 1 = 2.2 m/s
  s.state.x_m = Driving(0).state.x_m + 1.2;
  EXPECT_EQ(v.Check(s).reason, EgoRejection::kSpeedJump);
}

// Issue 21: after the continuity window a track is accepted within the capped reach only (it
// was accepted anywhere: a teleport after any silence longer than 1 s).
TEST(EgoValidator, AfterTheContinuityWindowATrackIsAcceptedWithinTheCappedReachOnly) {
  EgoValidatorOptions o;
  EgoValidator v(o);
  ASSERT_TRUE(v.Check(Driving(0)).accepted());
  EgoSample moved = Driving(20);  // 2 s later, 500 m away
  moved.state.x_m += 500.0;
  EXPECT_EQ(v.Check(moved).reason, EgoRejection::kPositionJump);
  EXPECT_TRUE(v.Check(Driving(21)).accepted()) << "2.1 s later, 21 m on";
}

TEST(EgoValidator, RejectsOffRoadWhenTheDistanceIsKnown) {
  EgoValidator v;
  EXPECT_EQ(v.Check(Driving(0), 7.5).reason, EgoRejection::kOffRoad);
  EXPECT_EQ(v.Check(Driving(0), std::numeric_limits<double>::quiet_NaN()).reason,
            EgoRejection::kOffRoad);
  EXPECT_TRUE(v.Check(Driving(0), 1.0).accepted());
}

TEST(EgoValidator, SecondPublisherCannotTakeOverWhileTheOwnerIsAlive) {
  EgoValidator v;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(v.Check(Driving(k, 10.0, /*publisher=*/1)).accepted());
    EXPECT_EQ(v.Check(Driving(k, 10.0, /*publisher=*/2)).reason, EgoRejection::kForeignPublisher);
  }
  EXPECT_EQ(v.rejected(EgoRejection::kForeignPublisher), 5u);
  EXPECT_EQ(v.publisher_changes(), 0u);
}

TEST(EgoValidator, NewPublisherPosingFarFromTheCarIsAJumpNotATakeOver) {
  EgoValidator v;
  ASSERT_TRUE(v.Check(Driving(0, 10.0, 1)).accepted());
  EgoSample far = Driving(15, 10.0, 2);  // 1.5 s later: reach 15 + 13.5 + 2 m
  far.state.x_m += 100.0;
  EXPECT_EQ(v.Check(far).reason, EgoRejection::kPositionJump);
  EXPECT_EQ(v.publisher_changes(), 0u);
  EXPECT_TRUE(v.Check(Driving(16, 10.0, 2)).accepted()) << "where the car would be: a restart";
}

TEST(EgoValidator, RestartedCarTakesOverAfterTheOwnersSilenceAndIsCounted) {
  EgoValidatorOptions o;
  EgoValidator v(o);
  ASSERT_TRUE(v.Check(Driving(0, 10.0, 1)).accepted());
  // New publisher 0.5 s later: owner not silent long enough.
  EXPECT_EQ(v.Check(Driving(5, 10.0, 2)).reason, EgoRejection::kForeignPublisher);
  // 1.5 s later: take-over, flagged.
  const EgoVerdict verdict = v.Check(Driving(15, 10.0, 2));
  EXPECT_TRUE(verdict.accepted());
  EXPECT_TRUE(verdict.publisher_change);
  EXPECT_EQ(v.publisher_changes(), 1u);
  // Now the old publisher is the foreign one.
  EXPECT_EQ(v.Check(Driving(16, 10.0, 1)).reason, EgoRejection::kForeignPublisher);
}

TEST(EgoValidator, FillsFaultCounters) {
  EgoValidator v;
  ASSERT_TRUE(v.Check(Driving(0)).accepted());
  EgoSample bad = Driving(1);
  bad.state.speed_mps = std::numeric_limits<double>::infinity();
  (void)v.Check(bad);
  FaultCounters f;
  f.hosted_vehicle_errors = 3;
  v.FillFaults(&f);
  EXPECT_EQ(f.samples_accepted, 1u);
  EXPECT_EQ(f.rejected_non_finite, 1u);
  EXPECT_EQ(f.hosted_vehicle_errors, 3u);  // not the validator's
}

TEST(EgoValidator, RejectsInconsistentOptions) {
  EgoValidatorOptions o;
  o.max_speed_mps = o.min_speed_mps - 1.0;
  EXPECT_THROW(EgoValidator{o}, std::invalid_argument);
  o = {};
  o.max_abs_accel_mps2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(EgoValidator{o}, std::invalid_argument);
}

TEST(EgoValidator, CheckDoesNotAllocate) {
  EgoValidator v;
  EgoSample samples[100];
  for (int k = 0; k < 100; ++k) samples[k] = Driving(k);
  samples[50].state.x_m = std::numeric_limits<double>::quiet_NaN();
  const long before = ecovil::testing::AllocationCount();
  for (const auto& s : samples) (void)v.Check(s, 0.5);
  EXPECT_EQ(ecovil::testing::AllocationCount() - before, 0);
  EXPECT_EQ(v.accepted(), 99u);
  // The counter works: a std::string beyond SSO allocates.
  std::string big(100, 'x');
  EXPECT_GT(ecovil::testing::AllocationCount() - before, 0);
}

}  // namespace
}  // namespace ecovil::bridge

namespace ecovil::bridge {
namespace {

// Issue 21: a stamp of INT64_MIN (or INT64_MAX) is out of range, without a signed overflow in
// arrival - stamp (UBSan-clean in the asan preset).
TEST(EgoValidator, ExtremeStampsAreOutOfRangeWithoutOverflow) {
  EgoValidator v;
  ASSERT_TRUE(v.Check(Driving(0)).accepted());
  for (const std::int64_t stamp :
       {std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()}) {
    EgoSample s = Driving(1);
    s.state.stamp_ns = stamp;
    EXPECT_EQ(v.Check(s).reason, EgoRejection::kStampOutOfRange) << stamp;
  }
  // With the stamp checks off, the continuity arithmetic sees the extreme stamps too.
  EgoValidatorOptions o;
  o.max_stamp_age_ns = 0;
  o.max_stamp_lead_ns = 0;
  EgoValidator w(o);
  EgoSample first = Driving(0);
  first.state.stamp_ns = std::numeric_limits<std::int64_t>::min();
  ASSERT_TRUE(w.Check(first).accepted());
  EgoSample next = Driving(1);
  next.state.stamp_ns = std::numeric_limits<std::int64_t>::max();
  EXPECT_TRUE(w.Check(next).accepted()) << "1 m on, within the capped reach";
}

// Issue 21: after a silence the reach no longer grows with it (v gap + 6 gap^2 + 2 m was 165 m
// after a 4.6 s dropout); capped at max_rebind_reach_m.
TEST(EgoValidator, ReachAfterASilenceIsCapped) {
  EgoValidatorOptions o;
  EgoValidator v(o);
  ASSERT_TRUE(v.Check(Driving(0)).accepted());
  // 4.6 s later, 165 m away: a new publisher (the old rule accepted it) and the same one.
  for (const std::uint64_t publisher : {8u, 7u}) {
    EgoSample far = Driving(46, 10.0, publisher);
    far.state.x_m = 165.0;
    EXPECT_EQ(v.Check(far).reason, EgoRejection::kPositionJump) << publisher;
  }
  // Within the cap: the car drove on at 5 m/s during 4.6 s (23 m) and is accepted back.
  EgoSample back = Driving(46, 5.0);
  back.state.x_m = 23.0;
  EXPECT_TRUE(v.Check(back).accepted());
  EXPECT_LE(o.max_rebind_reach_m, 30.0);
}

TEST(BoundedNumber, IsShortWhateverTheValue) {
  EXPECT_STREQ(BoundedNumber(12.34).data(), "12.3");
  EXPECT_STREQ(BoundedNumber(1e300).data(), "1e+300");
  EXPECT_STREQ(BoundedNumber(-1e300).data(), "-1e+300");
  EXPECT_LT(std::strlen(BoundedNumber(-1.7976931348623157e308).data()), 24u);
  EXPECT_STREQ(BoundedNumber(std::numeric_limits<double>::quiet_NaN()).data(), "nan");
}

}  // namespace
}  // namespace ecovil::bridge
