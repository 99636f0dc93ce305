#pragma once
// Generates the corridor's SUMO network from a scenario: plain XML (nodes, edges, signal programs)
// written by the project, then netconvert. The road runs along the x axis, x = route position.

#include <string>
#include <vector>

#include "core/scenario.h"

namespace ecovil::sim {

struct NetworkFiles {
  std::string dir;
  std::string nodes_file;
  std::string edges_file;
  std::string tllogic_file;
  std::string net_file;
  std::string routes_file;
  std::string tls_record_file;  // imported networks: the additional file recording signal switches
  std::vector<std::string> route_edges;  // the single route, start to end
};

// SUMO offset of a fixed-time program whose phases are [G, y, r] starting at the green onset:
// program time is (t - offset) mod cycle (STACK.md), so offset = onset mod cycle, in [0, cycle).
[[nodiscard]] double ProgramOffset(const core::SignalSpec& s);

// Writes the plain XML and the routes file into `dir` and runs netconvert. Throws std::runtime_error
// with netconvert's output on failure. Deterministic: same scenario, same files.
NetworkFiles BuildNetwork(const core::Scenario& scenario, const std::string& dir);

// An imported network (scenario.network, its corridor resolved): the user's net is used as it
// is; only the string's routes file and `tls_record.add.xml` (SUMO writes every switch of the
// route's traffic lights to `<dir>/../tls_switches.xml`, which the time-space diagram draws) go
// into `dir`.
NetworkFiles PrepareImportedNetwork(const core::Scenario& scenario, const std::string& dir);

// Writes the routes file (vTypes and the string of vehicles, front to back, ego last).
void WriteRoutes(const core::Scenario& scenario, const NetworkFiles& files);
// SUMO colour ("r,g,b") of a vehicle in the routes file, so sumo-gui shows kinds apart: HV blue,
// AV orange, CAV green, the ego red (tools/plot_run.py uses the same colours).
[[nodiscard]] const char* VehicleColor(core::DriverKind kind, bool ego);

// Vehicle ids: virtual vehicles "1".."N" from the front, the ego "ego".
inline constexpr const char* kEgoId = "ego";
// SUMO's minGap of the automated (AV / CAV) vTypes; a human's is its drawn CC0.
inline constexpr double kAutomatedMinGap_m = 2.0;

// The five XML special characters escaped, for attribute values (network, routes, run.sumocfg).
[[nodiscard]] std::string XmlEscape(const std::string& s);

}  // namespace ecovil::sim
