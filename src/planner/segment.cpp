#include "planner/segment.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ecovil::planner {

namespace {
// E6/E7 divide by powers of xi: a zero or negative duration is floored (see kMinSegmentDuration_s).
double Floored(double duration_s) {
  return std::isfinite(duration_s) ? std::max(duration_s, kMinSegmentDuration_s)
                                   : kMinSegmentDuration_s;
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

double SegmentAccel(const SegmentPolynomial& seg, double tau_s) {
  if (seg.bound != 0) {  // E16
    const double tau = std::clamp(tau_s, 0.0, seg.duration_s);
    if (tau <= seg.arc_start_s) return seg.slope_mps3 * (tau - seg.arc_start_s);
    if (tau <= seg.arc_end_s) return 0.0;
    return seg.slope_mps3 * (tau - seg.arc_end_s);
  }
  return seg.p1_mps3 * tau_s - seg.p2_mps2;
}

double SegmentSpeed(const SegmentPolynomial& seg, double tau_s) {
  if (seg.bound != 0) {  // E16: v = V + c (tau - t_j)^2 / 2 on the unconstrained arcs, V on the flat arc
    const double tau = std::clamp(tau_s, 0.0, seg.duration_s);
    const double d = tau <= seg.arc_start_s ? tau - seg.arc_start_s : (tau <= seg.arc_end_s ? 0.0 : tau - seg.arc_end_s);
    return seg.bound_speed_mps + 0.5 * seg.slope_mps3 * d * d;
  }
  // E6: v(tau) = va - p2 tau + p1 tau^2 / 2
  return seg.start_speed_mps - seg.p2_mps2 * tau_s + 0.5 * seg.p1_mps3 * tau_s * tau_s;
}

double SegmentPosition(const SegmentPolynomial& seg, double tau_s) {
  if (seg.bound != 0) {  // E16 integrated: s(t1) = V t1 + c t1^3 / 6, then V per second, then the last arc
    const double tau = std::clamp(tau_s, 0.0, seg.duration_s);
    const double v = seg.bound_speed_mps, c = seg.slope_mps3, t1 = seg.arc_start_s, t2 = seg.arc_end_s;
    if (tau <= t1) {
      const double d = tau - t1;
      return seg.start_position_m + v * tau + c * (d * d * d + t1 * t1 * t1) / 6.0;
    }
    const double s1 = seg.start_position_m + v * t1 + c * t1 * t1 * t1 / 6.0;
    if (tau <= t2) return s1 + v * (tau - t1);
    const double d = tau - t2;
    return s1 + v * (tau - t1) + c * d * d * d / 6.0;
  }
  // E6: s(tau) = s_start + va tau - p2 tau^2 / 2 + p1 tau^3 / 6
  return seg.start_position_m + seg.start_speed_mps * tau_s - 0.5 * seg.p2_mps2 * tau_s * tau_s +
         seg.p1_mps3 * tau_s * tau_s * tau_s / 6.0;
}

SpeedRange SegmentSpeedRange(const SegmentPolynomial& seg) {
  SpeedRange r;
  r.min_mps = std::min(seg.start_speed_mps, seg.end_speed_mps);
  r.max_mps = std::max(seg.start_speed_mps, seg.end_speed_mps);
  if (seg.bound > 0) r.max_mps = seg.bound_speed_mps;  // E16: monotone arcs into and out of the flat arc
  if (seg.bound < 0) r.min_mps = seg.bound_speed_mps;
  if (seg.bound != 0) return r;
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

namespace {

// E7 and its partial derivatives (polynomial in 1/xi, va, vb), written into t.
void FreeTerms(double l, double xi, double va, double vb, SegmentCostTerms& t) {
  t.feasible = true;
  t.bound = 0;
  t.root_a = t.root_b = t.cusp = 0.0;
  const double q = va * va + va * vb + vb * vb, sum = va + vb;
  const double x1 = 1.0 / xi, x2 = x1 * x1, x3 = x2 * x1, x4 = x3 * x1, x5 = x4 * x1;
  t.cost = 2.0 * q * x1 - 6.0 * l * sum * x2 + 6.0 * l * l * x3;
  t.d_xi = -2.0 * q * x2 + 12.0 * l * sum * x3 - 18.0 * l * l * x4;
  t.d_va = 2.0 * (2.0 * va + vb) * x1 - 6.0 * l * x2;
  t.d_vb = 2.0 * (va + 2.0 * vb) * x1 - 6.0 * l * x2;
  t.d_xi_xi = 4.0 * q * x3 - 36.0 * l * sum * x4 + 72.0 * l * l * x5;
  t.d_xi_va = -2.0 * (2.0 * va + vb) * x2 + 12.0 * l * x3;
  t.d_xi_vb = -2.0 * (va + 2.0 * vb) * x2 + 12.0 * l * x3;
  t.d_va_va = 4.0 * x1;
  t.d_va_vb = 2.0 * x1;
  t.d_vb_vb = 4.0 * x1;
}

// E18 quantities of a flat arc at speed v (sigma = +1 cap, -1 floor): the distances from the bound
// a = sigma (V - va), b = sigma (V - vb), the distance deficit D = sigma (V xi - l), K = a^1.5 + b^1.5.
struct ArcData {
  bool ok = false;
  double a = 0.0, b = 0.0, d = 0.0, k = 0.0, ra = 0.0, rb = 0.0;  // ra = sqrt(a), rb = sqrt(b)
};

ArcData Arc(double l, double xi, double va, double vb, double v, double sigma) {
  ArcData r;
  r.a = sigma * (v - va);
  r.b = sigma * (v - vb);
  r.d = sigma * (v * xi - l);
  // Boundary speeds on the wrong side of the bound (beyond round-off), or no distance deficit: no
  // profile with a flat arc at this bound exists.
  if (r.a < -kSpeedBoundTol_mps || r.b < -kSpeedBoundTol_mps || !(r.d > 0.0)) return r;
  r.a = std::max(r.a, 0.0);
  r.b = std::max(r.b, 0.0);
  r.ra = std::sqrt(r.a);
  r.rb = std::sqrt(r.b);
  r.k = r.a * r.ra + r.b * r.rb;
  r.ok = r.k > 0.0 && std::isfinite(r.k) && std::isfinite(r.d);
  return r;
}

void ArcTerms(const ArcData& r, double v, double sigma, int bound, SegmentCostTerms& t) {
  t.feasible = true;
  t.bound = bound;
  const double d = r.d, k = r.k, d2 = d * d;
  // E18: J = 2 K^2 / (9 D); its derivatives (E19). sqrt(a), sqrt(b) are floored in the curvature
  // terms K / (3 D sqrt(a)): at a = 0 (entering at the bound) the cost has a b^1.5 cusp.
  t.cost = 2.0 * k * k / (9.0 * d);
  t.d_xi = -sigma * 2.0 * k * k * v / (9.0 * d2);
  t.d_va = -sigma * (2.0 / 3.0) * k * r.ra / d;
  t.d_vb = -sigma * (2.0 / 3.0) * k * r.rb / d;
  t.d_xi_xi = 4.0 * k * k * v * v / (9.0 * d2 * d);
  t.d_xi_va = (2.0 / 3.0) * v * k * r.ra / d2;
  t.d_xi_vb = (2.0 / 3.0) * v * k * r.rb / d2;
  t.d_va_va = r.a / d + k / (3.0 * d * std::max(r.ra, kCuspRootFloor));
  t.d_va_vb = r.ra * r.rb / d;
  t.d_vb_vb = r.b / d + k / (3.0 * d * std::max(r.rb, kCuspRootFloor));
  t.root_a = r.ra;
  t.root_b = r.rb;
  t.cusp = k / (3.0 * d);
}

// Which closed form holds (0 E7, +1 cap, -1 floor; 2 = infeasible) for the given data.
int Classify(double l, double xi, double va, double vb, double v_lo, double v_hi) {
  if (va < v_lo - kSpeedBoundTol_mps || va > v_hi + kSpeedBoundTol_mps ||
      vb < v_lo - kSpeedBoundTol_mps || vb > v_hi + kSpeedBoundTol_mps)
    return 2;
  // Extremes of the E6 speed: the boundary speeds (inside the bounds here) and the vertex of
  // v(tau) at tau* = p2 / p1 where u = 0, if it lies inside (0, xi) (SegmentSpeedRange inlined).
  const double inv = 1.0 / xi;
  const double p1 = (6.0 * xi * (va + vb) - 12.0 * l) * inv * inv * inv;
  const double p2 = (4.0 * xi * va + 2.0 * xi * vb - 6.0 * l) * inv * inv;
  if (p1 == 0.0) return 0;
  const double tau = p2 / p1;
  if (!(tau > 0.0 && tau < xi)) return 0;
  const double v_star = va - 0.5 * p2 * tau;  // v(tau*) = va - p2 tau* + p1 tau*^2 / 2 with p1 tau* = p2
  if (v_star > v_hi + kSpeedBoundTol_mps) return 1;  // the cap form never dips below min(va, vb)
  if (v_star < v_lo - kSpeedBoundTol_mps)
    return -1;  // the floor form never rises above max(va, vb)
  return 0;
}

}  // namespace

SegmentCostTerms FreeSegmentCost(double length_m, double duration_s, double start_speed_mps, double end_speed_mps) {
  SegmentCostTerms t;
  FreeTerms(length_m, Floored(duration_s), start_speed_mps, end_speed_mps, t);
  return t;
}

void BoundedSegmentCost(double length_m, double duration_s, double start_speed_mps,
                        double end_speed_mps, double v_lo_mps, double v_hi_mps,
                        SegmentCostTerms& out) {
  const double xi = Floored(duration_s);
  const int form = Classify(length_m, xi, start_speed_mps, end_speed_mps, v_lo_mps, v_hi_mps);
  if (form == 0) {
    FreeTerms(length_m, xi, start_speed_mps, end_speed_mps, out);
    return;
  }
  if (form != 2) {
    const double v = form > 0 ? v_hi_mps : v_lo_mps, sigma = form > 0 ? 1.0 : -1.0;
    const ArcData r = Arc(length_m, xi, start_speed_mps, end_speed_mps, v, sigma);
    if (r.ok) {
      ArcTerms(r, v, sigma, form, out);
      return;
    }
  }
  out = SegmentCostTerms{};
  out.cost = std::numeric_limits<double>::infinity();
}

SegmentCostTerms BoundedSegmentCost(double length_m, double duration_s, double start_speed_mps,
                                    double end_speed_mps, double v_lo_mps, double v_hi_mps) {
  SegmentCostTerms t;
  BoundedSegmentCost(length_m, duration_s, start_speed_mps, end_speed_mps, v_lo_mps, v_hi_mps, t);
  return t;
}

SegmentPolynomial MakeBoundedSegment(double length_m, double duration_s, double start_speed_mps, double end_speed_mps,
                                     double v_lo_mps, double v_hi_mps, double start_time_s, double start_position_m) {
  SegmentPolynomial seg =
      MakeSegment(length_m, duration_s, start_speed_mps, end_speed_mps, start_time_s, start_position_m);
  const int form = Classify(length_m, seg.duration_s, start_speed_mps, end_speed_mps, v_lo_mps, v_hi_mps);
  if (form != 1 && form != -1) return seg;
  const double v = form > 0 ? v_hi_mps : v_lo_mps, sigma = form > 0 ? 1.0 : -1.0;
  const ArcData r = Arc(length_m, seg.duration_s, start_speed_mps, end_speed_mps, v, sigma);
  if (!r.ok) return seg;
  // E17: t1 = 3 D sqrt(a) / K, t3 = 3 D sqrt(b) / K, c = -sigma 2 K^2 / (9 D^2).
  const double t1 = 3.0 * r.d * r.ra / r.k, t3 = 3.0 * r.d * r.rb / r.k;
  seg.bound = form;
  seg.bound_speed_mps = v;
  seg.arc_start_s = std::min(t1, seg.duration_s);
  seg.arc_end_s = std::clamp(seg.duration_s - t3, seg.arc_start_s, seg.duration_s);  // t2 >= t1 (round-off)
  seg.slope_mps3 = -sigma * 2.0 * r.k * r.k / (9.0 * r.d * r.d);
  return seg;
}

}  // namespace ecovil::planner
