#pragma once
// Reactive traffic-light rule of the AV (CONTROLLERS.md "Traffic lights"), shared by the CAV's
// safety net: only the next signal within the lookahead; red, or an amber that cannot be cleared
// before it ends (v * t_amber,remaining < distance), puts a stationary bound s_stop = line - margin;
// at red with the line reachable within one control step, brake at a fixed deceleration.

#include "control/controller.h"

namespace ecovil::control {

struct LightRuleOptions {
  double lookahead_m = 1000.0;            // only the next signal within this distance is seen
  double stop_margin_m = 5.0;             // s_stop = stop line - margin
  double close_brake_accel_mps2 = -2.0;   // applied when the red line is within one control step
};

struct LightDecision {
  int signal_index = -1;       // index into ControllerInput::signals, -1: no signal seen
  double distance_m = 0.0;     // ego front to the stop line
  bool stop = false;           // stationary bound in effect
  double stop_position_m = 0.0;  // s_stop (absolute), valid when stop
  bool brake_now = false;      // red and the line is reached within one control step
};

[[nodiscard]] LightDecision EvaluateLightRule(const ControllerInput& input, double control_step_s,
                                              const LightRuleOptions& options);

}  // namespace ecovil::control
