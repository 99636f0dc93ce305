// Track frame <-> network frame (VIL.md "One tick", step 2): both directions, headings, the
// round trip, and the road distance used by the off-road check.

#include <gtest/gtest.h>

#include <cmath>

#include "vil/frame.h"
#include "vil/latency_stats.h"

namespace ecovil::vil {
namespace {

TEST(TrackTransform, IdentityKeepsThePose) {
  const Pose p = TrackToNetwork({12.0, -3.0, 45.0}, {});
  EXPECT_DOUBLE_EQ(p.x_m, 12.0);
  EXPECT_DOUBLE_EQ(p.y_m, -3.0);
  EXPECT_DOUBLE_EQ(p.heading_deg, 45.0);
}

TEST(TrackTransform, QuarterTurnMapsNorthboundTrackOntoTheEastboundRoad) {
  // A track driven northwards (heading 0) from its origin; the network road runs east (+x).
  // Rotating the track frame clockwise by 90 deg (rotation = -90, counter-clockwise positive) maps
  // track +y onto network +x.
  const TrackTransform t{100.0, -1.6, -90.0};
  const Pose p = TrackToNetwork({0.0, 50.0, 0.0}, t);
  EXPECT_NEAR(p.x_m, 150.0, 1e-9);
  EXPECT_NEAR(p.y_m, -1.6, 1e-9);
  EXPECT_NEAR(p.heading_deg, 90.0, 1e-9);
}

TEST(TrackTransform, NetworkToTrackInvertsTrackToNetwork) {
  const TrackTransform t{-512.25, 33.5, 37.0};
  for (double x : {-100.0, 0.0, 7.5, 1400.0}) {
    for (double h : {0.0, 10.0, 90.0, 181.0, 359.5}) {
      const Pose track{x, 0.3 * x - 4.0, h};
      const Pose net = TrackToNetwork(track, t);
      const Pose back = NetworkToTrack(net, t);
      EXPECT_NEAR(back.x_m, track.x_m, 1e-9);
      EXPECT_NEAR(back.y_m, track.y_m, 1e-9);
      EXPECT_NEAR(std::remainder(back.heading_deg - track.heading_deg, 360.0), 0.0, 1e-9);
    }
  }
}

TEST(TrackTransform, HeadingFollowsTheDirectionOfMotion) {
  // Moving 1 m along the heading in the track frame moves 1 m along the mapped heading in the
  // network frame (navigational: dx = sin h, dy = cos h).
  const TrackTransform t{5.0, 6.0, 25.0};
  const double h_track = 70.0;
  const Pose a = TrackToNetwork({1.0, 2.0, h_track}, t);
  const double r = h_track * M_PI / 180.0;
  const Pose b = TrackToNetwork({1.0 + std::sin(r), 2.0 + std::cos(r), h_track}, t);
  const double hn = a.heading_deg * M_PI / 180.0;
  EXPECT_NEAR(b.x_m - a.x_m, std::sin(hn), 1e-9);
  EXPECT_NEAR(b.y_m - a.y_m, std::cos(hn), 1e-9);
}

TEST(TrackTransform, HeadingsAreWrappedIntoOneTurn) {
  EXPECT_DOUBLE_EQ(WrapHeadingDeg(-90.0), 270.0);
  EXPECT_DOUBLE_EQ(WrapHeadingDeg(720.0), 0.0);
  EXPECT_GE(WrapHeadingDeg(-1e-14), 0.0);
  EXPECT_LT(WrapHeadingDeg(-1e-14), 360.0);
}

TEST(DistanceToRoad, ZeroOnTheLaneCentreAndGrowsOffIt) {
  core::Scenario sc;
  sc.network_start_m = 0.0;
  sc.stop_sign_m = 1000.0;
  sc.after_stop_m = 30.0;
  EXPECT_DOUBLE_EQ(DistanceToRoad(sc, 500.0, kLaneCentreY_m), 0.0);
  EXPECT_NEAR(DistanceToRoad(sc, 500.0, kLaneCentreY_m + 7.0), 7.0, 1e-12);
  EXPECT_NEAR(DistanceToRoad(sc, -3.0, kLaneCentreY_m + 4.0), 5.0, 1e-12);
  EXPECT_NEAR(DistanceToRoad(sc, 1040.0, kLaneCentreY_m), 10.0, 1e-12);
}

TEST(LatencyStats, PercentilesFollowTheSamples) {
  LatencyStats s;
  EXPECT_EQ(s.Percentile(0.5), 0);
  for (int i = 1; i <= 1000; ++i) s.Add(i * 1000);  // 1 .. 1000 us
  EXPECT_EQ(s.count(), 1000u);
  EXPECT_NEAR(static_cast<double>(s.Percentile(0.5)), 500'000.0, 1'000.0);
  EXPECT_NEAR(static_cast<double>(s.Percentile(0.99)), 990'000.0, 1'000.0);
  EXPECT_EQ(s.max_ns(), 1'000'000);
  s.Add(s.range_ns() * 3);  // overflow keeps the exact maximum
  EXPECT_EQ(s.overflow(), 1u);
  EXPECT_EQ(s.Percentile(1.0), s.range_ns() * 3);
}

}  // namespace
}  // namespace ecovil::vil
