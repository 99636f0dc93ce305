#pragma once
// Preview horizon (PLANNER.md §1) and green window selector (§2, E1-E4): builds the TimingProblem.

#include <array>

#include "core/status.h"
#include "planner/signal_preview.h"
#include "planner/timing_problem.h"

namespace ecovil::planner {

struct SelectorOptions {
  double v2i_range_m = 1200.0;     // l_lt.prv; 0 = not connected (no signal in the preview)
  double speed_limit_mps = 17.8;   // v_max (one constant limit on the route)
  double r_des = 0.9;              // v_des = r_des * v_max.c
  double dt_grn0_s = 1.0;          // usable window starts at g + dt_grn0
  double dt_grnf_s = 2.0;          // usable window ends at g + Delta_t_grn - dt_grnf
  double dt_des_s = 5.0;           // E4 early-entry allowance
  double dt_fea_s = 20.0;          // E4 feasible window width
  double virtual_point_m = 100.0;  // Delta_s_vp
  // Stop-sign final segment rule (PLANNER.md §2): xi_des,N+1 = stop_time_factor * l_N+1 / v_des.
  // 1.5 is the paper's implied final time; it is the duration at which the min-energy segment entered
  // at v_des and ending at rest starts with zero acceleration (E6: p2 = 0 when 4 xi va = 6 l).
  double stop_time_factor = 1.5;
  double min_segment_time_s = 0.05;  // floor on xi_min (a signal at the current position, xi near 0)
};

// Everything the selector decided, for the caller and for plotting.
struct WindowSelection {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  int num_signals = 0;                                // N connected signals in the horizon
  std::array<int, kMaxSignals> signal_index{};        // index into SignalPreview::signals
  std::array<GreenWindow, kMaxSignals> selected{};    // usable part [glo_i, ghi_i] of the selected window
  std::array<double, kMaxPoints> xi_des_s{};          // E1 desired segment times (N+1)
  std::array<double, kMaxPoints> t_des_s{};           // E2 desired entering times, t_f at index N
  std::array<double, kMaxSignals> t_min_s{};          // E3
  std::array<double, kMaxSignals> t_max_s{};          // E3
  double v_des_mps = 0.0;
  bool ends_at_stop_sign = false;
  TimingProblem problem;                              // E5 data with E4 bounds
};

// E1-E4 from the current state. `stop_sign_m` < 0 means no stop sign ahead.
// Status: kSolved; kInfeasible when a connected signal has no usable window at or after the
// desired arrival (SPaT list exhausted) - the problem then ends at that stop line, at rest;
// kInvalidInput for non-finite state or options.
[[nodiscard]] WindowSelection SelectWindows(double t0_s, double s0_m, double v0_mps,
                                            const SignalPreview& signals, double stop_sign_m,
                                            const SelectorOptions& options);

}  // namespace ecovil::planner
