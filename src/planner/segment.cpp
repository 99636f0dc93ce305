#include "planner/segment.h"

#include <algorithm>
#include <cmath>

namespace ecovil::planner {

namespace {
// E6/E7 divide by powers of xi: a zero or negative duration is floored (see kMinSegmentDurationS).
double Floored(double duration_s) {
  return std::isfinite(duration_s) ? std::max(duration_s, kMinSegmentDurationS) : kMinSegmentDurationS;
}
}  // namespace

SegmentPolynomial MakeSegment(double length_m, double duration_s, double start_speed_mps, double end_speed_mps,
                              double start_time_s, double start_position_m) {
  const double xi = Floored(duration_s);
  SegmentPolynomial seg;
  seg.start_time_s = start_time_s;
  seg.start_position_m = start_position_m;
  seg.duration_s = xi;
  seg.length_m = length_m;
  seg.start_speed_mps = start_speed_mps;
  seg.end_speed_mps = end_speed_mps;
  // E6: p1 = (6 xi (va + vb) - 12 l) / xi^3, p2 = (4 xi va + 2 xi vb - 6 l) / xi^2
  seg.p1_mps3 = (6.0 * xi * (start_speed_mps + end_speed_mps) - 12.0 * length_m) / (xi * xi * xi);
  seg.p2_mps2 = (4.0 * xi * start_speed_mps + 2.0 * xi * end_speed_mps - 6.0 * length_m) / (xi * xi);
  return seg;
}

double SegmentAccel(const SegmentPolynomial& seg, double tau_s) { return seg.p1_mps3 * tau_s - seg.p2_mps2; }

double SegmentSpeed(const SegmentPolynomial& seg, double tau_s) {
  // E6: v(tau) = va - p2 tau + p1 tau^2 / 2
  return seg.start_speed_mps - seg.p2_mps2 * tau_s + 0.5 * seg.p1_mps3 * tau_s * tau_s;
}

double SegmentPosition(const SegmentPolynomial& seg, double tau_s) {
  // E6: s(tau) = s_start + va tau - p2 tau^2 / 2 + p1 tau^3 / 6
  return seg.start_position_m + seg.start_speed_mps * tau_s - 0.5 * seg.p2_mps2 * tau_s * tau_s +
         seg.p1_mps3 * tau_s * tau_s * tau_s / 6.0;
}

SpeedRange SegmentSpeedRange(const SegmentPolynomial& seg) {
  SpeedRange r;
  r.min_mps = std::min(seg.start_speed_mps, seg.end_speed_mps);
  r.max_mps = std::max(seg.start_speed_mps, seg.end_speed_mps);
  // Vertex of v(tau) where u(tau) = 0: tau* = p2 / p1 (none when p1 = 0: v is linear).
  if (seg.p1_mps3 != 0.0) {
    const double tau_star = seg.p2_mps2 / seg.p1_mps3;
    if (tau_star > 0.0 && tau_star < seg.duration_s) {
      const double v_star = SegmentSpeed(seg, tau_star);
      r.min_mps = std::min(r.min_mps, v_star);
      r.max_mps = std::max(r.max_mps, v_star);
    }
  }
  return r;
}

SpeedRange SegmentSpeedRange(double length_m, double duration_s, double start_speed_mps, double end_speed_mps) {
  return SegmentSpeedRange(MakeSegment(length_m, duration_s, start_speed_mps, end_speed_mps));
}

double SegmentCost(double length_m, double duration_s, double start_speed_mps, double end_speed_mps) {
  const double xi = Floored(duration_s);
  const double va = start_speed_mps, vb = end_speed_mps, l = length_m;
  // E7 (linear middle term, PLANNER.md note)
  return 2.0 * (va * va + va * vb + vb * vb) / xi - 6.0 * l * (va + vb) / (xi * xi) + 6.0 * l * l / (xi * xi * xi);
}

double SegmentCostDurationDerivative(double length_m, double duration_s, double start_speed_mps,
                                     double end_speed_mps) {
  const double xi = Floored(duration_s);
  const double va = start_speed_mps, vb = end_speed_mps, l = length_m;
  const double xi2 = xi * xi;
  return -2.0 * (va * va + va * vb + vb * vb) / xi2 + 12.0 * l * (va + vb) / (xi2 * xi) -
         18.0 * l * l / (xi2 * xi2);
}

}  // namespace ecovil::planner
