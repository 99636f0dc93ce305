#include "experiment/behaviours.h"

#include <stdexcept>

#include "control/av_mpc.h"
#include "control/cav_controller.h"
#include "planner/planner.h"

namespace ecovil::experiment {

namespace {

// The "original" AV cost has TH = 0 (CONTROLLERS.md): it settles 2 m behind its leader, and with the
// 0.275 s lag it cannot match a W99 leader that brakes at -4.5 m/s^2 from 17 m/s (measured in the
// synthetic partial-AV runs: gap -0.12 m). Hosted in SUMO the AV keeps the scenario's time headway
// (controllers.av.time_headway_s, default 1 s); every other weight defaults to the original values.
control::AvMpcOptions HostedAvOptions(const core::ControllersSpec& c) {
  control::AvMpcOptions o;
  o.time_headway_s = c.av_time_headway_s;
  o.accel_weight = c.av_accel_weight;
  o.gap_weight = c.av_gap_weight;
  o.reference_gap_m = c.av_reference_gap_m;
  o.min_gap_m = c.av_min_gap_m;
  return o;
}

planner::Tuning NamedTuning(const core::ControllersSpec& c) {
  if (c.cav_tuning == "upstream") return planner::kTuningUpstream;
  if (c.cav_tuning == "upstream_downstream") return planner::kTuningUpstreamDownstream;
  if (c.cav_tuning == "low_speed") return planner::kTuningLowSpeedNoTraffic;
  if (c.cav_tuning == "custom") {
    return {c.cav_custom_tuning.r_des, c.cav_custom_tuning.dt_des_s, c.cav_custom_tuning.dt_fea_s};
  }
  return planner::kTuningNoTraffic;  // "no_traffic" (and the planner defaults under "auto")
}

}  // namespace

control::CavOptions CavOptionsFor(const core::Scenario& sc) {
  const core::ControllersSpec& c = sc.controllers;
  control::CavOptions o;
  o.planner.v2i_range_m = sc.v2i_range_m;
  o.planner.time_gap_s = c.cav_time_gap_s;
  o.planner.standstill_gap_m = c.cav_standstill_gap_m;
  o.planner.stop_comfort_decel_mps2 = c.cav_stop_comfort_decel_mps2;
  const planner::Tuning t = NamedTuning(c);
  o.planner.r_des = t.r_des;
  o.planner.dt_des_s = t.dt_des_s;
  o.planner.dt_fea_s = t.dt_fea_s;
  o.tuning_policy = c.cav_tuning == "auto" ? control::TuningPolicy::kAuto : control::TuningPolicy::kFixed;
  o.traffic_perception_m = c.cav_traffic_perception_m;
  o.av = HostedAvOptions(c);
  return o;
}

std::unique_ptr<control::Controller> MakeController(core::DriverKind kind, const core::Scenario& sc) {
  // The speed limit reaches the controllers through ControllerInput; the V2I range through the
  // SPaT that the host passes (only signals in range carry green windows) and the planner's preview.
  switch (kind) {
    case core::DriverKind::kHuman:
    case core::DriverKind::kGlosa:  // SUMO drives it (W99 + device.glosa, sim/network.cpp)
      return nullptr;
    case core::DriverKind::kAutomated: {
      control::AvMpcOptions o = HostedAvOptions(sc.controllers);
      return std::make_unique<control::AvMpc>(o);
    }
    case core::DriverKind::kConnectedAutomated:
    case core::DriverKind::kConnectedAutomatedQueue:
    case core::DriverKind::kConnectedAutomatedFuel: {
      control::CavOptions o = CavOptionsFor(sc);
      o.queue_aware = kind == core::DriverKind::kConnectedAutomatedQueue;
      o.fuel_aware = kind == core::DriverKind::kConnectedAutomatedFuel;
      return std::make_unique<control::CavController>(o);
    }
  }
  return nullptr;
}

HostedOptions HostedOptionsFor(const core::Scenario& sc, core::DriverKind kind,
                               bool simulated_ego) {
  HostedOptions o;
  o.v2i_range_m = core::IsConnected(kind) ? sc.v2i_range_m : 0.0;
  // The vehicles ahead (what the VIL car receives) are read only by cav-q's queue estimate; the
  // other controllers would get a list built every tick and never looked at.
  if (kind == core::DriverKind::kConnectedAutomatedQueue)
    o.surroundings_range_m = sc.vil.surroundings_range_m;
  o.simulate_lag = simulated_ego;
  o.stop_sign_wait_s = sc.controllers.stop_sign_wait_s;
  return o;
}

std::vector<HostedVehicle> AttachBehaviours(sim::Corridor& corridor, const core::Scenario& sc,
                                            const BehaviourWrapper& wrap, bool ego_injected) {
  std::vector<HostedVehicle> hosted;
  for (const auto& v : corridor.vehicles()) {
    const bool ego = v.id == sim::kEgoId;
    if (ego && ego_injected) {
      corridor.SetBehaviour(v.id, nullptr);  // the car drives it
      continue;
    }
    auto controller = MakeController(v.kind, sc);
    if (!controller) continue;
    const HostedOptions o = HostedOptionsFor(sc, v.kind, /*simulated_ego=*/ego);
    auto b = std::make_unique<ControllerBehaviour>(std::move(controller), o);
    hosted.push_back({v.id, v.kind, b.get()});
    if (!wrap) {
      corridor.SetBehaviour(v.id, std::move(b));
      continue;
    }
    std::unique_ptr<sim::HostedBehaviour> wrapped = wrap(hosted.back(), std::move(b));
    if (wrapped == nullptr)
      throw std::invalid_argument("the behaviour wrapper returned nothing for vehicle '" + v.id +
                                  "'");
    corridor.SetBehaviour(v.id, std::move(wrapped));
  }
  return hosted;
}

DemandBehaviourFactory DemandBehaviours(const core::Scenario& sc) {
  if (!sc.imported || !(sc.network.demand_automated.share > 0.0)) return {};
  // Copies what the behaviours need: the factory outlives the caller's scenario reference.
  const core::Scenario scenario = sc;
  return [scenario](const std::string&,
                    core::DriverKind kind) -> std::unique_ptr<sim::HostedBehaviour> {
    HostedOptions o = HostedOptionsFor(scenario, kind, /*simulated_ego=*/false);
    o.timing_capacity = 0;  // many short-lived vehicles: no per-step timing kept
    return std::make_unique<ControllerBehaviour>(MakeController(kind, scenario), o);
  };
}

}  // namespace ecovil::experiment
