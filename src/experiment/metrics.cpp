#include "experiment/metrics.h"

#include <algorithm>

#include "sim/network.h"

namespace ecovil::experiment {

MetricsAccumulator::MetricsAccumulator(const core::Scenario& scenario, MetricsOptions options)
    : scenario_(scenario),
      options_(options),
      window_start_s_(scenario.StartGreenTime()),
      window_end_m_(scenario.WindowEndPosition()),
      step_s_(core::ToSeconds(scenario.step_ms)) {
  // Every vehicle of the string from the start (1..N, then the ego), so that a run or session that
  // ends before its first step still reports each of them (as incomplete) instead of nothing.
  const int n = scenario.virtual_vehicles + 1;
  metrics_.resize(static_cast<std::size_t>(n));
  tracks_.resize(static_cast<std::size_t>(n));
  for (int k = 1; k <= n; ++k) {
    auto& m = metrics_[static_cast<std::size_t>(k - 1)];
    m.id = k == n ? std::string(sim::kEgoId) : std::to_string(k);
    m.kind = k == n ? scenario.ego_kind : scenario.VirtualKind(k);
    m.window_start_s = window_start_s_;
  }
}

const VehicleMetrics* MetricsAccumulator::Find(const std::string& id) const {
  for (const auto& m : metrics_) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

int MetricsAccumulator::total_collisions() const {
  int n = 0;
  for (const auto& m : metrics_) n += m.collisions;
  return n;
}

int MetricsAccumulator::total_red_violations() const {
  int n = 0;
  for (const auto& m : metrics_) n += m.red_violations;
  return n;
}

void MetricsAccumulator::Observe(double t_s, const std::vector<sim::VehicleState>& vehicles,
                                 const std::vector<sim::SignalSpat>& spat,
                                 const std::vector<std::string>& colliding_ids) {
  if (metrics_.size() != vehicles.size()) {
    metrics_.resize(vehicles.size());
    tracks_.resize(vehicles.size());
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      metrics_[i].id = vehicles[i].id;
      metrics_[i].kind = vehicles[i].kind;
      metrics_[i].window_start_s = window_start_s_;
    }
  }
  // An imported network's window opens when its start signal (the route's first) turns green:
  // the green's onset as SPaT states it (exact for a fixed-time programme), not before begin.
  if (window_start_s_ < 0.0 && scenario_.imported && !spat.empty() &&
      spat.front().state == core::LightState::kGreen) {
    window_start_s_ = std::max(core::ToSeconds(scenario_.BeginMs()),
                               core::ToSeconds(spat.front().state_start_ms));
    for (auto& m : metrics_) m.window_start_s = window_start_s_;
  }
  const bool window_known = window_start_s_ >= 0.0 || !scenario_.imported;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const auto& v = vehicles[i];
    auto& m = metrics_[i];
    auto& tr = tracks_[i];
    for (const auto& c : colliding_ids) {
      if (c == v.id) ++m.collisions;
    }
    if (!v.present) continue;
    // Stop-line crossings: front bumper passes the line during this step.
    if (tr.seen) {
      for (std::size_t k = 0; k < spat.size(); ++k) {
        const double line = spat[k].position_m;
        if (tr.prev_s_m < line && v.s_m >= line) {
          m.signal_crossings.push_back(spat[k].id);
          const core::LightState before = have_prev_spat_ ? prev_state_[k] : spat[k].state;
          if (before == core::LightState::kRed && spat[k].state == core::LightState::kRed)
            ++m.red_violations;
        }
      }
    }
    // Measurement window: [start green, reaching 99% of start signal -> stop sign).
    const bool was_in = tr.in_window;
    tr.in_window = window_known && !m.window_complete && t_s > window_start_s_ + 1e-9;
    if (tr.in_window) {
      // Rectangle rule over the step that ended at t_s, with the state at its end.
      m.fuel_midsuv_g += control::FuelRate(v.speed_mps, v.accel_mps2) * step_s_;
      m.fuel_sumo_g += v.sumo_fuel_mgps * 1e-3 * step_s_;
      if (!was_in) tr.moving = v.speed_mps > options_.moving_speed_mps;
      if (tr.moving && v.speed_mps < options_.stop_speed_mps) {
        ++m.stops;
        tr.moving = false;
      } else if (!tr.moving && v.speed_mps > options_.moving_speed_mps) {
        tr.moving = true;
      }
      if (v.s_m >= window_end_m_) {
        m.window_complete = true;
        m.window_end_s = t_s;
        m.travel_time_s = t_s - window_start_s_;
      }
    }
    tr.prev_s_m = v.s_m;
    tr.seen = true;
  }
  prev_state_.resize(spat.size());
  for (std::size_t k = 0; k < spat.size(); ++k) prev_state_[k] = spat[k].state;
  have_prev_spat_ = true;
}

}  // namespace ecovil::experiment
