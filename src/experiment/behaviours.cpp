#include "experiment/behaviours.h"

#include "control/av_mpc.h"
#include "control/cav_controller.h"

namespace ecovil::experiment {

namespace {

// The "original" AV cost has TH = 0 (CONTROLLERS.md): it settles 2 m behind its leader, and with the
// 0.275 s lag it cannot match a W99 leader that brakes at -4.5 m/s^2 from 17 m/s (measured in the
// synthetic partial-AV runs: gap -0.12 m). Hosted in SUMO the AV keeps a 1 s time headway instead;
// every other weight stays at the original values.
constexpr double kHostedAvTimeHeadway_s = 1.0;

control::AvMpcOptions HostedAvOptions() {
  control::AvMpcOptions o;
  o.time_headway_s = kHostedAvTimeHeadway_s;
  return o;
}

}  // namespace

std::unique_ptr<control::Controller> MakeController(core::DriverKind kind, const core::Scenario& sc) {
  // The speed limit reaches the controllers through ControllerInput; the V2I range through the
  // SPaT that the host passes (only signals in range carry green windows) and the planner's preview.
  switch (kind) {
    case core::DriverKind::kHuman:
      return nullptr;
    case core::DriverKind::kAutomated: {
      control::AvMpcOptions o = HostedAvOptions();
      o.Validate();
      return std::make_unique<control::AvMpc>(o);
    }
    case core::DriverKind::kConnectedAutomated: {
      control::CavOptions o;
      o.planner.v2i_range_m = sc.v2i_range_m;
      o.av = HostedAvOptions();
      o.Validate();
      return std::make_unique<control::CavController>(o);
    }
  }
  return nullptr;
}

std::vector<HostedVehicle> AttachBehaviours(sim::Corridor& corridor, const core::Scenario& sc) {
  std::vector<HostedVehicle> hosted;
  for (const auto& v : corridor.vehicles()) {
    auto controller = MakeController(v.kind, sc);
    if (!controller) continue;
    sim::HostedOptions o;
    o.v2i_range_m = v.kind == core::DriverKind::kConnectedAutomated ? sc.v2i_range_m : 0.0;
    o.simulate_lag = v.id == sim::kEgoId;
    auto b = std::make_unique<sim::ControllerBehaviour>(std::move(controller), o);
    hosted.push_back({v.id, v.kind, b.get()});
    corridor.SetBehaviour(v.id, std::move(b));
  }
  return hosted;
}

}  // namespace ecovil::experiment
