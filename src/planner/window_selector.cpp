#include "planner/window_selector.h"

#include <algorithm>
#include <cmath>

namespace ecovil::planner {

namespace {

bool Finite(double x) { return std::isfinite(x); }

// Usable part of a green window (margins dt_grn0 after the onset, dt_grnf before the red). The onset
// margin guards against arriving before the green starts; once the light is green at t0 it is not
// needed (otherwise a vehicle a step away from the line early in the green would be told to brake).
TimeWindow Usable(const TimeWindow& w, double t0_s, const SelectorOptions& o) {
  return {t0_s >= w.start_s ? w.start_s : w.start_s + o.dt_grn0_s, w.end_s - o.dt_grnf_s};
}

}  // namespace

WindowSelection SelectWindows(double t0_s, double s0_m, double v0_mps, const SignalPreview& signals,
                              double stop_sign_m, const SelectorOptions& o) {
  WindowSelection sel;
  TimingProblem& p = sel.problem;
  p.t0_s = t0_s;
  p.s0_m = s0_m;
  p.v0_mps = v0_mps;
  p.v_max_mps = o.speed_limit_mps;
  for (int z = 0; z < std::clamp(o.speed_limits.num_zones, 0, kMaxSpeedZones); ++z)
    p.v_max_mps = std::max(p.v_max_mps, o.speed_limits.zones[z].limit_mps);  // the highest limit
  if (!Finite(t0_s) || !Finite(s0_m) || !Finite(v0_mps) || !Finite(stop_sign_m) || !(o.speed_limit_mps > 0.0) ||
      !(o.r_des > 0.0) || !Finite(o.v2i_range_m) || !(o.virtual_point_m > 0.0) || !(o.stop_time_factor >= 1.0)) {
    sel.status = core::SolveStatus::kInvalidInput;
    return sel;
  }
  const double s_limit = s0_m + std::max(0.0, o.v2i_range_m);
  // §1 preview horizon: connected signals (SPaT received, s0 < s_i <= s0 + l_lt.prv), nearest first,
  // none at or beyond a stop sign (the vehicle stops there first). The first signal ahead without
  // SPaT (beyond the range, or none received) ends the connected horizon. The stop sign ends the
  // horizon only when no unconnected signal lies before it; otherwise a far stop sign would stretch
  // the final segment over the whole corridor and make a short-range CAV crawl through lights it
  // cannot see.
  bool has_stop_sign = stop_sign_m > s0_m;
  int n = 0;
  bool connected = true;
  for (int k = 0; k < signals.num_signals; ++k) {
    const SignalSpat& spat = signals.signals[k];
    const double s_i = spat.position_m;
    if (!Finite(s_i) || s_i <= s0_m) continue;                  // passed
    if (stop_sign_m > s0_m && s_i >= stop_sign_m) continue;      // after the stop sign
    connected = connected && s_i <= s_limit && spat.num_windows > 0;
    if (!connected) {
      has_stop_sign = false;  // an unconnected signal before the stop sign: virtual point
      break;
    }
    if (n == kMaxSignals) {
      has_stop_sign = false;  // more connected signals than the problem holds: recede
      break;
    }
    sel.signal_index[n] = k;
    p.position_m[n] = s_i;
    ++n;
  }
  // End point s_{N+1}: the stop sign after the last connected signal (v_f = 0), else the virtual
  // point Delta_s_vp beyond it (free v_f); with N = 0 the horizon recedes with s0.
  const double s_last = n > 0 ? p.position_m[n - 1] : s0_m;
  sel.ends_at_stop_sign = has_stop_sign;
  p.position_m[n] = has_stop_sign ? stop_sign_m : s_last + o.virtual_point_m;

  // E1: xi_min,i = sum_j l_i,j / v_max,i,j, v_des = r_des v_max.c with v_max.c = (distance covered
  // by the N signal segments) / sum_i xi_min,i (PLANNER.md writes l_lt.prv for the distance; the
  // covered distance gives v_max.c = v_max on a road with one constant limit, as stated there;
  // with N = 0 the end segment is used), xi_des,i = l_i / v_des.
  // xi_min is floored (a signal at the current position, xi near 0: E6-E8 divide by xi).
  auto segment_times = [&](int count) {
    double covered_m = 0.0, xi_sum_s = 0.0;
    for (int i = 0; i <= count; ++i) {
      const double from = i == 0 ? s0_m : p.position_m[i - 1];
      const double l_i = p.position_m[i] - from;
      const double xi_exact = MinTravelTime(o.speed_limits, o.speed_limit_mps, from, p.position_m[i]);
      p.xi_min_s[i] = std::max(xi_exact, o.min_segment_time_s);
      p.segment_v_max_mps[i] = LowestLimit(o.speed_limits, o.speed_limit_mps, from, p.position_m[i]);
      if (i < count || count == 0) {
        covered_m += l_i;
        xi_sum_s += xi_exact;
      }
    }
    const double v_max_c = xi_sum_s > 0.0 ? covered_m / xi_sum_s : SpeedLimitAt(o.speed_limits, o.speed_limit_mps, s0_m);
    sel.v_des_mps = o.r_des * v_max_c;
    for (int i = 0; i <= count; ++i) {
      const double l_i = p.position_m[i] - (i == 0 ? s0_m : p.position_m[i - 1]);
      sel.xi_des_s[i] = std::max(l_i / sel.v_des_mps, p.xi_min_s[i]);
    }
    // Final segment rules (E2, from v_des, see SelectorOptions::stop_time_factor).
    const double l_end = p.position_m[count] - (count == 0 ? s0_m : p.position_m[count - 1]);
    if (p.fixed_final_speed && has_stop_sign) {
      const double v_des = sel.v_des_mps;
      const double smooth_s = o.stop_time_factor * l_end / v_des;
      const double cruise_stop_s = l_end / v_des + v_des / (2.0 * o.stop_comfort_decel_mps2);
      double xi = std::max(smooth_s, cruise_stop_s);
      // Already in the final segment: a stop entered at v0 with vb = 0 reverses (v < 0 before the
      // end, i.e. overshoots the line) when xi > 3 l / v0, so the time is capped there. This only
      // shortens the time (a fast vehicle close to the line), it never stretches it.
      if (count == 0 && v0_mps > 0.0) xi = std::min(xi, 3.0 * l_end / v0_mps);
      sel.xi_des_s[count] = std::max(xi, p.xi_min_s[count]);
    } else if (p.fixed_final_speed) {
      // At rest on a signal's stop line (its SPaT list is exhausted: a red without a known green):
      // the smooth stop from the entry speed, 1.5 l / v_entry, so the vehicle never speeds up
      // towards the red; a slow entry counts as v_des / 2.
      const double v_entry = count == 0 ? std::clamp(v0_mps, 0.5 * sel.v_des_mps, sel.v_des_mps) : sel.v_des_mps;
      sel.xi_des_s[count] = std::max(o.stop_time_factor * l_end / v_entry, p.xi_min_s[count]);
    } else if (count == 0) {
      // Free end from v0: the natural end speed (3 l / xi - v0) / 2 (E8) is capped at v_des, i.e.
      // xi >= 3 l / (2 v_des + v0); equal to l / v_des at v0 = v_des.
      sel.xi_des_s[0] = std::max(sel.xi_des_s[0], 3.0 * l_end / (2.0 * sel.v_des_mps + std::max(0.0, v0_mps)));
    }
  };
  p.fixed_final_speed = has_stop_sign;
  p.final_speed_mps = 0.0;
  segment_times(n);

  // E2: desired entering times, sequentially from t_des,0 = t0.
  sel.status = core::SolveStatus::kSolved;
  double t_prev = t0_s;
  for (int i = 0; i < n; ++i) {
    const double c = t_prev + sel.xi_des_s[i];
    const SignalSpat& spat = signals.signals[sel.signal_index[i]];
    int found = -1;
    if (i == 0 && o.commit_decel_mps2 > 0.0) {
      const double l_1 = p.position_m[0] - s0_m;
      for (int w = 0; w < spat.num_windows && w < kMaxWindows; ++w) {
        const TimeWindow& win = spat.windows[w];
        const bool green_now = win.start_s <= t0_s && t0_s < win.end_s;
        if (green_now && v0_mps * v0_mps >= 2.0 * o.commit_decel_mps2 * l_1 && t0_s + p.xi_min_s[0] <= win.end_s) {
          sel.selected[0] = {win.start_s, win.end_s};  // committed: no margins
          sel.t_des_s[0] = std::clamp(c, t0_s + p.xi_min_s[0], win.end_s);
          t_prev = sel.t_des_s[0];
          found = w;
          break;
        }
      }
      if (found >= 0) continue;
    }
    for (int w = 0; w < spat.num_windows && w < kMaxWindows; ++w) {
      const TimeWindow u = Usable(spat.windows[w], t0_s, o);
      if (u.end_s > u.start_s && u.end_s >= c) {
        found = w;
        break;
      }
    }
    if (found < 0) {
      // No usable window at or after the desired arrival (SPaT list exhausted): the horizon ends at
      // this stop line, at rest. Reported as infeasible; the problem stays solvable (safe stop).
      sel.status = core::SolveStatus::kInfeasible;
      n = i;
      p.fixed_final_speed = true;
      p.final_speed_mps = 0.0;
      sel.ends_at_stop_sign = false;
      has_stop_sign = false;
      p.position_m[n] = spat.position_m;
      segment_times(n);
      break;
    }
    sel.selected[i] = Usable(spat.windows[found], t0_s, o);
    // Inside the usable part: keep c; before it (red or the onset margin): its start g + dt_grn0.
    sel.t_des_s[i] = std::max(c, sel.selected[i].start_s);
    t_prev = sel.t_des_s[i];
  }
  p.num_signals = n;
  sel.num_signals = n;
  sel.t_des_s[n] = t_prev + sel.xi_des_s[n];  // t_f
  p.t_final_s = sel.t_des_s[n];

  // E3: feasible limits within the selected windows, forward from t0 and backward from t_f.
  double t_min_prev = t0_s;
  for (int i = 0; i < n; ++i) {
    sel.t_min_s[i] = std::max(t_min_prev + p.xi_min_s[i], sel.selected[i].start_s);
    t_min_prev = sel.t_min_s[i];
  }
  double t_max_next = p.t_final_s;
  for (int i = n - 1; i >= 0; --i) {
    sel.t_max_s[i] = std::min(t_max_next - p.xi_min_s[i + 1], sel.selected[i].end_s);
    t_max_next = sel.t_max_s[i];
  }
  // E4: traffic-related tightening.
  for (int i = 0; i < n; ++i) {
    p.t_min_s[i] = std::max(sel.t_des_s[i] - o.dt_des_s, sel.t_min_s[i]);
    p.t_max_s[i] = std::min(p.t_min_s[i] + o.dt_fea_s, sel.t_max_s[i]);
  }
  // The tightened boxes must leave a feasible chain of entering times (t_ent,i - t_ent,i-1 >= xi_min,i,
  // t_f - t_ent,N >= xi_min,N+1). A narrow dt_fea after a late early-entry bound can cut the chain
  // although the selected windows are reachable: then the E3 limits apply (the tightening is a
  // preference, the windows are the constraint).
  const auto chain_feasible = [&] {
    double lo_prev = t0_s;
    std::array<double, kMaxSignals> lo{};
    for (int i = 0; i < n; ++i) {
      lo[i] = std::max(p.t_min_s[i], lo_prev + p.xi_min_s[i]);
      lo_prev = lo[i];
    }
    double hi_next = p.t_final_s;
    for (int i = n - 1; i >= 0; --i) {
      const double hi = std::min(p.t_max_s[i], hi_next - p.xi_min_s[i + 1]);
      if (lo[i] > hi + 1e-9) return false;
      hi_next = hi;
    }
    return n == 0 || lo[n - 1] + p.xi_min_s[n] <= p.t_final_s + 1e-9;
  };
  if (!chain_feasible()) {
    sel.e4_relaxed = true;
    for (int i = 0; i < n; ++i) {
      p.t_min_s[i] = sel.t_min_s[i];
      p.t_max_s[i] = sel.t_max_s[i];
    }
    if (!chain_feasible()) sel.status = core::SolveStatus::kInfeasible;
  }
  for (int i = 0; i < n; ++i) {
    if (p.t_min_s[i] > p.t_max_s[i]) sel.status = core::SolveStatus::kInfeasible;
  }
  return sel;
}

}  // namespace ecovil::planner
