#include "core/sumo_net.h"

#include <expat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "core/config_error.h"

namespace ecovil::core {

namespace {

using Attrs = std::map<std::string, std::string>;
using StartHandler = std::function<void(const std::string& element, const Attrs& attrs)>;

struct ParseContext {
  StartHandler on_start;
  std::string error;  // set by a handler: stops the parse
  XML_Parser parser = nullptr;
};

void XMLCALL OnStart(void* user, const XML_Char* name, const XML_Char** atts) {
  auto* ctx = static_cast<ParseContext*>(user);
  if (!ctx->error.empty()) return;
  Attrs a;
  for (int i = 0; atts[i] != nullptr && atts[i + 1] != nullptr; i += 2) a[atts[i]] = atts[i + 1];
  try {
    ctx->on_start(name, a);
  } catch (const std::exception& e) {
    ctx->error = std::string(e.what()) + " (line " +
                 std::to_string(XML_GetCurrentLineNumber(ctx->parser)) + ")";
    XML_StopParser(ctx->parser, XML_FALSE);
  }
}

// Streams `path` through expat; `what` names the kind of file in errors ("network").
void ParseXml(const std::string& path, const std::string& what, const StartHandler& on_start) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec == std::errc::too_many_symbolic_link_levels) {
    throw ConfigError(path, "",
                      what + " file: a symbolic link loop (too many levels of symbolic links)");
  }
  if (ec || !fs::exists(st)) throw ConfigError(path, "", what + " file does not exist");
  if (!fs::is_regular_file(st)) throw ConfigError(path, "", what + " file is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ConfigError(path, "", "cannot open the " + what + " file: " + std::strerror(errno));
  if (path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0) {
    throw ConfigError(path, "", "compressed " + what + " files are not read; unpack it (gunzip)");
  }
  ParseContext ctx;
  ctx.on_start = on_start;
  XML_Parser p = XML_ParserCreate(nullptr);
  if (p == nullptr) throw std::bad_alloc();
  ctx.parser = p;
  XML_SetUserData(p, &ctx);
  XML_SetStartElementHandler(p, OnStart);
  std::vector<char> buf(1 << 16);
  bool ok = true;
  std::string err;
  while (ok) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const auto n = in.gcount();
    const bool last = n < static_cast<std::streamsize>(buf.size());
    if (XML_Parse(p, buf.data(), static_cast<int>(n), last ? XML_TRUE : XML_FALSE) ==
        XML_STATUS_ERROR) {
      ok = false;
      if (ctx.error.empty()) {
        err = std::string("not a well-formed XML file: ") + XML_ErrorString(XML_GetErrorCode(p)) +
              " at line " + std::to_string(XML_GetCurrentLineNumber(p));
      }
    }
    if (last) break;
  }
  XML_ParserFree(p);
  if (!ctx.error.empty()) throw ConfigError(path, "", ctx.error);
  if (!ok) throw ConfigError(path, "", err);
}

std::string Get(const Attrs& a, const char* key) {
  const auto it = a.find(key);
  return it == a.end() ? std::string() : it->second;
}

double Number(const Attrs& a, const char* key, const std::string& element, double fallback) {
  const auto it = a.find(key);
  if (it == a.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v)) {
    throw std::runtime_error(element + " attribute " + key + "='" + it->second +
                             "' is not a number");
  }
  return v;
}

int Integer(const Attrs& a, const char* key, const std::string& element, int fallback) {
  const double v = Number(a, key, element, fallback);
  if (!(std::abs(v) <= 1e9) || v != std::floor(v)) {
    throw std::runtime_error(element + " attribute " + key + " is not an integer");
  }
  return static_cast<int>(v);
}

bool ListHas(const std::string& list, const char* word) {
  std::istringstream in(list);
  std::string w;
  while (in >> w) {
    if (w == word) return true;
  }
  return false;
}

