#pragma once
// Which controller drives which vehicle: every AV / CAV of a scenario (the ego or a virtual one)
// gets its controller hosted in SUMO; HVs stay with SUMO's Wiedemann 99.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "control/cav_controller.h"
#include "control/controller.h"
#include "core/scenario.h"
#include "experiment/controller_behaviour.h"
#include "sim/corridor.h"

namespace ecovil::experiment {

// The CAV options a scenario's `controllers:` section and V2I range give (not yet validated).
[[nodiscard]] control::CavOptions CavOptionsFor(const core::Scenario& sc);

// A controller for `kind` configured from the scenario (speed limit, V2I range); nullptr for HV.
[[nodiscard]] std::unique_ptr<control::Controller> MakeController(core::DriverKind kind, const core::Scenario& sc);

struct HostedVehicle {
  std::string id;
  core::DriverKind kind;
  const ControllerBehaviour* behaviour;  // owned by the corridor
};

// Turns the ControllerBehaviour built for a hosted vehicle into the behaviour the corridor runs
// (e.g. a recorder around it; return `built` itself to keep it as it is). The returned behaviour
// must own `built`: HostedVehicle::behaviour goes on pointing at it for the run's statistics.
using BehaviourWrapper = std::function<std::unique_ptr<sim::HostedBehaviour>(
    const HostedVehicle& vehicle, std::unique_ptr<ControllerBehaviour> built)>;

// The hosting options of a vehicle of `kind` in the scenario: its V2I range (connected kinds),
// the surroundings range (read by cav-q's queue estimate only), controllers.stop_sign_wait_s and,
// for the `simulated_ego` (headless: no physical car), the lag vehicle model. Every hosted
// vehicle, the VIL ego's controller and the hosted demand vehicles take them from here.
[[nodiscard]] HostedOptions HostedOptionsFor(const core::Scenario& sc, core::DriverKind kind,
                                             bool simulated_ego);

// Attaches a ControllerBehaviour to every automated vehicle, through `wrap` when given; the ego
// (no physical car) runs through the lag vehicle model. `ego_injected` (VIL): the ego gets no
// hosted behaviour (the car drives it) and is not listed. Returns the hosted vehicles for
// statistics; each points at the ControllerBehaviour the corridor now owns (directly or wrapped),
// so a behaviour must not be replaced afterwards with Corridor::SetBehaviour while the list is
// used.
std::vector<HostedVehicle> AttachBehaviours(sim::Corridor& corridor, const core::Scenario& sc,
                                            const BehaviourWrapper& wrap = {},
                                            bool ego_injected = false);

// Imported networks with network.demand_automated: the behaviour of each hosted demand vehicle
// (its own route, its own signals from SUMO; no lag model, no per-step timing). Empty otherwise.
using DemandBehaviourFactory = std::function<std::unique_ptr<sim::HostedBehaviour>(
    const std::string& id, core::DriverKind kind)>;
[[nodiscard]] DemandBehaviourFactory DemandBehaviours(const core::Scenario& sc);

}  // namespace ecovil::experiment
