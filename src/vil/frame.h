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
// Distance of a network point from the road's lane centre line (0 on it).
[[nodiscard]] double DistanceToRoad(const core::Scenario& scenario, double x_m, double y_m);

}  // namespace ecovil::vil
