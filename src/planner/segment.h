#pragma once
// One road segment of the free-flow problem solved by the minimum principle (PLANNER.md §3):
// fixed length l, duration xi and boundary speeds va -> vb, optimal u piecewise linear in time.
// Pure functions, no allocation, no exceptions.

namespace ecovil::planner {

// E6 coefficients: u(tau) = p1 tau - p2 on local time tau in [0, xi].
struct SegmentPolynomial {
  double start_time_s = 0.0;      // absolute time of tau = 0
  double start_position_m = 0.0;  // s at tau = 0
  double duration_s = 0.0;        // xi
  double length_m = 0.0;          // l
  double start_speed_mps = 0.0;   // va
  double end_speed_mps = 0.0;     // vb
  double p1_mps3 = 0.0;           // E6 p1 = (6 xi (va + vb) - 12 l) / xi^3
  double p2_mps2 = 0.0;           // E6 p2 = (4 xi va + 2 xi vb - 6 l) / xi^2
  // E16 speed-bounded profile (docs/planner-bounds.md), used instead of E6 when `bound` != 0:
  //   u = c (tau - t1) on [0, t1],  u = 0 on [t1, t2] (v = V, the bound),  u = c (tau - t2) on [t2, xi]
  // +1: flat arc at the cap V = v_max (c < 0); -1: flat arc at the floor V = 0 (c > 0).
  int bound = 0;
  double bound_speed_mps = 0.0;  // V
  double arc_start_s = 0.0;      // t1 (local time)
  double arc_end_s = 0.0;        // t2
  double slope_mps3 = 0.0;       // c = u' on both unconstrained arcs (lambda1 is continuous, E17)
};

// Below this duration a segment is treated as degenerate (E6/E7 divide by xi^3): coefficients and
// cost are evaluated at this floor instead so no caller ever sees inf/NaN.
inline constexpr double kMinSegmentDuration_s = 1e-3;

// E6. `duration_s` is floored at kMinSegmentDuration_s.
[[nodiscard]] SegmentPolynomial MakeSegment(double length_m, double duration_s, double start_speed_mps,
                                            double end_speed_mps, double start_time_s = 0.0,
                                            double start_position_m = 0.0);

// E6 (or E16 for a bounded segment) evaluated at local time tau (E6: not clamped, tau may be outside
// [0, xi]; E16: tau is clamped to [0, xi]).
[[nodiscard]] double SegmentAccel(const SegmentPolynomial& seg, double tau_s);     // u(tau)
[[nodiscard]] double SegmentSpeed(const SegmentPolynomial& seg, double tau_s);     // v(tau)
[[nodiscard]] double SegmentPosition(const SegmentPolynomial& seg, double tau_s);  // s(tau)

// Closed-form extremes of the quadratic v(tau) over tau in [0, xi] (vertex at tau* = p2/p1).
struct SpeedRange {
  double min_mps = 0.0;
  double max_mps = 0.0;
};
[[nodiscard]] SpeedRange SegmentSpeedRange(const SegmentPolynomial& seg);
[[nodiscard]] SpeedRange SegmentSpeedRange(double length_m, double duration_s, double start_speed_mps,
                                           double end_speed_mps);

// E7: J* = integral of u^2/2 = 2 (va^2 + va vb + vb^2) / xi - 6 l (va + vb) / xi^2 + 6 l^2 / xi^3 [m^2/s^3].
[[nodiscard]] double SegmentCost(double length_m, double duration_s, double start_speed_mps,
                                 double end_speed_mps);

// Partial derivative of E7 with respect to xi at fixed va, vb (the envelope-theorem gradient of E9):
// dJ/dxi = -2 (va^2 + va vb + vb^2) / xi^2 + 12 l (va + vb) / xi^3 - 18 l^2 / xi^4.
[[nodiscard]] double SegmentCostDurationDerivative(double length_m, double duration_s,
                                                   double start_speed_mps, double end_speed_mps);

// ---- Speed-bounded segment (docs/planner-bounds.md, E15-E19) -------------------------------------

// Tolerance on the unconstrained E6 extremes before a segment counts as bound-violating [m/s].
inline constexpr double kSpeedBoundTol_mps = 1e-9;

// Optimal cost of one segment under v_lo <= v(tau) <= v_hi (E15 problem) and its first and second
// partial derivatives in (xi, va, vb). `bound` says which closed form holds: 0 = E7 (the E6 cubic
// stays inside the bounds), +1 = E18 with a flat arc at v_hi, -1 = E18 with a flat arc at v_lo.
// feasible = false (cost = +inf, derivatives 0) when no profile meets the bounds: v_hi xi <= l (the
// segment cannot be covered at or below v_hi), va or vb outside [v_lo, v_hi], or v_lo xi >= l.
struct SegmentCostTerms {
  bool feasible = false;
  int bound = 0;
  double cost = 0.0;
  double d_xi = 0.0, d_va = 0.0, d_vb = 0.0;
  double d_xi_xi = 0.0, d_xi_va = 0.0, d_xi_vb = 0.0;
  double d_va_va = 0.0, d_va_vb = 0.0, d_vb_vb = 0.0;
  // E18 only (bound != 0): sqrt(a), sqrt(b) and cusp = K / (3 D), the coefficient of the unbounded
  // curvature terms K / (3 D sqrt(a)) of d_va_va and d_vb_vb (sqrt floored at kCuspRootFloor
  // there).
  double root_a = 0.0, root_b = 0.0, cusp = 0.0;
};
inline constexpr double kCuspRootFloor = 1e-6;  // sqrt(m/s)
// E7 and its first and second partial derivatives, no bounds (always feasible).
[[nodiscard]] SegmentCostTerms FreeSegmentCost(double length_m, double duration_s, double start_speed_mps,
                                               double end_speed_mps);
[[nodiscard]] SegmentCostTerms BoundedSegmentCost(double length_m, double duration_s, double start_speed_mps,
                                                  double end_speed_mps, double v_lo_mps, double v_hi_mps);

// The same, written into `out` (the solver's inner loop: no copy of the result).
void BoundedSegmentCost(double length_m, double duration_s, double start_speed_mps,
                        double end_speed_mps, double v_lo_mps, double v_hi_mps,
                        SegmentCostTerms& out);

// The optimal profile of the same problem: E6 if it stays inside the bounds, else E16. Not feasible
// (see BoundedSegmentCost): the E6 cubic is returned.
[[nodiscard]] SegmentPolynomial MakeBoundedSegment(double length_m, double duration_s, double start_speed_mps,
                                                   double end_speed_mps, double v_lo_mps, double v_hi_mps,
                                                   double start_time_s = 0.0, double start_position_m = 0.0);

}  // namespace ecovil::planner
