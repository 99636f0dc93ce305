#pragma once
// Reads what ecovil needs from a user's SUMO files without starting SUMO (issue 19): the network's
// edges, lanes, connections, junction types and signal programs (.net.xml), further programs from
// additional files, and the edges a demand file refers to. Expat, streaming: a city-sized network
// is read once at load time. Errors are ConfigError naming the file and what is wrong.

#include <map>
#include <string>
#include <vector>

namespace ecovil::core {

struct NetLane {
  std::string id;
  int index = 0;
  double length_m = 0.0;
  double speed_mps = 0.0;
  bool passenger = true;  // passenger cars may use it (allow / disallow)
};

struct NetEdge {
  std::string id;
  std::string from, to;  // junction ids
  bool internal = false;
  std::vector<NetLane> lanes;  // by index
};

struct NetConnection {
  std::string from, to;  // edge ids
  int from_lane = 0, to_lane = 0;
  std::string via;  // internal lane id or empty
  std::string tl;   // traffic light id or empty
  int link_index = -1;
};

struct NetPhase {
  double duration_s = 0.0;
  double min_dur_s = -1.0;  // -1: absent (= duration)
  double max_dur_s = -1.0;
  std::string state;
};

struct NetProgram {
  std::string tls_id;
  std::string program_id;
  std::string type;  // static, actuated, delay_based, ...
  double offset_s = 0.0;
  std::vector<NetPhase> phases;
  std::string file;  // where it was defined
  // Any phase with a duration range: its end is decided at run time.
  [[nodiscard]] bool Actuated() const;
};

struct SumoNet {
  std::string file;
  std::map<std::string, NetEdge> edges;              // every edge, internal ones included
  std::map<std::string, std::string> junction_type;  // junction id -> type
  std::vector<NetConnection> connections;
  std::vector<NetProgram> programs;  // in load order: net first, then additional files

  [[nodiscard]] const NetEdge* Edge(const std::string& id) const;
  [[nodiscard]] const NetLane* Lane(const std::string& lane_id) const;
  // The program SUMO runs for `tls_id` at start (the last one loaded), or nullptr.
  [[nodiscard]] const NetProgram* StartProgram(const std::string& tls_id) const;
  [[nodiscard]] const NetProgram* Program(const std::string& tls_id,
                                          const std::string& program_id) const;
};

// Reads a .net.xml (plain or .gz is not supported: SUMO's networks from netconvert are plain XML).
[[nodiscard]] SumoNet ReadSumoNet(const std::string& path);
// Adds the tlLogic elements of an additional file to net.programs (other elements are SUMO's).
void ReadAdditionalPrograms(const std::string& path, SumoNet& net);

// What a demand (route) file refers to: every edge named in a route / trip / flow, and the
// vehicle ids it defines (flows: their id prefix).
struct DemandRefs {
  std::vector<std::pair<std::string, std::string>> edges;  // (edge id, element it appears in)
  std::vector<std::string> vehicle_ids;
  int vehicles = 0;  // vehicle / trip / flow elements
};
[[nodiscard]] DemandRefs ReadDemandRefs(const std::string& path);

// Totals of SUMO's tripinfo output over the vehicles outside `exclude` (the string): the network's
// own traffic. Fuel from the emissions device (fuel_abs, mg in SUMO 1.15), so under the scenario's
// cross-check class; vehicles still running at the end count when SUMO wrote them unfinished.
struct TripTotals {
  int vehicles = 0;
  int hosted = 0;  // of them, in `hosted`
  double fuel_g = 0.0;
  double distance_m = 0.0;
  double duration_s = 0.0;
  double time_loss_s = 0.0;
  double hosted_fuel_g = 0.0, hosted_distance_m = 0.0, hosted_duration_s = 0.0;

  // Per vehicle and per km (0 without vehicles or distance).
  [[nodiscard]] double FuelPerVehicleG() const { return vehicles > 0 ? fuel_g / vehicles : 0.0; }
  [[nodiscard]] double FuelPerKmG() const {
    return distance_m > 0.0 ? fuel_g / (distance_m * 1e-3) : 0.0;
  }
  [[nodiscard]] double TravelTimePerVehicleS() const {
    return vehicles > 0 ? duration_s / vehicles : 0.0;
  }
  [[nodiscard]] double TimeLossPerVehicleS() const {
    return vehicles > 0 ? time_loss_s / vehicles : 0.0;
  }
  [[nodiscard]] double HostedFuelPerKmG() const {
    return hosted_distance_m > 0.0 ? hosted_fuel_g / (hosted_distance_m * 1e-3) : 0.0;
  }
};
[[nodiscard]] TripTotals ReadTripTotals(const std::string& path,
                                        const std::vector<std::string>& exclude,
                                        const std::vector<std::string>& hosted);

}  // namespace ecovil::core
