// Unit tests of the per-tick ego monitor and the pose extrapolation (no DDS).

#include "bridge/ego_monitor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "testing/alloc_counter.h"

namespace ecovil::bridge {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;

EgoSample At(int k, double speed_mps = 10.0) {
  EgoSample s;
  s.state.vehicle_id = "ego";
  s.state.publisher_id = 3;
  s.state.stamp_ns = kT0 + k * 100 * kMs;
  s.state.x_m = speed_mps * 0.1 * k;
  s.state.heading_deg = 90.0;
  s.state.speed_mps = speed_mps;
  s.arrival_ns = s.state.stamp_ns + 2 * kMs;
  return s;
}

std::int64_t TickTime(int k) { return kT0 + k * 100 * kMs + 10 * kMs; }

TEST(EgoMonitor, HealthGoesFromNoDataToOkToStaleAndBackCountingOneEpisode) {
  EgoMonitor m;
  EXPECT_EQ(m.Update({}, TickTime(0)).health, EgoHealth::kNoData);
  for (int k = 1; k <= 5; ++k) {
    const EgoSample s = At(k);
    EXPECT_EQ(m.Update({&s, 1}, TickTime(k)).health, EgoHealth::kOk);
  }
  // Silence: stale once the last arrival is more than 300 ms old.
  EXPECT_EQ(m.Update({}, TickTime(7)).health, EgoHealth::kOk);
  const EgoTick stale = m.Update({}, TickTime(9));
  EXPECT_EQ(stale.health, EgoHealth::kStale);
  EXPECT_TRUE(stale.became_stale);
  EXPECT_TRUE(stale.has_state);
  EXPECT_EQ(stale.newest.state.stamp_ns, At(5).state.stamp_ns);
  EXPECT_FALSE(m.Update({}, TickTime(10)).became_stale);
  const EgoSample back = At(11);
  const EgoTick recovered = m.Update({&back, 1}, TickTime(11));
  EXPECT_EQ(recovered.health, EgoHealth::kOk);
  EXPECT_TRUE(recovered.recovered);
  EXPECT_EQ(m.stale_episodes(), 1u);
}

TEST(EgoMonitor, RejectedWhenSamplesArriveButNoneIsUsable) {
  EgoMonitor m;
  const EgoSample good = At(0);
  ASSERT_EQ(m.Update({&good, 1}, TickTime(0)).health, EgoHealth::kOk);
  EgoTick t;
  for (int k = 1; k <= 6; ++k) {
    EgoSample bad = At(k);
    bad.state.accel_mps2 = std::numeric_limits<double>::quiet_NaN();
    t = m.Update({&bad, 1}, TickTime(k));
    EXPECT_EQ(t.rejected, 1u);
    EXPECT_EQ(t.last_rejection, EgoRejection::kNonFinite);
  }
  EXPECT_EQ(t.health, EgoHealth::kRejected);
  EXPECT_EQ(m.stale_episodes(), 1u);
  FaultCounters f;
  m.FillFaults(&f);
  EXPECT_EQ(f.rejected_non_finite, 6u);
  EXPECT_EQ(f.stale_episodes, 1u);
}

TEST(EgoMonitor, AnOccasionalBadSampleKeepsTheEgoOkAndTheNewestGoodState) {
  EgoMonitor m;
  std::vector<EgoSample> tick = {At(0), At(1)};
  tick[1].state.speed_mps = 500.0;
  const EgoTick t = m.Update(tick, TickTime(1));
  EXPECT_EQ(t.health, EgoHealth::kOk);
  EXPECT_EQ(t.accepted, 1u);
  EXPECT_EQ(t.rejected, 1u);
  EXPECT_EQ(t.newest.state.stamp_ns, At(0).state.stamp_ns);
}

TEST(EgoMonitor, UsesTheCallersRoadDistance) {
  EgoMonitor m;
  const EgoSample s = At(0);
  const EgoTick t =
      m.Update({&s, 1}, TickTime(0), [](const EgoState&) { return std::optional<double>(40.0); });
  EXPECT_EQ(t.last_rejection, EgoRejection::kOffRoad);
  EXPECT_EQ(t.health, EgoHealth::kRejected);
}

TEST(ExtrapolateEgo, MovesAlongTheNavigationalHeading) {
  EgoState s;
  s.stamp_ns = kT0;
  s.speed_mps = 10.0;
  s.accel_mps2 = 2.0;
  s.heading_deg = 0.0;  // north: +y
  s.has_route_position = true;
  s.route_position_m = 100.0;
  const EgoState n = ExtrapolateEgo(s, kT0 + 200 * kMs, 500 * kMs);
  EXPECT_NEAR(n.x_m, 0.0, 1e-12);
  EXPECT_NEAR(n.y_m, 10.0 * 0.2 + 0.5 * 2.0 * 0.04, 1e-12);
  EXPECT_NEAR(n.speed_mps, 10.4, 1e-12);
  EXPECT_NEAR(n.route_position_m, 100.0 + n.y_m, 1e-12);
  EXPECT_EQ(n.stamp_ns, kT0 + 200 * kMs);
  s.heading_deg = 90.0;  // east: +x
  const EgoState e = ExtrapolateEgo(s, kT0 + 200 * kMs, 500 * kMs);
  EXPECT_NEAR(e.x_m, n.y_m, 1e-12);
  EXPECT_NEAR(e.y_m, 0.0, 1e-12);
}

TEST(ExtrapolateEgo, StopsAtZeroSpeedAndClampsTheHorizon) {
  EgoState s;
  s.stamp_ns = kT0;
  s.speed_mps = 1.0;
  s.accel_mps2 = -4.0;  // stops after 0.25 s, 0.125 m
  s.heading_deg = 90.0;
  const EgoState n = ExtrapolateEgo(s, kT0 + 400 * kMs, 500 * kMs);
  EXPECT_NEAR(n.x_m, 0.125, 1e-12);
  EXPECT_EQ(n.speed_mps, 0.0);
  s.accel_mps2 = 0.0;
  EXPECT_NEAR(ExtrapolateEgo(s, kT0 + 5'000 * kMs, 500 * kMs).x_m, 0.5, 1e-12);  // clamped to 0.5 s
  EXPECT_NEAR(ExtrapolateEgo(s, kT0 - 100 * kMs, 500 * kMs).x_m, 0.0, 1e-12);    // no going back
}

TEST(EgoMonitor, UpdateDoesNotAllocate) {
  EgoMonitor m;
  std::vector<EgoSample> samples;
  for (int k = 0; k < 200; ++k) samples.push_back(At(k));
  samples[77].state.x_m = std::numeric_limits<double>::infinity();
  const long before = ecovil::testing::AllocationCount();
  for (int k = 0; k < 200; ++k) {
    const EgoTick t = m.Update({&samples[k], 1}, TickTime(k));
    (void)ExtrapolateEgo(t.newest.state, TickTime(k), 500 * kMs);
  }
  EXPECT_EQ(ecovil::testing::AllocationCount() - before, 0);
  EXPECT_EQ(m.validator().accepted(), 199u);
}

}  // namespace
}  // namespace ecovil::bridge

namespace ecovil::bridge {
namespace {

// Issue 21: the log names the rejected sample's own pose, not the tick's last sample's.
TEST(EgoMonitor, TheTickKeepsTheRejectedSampleItself) {
  EgoMonitor m;
  ASSERT_EQ(m.Update(std::vector<EgoSample>{At(0)}, TickTime(0)).accepted, 1u);
  EgoSample bad = At(1);
  bad.state.x_m = 1e300;  // off any road, far beyond the reach
  const EgoSample good = At(2);
  const EgoTick t = m.Update(std::vector<EgoSample>{bad, good}, TickTime(2));
  EXPECT_EQ(t.accepted, 1u);
  EXPECT_EQ(t.rejected, 1u);
  EXPECT_EQ(t.last_rejection, EgoRejection::kPositionJump);
  EXPECT_EQ(t.last_rejected.x_m, 1e300);
  EXPECT_EQ(t.newest.state.x_m, good.state.x_m);
}

}  // namespace
}  // namespace ecovil::bridge
