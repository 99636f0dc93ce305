#include "control/vehicle_model.h"

#include <algorithm>
#include <cmath>

namespace ecovil::control {

void PredictHeldCommand(const VehicleState& x0, double u, double dt_s, double tau_s,
                        std::span<VehicleState> out) {
  VehicleState x = x0;
  for (VehicleState& y : out) {
    x = PropagateLag(x, u, dt_s, tau_s);
    if (x.speed_mps < 0.0) x = {x.position_m, 0.0, 0.0};
    y = x;
  }
}

VehicleState PropagateLag(const VehicleState& x, double u, double t, double tau) {
  // Guard tau -> 0: the lag disappears, a = u immediately (limit of the formulas below).
  if (!(tau > 1e-9)) {
    return {x.position_m + x.speed_mps * t + 0.5 * u * t * t, x.speed_mps + u * t, u};
  }
  const double one_minus_e = -std::expm1(-t / tau);  // 1 - exp(-t/tau), accurate for small t
  const double d = x.accel_mps2 - u;
  VehicleState y;
  y.accel_mps2 = u + d * (1.0 - one_minus_e);
  y.speed_mps = x.speed_mps + u * t + d * tau * one_minus_e;
  y.position_m = x.position_m + x.speed_mps * t + 0.5 * u * t * t + d * tau * (t - tau * one_minus_e);
  return y;
}

double VehicleModel::Step(double command_mps2, core::SimTimeMs dt_ms) {
  if (dt_ms <= 0) return 0.0;
  const double dt_s = core::ToSeconds(dt_ms);
  const double tau = params_.lag_time_constant_s;
  double u = std::isfinite(command_mps2) ? command_mps2 : params_.limits.min_accel_mps2;
  u = params_.limits.Clamp(u, state_.speed_mps);

  // Stopped and told to brake: stay put (the brakes hold; no rolling backwards).
  if (state_.speed_mps <= 0.0 && u <= 0.0 && state_.accel_mps2 <= 0.0) {
    state_.speed_mps = 0.0;
    state_.accel_mps2 = 0.0;
    return u;
  }
  VehicleState next = PropagateLag(state_, u, dt_s, tau);
  if (next.speed_mps < 0.0) {
    // Find the first zero crossing of v(t) on [0, dt] by bisection (v is smooth; v(0) >= 0 and
    // v(dt) < 0). 50 halvings take the bracket below 1e-15 dt.
    double lo = 0.0, hi = dt_s;
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (PropagateLag(state_, u, mid, tau).speed_mps > 0.0) lo = mid; else hi = mid;
    }
    next = PropagateLag(state_, u, lo, tau);
    next.speed_mps = 0.0;
    next.accel_mps2 = 0.0;
  }
  state_ = next;
  return u;
}

}  // namespace ecovil::control