// Passenger cars may use a lane with these allow / disallow lists (SUMO's vClass rules).
bool PassengerAllowed(const Attrs& a) {
  const std::string allow = Get(a, "allow"), disallow = Get(a, "disallow");
  if (!allow.empty()) return ListHas(allow, "all") || ListHas(allow, "passenger");
  if (!disallow.empty()) return !(ListHas(disallow, "all") || ListHas(disallow, "passenger"));
  return true;
}

// The program-collecting part shared by the network and additional files.
class ProgramReader {
 public:
  ProgramReader(SumoNet& net, std::string file) : net_(net), file_(std::move(file)) {}
  bool Handle(const std::string& el, const Attrs& a) {
    if (el == "tlLogic") {
      NetProgram p;
      p.tls_id = Get(a, "id");
      p.program_id = Get(a, "programID");
      p.type = Get(a, "type");
      if (p.type.empty()) p.type = "static";
      p.offset_s = Number(a, "offset", "tlLogic", 0.0);
      p.file = file_;
      if (p.tls_id.empty()) throw std::runtime_error("tlLogic without an id");
      net_.programs.push_back(std::move(p));
      open_ = true;
      return true;
    }
    if (el == "phase" && open_ && !net_.programs.empty()) {
      NetPhase ph;
      ph.duration_s = Number(a, "duration", "phase", -1.0);
      if (!(ph.duration_s > 0.0)) {
        throw std::runtime_error("phase of tlLogic '" + net_.programs.back().tls_id +
                                 "' has no positive duration");
      }
      ph.min_dur_s = Number(a, "minDur", "phase", -1.0);
      ph.max_dur_s = Number(a, "maxDur", "phase", -1.0);
      ph.state = Get(a, "state");
      net_.programs.back().phases.push_back(std::move(ph));
      return true;
    }
    if (el != "param" && el != "condition" && el != "assignment" && el != "function") open_ = false;
    return false;
  }

 private:
  SumoNet& net_;
  std::string file_;
  bool open_ = false;
};

}  // namespace

bool NetProgram::Actuated() const {
  for (const auto& ph : phases) {
    const double lo = ph.min_dur_s < 0.0 ? ph.duration_s : ph.min_dur_s;
    const double hi = ph.max_dur_s < 0.0 ? ph.duration_s : ph.max_dur_s;
    if (lo != hi) return true;
  }
  return type == "actuated" || type == "delay_based" || type == "NEMA";
}

const NetEdge* SumoNet::Edge(const std::string& id) const {
  const auto it = edges.find(id);
  return it == edges.end() ? nullptr : &it->second;
}

const NetLane* SumoNet::Lane(const std::string& lane_id) const {
  const auto us = lane_id.rfind('_');
  if (us == std::string::npos) return nullptr;
  const NetEdge* e = Edge(lane_id.substr(0, us));
  if (e == nullptr) return nullptr;
  for (const auto& l : e->lanes) {
    if (l.id == lane_id) return &l;
  }
  return nullptr;
}

const NetProgram* SumoNet::StartProgram(const std::string& tls_id) const {
  const NetProgram* last = nullptr;
  for (const auto& p : programs) {
    if (p.tls_id == tls_id) last = &p;
  }
  return last;
}

const NetProgram* SumoNet::Program(const std::string& tls_id, const std::string& program_id) const {
  const NetProgram* found = nullptr;
  for (const auto& p : programs) {
    if (p.tls_id == tls_id && p.program_id == program_id) found = &p;
  }
  return found;
}

