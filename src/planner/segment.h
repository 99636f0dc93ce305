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
};

// Below this duration a segment is treated as degenerate (E6/E7 divide by xi^3): coefficients and
// cost are evaluated at this floor instead so no caller ever sees inf/NaN.
inline constexpr double kMinSegmentDurationS = 1e-3;

// E6. `duration_s` is floored at kMinSegmentDurationS.
[[nodiscard]] SegmentPolynomial MakeSegment(double length_m, double duration_s, double start_speed_mps,
                                            double end_speed_mps, double start_time_s = 0.0,
                                            double start_position_m = 0.0);

// E6 evaluated at local time tau (not clamped; tau may be outside [0, xi]).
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

}  // namespace ecovil::planner
