#include "planner/signal_preview.h"

#include <algorithm>
#include <cmath>

namespace ecovil::planner {

SignalSpat MakePeriodicSpat(const PeriodicTiming& timing, double now_s, int num_windows) {
  SignalSpat spat;
  spat.position_m = timing.position_m;
  const double width = timing.green_s + timing.amber_s;  // Delta_t_grn
  if (!(timing.cycle_s > 0.0) || !(width > 0.0) || !std::isfinite(now_s) || !std::isfinite(timing.green_onset_s))
    return spat;
  num_windows = std::clamp(num_windows, 0, kMaxWindows);
  // Earliest onset whose window [g, g + width) has not ended at now_s: g + width > now_s.
  const double k = std::floor((now_s - width - timing.green_onset_s) / timing.cycle_s) + 1.0;
  double onset = timing.green_onset_s + k * timing.cycle_s;
  // Round-off of k can leave the onset a cycle off; one step either way corrects it. Where a cycle
  // is below the resolution of the clock (|now_s| of about 1e17 s and more, where onset + cycle ==
  // onset) no window can be told from the next: none is given rather than looping for ever.
  if (onset + width <= now_s) onset += timing.cycle_s;
  if (onset - timing.cycle_s + width > now_s) onset -= timing.cycle_s;
  if (!(onset + width > now_s) || !(onset + timing.cycle_s > onset)) return spat;
  for (int w = 0; w < num_windows; ++w, onset += timing.cycle_s) {
    spat.windows[w] = {onset, onset + std::min(width, timing.cycle_s)};
    spat.num_windows = w + 1;
  }
  return spat;
}

SignalSpat ToPlannerSpat(const core::SignalSpat& spat) {
  SignalSpat out;
  out.position_m = spat.position_m;
  out.num_windows = std::clamp(spat.num_windows, 0, kMaxWindows);
  for (int w = 0; w < out.num_windows; ++w) {
    const core::GreenWindow& g = spat.windows[w];
    // Fixed time: the window as it is. Actuated: only its guaranteed part; without one, an empty
    // window at its earliest end, which the selector never uses (a window keeps its index, so the
    // queue estimate of window w, control/queue_estimate.h, stays that of window w).
    const bool empty = !g.IsFixed() && !g.HasGuaranteedPart();
    out.windows[w] = {core::ToSeconds(empty ? g.end_ms : g.latest_start_ms),
                      core::ToSeconds(g.end_ms)};
  }
  return out;
}

bool AddSignal(SignalPreview& preview, const SignalSpat& signal) {
  if (preview.num_signals >= kMaxRouteSignals) return false;
  int i = preview.num_signals++;
  while (i > 0 && preview.signals[i - 1].position_m > signal.position_m) {
    preview.signals[i] = preview.signals[i - 1];
    --i;
  }
  preview.signals[i] = signal;
  return true;
}

}  // namespace ecovil::planner
