#include "sim/spat.h"

namespace ecovil::sim {

using core::LightState;
using core::SimTimeMs;

SignalSpat BuildSpat(const std::vector<ProgramPhase>& phases, int current_phase,
                     SimTimeMs next_switch_ms, SimTimeMs now_ms, int min_cycles) {
  SignalSpat out;
  out.state = LightState::kRed;
  out.next_change_ms = 0;
  const int n = static_cast<int>(phases.size());
  if (n == 0 || current_phase < 0 || current_phase >= n) return out;
  SimTimeMs cycle = 0;
  for (const auto& p : phases) cycle += p.duration_ms;
  out.cycle_ms = cycle;
  if (cycle <= 0) return out;

  // Walk back to the start of the current state run, then forward over the horizon.
  const auto state_of = [&](int k) { return phases[((k % n) + n) % n].state; };
  const auto dur_of = [&](int k) { return phases[((k % n) + n) % n].duration_ms; };
  const LightState now_state = state_of(current_phase);
  out.state = now_state;
  SimTimeMs start = next_switch_ms - dur_of(current_phase);
  int k = current_phase;
  for (int guard = 0; guard < n && state_of(k - 1) == now_state; ++guard) {
    --k;
    start -= dur_of(k);
  }
  out.state_start_ms = start;
  SimTimeMs end = next_switch_ms;
  for (int j = current_phase + 1, guard = 0; guard < n && state_of(j) == now_state; ++j, ++guard) {
    end += dur_of(j);
  }
  out.next_change_ms = end;

  // Forward timeline from the start of the current run; a window is a G run plus its y run.
  // If the current run is amber, its window's green began in earlier phases: step back over them.
  if (now_state == LightState::kAmber) {
    for (int guard = 0; guard < n && state_of(k - 1) == LightState::kGreen; ++guard) {
      --k;
      start -= dur_of(k);
    }
  }
  const SimTimeMs horizon = now_ms + (min_cycles + 1) * cycle;
  SimTimeMs t = start;
  bool in_window = false;
  SimTimeMs win_start = 0;
  for (int j = k, guard = 0; t < horizon && guard < 64 * n; ++j, ++guard) {
    const LightState s = state_of(j);
    const SimTimeMs t_end = t + dur_of(j);
    if (s == LightState::kGreen && !in_window) {
      in_window = true;
      win_start = t;
    }
    const LightState next = state_of(j + 1);
    const bool window_closes = in_window && s != LightState::kRed && next == LightState::kRed;
    if (window_closes) {
      if (t_end > now_ms && out.num_windows < kMaxSpatWindows) {
        out.windows[out.num_windows++] = {win_start, t_end};
      }
      in_window = false;
    }
    t = t_end;
  }
  return out;
}

}  // namespace ecovil::sim
