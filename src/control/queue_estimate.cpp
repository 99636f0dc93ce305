#include "control/queue_estimate.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/check.h"

namespace ecovil::control {

bool QueueModel::IsValid(std::string* why) const {
  const auto in = [](double x, double lo, double hi) {
    return std::isfinite(x) && x >= lo && x <= hi;
  };
  if (!(in(saturation_headway_s, 0.0, 10.0) && saturation_headway_s > 0.0))
    return core::Invalid(why, "saturation_headway_s", "must be in (0, 10]");
  if (!in(startup_lost_time_s, -5.0, 20.0))
    return core::Invalid(why, "startup_lost_time_s", "must be in [-5, 20]");
  if (!in(jam_spacing_m, 1.0, 50.0))
    return core::Invalid(why, "jam_spacing_m", "must be in [1, 50]");
  if (!(in(queued_speed_mps, 0.0, 10.0) && queued_speed_mps > 0.0))
    return core::Invalid(why, "queued_speed_mps", "must be in (0, 10]");
  if (!in(perception_m, 0.0, 10000.0))
    return core::Invalid(why, "perception_m", "must be in [0, 10000]");
  if (!in(green_end_margin_s, 0.0, 60.0))
    return core::Invalid(why, "green_end_margin_s", "must be in [0, 60]");
  if (!in(delay_threshold_s, 0.0, 60.0))
    return core::Invalid(why, "delay_threshold_s", "must be in [0, 60]");
  return true;
}

bool AddVehicleAhead(ControllerInput& input, const VehicleAhead& vehicle) {
  if (input.num_vehicles_ahead >= kMaxVehiclesAhead) return false;
  int i = input.num_vehicles_ahead;
  while (i > 0 && input.vehicles_ahead[i - 1].position_m > vehicle.position_m) {
    input.vehicles_ahead[i] = input.vehicles_ahead[i - 1];
    --i;
  }
  input.vehicles_ahead[i] = vehicle;
  ++input.num_vehicles_ahead;
  return true;
}

void EstimateQueues(const ControllerInput& in, const QueueModel& m, QueueEstimate& out) {
  const double now_s = core::ToSeconds(in.now_ms);
  const double h = m.saturation_headway_s;
  const double lost = m.startup_lost_time_s;
  out.num_signals = std::clamp(in.num_signals, 0, kMaxSignalsAhead);
  const int num_vehicles = std::clamp(in.num_vehicles_ahead, 0, kMaxVehiclesAhead);
  double stretch_start_m = in.position_m;  // the previous signal ahead, or the ego
  const bool ego_standing = in.speed_mps < m.queued_speed_mps;
  bool first_ahead = true;
  for (int i = 0; i < out.num_signals; ++i) {
    const SignalAhead& sig = in.signals[i];
    const int nw = std::clamp(sig.num_windows, 0, planner::kMaxWindows);
    out.vehicles_considered[i] = 0;
    out.ego_in_queue[i] = false;
    // Onsets: the latest (an actuated green may start that late; fixed time: the onset).
    for (int w = 0; w < planner::kMaxWindows; ++w) {
      out.discharge_s[i][w] = kNoQueue;
      out.enter_s[i][w] = w < nw ? core::ToSeconds(sig.windows[w].latest_start_ms) : 0.0;
      out.queued[i][w] = 0;
    }
    const double x = sig.position_m;
    if (x <= in.position_m) continue;  // passed
    const double lo = stretch_start_m;
    stretch_start_m = x;
    const bool first = first_ahead;
    first_ahead = false;
    if (nw == 0) continue;  // not connected: no SPaT to predict with
    // Q1-Q3 over the vehicles of the stretch (lo, x), nearest to the line first (descending
    // position; vehicles_ahead is ascending).
    double c_prev = -1e18;
    std::array<int, planner::kMaxWindows>
        served_count{};  // vehicles of the stretch served per window
    for (int k = num_vehicles - 1; k >= 0; --k) {
      const VehicleAhead& o = in.vehicles_ahead[k];
      if (!(o.position_m < x) || !(o.position_m > lo) ||
          o.position_m - in.position_m > m.perception_m)
        continue;
      if (!std::isfinite(o.position_m) || !std::isfinite(o.speed_mps)) continue;
      ++out.vehicles_considered[i];
      const double d = x - o.position_m;
      const bool standing = o.speed_mps < m.queued_speed_mps;
      // Q1: free arrival at the line holding its speed; a standing vehicle is ready now.
      const double arrival = standing ? now_s : now_s + d / o.speed_mps;
      // Its place in a standing queue (1 = at the line), from its distance and the jam spacing.
      const double place = std::floor(d / m.jam_spacing_m) + 1.0;
      // Q2: the stop line serves one vehicle per h_s, in green windows only.
      double c = std::max(arrival, c_prev + h);
      int served = -1;
      int earlier =
          0;  // vehicles ahead of it served in earlier windows: the queue moved up by them
      for (int w = 0; w < nw; ++w) {
        const double start = core::ToSeconds(sig.windows[w].latest_start_ms);
        const double last = core::ToSeconds(sig.windows[w].end_ms) - m.green_end_margin_s;
        if (w > 0) earlier += served_count[w - 1];
        if (c >= last) continue;
        if (c < start) c = std::max(c, start + lost + h);  // held by the red
        if (standing)
          c = std::max(c,
                       start + lost + std::max(1.0, place - earlier) * h);  // waits for its place
        if (c >= last) continue;  // the queue spills over into the next window
        served = w;
        break;
      }
      if (served < 0) break;  // beyond the SPaT list: nothing further can be predicted
      ++served_count[served];
      c_prev = c;
      // Q3: a vehicle held beyond its free arrival is part of the queue of that window.
      if (c > arrival + m.delay_threshold_s) {
        out.discharge_s[i][served] = std::max(out.discharge_s[i][served], c);
        ++out.queued[i][served];
      }
    }
    // Q4: the CAV enters one saturation headway after the last queued vehicle, unless it stands
    // in that queue itself (its leaders pace it).
    int queued_total = 0;
    for (int w = 0; w < nw; ++w) queued_total += out.queued[i][w];
    out.ego_in_queue[i] = first && ego_standing && queued_total > 0;
    if (out.ego_in_queue[i]) continue;
    for (int w = 0; w < nw; ++w) {
      if (out.discharge_s[i][w] > kNoQueue) {
        out.enter_s[i][w] =
            std::max(core::ToSeconds(sig.windows[w].latest_start_ms), out.discharge_s[i][w] + h);
      }
    }
  }
}

void ApplyQueueEstimate(const QueueEstimate& q, int i, double dt_grn0_s, double dt_grnf_s,
                        double min_usable_s, planner::SignalSpat& spat) {
  if (i < 0 || i >= q.num_signals) return;
  int kept = 0;
  const int n = std::clamp(spat.num_windows, 0, planner::kMaxWindows);
  for (int w = 0; w < n; ++w) {
    planner::TimeWindow g = spat.windows[w];
    g.start_s = std::max(g.start_s, q.enter_s[i][w] - dt_grn0_s);
    const bool usable = g.end_s - dt_grnf_s - (g.start_s + dt_grn0_s) >= min_usable_s;
    if (!usable && !(w == n - 1 && kept == 0)) continue;
    if (!usable) g.start_s = spat.windows[w].start_s;  // keep the last window as SPaT gives it
    spat.windows[kept++] = g;
  }
  spat.num_windows = kept;
}

}  // namespace ecovil::control