SumoNet ReadSumoNet(const std::string& path) {
  SumoNet net;
  net.file = path;
  bool saw_net = false;
  NetEdge* edge = nullptr;
  ProgramReader programs(net, path);
  ParseXml(path, "network", [&](const std::string& el, const Attrs& a) {
    if (el == "net") {
      saw_net = true;
      return;
    }
    if (!saw_net)
      throw std::runtime_error("not a SUMO network: the root element is <" + el + ">, not <net>");
    if (programs.Handle(el, a)) {
      edge = nullptr;
      return;
    }
    if (el == "edge") {
      NetEdge e;
      e.id = Get(a, "id");
      if (e.id.empty()) throw std::runtime_error("edge without an id");
      e.from = Get(a, "from");
      e.to = Get(a, "to");
      e.internal = Get(a, "function") == "internal";
      auto [it, fresh] = net.edges.emplace(e.id, std::move(e));
      if (!fresh) throw std::runtime_error("edge '" + it->first + "' defined twice");
      edge = &it->second;
      return;
    }
    if (el == "lane" && edge != nullptr) {
      NetLane l;
      l.id = Get(a, "id");
      l.index = Integer(a, "index", "lane", static_cast<int>(edge->lanes.size()));
      l.length_m = Number(a, "length", "lane", 0.0);
      l.speed_mps = Number(a, "speed", "lane", 13.89);
      l.passenger = PassengerAllowed(a);
      edge->lanes.push_back(std::move(l));
      return;
    }
    if (el == "stopOffset" || el == "param" || el == "neigh") return;
    edge = nullptr;
    if (el == "junction") {
      net.junction_type[Get(a, "id")] = Get(a, "type");
    } else if (el == "connection") {
      NetConnection c;
      c.from = Get(a, "from");
      c.to = Get(a, "to");
      c.from_lane = Integer(a, "fromLane", "connection", 0);
      c.to_lane = Integer(a, "toLane", "connection", 0);
      c.via = Get(a, "via");
      c.tl = Get(a, "tl");
      c.link_index = Integer(a, "linkIndex", "connection", -1);
      net.connections.push_back(std::move(c));
    }
  });
  if (!saw_net) throw ConfigError(path, "", "not a SUMO network (no <net> element)");
  return net;
}

void ReadAdditionalPrograms(const std::string& path, SumoNet& net) {
  ProgramReader programs(net, path);
  ParseXml(path, "additional",
           [&](const std::string& el, const Attrs& a) { programs.Handle(el, a); });
}

DemandRefs ReadDemandRefs(const std::string& path) {
  DemandRefs out;
  const auto add_edges = [&](const std::string& list, const std::string& where) {
    std::istringstream in(list);
    std::string e;
    while (in >> e) out.edges.emplace_back(e, where);
  };
  ParseXml(path, "demand", [&](const std::string& el, const Attrs& a) {
    const bool vehicle_like = el == "vehicle" || el == "trip" || el == "flow";
    if (vehicle_like) {
      ++out.vehicles;
      out.vehicle_ids.push_back(Get(a, "id"));
    }
    if (vehicle_like || el == "route") {
      const std::string where = "<" + el + " id='" + Get(a, "id") + "'>";
      for (const char* key : {"from", "to"}) {
        const std::string e = Get(a, key);
        if (!e.empty()) out.edges.emplace_back(e, where);
      }
      add_edges(Get(a, "via"), where);
      add_edges(Get(a, "edges"), where);
    }
  });
  return out;
}

TripTotals ReadTripTotals(const std::string& path, const std::vector<std::string>& exclude,
                          const std::vector<std::string>& hosted) {
  const std::set<std::string> skip(exclude.begin(), exclude.end());
  const std::set<std::string> host(hosted.begin(), hosted.end());
  TripTotals t;
  bool counting = false, is_hosted = false;
  ParseXml(path, "tripinfo", [&](const std::string& el, const Attrs& a) {
    if (el == "tripinfo") {
      const std::string id = Get(a, "id");
      counting = !skip.count(id);
      if (!counting) return;
      is_hosted = host.count(id) > 0;
      ++t.vehicles;
      const double len = Number(a, "routeLength", "tripinfo", 0.0),
                   dur = Number(a, "duration", "tripinfo", 0.0);
      t.distance_m += len;
      t.duration_s += dur;
      t.time_loss_s += Number(a, "timeLoss", "tripinfo", 0.0);
      if (is_hosted) {
        ++t.hosted;
        t.hosted_distance_m += len;
        t.hosted_duration_s += dur;
      }
    } else if (el == "emissions" && counting) {
      const double g = Number(a, "fuel_abs", "emissions", 0.0) * 1e-3;
      t.fuel_g += g;
      if (is_hosted) t.hosted_fuel_g += g;
      counting = false;
    }
  });
  return t;
}

}  // namespace ecovil::core
