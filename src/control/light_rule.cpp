#include "control/light_rule.h"

#include <algorithm>

namespace ecovil::control {

bool AddSignal(ControllerInput& input, const SignalAhead& signal) {
  if (input.num_signals >= kMaxSignalsAhead) return false;
  int i = input.num_signals;
  while (i > 0 && input.signals[i - 1].position_m > signal.position_m) {
    input.signals[i] = input.signals[i - 1];
    --i;
  }
  input.signals[i] = signal;
  ++input.num_signals;
  return true;
}

LightDecision EvaluateLightRule(const ControllerInput& in, double control_step_s,
                                const LightRuleOptions& o) {
  LightDecision d;
  const int count = std::clamp(in.num_signals, 0, kMaxSignalsAhead);
  for (int i = 0; i < count; ++i) {
    const double distance_m = in.signals[i].position_m - in.position_m;
    if (distance_m <= 0.0) continue;  // passed (front bumper over the line)
    if (distance_m > o.lookahead_m) break;
    d.signal_index = i;
    d.distance_m = distance_m;
    break;
  }
  if (d.signal_index < 0) return d;
  const SignalAhead& sig = in.signals[d.signal_index];
  const double v = std::max(in.speed_mps, 0.0);
  switch (sig.state) {
    case LightState::kGreen:
      break;
    case LightState::kAmber:
      // Clearable amber: at the current speed the line is reached before the amber ends.
      d.stop = v * std::max(sig.TimeToChangeS(in.now_ms), 0.0) < d.distance_m;
      break;
    case LightState::kRed:
      d.stop = true;
      d.brake_now = d.distance_m <= v * control_step_s;
      break;
  }
  if (d.stop) d.stop_position_m = sig.position_m - o.stop_margin_m;
  return d;
}

}  // namespace ecovil::control
