#pragma once
// Per-vehicle accounting over the measurement window (SCENARIOS.md): from the start signal turning
// green until the vehicle has travelled 99% of the distance from the start signal to the stop sign.
// Fuel under both models, travel time, stops; collisions and red-light violations over the whole run.
// Fed once per step; no SUMO calls, so unit tests can drive it with made-up states.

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

 private:
  struct Track {
    bool seen = false;
    double prev_s_m = 0.0;
    bool moving = false;
    bool in_window = false;
  };
  core::Scenario scenario_;
  MetricsOptions options_;
  double window_start_s_;
  double window_end_m_;
  double step_s_;
  std::vector<VehicleMetrics> metrics_;
  std::vector<Track> tracks_;
  std::vector<core::LightState> prev_state_;  // per signal, state before this step
  bool have_prev_spat_ = false;
};

}  // namespace ecovil::experiment
