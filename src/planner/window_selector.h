#pragma once
// Preview horizon (PLANNER.md §1) and green window selector (§2, E1-E4): builds the TimingProblem.

#include <array>

#include "core/status.h"
#include "planner/signal_preview.h"
#include "planner/speed_limits.h"
#include "planner/timing_problem.h"

namespace ecovil::planner {

struct SelectorOptions {
  double v2i_range_m = 1200.0;     // l_lt.prv; 0 = not connected (no signal in the preview)
  double speed_limit_mps = 17.8;   // v_max where no speed-limit zone applies
  SpeedLimitProfile speed_limits;  // optional zones (E1 sub-segments); none: speed_limit_mps everywhere
  double r_des = 0.9;              // v_des = r_des * v_max.c
  double dt_grn0_s = 1.0;          // usable window starts at g + dt_grn0
  double dt_grnf_s = 2.0;          // usable window ends at g + Delta_t_grn - dt_grnf
  double dt_des_s = 5.0;           // E4 early-entry allowance
  double dt_fea_s = 20.0;          // E4 feasible window width
  double virtual_point_m = 100.0;  // Delta_s_vp
  // Stop-sign final segment rule (PLANNER.md §2 E2), always from v_des and recomputed at every
  // replan (never from the current speed, never pinned):
  //   xi_des,N+1 = max(stop_time_factor * l / v_des, l / v_des + v_des / (2 b_des)).
  // The first term (1.5: the paper's implied final time; the min-energy segment entered at v_des
  // and ending at rest then starts with zero acceleration, E6 p2 = 0) governs long final segments
  // and keeps the planner-only case's times. Alone and recomputed it would never brake (u(0) = 0 at
  // v_des for every l); the second term (cruise, then a stop at the comfort deceleration b_des)
  // takes over below l = v_des^2 / b_des and brings a vehicle at v_des smoothly to rest on the line.
  // Free end with N = 0: xi_des,1 = max(l / v_des, 3 l / (2 v_des + v0)) so the natural end speed
  // does not exceed v_des (the receding horizon then converges to v_des).
  double stop_time_factor = 1.5;
  // 3 m/s^2: measured in the partial-CAV runs, b_des = 1.5 delayed the lead CAV at the 99 % point
  // by ~2 s more and every follower inherited it at the all-way stop (issue 8).
  double stop_comfort_decel_mps2 = 3.0;  // b_des
  double min_segment_time_s = 0.05;  // floor on xi_min (a signal at the current position, xi near 0)
  // Point of no return at the first signal: if it is green now, the vehicle cannot stop before the
  // line at this deceleration (v0^2 / (2 b) >= l_1) and can still reach it before the red at v_max,
  // the current window is selected (up to its full end, amber included) whatever E2's c_1 says.
  double commit_decel_mps2 = 3.0;
};

// Everything the selector decided, for the caller and for plotting.
struct WindowSelection {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  int num_signals = 0;                                // N connected signals in the horizon
  std::array<int, kMaxSignals> signal_index{};        // index into SignalPreview::signals
  std::array<TimeWindow, kMaxSignals>
      selected{};  // usable part [glo_i, ghi_i] of the selected window
  std::array<double, kMaxPoints> xi_des_s{};          // E1 desired segment times (N+1)
  std::array<double, kMaxPoints> t_des_s{};           // E2 desired entering times, t_f at index N
  std::array<double, kMaxSignals> t_min_s{};          // E3
  std::array<double, kMaxSignals> t_max_s{};          // E3
  double v_des_mps = 0.0;
  bool ends_at_stop_sign = false;
  bool e4_relaxed = false;                            // some E4 bound fell back to E3 (see above)
  TimingProblem problem;                              // E5 data with E4 bounds
};

// E1-E4 from the current state. `stop_sign_m` < 0 means no stop sign ahead.
// Status: kSolved; kInfeasible when a connected signal has no usable window at or after the
// desired arrival (SPaT list exhausted) - the problem then ends at that stop line, at rest;
// kInvalidInput for non-finite state or options.
// Signals of the preview without green windows, or beyond the V2I range, are unconnected: known
// positions without SPaT (PLANNER.md §1). The connected horizon stops at the first of them, and an
// unconnected signal before the stop sign means the end point is a virtual point, never the sign.
// E4 tightening that leaves no feasible entering time (t_min,n > t_max,n, or consecutive bounds
// closer than xi_min) is relaxed to the E3 limits of that signal (`e4_relaxed`), so a tight
// dt_fea never turns a reachable green into an infeasible plan.
// The usable part of a window is [g + dt_grn0, g + Delta_t_grn - dt_grnf], except that the onset
// margin is dropped for a window already green at t0.
[[nodiscard]] WindowSelection SelectWindows(double t0_s, double s0_m, double v0_mps,
                                            const SignalPreview& signals, double stop_sign_m,
                                            const SelectorOptions& options);

}  // namespace ecovil::planner
