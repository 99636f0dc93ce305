#pragma once
// The corridor description (issues 19 and 20): the one picture of a corridor every layer reads,
// whoever produced it. Two producers: the generated corridors (a straight road along x from the
// scenario's road:/start_signal:/signals:, DescribeGenerated) and a user's SUMO network
// (network:, DescribeImported, which reads the files and checks them before SUMO starts).
// Positions s_m are distance along the route, internal junction lanes included; on the generated
// road s = x. Lanes are carried from the start: the multi-lane work builds on edges[i].lanes.

#include <string>
#include <vector>

namespace ecovil::core {

struct RouteEdge {
  std::string id;
  double start_m = 0.0;   // s of the edge's start
  double length_m = 0.0;  // of its rightmost passenger lane
  int lanes = 1;
  double speed_mps = 0.0;  // highest lane speed on the edge
  bool operator==(const RouteEdge&) const = default;
};

// A traffic light on the route: a controlled link from a route lane into the next route edge.
struct RouteSignal {
  std::string id;           // TLS id (SUMO's)
  double position_m = 0.0;  // stop line along the route (end of the approach edge)
  int edge_index = 0;       // the route edge that ends at the stop line
  int link_index = 0;       // the link SPaT is built for: from the string's lane (the lowest)
  std::vector<int>
      lane_link_index;  // per lane of the approach edge: its link into the next route edge, -1 none
  bool actuated = false;   // the program in force at start has duration ranges
  std::string program_id;  // program in force at start
  bool operator==(const RouteSignal&) const = default;
};

// An internal junction lane between two route edges and where it starts along the route.
struct InternalLaneOffset {
  std::string lane_id;
  double start_m = 0.0;
  bool operator==(const InternalLaneOffset&) const = default;
};

struct CorridorDescription {
  bool imported = false;
  std::string net_file;                            // imported: the network SUMO loads
  std::vector<RouteEdge> edges;                    // the route, in order
  std::vector<InternalLaneOffset> internal_lanes;  // imported: junction lanes between route edges
  std::vector<RouteSignal> signals;  // ascending position; signals[0] plays the start signal
  double start_m = 0.0;              // s at the route's start
  double end_m = 0.0;                // s at the route's end
  double stop_sign_m = -1.0;         // an all-way stop on the route (< 0: none)
  int string_lane = 0;               // lane of the first edge the string queues in
  double speed_limit_mps = 0.0;      // the highest lane speed along the route

  [[nodiscard]] double length_m() const { return end_m - start_m; }
  // s of the front bumper at `lane_pos_m` on lane `lane_id` (edge route_index), or NaN off-route.
  [[nodiscard]] double RoutePosition(const std::string& lane_id, int route_index,
                                     double lane_pos_m) const;
  bool operator==(const CorridorDescription&) const = default;
};

struct Scenario;
// The generated road's junctions in order along x: road_start, the signals (start signal first),
// stop_sign, road_end; edge i runs from node i to node i + 1 and is named e_<from>_<to>. The one
// list sim/network.cpp writes the network from and DescribeGenerated describes.
struct GeneratedNode {
  std::string id;
  double x_m = 0.0;
  const char* type = "dead_end";  // dead_end, traffic_light, allway_stop
};
[[nodiscard]] std::vector<GeneratedNode> GeneratedNodes(const Scenario& s);
[[nodiscard]] inline std::string GeneratedEdgeId(const GeneratedNode& from,
                                                 const GeneratedNode& to) {
  return "e_" + from.id + "_" + to.id;
}

// The generated road's description (s = x; edges e_<node>_<node> as sim/network.cpp names them).
[[nodiscard]] CorridorDescription DescribeGenerated(const Scenario& s);
// Reads s.network's files and describes the route through them; throws ConfigError naming the
// file, the key and the problem (unknown edges, signals or programs, a route that does not
// connect or has no signal, a demand file for another network, a missing file).
[[nodiscard]] CorridorDescription DescribeImported(const Scenario& s);

}  // namespace ecovil::core
