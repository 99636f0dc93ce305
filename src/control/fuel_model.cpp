#include "control/fuel_model.h"

#include <algorithm>
#include <cmath>

namespace ecovil::control {

FuelRateResult EvaluateFuelRate(double speed_mps, double accel_mps2, double grade_rad,
                          const FuelModelParams& p) {
  const double v = speed_mps;
  const double a = accel_mps2;
  const double g = grade_rad;
  if (!std::isfinite(v) || !std::isfinite(a) || !std::isfinite(g)) {
    return {p.idle_rate_gps, FuelBranch::kIdle};  // safe, finite fallback
  }
  // Idle branch: fc = fc_idle if v < 0.1 and |a| < 0.01.
  if (v < p.idle_speed_mps && std::abs(a) < p.idle_accel_mps2) {
    return {p.idle_rate_gps, FuelBranch::kIdle};
  }
  // Fuel cut: fc = 0 if v > v_c and a <= a0 + a1 v + a2 g + a3 v^2 + a4 v g.
  if (v > p.cut_speed_mps) {
    const double cut_accel_mps2 = p.a0 + p.a1 * v + p.a2 * g + p.a3 * v * v + p.a4 * v * g;
    if (a <= cut_accel_mps2) return {0.0, FuelBranch::kFuelCut};
  }
  // a+ = max(a, -(p0 + p1 v + p2 v^2) / (2 (q0 + q1 v))): the vertex of the quadratic in a.
  // Guard: q0 + q1 v = 0 (at v = 0 with q0 = 0) means the model is linear in a; a+ = a then only
  // matters through q0 + q1 v, which is zero, so any finite value works -- use a.
  const double lin = p.p0 + p.p1 * v + p.p2 * v * v;
  const double quad = p.q0 + p.q1 * v;
  double a_plus = a;
  if (quad > 1e-12) a_plus = std::max(a, -lin / (2.0 * quad));
  const double fc = p.c0 + p.c1 * v + p.c2 * v * v + p.c3 * v * v * v + lin * a +
                    quad * a_plus * a_plus + (p.z0 + p.z1 * v + p.z2 * v * v) * g;
  // Floor: fc >= beta0 for v <= v_c.
  if (v <= p.cut_speed_mps && fc < p.floor_rate_gps) return {p.floor_rate_gps, FuelBranch::kFloor};
  // Above v_c outside the cut region the polynomial is positive for the table's coefficients;
  // clamp at 0 anyway so a steep downhill never yields a negative rate.
  return {std::max(fc, 0.0), FuelBranch::kPolynomial};
}

double FuelAccumulator::Add(double speed_mps, double accel_mps2, double grade_rad,
                            core::SimTimeMs dt_ms) {
  if (dt_ms <= 0) return 0.0;
  const double dt_s = core::ToSeconds(dt_ms);
  const double fuel_g = FuelRate(speed_mps, accel_mps2, grade_rad, params_) * dt_s;
  total_fuel_g_ += fuel_g;
  total_time_ms_ += dt_ms;
  if (std::isfinite(speed_mps)) total_distance_m_ += std::max(speed_mps, 0.0) * dt_s;
  return fuel_g;
}

}  // namespace ecovil::control
