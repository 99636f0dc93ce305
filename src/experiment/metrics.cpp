#include "experiment/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/network.h"

namespace ecovil::experiment {

MetricsAccumulator::MetricsAccumulator(const core::Scenario& scenario, MetricsOptions options)
    : scenario_(scenario),
      options_(options),
      window_start_s_(scenario.StartGreenTime()),
      window_end_m_(scenario.WindowEndPosition()),
      step_s_(core::ToSeconds(scenario.step_ms)),
      lanes_(std::max(1, scenario.RoadLanes())) {
  // Every vehicle of the string from the start (1..N, then the ego), so that a run or session that
  // ends before its first step still reports each of them (as incomplete) instead of nothing.
  const int n = scenario.virtual_vehicles + 1;
  Resize(static_cast<std::size_t>(n));
  for (int k = 1; k <= n; ++k) {
    auto& m = metrics_[static_cast<std::size_t>(k - 1)];
    m.id = k == n ? std::string(sim::kEgoId) : std::to_string(k);
    m.kind = k == n ? scenario.ego_kind : scenario.VirtualKind(k);
  }
}

void MetricsAccumulator::Resize(std::size_t n) {
  metrics_.resize(n);
  tracks_.resize(n);
  for (auto& m : metrics_) {
    m.window_start_s = window_start_s_;
    if (m.time_in_lane_s.empty()) m.time_in_lane_s.assign(static_cast<std::size_t>(lanes_), 0.0);
  }
  pair_state_.assign(n * n, kNotSeen);
  pos_m_.assign(n, 0.0);
  human_.assign(n, 0);
  changed_lane_.assign(n, 0);
}

bool MetricsAccumulator::OnRouteEdge(const sim::VehicleState& v) const {
  // The generated road's lanes run straight through its junctions; its route_index stays -1.
  if (!scenario_.imported || v.route_index < 0) return true;
  const auto& edges = scenario_.corridor.edges;
  if (v.route_index >= static_cast<int>(edges.size())) return false;
  // s_m past the edge's (rightmost lane's) end: on a junction's internal lane, whose index is its
  // own, while SUMO's route index still names the edge before the junction.
  const core::RouteEdge& e = edges[static_cast<std::size_t>(v.route_index)];
  return v.s_m >= e.start_m - 1e-6 && v.s_m < e.start_m + e.length_m;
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
    Resize(vehicles.size());
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      metrics_[i].id = vehicles[i].id;
      metrics_[i].kind = vehicles[i].kind;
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
    changed_lane_[i] = 0;
    if (!v.present) {
      tr.lane_known = false;  // a change counts between consecutive steps present only
      continue;
    }
    // Lane changes: between two readings on the same route edge (generated road: any two).
    if (OnRouteEdge(v)) {
      if (tr.lane_known && v.lane != tr.lane && v.route_index == tr.route_index) {
        ++m.lane_changes;
        changed_lane_[i] = 1;
      }
      tr.lane = v.lane;
      tr.route_index = v.route_index;
      tr.lane_known = true;
    }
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
      const auto lane = static_cast<std::size_t>(std::max(0, tr.lane_known ? tr.lane : v.lane));
      if (lane >= m.time_in_lane_s.size()) m.time_in_lane_s.resize(lane + 1, 0.0);  // not expected
      m.time_in_lane_s[lane] += step_s_;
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
  // A lane change into a gap below the stated minimum: to the new leader, or of the new follower.
  const double min_gap_m = scenario_.lane_change.min_gap_m;
  const auto tight = [&](const sim::VehicleState& v) {
    return v.gap_m >= 0.0 && v.gap_m < min_gap_m;
  };
  const auto at_speed = [&](const sim::VehicleState& a, const sim::VehicleState& b) {
    return std::max(a.speed_mps, b.speed_mps) > options_.moving_speed_mps;
  };
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    if (changed_lane_[i] == 0) continue;
    const auto& c = vehicles[i];
    bool conflict = tight(c) && c.speed_mps > options_.moving_speed_mps;
    for (std::size_t j = 0; j < vehicles.size() && !conflict; ++j) {
      const auto& f = vehicles[j];
      conflict = j != i && f.present && f.leader_id == c.id && tight(f) && at_speed(c, f);
    }
    if (conflict) ++lane_change_conflicts_;
  }
  CountOvertakes(vehicles, window_known && t_s > window_start_s_ + 1e-9);
  prev_state_.resize(spat.size());
  for (std::size_t k = 0; k < spat.size(); ++k) prev_state_[k] = spat[k].state;
  have_prev_spat_ = true;
}

void MetricsAccumulator::CountOvertakes(const std::vector<sim::VehicleState>& vehicles,
                                        bool counting) {
  // Before the start signal's green, or on one lane, where nobody can pass (0 on every one-lane
  // vehicle of the matrix-lanes sweep): no pass over the pairs.
  if (!counting || lanes_ < 2) return;
  // O(n^2) pairs a step: positions copied into a contiguous scratch first (a VehicleState is large;
  // 200 vehicles cost tens of microseconds a step read in place).
  const std::size_t n = vehicles.size();
  for (std::size_t i = 0; i < n; ++i) {
    pos_m_[i] = vehicles[i].present ? vehicles[i].s_m : std::numeric_limits<double>::quiet_NaN();
    human_[i] = vehicles[i].present && core::IsHumanDriven(vehicles[i].kind) ? 1 : 0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double a = pos_m_[i];
    if (std::isnan(a)) continue;
    unsigned char* pair = &pair_state_[i * n];
    int count = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (human_[j] == 0 || j == i) continue;
      const double h = pos_m_[j];
      if (h < a) {
        if (pair[j] == kNotSeen) pair[j] = kSeenBehind;
      } else if (h > a && pair[j] == kSeenBehind) {
        pair[j] = kOvertook;
        ++count;
      }
    }
    metrics_[i].overtaken_by += count;
  }
}

}  // namespace ecovil::experiment
