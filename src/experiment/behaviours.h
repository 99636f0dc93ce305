#pragma once
// Which controller drives which vehicle: every AV / CAV of a scenario (the ego or a virtual one)
// gets its controller hosted in SUMO; HVs stay with SUMO's Wiedemann 99.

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

// Attaches a ControllerBehaviour to every automated vehicle; the ego (no physical car) runs
// through the lag vehicle model. Returns the hosted vehicles for statistics.
std::vector<HostedVehicle> AttachBehaviours(sim::Corridor& corridor, const core::Scenario& sc);

}  // namespace ecovil::experiment
