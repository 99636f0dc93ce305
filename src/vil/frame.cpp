#include "vil/frame.h"

#include <algorithm>
#include <cmath>

namespace ecovil::vil {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}  // namespace

double WrapHeadingDeg(double heading_deg) {
  double h = std::fmod(heading_deg, 360.0);
  if (h < 0.0) h += 360.0;
  if (h >= 360.0) h = 0.0;  // fmod of tiny negatives rounds up to 360
  return h;
}

Pose TrackToNetwork(const Pose& p, const TrackTransform& t) {
  const double c = std::cos(t.rotation_deg * kDegToRad);
  const double s = std::sin(t.rotation_deg * kDegToRad);
  return {c * p.x_m - s * p.y_m + t.offset_x_m, s * p.x_m + c * p.y_m + t.offset_y_m,
          WrapHeadingDeg(p.heading_deg - t.rotation_deg)};
}

Pose NetworkToTrack(const Pose& p, const TrackTransform& t) {
  const double c = std::cos(t.rotation_deg * kDegToRad);
  const double s = std::sin(t.rotation_deg * kDegToRad);
  const double dx = p.x_m - t.offset_x_m;
  const double dy = p.y_m - t.offset_y_m;
  return {c * dx + s * dy, -s * dx + c * dy, WrapHeadingDeg(p.heading_deg + t.rotation_deg)};
}

double DistanceToRoad(const core::Scenario& sc, double x_m, double y_m) {
  // Imported networks: the transform's target is the route frame (x = distance along the route).
  const double x0 = sc.RoadStartM();
  const double x1 = sc.RoadEndM();
  const double dx = x_m < x0 ? x0 - x_m : (x_m > x1 ? x_m - x1 : 0.0);
  double dy = y_m - kLaneCentreY_m;
  const int lanes = sc.RoadLanes();
  if (lanes > 1) {
    // Between the rightmost and the leftmost lane's centre lines the car is on the road.
    const double band_m = (lanes - 1) * sc.vil.lane_width_m;
    dy = dy < 0.0 ? dy : (dy > band_m ? dy - band_m : 0.0);
  }
  return std::hypot(dx, dy);
}

double LateralOffsetM(double network_y_m, double lane_width_m) {
  return (network_y_m - kLaneCentreY_m) + 0.5 * lane_width_m;
}

std::optional<int> LaneAtOffset(double offset_m, double lane_width_m, int lanes) {
  if (lanes < 1 || !std::isfinite(lane_width_m) || !(lane_width_m > 0.0) ||
      !std::isfinite(offset_m))
    return std::nullopt;
  const double band = std::floor(offset_m / lane_width_m);
  if (band <= 0.0) return 0;
  if (band >= static_cast<double>(lanes - 1)) return lanes - 1;
  return static_cast<int>(band);
}

double SumoLaneCentreY(int lane, int lanes) { return -(lanes - lane - 0.5) * kSumoLaneWidth_m; }

double SumoToCarLateralY(double sumo_y_m, int lane, int lanes, double lane_width_m) {
  return kLaneCentreY_m + lane * lane_width_m + (sumo_y_m - SumoLaneCentreY(lane, lanes));
}

}  // namespace ecovil::vil
