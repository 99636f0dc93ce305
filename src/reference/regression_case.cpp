#include "reference/regression_case.h"

#include <array>

#include "planner/signal_preview.h"

namespace ecovil::reference {

std::vector<RegressionTuning> RegressionTunings() {
  // PLANNER.md §2 reference tunings.
  return {{"upstream", 0.9, 5.0, 2.0},
          {"up+downstream", 0.9, 1.0, 2.0},
          {"no_traffic", 0.9, 5.0, 20.0},
          {"low_speed", 0.7, 5.0, 20.0}};
}

planner::SignalPreview RegressionSignals() {
  constexpr std::array<double, 4> kPositionM{300.0, 600.0, 900.0, 1200.0};
  constexpr std::array<double, 4> kFirstGreenS{57.0, 47.0, 73.0, 59.0};
  planner::SignalPreview preview;
  for (std::size_t i = 0; i < kPositionM.size(); ++i) {
    planner::PeriodicTiming timing;
    timing.position_m = kPositionM[i];
    timing.cycle_s = 90.0;
    timing.green_onset_s = kFirstGreenS[i];
    timing.green_s = 46.0;
    timing.amber_s = 5.0;
    // Windows not yet ended at t = 0: the one that began a cycle before the first onset
    // (57 - 90 = -33 s, ...) and the following ones.
    const bool added = planner::AddSignal(preview, planner::MakePeriodicSpat(timing, 0.0));
    (void)added;  // four signals always fit (kMaxRouteSignals)
  }
  return preview;
}

std::vector<RegressionCase> BuildRegressionCases() {
  std::vector<RegressionCase> cases;
  const planner::SignalPreview signals = RegressionSignals();
  for (const RegressionTuning& tuning : RegressionTunings()) {
    RegressionCase c;
    c.tuning = tuning;
    c.selector.v2i_range_m = 1200.0;  // all four signals connected from s = 0
    c.selector.speed_limit_mps = kRegressionSpeedLimit_mps;
    c.selector.r_des = tuning.r_des;
    c.selector.dt_des_s = tuning.dt_des_s;
    c.selector.dt_fea_s = tuning.dt_fea_s;
    c.selection = planner::SelectWindows(0.0, 0.0, 0.0, signals, kRegressionStopSign_m, c.selector);
    cases.push_back(c);
  }
  return cases;
}

}  // namespace ecovil::reference
