#include "sim/spat.h"

#include <cmath>

namespace ecovil::sim {

char NormaliseState(char c) {
  if (c == 'G' || c == 'g') return 'G';
  if (c == 'y' || c == 'Y') return 'y';
  return 'r';
}

SignalSpat BuildSpat(const std::vector<ProgramPhase>& phases, int current_phase, double next_switch_s,
                     double now_s, int min_cycles) {
  SignalSpat out;
  const int n = static_cast<int>(phases.size());
  if (n == 0 || current_phase < 0 || current_phase >= n) return out;
  double cycle = 0.0;
  for (const auto& p : phases) cycle += p.duration_s;
  out.cycle_s = cycle;
  if (!(cycle > 0.0)) return out;

  // Walk back to the start of the current state run, then forward over the horizon.
  const auto state_of = [&](int k) { return NormaliseState(phases[((k % n) + n) % n].state); };
  const auto dur_of = [&](int k) { return phases[((k % n) + n) % n].duration_s; };
  const char now_state = state_of(current_phase);
  out.state = now_state;
  double start = next_switch_s - dur_of(current_phase);
  int k = current_phase;
  for (int guard = 0; guard < n && state_of(k - 1) == now_state; ++guard) {
    --k;
    start -= dur_of(k);
  }
  out.state_start_s = start;
  double end = next_switch_s;
  for (int j = current_phase + 1, guard = 0; guard < n && state_of(j) == now_state; ++j, ++guard) {
    end += dur_of(j);
  }
  out.next_change_s = end;

  // Forward timeline from the start of the current run; a window is a G run plus its y run.
  // If the current run is amber, its window's green began in earlier phases: step back over them.
  if (now_state == 'y') {
    for (int guard = 0; guard < n && state_of(k - 1) == 'G'; ++guard) {
      --k;
      start -= dur_of(k);
    }
  }
  const double horizon = now_s + (min_cycles + 1) * cycle;
  double t = start;
  double win_start = NAN;
  for (int j = k, guard = 0; t < horizon && guard < 64 * n; ++j, ++guard) {
    const char s = state_of(j);
    const double t_end = t + dur_of(j);
    if (s == 'G' && std::isnan(win_start)) win_start = t;
    const char next = state_of(j + 1);
    const bool window_closes = !std::isnan(win_start) && s != 'r' && next == 'r';
    if (window_closes) {
      if (t_end > now_s && out.num_windows < kMaxSpatWindows) {
        out.windows[out.num_windows++] = {win_start, t_end};
      }
      win_start = NAN;
    }
    t = t_end;
  }
  return out;
}

}  // namespace ecovil::sim
