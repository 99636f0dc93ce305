// Track frame <-> network frame (VIL.md "One tick", step 2): both directions, headings, the
// round trip, and the road distance used by the off-road check.

#include "vil/frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>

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

// ---- Lanes (issue 20, frame.h "Lanes") ----------------------------------------------------------

TEST(DistanceToRoad, OnARoadWithSeveralLanesEveryLaneCentreIsOnTheRoad) {
  core::Scenario sc;
  sc.network_start_m = 0.0;
  sc.stop_sign_m = 1000.0;
  sc.after_stop_m = 30.0;
  sc.lanes = 3;
  sc.vil.lane_width_m = 3.5;
  for (int k = 0; k < 3; ++k)
    EXPECT_DOUBLE_EQ(DistanceToRoad(sc, 500.0, kLaneCentreY_m + k * 3.5), 0.0) << k;
  EXPECT_NEAR(DistanceToRoad(sc, 500.0, kLaneCentreY_m + 2 * 3.5 + 4.0), 4.0,
              1e-12);                                                        // left of lane 2
  EXPECT_NEAR(DistanceToRoad(sc, 500.0, kLaneCentreY_m - 4.0), 4.0, 1e-12);  // right of lane 0
  EXPECT_NEAR(DistanceToRoad(sc, -3.0, kLaneCentreY_m - 4.0), 5.0, 1e-12);
}

TEST(Lanes, TheStartPoseIsTheCentreOfTheRightmostLane) {
  for (const double w : {2.0, 3.2, 3.75, 6.0}) {
    EXPECT_DOUBLE_EQ(LateralOffsetM(kLaneCentreY_m, w), 0.5 * w) << w;
    EXPECT_NEAR(LateralOffsetM(kLaneCentreY_m + 2 * w, w), 2.5 * w, 1e-12) << w;
    EXPECT_EQ(LaneAtOffset(LateralOffsetM(kLaneCentreY_m, w), w, 4), 0);
  }
}

TEST(Lanes, EachLaneIsTheBandOfOneWidthLeftOfTheRightBorder) {
  const double w = 3.5;
  // Lane k is [k w, (k + 1) w): its right border belongs to it, its left border to the next.
  EXPECT_EQ(LaneAtOffset(0.0, w, 3), 0);
  EXPECT_EQ(LaneAtOffset(3.4999, w, 3), 0);
  EXPECT_EQ(LaneAtOffset(3.5, w, 3), 1);
  EXPECT_EQ(LaneAtOffset(1.5 * w, w, 3), 1);
  EXPECT_EQ(LaneAtOffset(6.9999, w, 3), 1);
  EXPECT_EQ(LaneAtOffset(7.0, w, 3), 2);
  EXPECT_EQ(LaneAtOffset(10.4, w, 3), 2);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(LaneAtOffset((k + 0.5) * 3.2, 3.2, 4), k) << k;
}

TEST(Lanes, OffsetsOffTheRoadAreClampedToTheOuterLanes) {
  EXPECT_EQ(LaneAtOffset(-0.01, 3.2, 2), 0);
  EXPECT_EQ(LaneAtOffset(-50.0, 3.2, 2), 0);
  EXPECT_EQ(LaneAtOffset(6.4, 3.2, 2), 1);
  EXPECT_EQ(LaneAtOffset(1e9, 3.2, 2), 1);
  EXPECT_EQ(LaneAtOffset(-1e300, 3.2, 4), 0);
  EXPECT_EQ(LaneAtOffset(1e300, 3.2, 4), 3);
  // One lane: every offset is lane 0.
  for (const double o : {-10.0, 0.0, 1.6, 3.2, 100.0}) EXPECT_EQ(LaneAtOffset(o, 3.2, 1), 0) << o;
}

TEST(Lanes, BadWidthsOffsetsOrLaneCountsHaveNoLane) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double w : {0.0, -3.2, nan, inf, -inf})
    EXPECT_EQ(LaneAtOffset(1.6, w, 2), std::nullopt) << w;
  for (const double o : {nan, inf, -inf}) EXPECT_EQ(LaneAtOffset(o, 3.2, 2), std::nullopt) << o;
  EXPECT_EQ(LaneAtOffset(1.6, 3.2, 0), std::nullopt);
  EXPECT_EQ(LaneAtOffset(1.6, 3.2, -1), std::nullopt);
}

TEST(Lanes, SumoLanesLieRightOfTheEdgeLineAndMapOntoTheCarsLanes) {
  // netconvert (default width 3.2, edge geometry at y = 0): lane k at -(N - k - 0.5) * 3.2.
  EXPECT_DOUBLE_EQ(SumoLaneCentreY(0, 1), kLaneCentreY_m);
  EXPECT_DOUBLE_EQ(SumoLaneCentreY(0, 2), -4.8);
  EXPECT_DOUBLE_EQ(SumoLaneCentreY(1, 2), -1.6);
  EXPECT_DOUBLE_EQ(SumoLaneCentreY(0, 4), -11.2);
  // A vehicle on SUMO's lane k is published on the car's lane k (any car lane width), with its
  // lateral position inside the lane kept.
  for (const double w : {2.5, 3.2, 4.0}) {
    for (int k = 0; k < 3; ++k) {
      const double y = SumoToCarLateralY(SumoLaneCentreY(k, 3) + 0.3, k, 3, w);
      EXPECT_NEAR(y, kLaneCentreY_m + k * w + 0.3, 1e-12);
      EXPECT_EQ(LaneAtOffset(LateralOffsetM(y, w), w, 3), k);
    }
  }
}

TEST(Lanes, ARotatedTrackFrameSelectsTheLaneLeftOfTheDirectionOfTravel) {
  // The car's track runs north (heading 0); the network road east: left of the car (west, -x in
  // the track frame) is +y of the network.
  const TrackTransform t{100.0, kLaneCentreY_m, -90.0};
  const double w = 3.2;
  for (int k = 0; k < 3; ++k) {
    const Pose n = TrackToNetwork({-(k * w) - 0.4, 50.0, 0.0}, t);
    EXPECT_NEAR(n.x_m, 150.0, 1e-9);
    EXPECT_EQ(LaneAtOffset(LateralOffsetM(n.y_m, w), w, 3), k) << k;
  }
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
