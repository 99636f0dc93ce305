#pragma once
// Acceleration limits shared by the vehicle model and the controllers (CONTROLLERS.md "AV"):
// u_min <= u <= u_max and the wide-open-throttle lines u <= w0 + w1 v, u <= w2 + w3 v.

#include <algorithm>

namespace ecovil::control {

struct AccelLimits {
  double min_accel_mps2 = -4.5;
  // u_max defaults to the intersection of the two WOT lines (as in the original driver model),
  // so it only binds when a caller lowers it.
  double max_accel_mps2 = 3.98781;
  double wot_low_offset_mps2 = 2.0;    // u <= 2.0 + 0.285 v
  double wot_low_slope_1ps = 0.285;
  double wot_high_offset_mps2 = 4.83;  // u <= 4.83 - 0.12075 v
  double wot_high_slope_1ps = -0.12075;

  // Largest admissible command at speed v.
  [[nodiscard]] double MaxAt(double speed_mps) const {
    return std::min({max_accel_mps2, wot_low_offset_mps2 + wot_low_slope_1ps * speed_mps,
                     wot_high_offset_mps2 + wot_high_slope_1ps * speed_mps});
  }
  // Clamp a command to [u_min, MaxAt(v)]. If MaxAt(v) < u_min (only at absurd speeds) u_min wins:
  // braking authority is never removed.
  [[nodiscard]] double Clamp(double accel_mps2, double speed_mps) const {
    return std::max(min_accel_mps2, std::min(accel_mps2, MaxAt(speed_mps)));
  }
};

}  // namespace ecovil::control
