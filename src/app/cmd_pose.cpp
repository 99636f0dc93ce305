// `ecovil pose <scenario.yaml> [--at-m S]`: the car's pose in its own track frame (the scenario's
// `vil:` transform) at route position S, by default where the ego departs. What a real car's
// localisation must report there, and the stand-in car's --origin-*/--heading-deg arguments.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>

#include "app/cli_checks.h"
#include "app/command.h"
#include "core/scenario.h"
#include "vil/frame.h"
#include "vil/server.h"

namespace ecovil::app {
namespace {

int CmdPose(int argc, char** argv) {
  CLI::App cli{
      "Print the car's pose in its track frame at a route position (default: the ego's start)."};
  std::string scenario_file;
  std::optional<double> at_m;
  cli.add_option("scenario", scenario_file, "scenario YAML (e.g. scenarios/peachtree.yaml)")
      ->required();
  cli.add_option("--at-m", at_m,
                 "route position of the car's front bumper [m] (default: the ego's start)")
      ->check(Finite());
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  try {
    const core::Scenario sc = core::LoadScenario(scenario_file);
    // The ego departs behind the queue of virtual vehicles (front bumper), as the session inserts
    // it; the server arms at this pose (vil::ScenarioStartPose).
    const double start_m = vil::ScenarioStartPose(sc).route_position_m;
    const double s_m = at_m.value_or(start_m);
    const double road_start_m = sc.RoadStartM();
    const double road_end_m = sc.RoadEndM();
    if (!(s_m >= road_start_m && s_m <= road_end_m)) {
      std::fprintf(stderr,
                   "ecovil pose: error: --at-m %.2f is off the corridor's road [%.2f, %.2f] m\n",
                   s_m, road_start_m, road_end_m);
      return 2;
    }
    // The road runs along +x of the network frame at the lane centre; route position = network x
    // (imported: the route frame, where x is the distance along the route).
    const vil::Pose network{s_m, vil::kLaneCentreY_m, 90.0};
    const vil::Pose track = vil::NetworkToTrack(network, vil::TrackTransform::FromScenario(sc.vil));
    std::printf("route_position_m=%.3f\n", s_m);
    std::printf("track_x_m=%.3f\ntrack_y_m=%.3f\ntrack_heading_deg=%.3f\n", track.x_m, track.y_m,
                track.heading_deg);
    std::printf("network_x_m=%.3f\nnetwork_y_m=%.3f\nnetwork_heading_deg=%.3f\n", network.x_m,
                network.y_m, network.heading_deg);
    if (!at_m) {
      std::printf("arming_tolerance_m=%.1f\narming_max_speed_mps=%.1f\n", vil::kArmingToleranceM,
                  vil::kArmingMaxSpeedMps);
    }
    std::printf("standin_args=--origin-x-m %.3f --origin-y-m %.3f --heading-deg %.3f%s\n",
                track.x_m, track.y_m, track.heading_deg,
                at_m ? "  (with --initial-position-m 0 at this position)" : "");
  } catch (const std::exception& e) {
    return ErrorExit("pose", e);
  }
  return 0;
}

const CommandRegistrar kRegistrar{
    "pose", "the car's start pose in its track frame (for the car / stand-in set-up)", &CmdPose};

}  // namespace
}  // namespace ecovil::app
