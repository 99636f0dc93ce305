#include "sim/spat.h"

#include <algorithm>

namespace ecovil::sim {

using core::LightState;
using core::SimTimeMs;

SignalSpat BuildSpat(const std::vector<ProgramPhase>& phases, int current_phase,
                     SimTimeMs next_switch_ms, SimTimeMs now_ms, int min_cycles,
                     SimTimeMs phase_start_ms) {
  SignalSpat out;
  out.state = LightState::kRed;
  out.next_change_ms = 0;
  out.next_change_max_ms = 0;
  const int n = static_cast<int>(phases.size());
  if (n == 0 || current_phase < 0 || current_phase >= n) return out;
  SimTimeMs cycle = 0;
  for (const auto& p : phases) cycle += p.duration_ms;
  out.cycle_ms = cycle;
  if (cycle <= 0) return out;

  const auto phase_of = [&](int k) -> const ProgramPhase& { return phases[((k % n) + n) % n]; };
  const auto state_of = [&](int k) { return phase_of(k).state; };
  const auto dur_of = [&](int k) { return phase_of(k).duration_ms; };
  // A phase's shortest and longest run (-1 = duration_ms; a max below the min reads as the min).
  const auto min_of = [&](int k) {
    const ProgramPhase& p = phase_of(k);
    return p.min_duration_ms < 0 ? p.duration_ms : p.min_duration_ms;
  };
  const auto max_of = [&](int k) {
    const ProgramPhase& p = phase_of(k);
    return std::max(min_of(k), p.max_duration_ms < 0 ? p.duration_ms : p.max_duration_ms);
  };
  // A phase with min == max is fixed and lasts duration_ms (SUMO's non-actuated phase).
  const auto fixed = [&](int k) { return min_of(k) == max_of(k); };
  const auto earliest_dur = [&](int k) { return fixed(k) ? dur_of(k) : min_of(k); };
  const auto latest_dur = [&](int k) { return fixed(k) ? dur_of(k) : max_of(k); };
  for (int k = 0; k < n; ++k) out.actuated = out.actuated || !fixed(k);

  // The current phase: its start, and its end in [earliest, latest]. Fixed: SUMO's next switch.
  // Actuated: [max(now, start + minDur), start + maxDur] (after minDur it may end at any step).
  const SimTimeMs cur_start = phase_start_ms != kUnknownPhaseStart
                                  ? phase_start_ms
                                  : next_switch_ms - dur_of(current_phase);
  SimTimeMs cur_end = next_switch_ms;
  SimTimeMs cur_end_late = next_switch_ms;
  if (!fixed(current_phase)) {
    cur_end = std::max(now_ms, cur_start + min_of(current_phase));
    cur_end_late = std::max(cur_end, cur_start + max_of(current_phase));
  }

  // Walk back to the start of the current state run, then forward over the horizon. Phases
  // before the current one are taken at their nominal duration (what an actuated one ran is not
  // known here): they only place the onset of a run or window already in progress.
  const LightState now_state = state_of(current_phase);
  out.state = now_state;
  SimTimeMs start = cur_start;
  int k = current_phase;
  for (int guard = 0; guard < n && state_of(k - 1) == now_state; ++guard) {
    --k;
    start -= dur_of(k);
  }
  out.state_start_ms = start;
  // The run's end: the earliest times add the minDur, the latest the maxDur of what follows.
  SimTimeMs end = cur_end;
  SimTimeMs end_late = cur_end_late;
  for (int j = current_phase + 1, guard = 0; guard < n && state_of(j) == now_state; ++j, ++guard) {
    end += earliest_dur(j);
    end_late += latest_dur(j);
  }
  out.next_change_ms = end;
  out.next_change_max_ms = end_late;

  // Forward timeline from the start of the current run; a window is a G run plus its y run.
  // If the current run is amber, its window's green began in earlier phases: step back over them.
  if (now_state == LightState::kAmber) {
    for (int guard = 0; guard < n && state_of(k - 1) == LightState::kGreen; ++guard) {
      --k;
      start -= dur_of(k);
    }
  }
  const SimTimeMs horizon = now_ms + (min_cycles + 1) * cycle;
  SimTimeMs t = start;       // earliest start of phase j
  SimTimeMs t_late = start;  // latest start of phase j (= t up to the current phase)
  bool in_window = false;
  SimTimeMs win_start = 0;
  SimTimeMs win_start_late = 0;
  for (int j = k, guard = 0; t < horizon && guard < 64 * n; ++j, ++guard) {
    const LightState s = state_of(j);
    SimTimeMs t_end = 0;
    SimTimeMs t_end_late = 0;
    if (j < current_phase) {
      t_end = t_end_late = t + dur_of(j);
    } else if (j == current_phase) {
      t_end = cur_end;
      t_end_late = cur_end_late;
    } else {
      t_end = t + earliest_dur(j);
      t_end_late = t_late + latest_dur(j);
    }
    if (s == LightState::kGreen && !in_window) {
      in_window = true;
      win_start = t;
      win_start_late = t_late;
    }
    const LightState next = state_of(j + 1);
    const bool window_closes = in_window && s != LightState::kRed && next == LightState::kRed;
    if (window_closes) {
      // Kept while it may still be open at now (fixed time: while it has not ended).
      if (t_end_late > now_ms && out.num_windows < kMaxSpatWindows) {
        out.windows[out.num_windows++] = {win_start, t_end, win_start_late, t_end_late};
      }
      in_window = false;
    }
    t = t_end;
    t_late = t_end_late;
  }
  // Not periodic (the IDL's cycle_ms convention): the nominal cycle above only sets the horizon.
  if (out.actuated) out.cycle_ms = 0;
  return out;
}

}  // namespace ecovil::sim
