#pragma once
// The planner-only regression case (task brief, PLANNER.md §2 tunings): from rest at s = 0, t = 0;
// synthetic signals at 300/600/900/1200 m, cycle 90 s = 46 s green + 5 s amber + 39 s red, first
// green onsets 57/47/73/59 s (the windows one cycle earlier, still in progress at t = 0, included);
// stop sign at 1500 m; speed limit 17.8 m/s; four tunings (r_des, dt_des, dt_fea). The
// TimingProblems are built by the planner's own window selector (E1-E4).

#include <string>
#include <vector>

#include "planner/window_selector.h"

namespace ecovil::reference {

struct RegressionTuning {
  std::string label;
  double r_des = 0.9;
  double dt_des_s = 5.0;
  double dt_fea_s = 20.0;
};

struct RegressionCase {
  RegressionTuning tuning;
  planner::SelectorOptions selector;
  planner::WindowSelection selection;  // status + selection.problem (E5 data)
};

[[nodiscard]] std::vector<RegressionTuning> RegressionTunings();
[[nodiscard]] planner::SignalPreview RegressionSignals();
inline constexpr double kRegressionStopSign_m = 1500.0;
inline constexpr double kRegressionSpeedLimit_mps = 17.8;

[[nodiscard]] std::vector<RegressionCase> BuildRegressionCases();

}  // namespace ecovil::reference
