#include "core/corridor.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <queue>
#include <set>
#include <string_view>

#include "core/config_error.h"
#include "core/scenario.h"
#include "core/sumo_net.h"

namespace ecovil::core {

double CorridorDescription::RoutePosition(const std::string& lane_id, int route_index,
                                          double lane_pos_m) const {
  if (!lane_id.empty() && lane_id.front() == ':') {
    for (const auto& l : internal_lanes) {
      if (l.lane_id == lane_id) return l.start_m + lane_pos_m;
    }
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (route_index < 0 || route_index >= static_cast<int>(edges.size()))
    return std::numeric_limits<double>::quiet_NaN();
  return edges[static_cast<std::size_t>(route_index)].start_m + lane_pos_m;
}

std::vector<GeneratedNode> GeneratedNodes(const Scenario& s) {
  std::vector<GeneratedNode> nodes{{"road_start", s.network_start_m, "dead_end"}};
  for (const auto& sig : s.AllSignals()) nodes.push_back({sig.id, sig.position_m, "traffic_light"});
  nodes.push_back({"stop_sign", s.stop_sign_m, "allway_stop"});
  nodes.push_back({"road_end", s.stop_sign_m + s.after_stop_m, "dead_end"});
  return nodes;
}

CorridorDescription DescribeGenerated(const Scenario& s) {
  CorridorDescription c;
  const auto nodes = GeneratedNodes(s);
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    c.edges.push_back({GeneratedEdgeId(nodes[i], nodes[i + 1]), nodes[i].x_m,
                       nodes[i + 1].x_m - nodes[i].x_m, s.lanes, s.speed_limit_mps});
    // A signal node ends edge i: its stop line; lane k of the approach runs straight on through
    // link k (sim/network.cpp), SPaT is built for lane 0's.
    if (std::string_view(nodes[i + 1].type) == "traffic_light") {
      RouteSignal r;
      r.id = nodes[i + 1].id;
      r.position_m = nodes[i + 1].x_m;
      r.edge_index = static_cast<int>(i);
      r.link_index = 0;
      for (int k = 0; k < s.lanes; ++k) r.lane_link_index.push_back(k);
      r.program_id = "0";
      c.signals.push_back(r);
    }
  }
  c.start_m = nodes.front().x_m;
  c.end_m = nodes.back().x_m;
  c.stop_sign_m = s.stop_sign_m;
  c.speed_limit_mps = s.speed_limit_mps;
  return c;
}

namespace {

std::string LaneEdge(const std::string& lane_id) {
  const auto us = lane_id.rfind('_');
  return us == std::string::npos ? lane_id : lane_id.substr(0, us);
}

int LaneIndex(const std::string& lane_id) {
  const auto us = lane_id.rfind('_');
  if (us == std::string::npos) return 0;
  return std::atoi(lane_id.c_str() + us + 1);
}

const NetLane* EdgeLane(const NetEdge& e, int index) {
  for (const auto& l : e.lanes) {
    if (l.index == index) return &l;
  }
  return nullptr;
}

bool PassengerConnection(const SumoNet& net, const NetConnection& c) {
  const NetEdge* from = net.Edge(c.from);
  const NetEdge* to = net.Edge(c.to);
  if (from == nullptr || to == nullptr || from->internal || to->internal) return false;
  const NetLane* fl = EdgeLane(*from, c.from_lane);
  const NetLane* tl = EdgeLane(*to, c.to_lane);
  return fl != nullptr && tl != nullptr && fl->passenger && tl->passenger;
}

double EdgeLength(const NetEdge& e) {
  for (const auto& l : e.lanes) {
    if (l.passenger) return l.length_m;
  }
  return e.lanes.empty() ? 0.0 : e.lanes.front().length_m;
}

double EdgeSpeed(const NetEdge& e) {
  double v = 0.0;
  for (const auto& l : e.lanes) v = std::max(v, l.speed_mps);
  return v;
}

// Fastest path by free-flow travel time over passenger connections (what SUMO's router does
// for an empty network).
std::vector<std::string> FastestPath(const SumoNet& net, const std::string& from,
                                     const std::string& to) {
  std::map<std::string, std::vector<std::string>> next;
  for (const auto& c : net.connections) {
    if (!PassengerConnection(net, c)) continue;
    auto& v = next[c.from];
    if (std::find(v.begin(), v.end(), c.to) == v.end()) v.push_back(c.to);
  }
  std::map<std::string, double> cost{{from, 0.0}};
  std::map<std::string, std::string> prev;
  using Item = std::pair<double, std::string>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  open.push({0.0, from});
  while (!open.empty()) {
    const auto [d, e] = open.top();
    open.pop();
    if (d > cost[e]) continue;
    if (e == to) break;
    for (const auto& n : next[e]) {
      const NetEdge* ne = net.Edge(n);
      const double w = EdgeLength(*ne) / std::max(0.1, EdgeSpeed(*ne));
      const auto it = cost.find(n);
      if (it == cost.end() || d + w < it->second) {
        cost[n] = d + w;
        prev[n] = e;
        open.push({d + w, n});
      }
    }
  }
  if (from != to && !prev.count(to)) return {};
  std::vector<std::string> path{to};
  while (path.back() != from) path.push_back(prev.at(path.back()));
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace

CorridorDescription DescribeImported(const Scenario& s) {
  const std::string& f = s.source_file;
  const NetworkSpec& n = s.network;
  SumoNet net = ReadSumoNet(n.sumo_net);
  for (const auto& a : n.additional) ReadAdditionalPrograms(a, net);

  const auto require_edge = [&](const std::string& id, const std::string& key) -> const NetEdge& {
    const NetEdge* e = net.Edge(id);
    if (e == nullptr || e->internal) {
      throw ConfigError(f, key, "unknown edge '" + id + "' (not in " + n.sumo_net + ")");
    }
    return *e;
  };
  const auto connections = [&](const std::string& a, const std::string& b) {
    std::vector<const NetConnection*> out;
    for (const auto& c : net.connections) {
      if (c.from == a && c.to == b && PassengerConnection(net, c)) out.push_back(&c);
    }
    std::sort(out.begin(), out.end(), [](const NetConnection* x, const NetConnection* y) {
      return x->from_lane < y->from_lane;
    });
    return out;
  };

  std::vector<std::string> route = n.route_edges;
  if (route.empty()) {
    require_edge(n.from_edge, "network.route.from_edge");
    require_edge(n.to_edge, "network.route.to_edge");
    route = FastestPath(net, n.from_edge, n.to_edge);
    if (route.empty()) {
      throw ConfigError(
          f, "network.route",
          "no path for passenger cars from '" + n.from_edge + "' to '" + n.to_edge + "'");
    }
  } else {
    for (std::size_t i = 0; i < route.size(); ++i)
      require_edge(route[i], "network.route_edges[" + std::to_string(i) + "]");
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
      if (connections(route[i], route[i + 1]).empty()) {
        throw ConfigError(f, "network.route_edges[" + std::to_string(i + 1) + "]",
                          "the route does not connect: no lane of '" + route[i] + "' leads to '" +
                              route[i + 1] + "'");
      }
    }
  }

  CorridorDescription c;
  c.imported = true;
  c.net_file = n.sumo_net;
  double s_m = 0.0;
  for (std::size_t i = 0; i < route.size(); ++i) {
    const NetEdge& e = *net.Edge(route[i]);
    RouteEdge r;
    r.id = e.id;
    r.start_m = s_m;
    r.length_m = EdgeLength(e);
    r.lanes = static_cast<int>(e.lanes.size());
    r.speed_mps = EdgeSpeed(e);
    c.speed_limit_mps = std::max(c.speed_limit_mps, r.speed_mps);
    c.edges.push_back(r);
    s_m += r.length_m;
    if (i + 1 == route.size()) break;
    // The junction: every lane's internal chain into the next route edge starts at s_m; the next
    // edge starts after the chain of the lowest connecting lane. A signal: a controlled link from
    // a route lane into the next route edge (its link per lane).
    double next_start = s_m;
    bool first = true;
    RouteSignal sig;
    sig.lane_link_index.assign(e.lanes.size(), -1);
    for (const NetConnection* conn : connections(route[i], route[i + 1])) {
      double at = s_m;
      std::string via = conn->via;
      for (int guard = 0; !via.empty() && guard < 16; ++guard) {
        const NetLane* l = net.Lane(via);
        if (l == nullptr) break;
        if (std::none_of(c.internal_lanes.begin(), c.internal_lanes.end(),
                         [&](const InternalLaneOffset& o) { return o.lane_id == via; })) {
          c.internal_lanes.push_back({via, at});
        }
        at += l->length_m;
        std::string next_via;
        for (const auto& ic : net.connections) {
          if (ic.from == LaneEdge(via) && ic.from_lane == LaneIndex(via) && ic.to == route[i + 1]) {
            next_via = ic.via;
            break;
          }
        }
        via = next_via;
      }
      if (first) next_start = at;
      first = false;
      if (conn->tl.empty() || conn->link_index < 0) continue;
      if (sig.id.empty()) {
        sig.id = conn->tl;
        sig.link_index = conn->link_index;
      }
      if (conn->tl != sig.id) continue;
      if (conn->from_lane >= 0 && conn->from_lane < static_cast<int>(sig.lane_link_index.size()) &&
          sig.lane_link_index[static_cast<std::size_t>(conn->from_lane)] < 0) {
        sig.lane_link_index[static_cast<std::size_t>(conn->from_lane)] = conn->link_index;
      }
    }
    if (!sig.id.empty()) {
      sig.position_m = s_m;
      sig.edge_index = static_cast<int>(i);
      c.signals.push_back(sig);
    }
    const auto junction = net.junction_type.find(e.to);
    if (c.stop_sign_m < 0.0 && junction != net.junction_type.end() &&
        junction->second == "allway_stop" && !c.signals.empty())
      c.stop_sign_m = s_m;
    s_m = next_start;
  }
  c.start_m = 0.0;
  c.end_m = s_m;

  // Programs: the one chosen per TLS, else the one SUMO starts with.
  for (const auto& [tls, program] : n.tls_program) {
    const std::string key = "network.tls_program." + tls;
    if (net.StartProgram(tls) == nullptr) {
      throw ConfigError(f, key,
                        "unknown traffic light '" + tls +
                            "' (no program for it in the network or additional files)");
    }
    if (net.Program(tls, program) == nullptr) {
      std::string known;
      for (const auto& p : net.programs) {
        if (p.tls_id == tls) known += (known.empty() ? "" : ", ") + p.program_id;
      }
      throw ConfigError(
          f, key,
          "no program '" + program + "' for traffic light '" + tls + "' (programs: " + known + ")");
    }
  }
  for (auto& sig : c.signals) {
    const auto chosen = n.tls_program.find(sig.id);
    const NetProgram* p = chosen != n.tls_program.end() ? net.Program(sig.id, chosen->second)
                                                        : net.StartProgram(sig.id);
    if (p == nullptr)
      throw ConfigError(f, "network.sumo_net", "traffic light '" + sig.id + "' has no program");
    for (const auto& ph : p->phases) {
      if (static_cast<int>(ph.state.size()) <= sig.link_index) {
        throw ConfigError(p->file, "tlLogic " + sig.id + " program " + p->program_id,
                          "a phase state has " + std::to_string(ph.state.size()) +
                              " links; the route uses link " + std::to_string(sig.link_index));
      }
    }
    sig.actuated = p->Actuated();
    sig.program_id = p->program_id;
  }
  if (c.signals.empty()) {
    throw ConfigError(f, n.route_edges.empty() ? "network.route" : "network.route_edges",
                      "the route has no traffic light (its first signal plays the start signal)");
  }

  // The string queues on the first edge, in its lowest lane that leads on along the route.
  const NetEdge& e0 = *net.Edge(route.front());
  c.string_lane = -1;
  if (route.size() > 1) {
    const auto conns = connections(route[0], route[1]);
    if (!conns.empty()) c.string_lane = conns.front()->from_lane;
  }
  if (c.string_lane < 0) {
    for (const auto& l : e0.lanes) {
      if (l.passenger) {
        c.string_lane = l.index;
        break;
      }
    }
  }
  const double needed_m = (s.virtual_vehicles + 1) * s.queue_spacing_m + 5.0;
  if (c.edges.front().length_m < needed_m) {
    throw ConfigError(f, "network.route",
                      "the route's first edge '" + e0.id + "' is " +
                          std::to_string(c.edges.front().length_m) + " m long; the string of " +
                          std::to_string(s.virtual_vehicles + 1) + " vehicles needs " +
                          std::to_string(needed_m) + " m there (start the route further upstream)");
  }

  // Demand: every edge it names must be in this network, and no id may be one of the string's.
  std::set<std::string> string_ids{"ego"};
  for (int k = 1; k <= s.virtual_vehicles; ++k) string_ids.insert(std::to_string(k));
  for (std::size_t i = 0; i < n.demand.size(); ++i) {
    const std::string key = "network.demand[" + std::to_string(i) + "]";
    DemandRefs refs;
    try {
      refs = ReadDemandRefs(n.demand[i]);
    } catch (const ConfigError& e) {
      throw ConfigError(f, key, e.what());
    }
    for (const auto& [edge, where] : refs.edges) {
      const NetEdge* e = net.Edge(edge);
      if (e == nullptr) {
        throw ConfigError(f, key,
                          n.demand[i] + ": edge '" + edge + "' of " + where + " is not in " +
                              n.sumo_net + " (a demand file for another network?)");
      }
    }
    for (const auto& id : refs.vehicle_ids) {
      if (string_ids.count(id)) {
        throw ConfigError(f, key,
                          n.demand[i] + ": vehicle id '" + id +
                              "' is one of the string's (1..N, ego); rename it");
      }
    }
  }
  return c;
}

}  // namespace ecovil::core
