#pragma once
// Per-vehicle accounting over the measurement window (SCENARIOS.md): from the start signal turning
// green until the vehicle has travelled 99% of the distance from the start signal to the stop sign.
// Fuel under both models, travel time, stops; collisions and red-light violations over the whole
// run. Roads with several lanes (issue 20): lane changes, time per lane, overtaking humans, and
// lane changes into a gap below traffic.lane_change.min_gap_m (conflicts). Fed once per step; no
// SUMO calls, so unit tests can drive it with made-up states.

#include <string>
#include <vector>

#include "control/fuel_model.h"
#include "core/scenario.h"
#include "sim/corridor.h"

namespace ecovil::experiment {

struct VehicleMetrics {
  std::string id;
  core::DriverKind kind = core::DriverKind::kHuman;
  bool window_complete = false;  // reached the window end before the run ended
  double window_start_s = 0.0;
  double window_end_s = 0.0;
  double travel_time_s = 0.0;
  double fuel_midsuv_g = 0.0;  // MidSUV model (CONTROLLERS.md)
  double fuel_sumo_g = 0.0;    // SUMO's emission model
  int stops = 0;               // standstills inside the window (the initial one excluded)
  int collisions = 0;          // steps in which SUMO reported this vehicle colliding
  int red_violations = 0;      // stop lines crossed while the signal was red
  std::vector<std::string> signal_crossings;  // signal ids in crossing order
  // Changes of VehicleState::lane between two consecutive steps the vehicle was present in, over
  // the whole run. Imported networks: only between two readings on the same route edge (a lane
  // index is per edge; a junction's internal lanes have their own), so passing onto an edge with
  // another lane count, or through a junction, is not a change.
  int lane_changes = 0;
  // Seconds in each lane index 0 .. scenario.RoadLanes() - 1 (0 = rightmost) inside the window,
  // by the same rectangle rule as the fuel (a step counts for the lane at its end; imported: the
  // lane of the last reading on a route edge while in a junction). Their sum is the time the
  // vehicle was present inside the window: travel_time_s for a vehicle that completed it.
  std::vector<double> time_in_lane_s;
  // Distinct human-driven vehicles (core::IsHumanDriven) that were behind this one (smaller s_m) at
  // a step both were present in and ahead of it (larger s_m) at a later such step; each once.
  // Counted from the start signal's green on (the window's start): humans pulling up beside the
  // queue in an empty lane during the initial red are no overtaking. 0 on a one-lane road.
  int overtaken_by = 0;
};

struct MetricsOptions {
  double stop_speed_mps = 0.1;    // below: standing
  double moving_speed_mps = 1.0;  // above: moving again (hysteresis for counting stops)
};

class MetricsAccumulator {
 public:
  MetricsAccumulator(const core::Scenario& scenario, MetricsOptions options = {});

  // One step: time after the step, the vehicles and SPaT after the step, the colliding ids.
  // SPaT of the previous call decides whether a crossing happened on red.
  void Observe(double t_s, const std::vector<sim::VehicleState>& vehicles,
               const std::vector<sim::SignalSpat>& spat, const std::vector<std::string>& colliding_ids);

  [[nodiscard]] const std::vector<VehicleMetrics>& metrics() const { return metrics_; }
  [[nodiscard]] const VehicleMetrics* Find(const std::string& id) const;
  [[nodiscard]] int total_collisions() const;
  [[nodiscard]] int total_red_violations() const;
  // Lane changes (as counted in lane_changes) at speed that left the changing vehicle a
  // bumper-to-bumper gap below scenario.lane_change.min_gap_m to its new leader, or its new
  // follower (a present vehicle whose leader it is) such a gap to it; one per change. "At speed":
  // the changer or that follower faster than MetricsOptions::moving_speed_mps (a change inside a
  // standing queue into a gap at least the driver's own standstill gap is SUMO's normal queueing,
  // measured: 1.3 and 1.9 m gaps of a driver with CC0 1.28 m). Only vehicles of the string are
  // seen (an imported network's own traffic is not).
  [[nodiscard]] int lane_change_conflicts() const { return lane_change_conflicts_; }

 private:
  struct Track {
    bool seen = false;
    double prev_s_m = 0.0;
    bool moving = false;
    bool in_window = false;
    // The lane of the last reading that counts (imported: on a route edge) and its route index.
    bool lane_known = false;
    int lane = 0;
    int route_index = -1;
  };
  void Resize(std::size_t n);
  // Whether a reading of `v`'s lane is on a route edge (generated road: always).
  [[nodiscard]] bool OnRouteEdge(const sim::VehicleState& v) const;
  void CountOvertakes(const std::vector<sim::VehicleState>& vehicles, bool counting);
  core::Scenario scenario_;
  MetricsOptions options_;
  double window_start_s_;
  double window_end_m_;
  double step_s_;
  std::vector<VehicleMetrics> metrics_;
  std::vector<Track> tracks_;
  std::vector<core::LightState> prev_state_;  // per signal, state before this step
  bool have_prev_spat_ = false;
  int lanes_ = 1;  // scenario.RoadLanes()
  int lane_change_conflicts_ = 0;
  // Overtaking, per ordered pair (i, j) at i * n + j: whether j was seen behind i, and whether it
  // has been counted as having overtaken i. Sized with the vehicles, never per step.
  static constexpr unsigned char kNotSeen = 0, kSeenBehind = 1, kOvertook = 2;
  std::vector<unsigned char> pair_state_;
  std::vector<double> pos_m_;                // per vehicle this step: s_m, NaN when not present
  std::vector<unsigned char> human_;         // per vehicle this step: present and human-driven
  std::vector<unsigned char> changed_lane_;  // per vehicle, this step
};

}  // namespace ecovil::experiment
