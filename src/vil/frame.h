#pragma once
// Track frame <-> network frame (VIL.md "One tick", step 2). The car reports its pose in its own
// track frame; SUMO wants network coordinates (the corridor's road runs along +x at the lane
// centre y = -1.6 m, netconvert keeps the coordinates: --offset.disable-normalization).
//   network = R(rotation) * track + offset        (R counter-clockwise, mathematical sense)
//   heading_network = heading_track - rotation    (headings navigational: north = 0, clockwise)
// Pure functions, no allocation.

#include <optional>

#include "core/scenario.h"

namespace ecovil::vil {

struct Pose {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_deg = 0.0;  // navigational
};

struct TrackTransform {
  double offset_x_m = 0.0;
  double offset_y_m = 0.0;
  double rotation_deg = 0.0;

  [[nodiscard]] static TrackTransform FromScenario(const core::VilSpec& vil) {
    return {vil.track_offset_x_m, vil.track_offset_y_m, vil.track_rotation_deg};
  }
};

[[nodiscard]] Pose TrackToNetwork(const Pose& track, const TrackTransform& t);
[[nodiscard]] Pose NetworkToTrack(const Pose& network, const TrackTransform& t);

// Heading wrapped into [0, 360).
[[nodiscard]] double WrapHeadingDeg(double heading_deg);

// The corridor road as a segment along x (lane centre y = -1.6 m) from network_start_m to
// stop_sign_m + after_stop_m.
inline constexpr double kLaneCentreY_m = -1.6;

// Imported networks (issue 19): the transform's target is the route frame instead, x = distance
// along the route (internal junction lanes included) and y the same lane-centre offset, so
// distance along the track = distance along the route (the paper's mapping); the session places
// the car on the route's lane at that distance and publishes surroundings back through it.
// Distance of a network point from the road: from the lane centre line on a one-lane road (0 on
// it); on a road with several lanes from the band between the centre lines of its rightmost and
// leftmost lanes in the car's frame (LateralOffsetM below), 0 inside it.
[[nodiscard]] double DistanceToRoad(const core::Scenario& scenario, double x_m, double y_m);

// ---- Lanes (issue 20)
// ---------------------------------------------------------------------------- The car's lanes. The
// car's track has scenario.RoadLanes() lanes of vil.lane_width_m (w) each; the start pose (`ecovil
// pose`, ScenarioStartPose) lies on the centre line of the rightmost one, which the transform maps
// onto y = kLaneCentreY_m of the network frame, as on a one-lane road. The car's lateral offset o
// is measured to the LEFT (counter-clockwise from the direction of travel; +y of the network frame,
// where the road runs along +x) of the rightmost lane's right border, which lies w / 2 to the right
// of the start pose:
//   o = (y_network - kLaneCentreY_m) + w / 2;    lane k is the band [k w, (k + 1) w)
// clamped to 0 .. RoadLanes() - 1; lane k's centre line is at o = (k + 0.5) w (the stand-in's
// --lane-schedule drives there, measured from its --origin, which is then the right border).
// SUMO's generated network places lane k of an N-lane edge (edge geometry at y = 0, lanes to its
// right, netconvert's default width kSumoLaneWidth_m) at y = -(N - k - 0.5) * kSumoLaneWidth_m, so
// lane N - 1 is at kLaneCentreY_m and lane 0 at -(N - 0.5) * 3.2 (checked on SUMO's own lane
// shapes in tests/vil/vil_lanes_test.cpp). The ego is injected on its lane's centre line in SUMO;
// the surroundings are published in the car's lanes (SumoToCarLateralY).
inline constexpr double kSumoLaneWidth_m = 3.2;  // the generated edges set no width: SUMO's default

// o of a network-frame y (after TrackToNetwork), for lanes of lane_width_m.
[[nodiscard]] double LateralOffsetM(double network_y_m, double lane_width_m);
// The lane of lateral offset o: floor(o / w) clamped to 0 .. lanes - 1. std::nullopt when there is
// no answer: w not a finite number > 0, o not finite, or lanes < 1 (the scenario refuses such
// widths at load; a caller in the real-time step falls back to lane 0).
[[nodiscard]] std::optional<int> LaneAtOffset(double offset_m, double lane_width_m, int lanes);
// SUMO's y of lane `lane`'s centre line on an edge of `lanes` lanes of the generated network.
[[nodiscard]] double SumoLaneCentreY(int lane, int lanes);
// A vehicle SUMO has at y = sumo_y_m in lane `lane` (of `lanes`), in the car's lanes of
// lane_width_m: network y = kLaneCentreY_m + lane * w + (sumo_y_m - SumoLaneCentreY(lane, lanes)),
// so that LaneAtOffset(LateralOffsetM(result)) is `lane`.
[[nodiscard]] double SumoToCarLateralY(double sumo_y_m, int lane, int lanes, double lane_width_m);

}  // namespace ecovil::vil
