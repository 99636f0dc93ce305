#pragma once
// Simulated ego / stand-in car (CONTROLLERS.md "Vehicle model"): commanded acceleration u through the
// first-order lag a' = (u - a) / tau, s' = v, v' = a, discretised exactly for u held over the step
// (zero-order hold), u clamped by AccelLimits, speed never below 0. No allocation.

#include <span>

#include "control/accel_limits.h"
#include "core/sim_time.h"

namespace ecovil::control {

struct VehicleState {
  double position_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;  // actual (lagged) acceleration
};

struct VehicleModelParams {
  double lag_time_constant_s = 0.275;  // tau (1/tau = 3.6364 1/s)
  AccelLimits limits;
};

// Exact ZOH step of the unconstrained lag model: used by the MPC's prediction and the vehicle model.
// With alpha = 1/tau, e = exp(-alpha t), d = a0 - u:
//   a(t) = u + d e
//   v(t) = v0 + u t + d tau (1 - e)
//   s(t) = s0 + v0 t + u t^2/2 + d tau (t - tau (1 - e))
[[nodiscard]] VehicleState PropagateLag(const VehicleState& x, double command_mps2, double dt_s,
                                        double tau_s);

// A command held over out.size() steps of dt_s from x, through the lag (the VIL ego reference the
// car tracks): out[k] is the state after k + 1 steps; once the speed would go negative the vehicle
// stands (speed and acceleration 0, position kept). The command is not clamped. No allocation.
void PredictHeldCommand(const VehicleState& x, double command_mps2, double dt_s, double tau_s,
                        std::span<VehicleState> out);

class VehicleModel {
 public:
  explicit VehicleModel(const VehicleModelParams& params = {}, const VehicleState& initial = {})
      : params_(params), state_(initial) {}

  // Advances by dt_ms with the command held; returns the command actually applied (clamped).
  // When the speed would cross zero the vehicle stops at the crossing time and stays stopped
  // (brakes hold, actual acceleration 0) for the rest of the step.
  double Step(double command_mps2, core::SimTimeMs dt_ms);

  [[nodiscard]] const VehicleState& state() const { return state_; }
  void set_state(const VehicleState& s) { state_ = s; }
  [[nodiscard]] const VehicleModelParams& params() const { return params_; }

 private:
  VehicleModelParams params_;
  VehicleState state_;
};

}  // namespace ecovil::control
