#include "core/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <type_traits>

#include "core/config_error.h"
#include "core/strict_yaml.h"

namespace ecovil::core {

const char* ToString(DriverKind k) {
  switch (k) {
    case DriverKind::kHuman: return "hv";
    case DriverKind::kAutomated: return "av";
    case DriverKind::kConnectedAutomated: return "cav";
    case DriverKind::kGlosa:
      return "glosa";
    case DriverKind::kConnectedAutomatedQueue:
      return "cav-q";
    case DriverKind::kConnectedAutomatedFuel:
      return "cav-fuel";
  }
  return "?";
}

std::optional<DriverKind> ParseDriverKind(const std::string& s) {
  if (s == "hv") return DriverKind::kHuman;
  if (s == "av") return DriverKind::kAutomated;
  if (s == "cav") return DriverKind::kConnectedAutomated;
  if (s == "glosa") return DriverKind::kGlosa;
  if (s == "cav-q") return DriverKind::kConnectedAutomatedQueue;
  if (s == "cav-fuel") return DriverKind::kConnectedAutomatedFuel;
  return std::nullopt;
}

double SignalSpec::CycleStartAt(double t_s) const {
  const double k = std::floor((t_s - green_onset_s) / cycle_s);
  return green_onset_s + k * cycle_s;
}

LightState SignalSpec::StateAt(double t_s) const {
  const double into = t_s - CycleStartAt(t_s);
  if (into < green_s) return LightState::kGreen;
  if (into < green_s + amber_s) return LightState::kAmber;
  return LightState::kRed;
}

std::vector<SignalSpec> Scenario::AllSignals() const {
  if (imported) return {};
  std::vector<SignalSpec> all{start_signal};
  all.insert(all.end(), signals.begin(), signals.end());
  return all;
}

double Scenario::StartGreenTime() const {
  if (imported) return -1.0;
  double g = start_signal.CycleStartAt(0.0);
  if (g < 0.0) g += start_signal.cycle_s;
  return g;
}

double Scenario::WindowEndPosition() const {
  if (imported) {
    const CorridorDescription& c = corridor;
    if (c.signals.empty()) return c.end_m;
    const double end = c.stop_sign_m >= 0.0 ? c.stop_sign_m : c.end_m;
    return c.signals.front().position_m + 0.99 * (end - c.signals.front().position_m);
  }
  return start_signal.position_m + 0.99 * (stop_sign_m - start_signal.position_m);
}

CorridorDescription Scenario::Describe() const {
  if (!corridor.edges.empty()) return corridor;
  return imported ? DescribeImported(*this) : DescribeGenerated(*this);
}

DriverKind Scenario::VirtualKind(int id) const {
  if (std::find(automated_ids.begin(), automated_ids.end(), id) == automated_ids.end()) {
    return DriverKind::kHuman;
  }
  if (automated_controller) return *automated_controller;
  return v2i_range_m > 0.0 ? DriverKind::kConnectedAutomated : DriverKind::kAutomated;
}

namespace {

// splitmix64: a small, well-mixed generator whose output is the same on every platform (the
// standard library's distributions are not specified bit for bit).
std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Uniform01(std::uint64_t& state) {  // (0, 1)
  return (static_cast<double>(SplitMix64(state) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

// Normal(mean, sd) truncated to [lo, hi] by rejection (Box-Muller); sd = 0 gives the mean.
double TruncatedNormal(std::uint64_t& state, double mean, double sd, double lo, double hi) {
  if (!(sd > 0.0)) return std::clamp(mean, lo, hi);
  for (int i = 0; i < 64; ++i) {
    const double u1 = Uniform01(state), u2 = Uniform01(state);
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    const double x = mean + sd * z;
    if (x >= lo && x <= hi) return x;
  }
  return std::clamp(mean, lo, hi);  // practically unreachable (P < 0.05^64)
}

}  // namespace

double Scenario::QueueHeadM() const {
  if (!imported) return start_signal.position_m;
  const RouteEdge& first = corridor.edges.front();
  return first.start_m + first.length_m;
}

int Scenario::RoadLanes() const {
  if (!imported) return lanes;
  int most = 1;
  for (const auto& e : corridor.edges) most = std::max(most, e.lanes);
  return most;
}

bool Scenario::DemandVehicleHosted(const std::string& id) const {
  const double share = network.demand_automated.share;
  if (!imported || !(share > 0.0)) return false;
  std::uint64_t state = static_cast<std::uint64_t>(seed) << 32;
  for (unsigned char c : id)
    state = (state ^ c) * 0x100000001B3ull;  // the id's characters (FNV-1a)
  return Uniform01(state) < share;
}

std::vector<HumanDriver> DrawHumanDrivers(const Scenario& s) {
  std::vector<HumanDriver> out;
  const HumanHeterogeneity& h = s.human_heterogeneity;
  for (int k = 1; k <= s.virtual_vehicles + 1; ++k) {
    const bool ego = k == s.virtual_vehicles + 1;
    if (!IsHumanDriven(ego ? s.ego_kind : s.VirtualKind(k))) continue;
    // One stream per (seed, vehicle): the same id draws the same driver in every traffic case.
    std::uint64_t state = (static_cast<std::uint64_t>(s.seed) << 32) ^ static_cast<std::uint64_t>(ego ? 0xE90 : k);
    (void)SplitMix64(state);
    HumanDriver d;
    d.vehicle_id = ego ? "ego" : std::to_string(k);
    d.speed_factor = TruncatedNormal(state, 1.0, h.speed_factor_sd, 1.0 - 2.0 * h.speed_factor_sd,
                                     1.0 + 2.0 * h.speed_factor_sd);
    d.cc0_m = TruncatedNormal(state, s.w99.cc0_m, h.cc0_sd_m, std::max(0.5, s.w99.cc0_m - 2.0 * h.cc0_sd_m),
                              s.w99.cc0_m + 2.0 * h.cc0_sd_m);
    d.cc1_s = TruncatedNormal(state, s.w99.cc1_s, h.cc1_sd_s, std::max(0.3, s.w99.cc1_s - 2.0 * h.cc1_sd_s),
                              s.w99.cc1_s + 2.0 * h.cc1_sd_s);
    // After the car-following terms, from the same stream: those are unchanged by these.
    const LaneChangeParameters& lc = s.lane_change;
    d.lc_speed_gain = TruncatedNormal(state, lc.speed_gain, h.lc_speed_gain_sd,
                                      std::max(0.0, lc.speed_gain - 2.0 * h.lc_speed_gain_sd),
                                      lc.speed_gain + 2.0 * h.lc_speed_gain_sd);
    d.lc_keep_right = TruncatedNormal(state, lc.keep_right, h.lc_keep_right_sd,
                                      std::max(0.0, lc.keep_right - 2.0 * h.lc_keep_right_sd),
                                      lc.keep_right + 2.0 * h.lc_keep_right_sd);
    d.lc_cooperative = TruncatedNormal(state, lc.cooperative, h.lc_cooperative_sd,
                                       std::max(0.0, lc.cooperative - 2.0 * h.lc_cooperative_sd),
                                       std::min(1.0, lc.cooperative + 2.0 * h.lc_cooperative_sd));
    out.push_back(d);
  }
  return out;
}

namespace {

// Sets `value` at the dotted path parts[i..] below `node`, creating mappings on the way.
void SetPath(YAML::Node node, const std::vector<std::string>& parts, std::size_t i, const YAML::Node& value,
             const std::string& key) {
  if (!node.IsMap() && node.IsDefined() && !node.IsNull()) {
    throw ConfigError("--set", key, "'" + parts[i - 1] + "' is not a mapping");
  }
  if (i + 1 == parts.size()) {
    node[parts[i]] = value;
    return;
  }
  SetPath(node[parts[i]], parts, i + 1, value, key);
}

void ApplyOverride(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set", assignment, "expected key=value, e.g. controllers.av.time_headway_s=0");
  }
  const std::string key = assignment.substr(0, eq);
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (parts.back().empty()) throw ConfigError("--set", key, "empty key component");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set", key, std::string("value is not YAML: ") + e.what());
  }
  if (!root.IsMap()) throw ConfigError("--set", key, "the scenario document is not a mapping");
  SetPath(root, parts, 0, value, key);
}

void CheckFinite(const std::string& file, const std::string& key, double v) {
  if (!std::isfinite(v)) throw ConfigError(file, key, "must be a finite number");
}

std::string Text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Names that reach SUMO's XML and option parser: [A-Za-z0-9] first, then [A-Za-z0-9_.-] (plus
// '/' where `extra` says so), at most 64 characters.
void CheckName(const std::string& file, const std::string& key, const std::string& v, const char* extra = "") {
  const auto ok_char = [&](char c, bool first) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
    if (first) return false;
    return c == '_' || c == '.' || c == '-' || (c != '\0' && std::strchr(extra, c) != nullptr);
  };
  if (v.empty()) throw ConfigError(file, key, "must not be empty");
  if (v.size() > 64) throw ConfigError(file, key, "longer than 64 characters");
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!ok_char(v[i], i == 0)) {
      throw ConfigError(file, key, "'" + v + "' has a character outside [A-Za-z0-9] then [A-Za-z0-9_.-" +
                                       std::string(extra) + "]");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The field list. Every key of the scenario format is named once, below, with its presence and
// its stated range; three archives walk the list (Drake's `Serialize(Archive*)` pattern):
//   YamlReader   LoadScenario: reads each key strictly, checks its range where it was written;
//   RangeChecker ValidateScenario: checks the ranges of a Scenario built in code;
//   JsonWriter   ScenarioToJson: writes every key back (config.json's "scenario"), which the
//                loader reads back to an equal Scenario.
// Checks that relate several fields (cycle = green + amber + red, ascending signals, queue
// storage, ...) follow the field list in ValidateScenario. Adding a key is one line here.

enum class Presence {
  kRequired,
  kOptional,  // the struct's in-class default when absent
  kLegacy,    // an older place of a key that moved: still read, never written or checked
};

// What a value must satisfy: a range (numbers; `lo_open` / `hi_open` exclude the bound), a name
// reaching SUMO (strings; `extra` = characters allowed beyond [A-Za-z0-9_.-]) or one of `names`.
struct Rule {
  enum class Kind { kNone, kRange, kName, kChoice } kind = Kind::kNone;
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;
  const char* extra = "";
  const char* what = "";  // kChoice: what the value names ("tuning")
  std::vector<const char*> names;
};
Rule Range(double lo, double hi, bool lo_open, bool hi_open) {
  Rule r;
  r.kind = Rule::Kind::kRange;
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  return r;
}
Rule In(double lo, double hi) { return Range(lo, hi, false, false); }     // [lo, hi]
Rule Above(double lo, double hi) { return Range(lo, hi, true, false); }   // (lo, hi]
Rule Between(double lo, double hi) { return Range(lo, hi, true, true); }  // (lo, hi)
Rule SumoName(const char* extra = "") {
  Rule r;
  r.kind = Rule::Kind::kName;
  r.extra = extra;
  return r;
}
Rule OneOf(const char* what, std::vector<const char*> names) {
  Rule r;
  r.kind = Rule::Kind::kChoice;
  r.what = what;
  r.names = std::move(names);
  return r;
}

constexpr Presence kRequired = Presence::kRequired;
constexpr Presence kOptional = Presence::kOptional;
constexpr Presence kLegacy = Presence::kLegacy;

const std::vector<const char*> kCavTuningNames = {"auto",       "upstream",  "upstream_downstream",
                                                  "no_traffic", "low_speed", "custom"};

std::string NameList(const std::vector<const char*>& names) {  // "a, b or c"
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
  }
  return out;
}

std::string RangeText(const Rule& r, bool integral) {
  const auto num = [&](double v) {
    return integral ? std::to_string(static_cast<long long>(v)) : Text(v);
  };
  if (!r.lo_open && !r.hi_open) return num(r.lo) + " .. " + num(r.hi);
  return std::string(r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) +
         (r.hi_open ? ")" : "]");
}

template <typename T>
void CheckRule(const Rule& r, const std::string& file, const std::string& key, const T& v) {
  if constexpr (std::is_same_v<T, std::string>) {
    if (r.kind == Rule::Kind::kName) CheckName(file, key, v, r.extra);
    if (r.kind == Rule::Kind::kChoice &&
        std::none_of(r.names.begin(), r.names.end(), [&](const char* n) { return v == n; })) {
      throw ConfigError(
          file, key, "unknown " + std::string(r.what) + " '" + v + "' (" + NameList(r.names) + ")");
    }
  } else if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (r.kind != Rule::Kind::kRange) return;
    const double x = static_cast<double>(v);
    if constexpr (std::is_floating_point_v<T>) CheckFinite(file, key, x);
    if ((r.lo_open ? x <= r.lo : x < r.lo) || (r.hi_open ? x >= r.hi : x > r.hi)) {
      const std::string value =
          std::is_integral_v<T> ? std::to_string(static_cast<long long>(v)) : Text(x);
      throw ConfigError(file, key, value + " outside " + RangeText(r, std::is_integral_v<T>));
    }
  }
}

template <typename A, typename S>  // S: SignalSpec or const SignalSpec
void VisitSignal(A& a, S& s) {
  a.Field("id", s.id, kRequired, SumoName());
  a.Field("position_m", s.position_m, kRequired, In(-kMaxAbsPosition_m, kMaxAbsPosition_m));
  // The durations' checks (non-negative, at most an hour, adding up, whole ms) are in
  // ValidateSignal.
  a.Field("cycle_s", s.cycle_s, kRequired);
  a.Field("green_s", s.green_s, kRequired);
  a.Field("amber_s", s.amber_s, kRequired);
  a.Field("red_s", s.red_s, kRequired);
  a.Onset("green_onset_s", s.green_onset_s, In(-kMaxAbsOnset_s, kMaxAbsOnset_s));
}

template <typename A, typename S>  // S: Scenario or const Scenario
void VisitScenario(A& a, S& s) {
  a.Field("name", s.name, kRequired, SumoName());
  a.Field("seed", s.seed, kRequired, In(0, kMaxSeed));
  a.Field("step_ms", s.step_ms, kOptional, In(1, 1000));
  a.Field("max_duration_s", s.max_duration_s, kOptional, In(0.0, kMaxDuration_s));
  a.Field("max_steps", s.max_steps, kOptional, In(1, kMaxStepsLimit));
  // The generated road (road:, start_signal:, signals:) or a user's network (network:); which
  // one is checked in LoadScenario, and only the one in use is range-checked and written.
  if (a.Uses(false, s.imported)) {
    a.Section("road", kOptional, [&](auto& r) {
      r.Field("speed_limit_mps", s.speed_limit_mps, kRequired, Between(0.0, 70.0));
      r.Field("network_start_m", s.network_start_m, kRequired,
              In(-kMaxAbsPosition_m, kMaxAbsPosition_m));
      r.Field("stop_sign_m", s.stop_sign_m, kRequired, In(-kMaxAbsPosition_m, kMaxAbsPosition_m));
      r.Field("after_stop_m", s.after_stop_m, kOptional, In(5.0, 1000.0));
      r.Field("lanes", s.lanes, kOptional, In(1, 4));
    });
    // Added to every green onset on reading; the resolved onsets are written (and the base
    // omitted).
    a.TimeBase("signal_time_base_s", In(-kMaxAbsOnset_s / 2, kMaxAbsOnset_s / 2));
    a.Section("start_signal", kOptional, [&](auto& g) { VisitSignal(g, s.start_signal); });
    a.MapList("signals", s.signals, [](auto& g, auto& signal) { VisitSignal(g, signal); });
  }
  if (a.Uses(true, s.imported)) {
    auto& n = s.network;
    a.Section("network", kOptional, [&](auto& m) {
      m.Field("sumo_net", n.sumo_net, kRequired);
      m.List("additional", n.additional, kOptional);
      m.StringMap("tls_program", n.tls_program);
      if (m.Uses(true, !n.from_edge.empty())) {
        m.Section("route", kOptional, [&](auto& r) {
          r.Field("from_edge", n.from_edge, kRequired);
          r.Field("to_edge", n.to_edge, kRequired);
        });
      }
      if (m.Uses(true, !n.route_edges.empty())) m.List("route_edges", n.route_edges, kOptional);
      m.List("demand", n.demand, kOptional);
      m.Field("begin_s", n.begin_s, kOptional, In(0.0, kMaxDuration_s));
      m.Section("demand_automated", kOptional, [&](auto& d) {
        d.Field("share", n.demand_automated.share, kRequired, In(0.0, 1.0));
        d.Field("controller", n.demand_automated.controller, kRequired);
      });
    });
  }
  a.Section("traffic", kRequired, [&](auto& t) {
    t.Field("virtual_vehicles", s.virtual_vehicles, kRequired, In(0, 250));
    t.List("automated_ids", s.automated_ids, kOptional);
    t.Field("automated_controller", s.automated_controller,
            kOptional);  // absent or "auto": nullopt
    t.Field("ego_controller", s.ego_kind, kRequired);
    t.Field("v2i_range_m", s.v2i_range_m, kLegacy,
            In(0.0, kMaxV2iRange_m));  // now controllers.v2i_range_m
    t.Field("vehicle_length_m", s.vehicle_length_m, kOptional, Between(1.0, 20.0));
    t.Field("queue_spacing_m", s.queue_spacing_m, kOptional, In(0.0, 100.0));
    t.Field("human_parameters", s.human_parameter_set, kOptional,
            OneOf("parameter set", {"vissim", "sumo"}));
    t.Section("human_heterogeneity", kOptional, [&](auto& h) {
      h.Field("speed_factor_sd", s.human_heterogeneity.speed_factor_sd, kOptional, In(0.0, 0.2));
      h.Field("cc0_sd_m", s.human_heterogeneity.cc0_sd_m, kOptional, In(0.0, 1.0));
      h.Field("cc1_sd_s", s.human_heterogeneity.cc1_sd_s, kOptional, In(0.0, 0.5));
      h.Field("lc_speed_gain_sd", s.human_heterogeneity.lc_speed_gain_sd, kOptional, In(0.0, 2.0));
      h.Field("lc_keep_right_sd", s.human_heterogeneity.lc_keep_right_sd, kOptional, In(0.0, 2.0));
      h.Field("lc_cooperative_sd", s.human_heterogeneity.lc_cooperative_sd, kOptional,
              In(0.0, 0.5));
    });
    t.Section("lane_change", kOptional, [&](auto& l) {
      l.Field("speed_gain", s.lane_change.speed_gain, kOptional, In(0.0, 10.0));
      l.Field("keep_right", s.lane_change.keep_right, kOptional, In(0.0, 10.0));
      l.Field("cooperative", s.lane_change.cooperative, kOptional, In(0.0, 1.0));
      l.Field("min_gap_m", s.lane_change.min_gap_m, kOptional, In(0.0, 20.0));
    });
  });
  auto& c = s.controllers;
  a.Section("controllers", kOptional, [&](auto& m) {
    m.Field("v2i_range_m", s.v2i_range_m, kOptional,
            In(0.0, kMaxV2iRange_m));  // required here or in traffic
    m.Field("stop_sign_wait_s", c.stop_sign_wait_s, kOptional, In(0.0, 10.0));
    m.Field("lane_policy", c.lane_policy, kOptional, OneOf("lane policy", {"keep", "sumo"}));
    m.Section("av", kOptional, [&](auto& av) {
      av.Field("time_headway_s", c.av_time_headway_s, kOptional, In(0.0, 5.0));
      av.Field("accel_weight", c.av_accel_weight, kOptional, Above(0.0, 1e6));
      av.Field("gap_weight", c.av_gap_weight, kOptional, In(0.0, 1e6));
      av.Field("reference_gap_m", c.av_reference_gap_m, kOptional, In(0.0, 50.0));
      av.Field("min_gap_m", c.av_min_gap_m, kOptional, In(0.0, 50.0));
    });
    m.Section("cav", kOptional, [&](auto& cav) {
      cav.Field("tuning", c.cav_tuning, kOptional, OneOf("tuning", kCavTuningNames));
      cav.Section("custom_tuning", kOptional, [&](auto& t) {  // required with tuning 'custom'
        t.Field("r_des", c.cav_custom_tuning.r_des, kRequired, Above(0.0, 1.0));
        t.Field("dt_des_s", c.cav_custom_tuning.dt_des_s, kRequired, In(0.0, 120.0));
        t.Field("dt_fea_s", c.cav_custom_tuning.dt_fea_s, kRequired, In(0.0, 120.0));
      });
      cav.Field("traffic_perception_m", c.cav_traffic_perception_m, kOptional, In(0.0, 1000.0));
      cav.Field("time_gap_s", c.cav_time_gap_s, kOptional, In(0.0, 5.0));
      cav.Field("standstill_gap_m", c.cav_standstill_gap_m, kOptional, In(0.0, 20.0));
      cav.Field("stop_comfort_decel_mps2", c.cav_stop_comfort_decel_mps2, kOptional, In(0.5, 4.5));
    });
  });
  a.Section("fuel", kOptional, [&](auto& f) {
    f.Field("sumo_emission_class", s.sumo_emission_class, kOptional, SumoName("/"));
  });
  a.Section("output", kOptional, [&](auto& o) {
    o.Field("dir", s.output.dir, kOptional);  // its characters: ValidateScenario
    o.Field("fcd", s.output.fcd, kOptional);
    o.Field("fcd_gzip", s.output.fcd_gzip, kOptional);
    o.Field("tripinfo", s.output.tripinfo, kOptional);
    o.Field("trajectories", s.output.trajectories, kOptional);
    o.Field("plans", s.output.plans, kOptional);
    o.Field("plot", s.output.plot, kOptional);
  });
  a.Section("vil", kOptional, [&](auto& v) {
    v.Field("track_offset_x_m", s.vil.track_offset_x_m, kOptional, In(-1e7, 1e7));
    v.Field("track_offset_y_m", s.vil.track_offset_y_m, kOptional, In(-1e7, 1e7));
    v.Field("track_rotation_deg", s.vil.track_rotation_deg, kOptional, In(-360.0, 360.0));
    v.Field("surroundings_range_m", s.vil.surroundings_range_m, kOptional,
            Above(0.0, kMaxV2iRange_m));
    v.Field("lane_width_m", s.vil.lane_width_m, kOptional, In(2.0, 6.0));
  });
}

// Reads a YAML document strictly; each value is range-checked under the key it was written at.
class YamlReader {
 public:
  struct State {
    double time_base_s = 0.0;
    std::set<std::string> present;  // dotted keys found in the document
  };
  YamlReader(StrictMap& m, State& st) : m_(m), st_(st) {}

  template <typename T>
  void Field(const std::string& key, T& v, Presence p, const Rule& rule = {}) {
    if (p != kRequired && !m_.Has(key)) return;
    st_.present.insert(m_.KeyPath(key));
    if constexpr (std::is_same_v<T, DriverKind>) {
      const std::string name = m_.Required<std::string>(key);
      const auto kind = ParseDriverKind(name);
      if (!kind)
        m_.Fail(key, "unknown controller '" + name + "' (hv, av, cav, cav-q, cav-fuel or glosa)");
      v = *kind;
    } else if constexpr (std::is_same_v<T, std::optional<DriverKind>>) {  // automated: "auto" =
                                                                          // nullopt
      const std::string name = m_.Required<std::string>(key);
      v.reset();
      if (name != "auto") {
        const auto kind = ParseDriverKind(name);
        if (!kind || *kind == DriverKind::kHuman) {
          m_.Fail(key,
                  "unknown controller '" + name + "' (auto, av, cav, cav-q, cav-fuel or glosa)");
        }
        v = *kind;
      }
    } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      const long long x = m_.Required<long long>(key);
      CheckRule(rule, m_.file(), m_.KeyPath(key), x);
      if (x < static_cast<long long>(std::numeric_limits<T>::min()) ||
          static_cast<unsigned long long>(x) >
              static_cast<unsigned long long>(std::numeric_limits<T>::max())) {
        m_.Fail(key, std::to_string(x) + " does not fit");
      }
      v = static_cast<T>(x);
    } else {
      v = m_.Required<T>(key);
      CheckRule(rule, m_.file(), m_.KeyPath(key), v);
    }
  }
  void Onset(const std::string& key, double& v, const Rule& rule) {
    v = m_.Required<double>(key) + st_.time_base_s;
    CheckRule(rule, m_.file(), m_.KeyPath(key), v);
  }
  void TimeBase(const std::string& key, const Rule& rule) {
    if (m_.Has(key)) st_.present.insert(m_.KeyPath(key));
    st_.time_base_s = m_.Optional<double>(key, 0.0);
    CheckRule(rule, m_.file(), m_.KeyPath(key), st_.time_base_s);
  }
  template <typename F>
  void Section(const std::string& key, Presence p, F&& visit) {
    if (p != kRequired && !m_.Has(key)) return;
    st_.present.insert(m_.KeyPath(key));
    StrictMap sub = m_.Map(key);
    YamlReader r(sub, st_);
    visit(r);
    sub.Finish();
  }
  // The reader reads whichever part the document has (LoadScenario checks which).
  static bool Uses(bool, bool) { return true; }
  void StringMap(const std::string& key, std::map<std::string, std::string>& out) {
    if (!m_.Has(key)) return;
    st_.present.insert(m_.KeyPath(key));
    StrictMap sub = m_.Map(key);
    out = sub.AllStrings();
    sub.Finish();
  }
  template <typename T, typename F>
  void MapList(const std::string& key, std::vector<T>& out, F&& visit) {
    if (!m_.Has(key)) return;  // signals: required with road:, checked in LoadScenario
    st_.present.insert(m_.KeyPath(key));
    for (StrictMap& m : m_.MapList(key)) {
      T item;
      YamlReader r(m, st_);
      visit(r, item);
      m.Finish();
      out.push_back(item);
    }
  }
  template <typename T>
  void List(const std::string& key, std::vector<T>& out, Presence p) {
    out = m_.List<T>(key, p == kRequired);
  }

 private:
  StrictMap& m_;
  State& st_;
};

// Checks the stated range of every field of a Scenario (legacy places are not visited).
class RangeChecker {
 public:
  RangeChecker(const std::string& file, std::string path) : file_(file), path_(std::move(path)) {}

  template <typename T>
  void Field(const std::string& key, const T& v, Presence p, const Rule& rule = {}) {
    if constexpr (!std::is_same_v<T, std::optional<DriverKind>>) {
      if (p != kLegacy) CheckRule(rule, file_, Key(key), v);
    }
  }
  void Onset(const std::string& key, double v, const Rule& rule) {
    CheckRule(rule, file_, Key(key), v);
  }
  void TimeBase(const std::string&, const Rule&) {}
  static bool Uses(bool part, bool in_use) { return part == in_use; }
  void StringMap(const std::string&, const std::map<std::string, std::string>&) {}
  template <typename F>
  void Section(const std::string& key, Presence, F&& visit) {
    RangeChecker sub(file_, Key(key));
    visit(sub);
  }
  template <typename T, typename F>
  void MapList(const std::string& key, const std::vector<T>& items, F&& visit) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      RangeChecker sub(file_, Key(key) + "[" + std::to_string(i) + "]");
      visit(sub, items[i]);
    }
  }
  template <typename T>
  void List(const std::string&, const std::vector<T>&, Presence) {}

 private:
  std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& file_;
  std::string path_;
};

// Writes every key (optional ones with their value in force); legacy places are not written.
class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::ordered_json& j) : j_(j) {}

  template <typename T>
  void Field(const std::string& key, const T& v, Presence p, const Rule& = {}) {
    if (p == kLegacy) return;
    if constexpr (std::is_same_v<T, DriverKind>) {
      j_[key] = ToString(v);
    } else if constexpr (std::is_same_v<T, std::optional<DriverKind>>) {
      j_[key] = v ? ToString(*v) : "auto";
    } else {
      j_[key] = v;
    }
  }
  void Onset(const std::string& key, double v, const Rule&) { j_[key] = v; }
  void TimeBase(const std::string&, const Rule&) {}
  static bool Uses(bool part, bool in_use) { return part == in_use; }
  void StringMap(const std::string& key, const std::map<std::string, std::string>& v) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [k, x] : v) m[k] = x;
    j_[key] = std::move(m);
  }
  template <typename F>
  void Section(const std::string& key, Presence, F&& visit) {
    nlohmann::ordered_json sub = nlohmann::ordered_json::object();
    JsonWriter w(sub);
    visit(w);
    j_[key] = std::move(sub);
  }
  template <typename T, typename F>
  void MapList(const std::string& key, const std::vector<T>& items, F&& visit) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const T& item : items) {
      nlohmann::ordered_json one = nlohmann::ordered_json::object();
      JsonWriter w(one);
      visit(w, item);
      list.push_back(std::move(one));
    }
    j_[key] = std::move(list);
  }
  template <typename T>
  void List(const std::string& key, const std::vector<T>& v, Presence) {
    j_[key] = v;
  }

 private:
  nlohmann::ordered_json& j_;
};

// The checks of a signal that the field list cannot state: reserved ids and the durations.
void ValidateSignal(const std::string& file, const std::string& key, const SignalSpec& s) {
  for (const char* reserved : kReservedIds) {
    if (s.id == reserved) throw ConfigError(file, key + ".id", "'" + s.id + "' is reserved for the generated network");
  }
  const std::pair<const char*, double> durations[] = {
      {"cycle_s", s.cycle_s}, {"green_s", s.green_s}, {"amber_s", s.amber_s}, {"red_s", s.red_s}};
  for (const auto& [name, v] : durations) {
    CheckFinite(file, key + "." + name, v);
    if (v < 0.0) throw ConfigError(file, key + "." + name, "negative duration " + std::to_string(v));
    if (v > kMaxCycle_s) throw ConfigError(file, key + "." + name, Text(v) + " s is longer than an hour");
  }
  if (s.green_s <= 0.0) throw ConfigError(file, key + ".green_s", "green must be positive");
  if (std::abs(s.green_s + s.amber_s + s.red_s - s.cycle_s) > 1e-6) {
    throw ConfigError(file, key + ".cycle_s",
                      "cycle " + std::to_string(s.cycle_s) + " s != green + amber + red = " +
                          std::to_string(s.green_s + s.amber_s + s.red_s) + " s");
  }
  // netconvert keeps phase durations and program offsets to 10 ms (26.004 s would run as 26.00
  // s while config.json records 26.004, a 1 ms amber fails in SUMO): every duration and the green
  // onset (the offset is onset mod cycle; signal_time_base_s included) are whole 10 ms.
  const auto whole_10ms = [](double v) {
    return std::abs(v * 100.0 - std::round(v * 100.0)) <= 1e-6;
  };
  for (const auto& [name, v] : durations) {
    if (!whole_10ms(v)) {
      throw ConfigError(
          file, key + "." + name,
          Text(v) +
              " s is not a multiple of 10 ms (0.01 s), the resolution of SUMO's signal programs");
    }
  }
  if (!whole_10ms(s.green_onset_s)) {
    throw ConfigError(file, key + ".green_onset_s",
                      Text(s.green_onset_s) +
                          " s (with signal_time_base_s) is not a multiple of 10 ms (0.01 s), the "
                          "resolution of SUMO's program offsets");
  }
}

// SUMO 1.15's emission classes (its utils/emissions helpers): HBEFA3's fixed list, PHEMlight and
// PHEMlight5 classes by their data files under $SUMO_HOME/data/emissions (the ones SUMO can load),
// Energy/unknown, MMPEVEM, Zero; HBEFA2 and HBEFA4 by family only. "" when known, else the problem.
std::string EmissionClassProblem(const std::string& name) {
  static const std::set<std::string> kHbefa3 = [] {
    std::set<std::string> c = {"Bus",        "Coach",      "HDV",      "HDV_G",
                               "zero",       "LDV",        "PC",       "PC_Alternative",
                               "HDV_D_East", "LDV_G_East", "PC_G_East"};
    for (const char* f : {"HDV_D_EU", "LDV_G_EU", "LDV_D_EU", "PC_G_EU", "PC_D_EU"}) {
      for (int k = 0; k <= 6; ++k) c.insert(f + std::to_string(k));
    }
    return c;
  }();
  if (name == "Zero" || name == "Energy/unknown" || name == "MMPEVEM") return {};
  const auto slash = name.find('/');
  const std::string family = name.substr(0, slash);
  const std::string cls = slash == std::string::npos ? std::string() : name.substr(slash + 1);
  const std::string families =
      "HBEFA3/<class>, PHEMlight/<class>, PHEMlight5/<class>, HBEFA2/<class>, "
      "HBEFA4/<class>, Energy/unknown, MMPEVEM or Zero";
  if (cls.empty() || cls.find('/') != std::string::npos) {
    return "'" + name + "' is not a SUMO emission class (" + families + ")";
  }
  if (family == "HBEFA3") {
    if (kHbefa3.count(cls) > 0) return {};
    return "'" + name + "' is not one of SUMO's HBEFA3 classes (e.g. HBEFA3/PC_G_EU4)";
  }
  if (family == "PHEMlight" || family == "PHEMlight5") {
    const char* home = std::getenv("SUMO_HOME");
    const std::filesystem::path dir =
        std::filesystem::path(home != nullptr && *home != '\0' ? home : "/usr/share/sumo") /
        "data" / "emissions" / family;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) return {};  // SUMO's data not here: SUMO decides
    if (std::filesystem::is_regular_file(dir / (cls + ".PHEMLight.veh"), ec)) return {};
    std::string have;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      const std::string f = e.path().filename().string();
      const std::string suffix = ".PHEMLight.veh";
      if (f.size() > suffix.size() &&
          f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0) {
        have += (have.empty() ? "" : ", ") + family + "/" + f.substr(0, f.size() - suffix.size());
      }
    }
    return "'" + name + "': SUMO has no data for this class (" +
           (dir / (cls + ".PHEMLight.veh")).string() +
           " does not exist; available: " + (have.empty() ? "none" : have) + ")";
  }
  if (family == "HBEFA2" || family == "HBEFA4") return {};
  return "'" + name + "' is not a SUMO emission class (" + families + ")";
}

}  // namespace

bool IsCavTuningName(const std::string& s) {
  return std::any_of(kCavTuningNames.begin(), kCavTuningNames.end(),
                     [&](const char* n) { return s == n; });
}

namespace {

// The generated road's checks (road:, start_signal:, signals:).
void ValidateGeneratedRoad(const Scenario& s) {
  const std::string& f = s.source_file;
  const double route_m = s.stop_sign_m + s.after_stop_m - s.network_start_m;
  if (route_m > kMaxRoute_m) {
    throw ConfigError(f, "road.stop_sign_m", "the route is " + Text(route_m) + " m long, more than 100 km");
  }
  if (s.signals.size() > kMaxSignals) {
    throw ConfigError(f, "signals", std::to_string(s.signals.size()) + " signals, more than " +
                                        std::to_string(kMaxSignals));
  }
  ValidateSignal(f, "start_signal", s.start_signal);
  for (std::size_t i = 0; i < s.signals.size(); ++i) {
    ValidateSignal(f, "signals[" + std::to_string(i) + "]", s.signals[i]);
  }
  // Every signal id once (the start signal included); the generated edge ids must not collide.
  {
    std::set<std::string> ids{s.start_signal.id};
    for (std::size_t i = 0; i < s.signals.size(); ++i) {
      if (!ids.insert(s.signals[i].id).second) {
        throw ConfigError(f, "signals[" + std::to_string(i) + "].id", "duplicate id '" + s.signals[i].id + "'");
      }
    }
    const auto nodes = GeneratedNodes(s);
    std::set<std::string> edges;
    for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
      if (!edges.insert(GeneratedEdgeId(nodes[i], nodes[i + 1])).second) {
        throw ConfigError(f, "signals",
                          "ids '" + nodes[i].id + "' and '" + nodes[i + 1].id +
                              "' make an edge id that another pair of signals also makes");
      }
    }
  }
  const double storage_m = s.start_signal.position_m - s.network_start_m;
  const double needed_m = (s.virtual_vehicles + 1) * s.queue_spacing_m + 5.0;
  if (storage_m < needed_m) {
    throw ConfigError(f, "start_signal.position_m",
                      "queue storage before the start signal is " + std::to_string(storage_m) +
                          " m; the string needs at least " + std::to_string(needed_m) + " m");
  }
  // Signals strictly ascending, apart by a junction's length, all before the stop sign.
  constexpr double kMinSpacing_m = 20.0;
  double prev = s.start_signal.position_m;
  std::string prev_key = "start_signal";
  for (std::size_t i = 0; i < s.signals.size(); ++i) {
    const std::string key = "signals[" + std::to_string(i) + "].position_m";
    if (s.signals[i].position_m < prev + kMinSpacing_m) {
      throw ConfigError(f, key,
                        "signal '" + s.signals[i].id + "' at " + std::to_string(s.signals[i].position_m) +
                            " m overlaps or is out of order with " + prev_key + " at " +
                            std::to_string(prev) + " m (need ascending, >= 20 m apart)");
    }
    prev = s.signals[i].position_m;
    prev_key = "signal '" + s.signals[i].id + "'";
  }
  if (s.stop_sign_m < prev + kMinSpacing_m) {
    throw ConfigError(f, "road.stop_sign_m", "stop sign must lie at least 20 m after the last signal");
  }
}

}  // namespace

void ValidateScenario(const Scenario& s) {
  const std::string& f = s.source_file;
  RangeChecker ranges(f, "");
  VisitScenario(ranges, s);
  // Checks relating several fields.
  if (FromSeconds(s.max_duration_s) < s.step_ms) {
    throw ConfigError(f, "max_duration_s",
                      Text(s.max_duration_s) + " s is shorter than one step (" +
                          std::to_string(s.step_ms) + " ms)");
  }
  const std::int64_t steps = (FromSeconds(s.max_duration_s) + s.step_ms - 1) / s.step_ms;
  if (steps > s.max_steps) {
    throw ConfigError(f, "max_duration_s",
                      Text(s.max_duration_s) + " s at step_ms " + std::to_string(s.step_ms) +
                          " is " + std::to_string(steps) + " steps, more than max_steps " +
                          std::to_string(s.max_steps) +
                          " (raise max_steps explicitly for longer runs)");
  }
  if (!s.imported) ValidateGeneratedRoad(s);
  std::set<int> automated;
  for (int id : s.automated_ids) {
    if (id < 1 || id > s.virtual_vehicles) {
      throw ConfigError(f, "traffic.automated_ids", "id " + std::to_string(id) + " is not a virtual vehicle");
    }
    if (!automated.insert(id).second) {
      throw ConfigError(f, "traffic.automated_ids", "id " + std::to_string(id) + " listed twice");
    }
  }
  if (!(s.queue_spacing_m >= s.vehicle_length_m + 0.5)) {
    throw ConfigError(f, "traffic.queue_spacing_m", "must exceed the vehicle length by at least 0.5 m");
  }
  if (const std::string p = EmissionClassProblem(s.sumo_emission_class); !p.empty()) {
    throw ConfigError(f, "fuel.sumo_emission_class", p);
  }
  if (s.output.dir.empty()) throw ConfigError(f, "output.dir", "must not be empty");
  if (s.output.dir.size() > 1024) throw ConfigError(f, "output.dir", "longer than 1024 characters");
  for (char c : s.output.dir) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f || c == ',') {
      throw ConfigError(f, "output.dir", "holds a control character or a comma (SUMO splits file lists at commas)");
    }
  }
}

namespace {

// network: paths are relative to the scenario file's folder; exactly one way to give the route;
// the hosted share of the demand is an automated kind.
void ResolveNetworkPaths(const std::string& path, const std::set<std::string>& present,
                         NetworkSpec& n) {
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  const auto resolve = [&](std::string& p) {
    if (p.empty()) return;
    std::filesystem::path q(p);
    if (q.is_relative()) q = base / q;
    p = q.lexically_normal().string();
  };
  resolve(n.sumo_net);
  for (auto& a : n.additional) resolve(a);
  for (auto& d : n.demand) resolve(d);
  const bool by_ends = present.count("network.route") > 0;
  const bool by_edges = present.count("network.route_edges") > 0 || !n.route_edges.empty();
  if (by_ends == by_edges) {
    throw ConfigError(
        path, "network.route",
        by_ends
            ? "given twice (also network.route_edges); keep one"
            : "missing: give route: {from_edge: E1, to_edge: E2} or route_edges: [E1, ..., En]");
  }
  const DriverKind k = n.demand_automated.controller;
  if (k != DriverKind::kAutomated && k != DriverKind::kConnectedAutomated &&
      k != DriverKind::kConnectedAutomatedQueue && k != DriverKind::kConnectedAutomatedFuel) {
    throw ConfigError(
        path, "network.demand_automated.controller",
        std::string("'") + ToString(k) + "' is not a hosted kind (av, cav, cav-q or cav-fuel)");
  }
}

}  // namespace

Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = LoadYamlFile(path);
  for (const auto& o : overrides) ApplyOverride(root, o);
  StrictMap top(root, path, "");
  Scenario s;
  s.source_file = path;
  YamlReader::State state;
  YamlReader reader(top, state);
  VisitScenario(reader, s);
  top.Finish();
  s.w99 = s.human_parameter_set == "sumo" ? W99Parameters::Sumo() : W99Parameters::Vissim();
  if (s.controllers.cav_tuning == "custom" &&
      !state.present.count("controllers.cav.custom_tuning")) {
    throw ConfigError(path, "controllers.cav.custom_tuning",
                      "tuning 'custom' needs custom_tuning: {r_des, dt_des_s, dt_fea_s}");
  }
  // The V2I range lives in controllers: (v2i_range_m); traffic.v2i_range_m is still read, not both.
  const bool range_in_traffic = state.present.count("traffic.v2i_range_m") > 0;
  const bool range_in_controllers = state.present.count("controllers.v2i_range_m") > 0;
  if (range_in_traffic && range_in_controllers) {
    throw ConfigError(path, "controllers.v2i_range_m", "given twice (also traffic.v2i_range_m); keep one");
  }
  if (!range_in_traffic && !range_in_controllers) {
    throw ConfigError(path, "controllers.v2i_range_m", "missing required key (the V2I range of connected vehicles)");
  }
  s.imported = state.present.count("network") > 0;
  if (s.imported) {
    for (const char* key : {"road", "start_signal", "signals", "signal_time_base_s"}) {
      if (state.present.count(key)) {
        throw ConfigError(
            path, key,
            "not used with network: (the network's own road and signals replace road:, "
            "start_signal: and signals:); remove it");
      }
    }
    ResolveNetworkPaths(path, state.present, s.network);
  } else {
    for (const char* key : {"road", "start_signal", "signals"}) {
      if (!state.present.count(key)) {
        throw ConfigError(
            path, key,
            "missing required key (or a network: section for a SUMO network of your own)");
      }
    }
  }
  ValidateScenario(s);
  s.corridor = s.imported ? DescribeImported(s) : DescribeGenerated(s);
  return s;
}

std::string ScenarioToJson(const Scenario& s) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  JsonWriter writer(j);
  VisitScenario(writer, s);
  return j.dump(2);
}

namespace {

// Walks the field list for the docs (DescribeScenarioFields): type, default and rule of every key.
class DocWriter {
 public:
  DocWriter(std::vector<FieldDoc>& out, std::string section, std::string prefix)
      : out_(out), section_(std::move(section)), prefix_(std::move(prefix)) {}

  template <typename T>
  void Field(const std::string& key, const T& v, Presence p, const Rule& rule = {}) {
    std::string type, text, rule_text = RuleText(rule, std::is_integral_v<T>);
    if constexpr (std::is_same_v<T, DriverKind> || std::is_same_v<T, std::optional<DriverKind>>) {
      type = "controller";
      const bool automated = std::is_same_v<T, std::optional<DriverKind>>;
      rule_text = automated ? "`auto` \\| `av` \\| `cav` \\| `cav-q` \\| `cav-fuel` \\| `glosa`"
                            : "`hv` \\| `av` \\| `cav` \\| `cav-q` \\| `cav-fuel` \\| `glosa`";
      if constexpr (std::is_same_v<T, DriverKind>)
        text = ToString(v);
      else
        text = v ? ToString(*v) : "auto";
    } else if constexpr (std::is_same_v<T, bool>) {
      type = "true/false";
      text = v ? "true" : "false";
    } else if constexpr (std::is_integral_v<T>) {
      type = "integer";
      text = std::to_string(static_cast<long long>(v));
    } else if constexpr (std::is_floating_point_v<T>) {
      type = "number";
      text = Text(v);
    } else {
      type = "string";
      text = v;
    }
    // Two rules the field list cannot state, checked in LoadScenario: the V2I range is required in
    // one of its two places, and the hosted share of a network's demand is a hosted kind.
    if (prefix_ + key == "v2i_range_m" && section_ == "controllers") text = "required";
    if (prefix_ + key == "demand_automated.controller")
      rule_text = "`av` \\| `cav` \\| `cav-q` \\| `cav-fuel`";
    Add(key, type,
        p == kRequired ? "required"
        : p == kLegacy ? "—"
                       : text,
        rule_text, p == kLegacy);
  }
  void Onset(const std::string& key, double, const Rule& rule) {
    Add(key, "number", "required", RuleText(rule, false));
  }
  void TimeBase(const std::string& key, const Rule& rule) {
    Add(key, "number", "0", RuleText(rule, false));
  }
  static bool Uses(bool, bool) {
    return true;
  }  // both the generated road and network: are documented
  void StringMap(const std::string& key, const std::map<std::string, std::string>&) {
    Add(key, "mapping", "{}", "");
  }
  template <typename F>
  void Section(const std::string& key, Presence p, F&& visit) {
    const std::string presence = p == kRequired ? "required" : "optional";
    if (key == "start_signal") {  // a signal: its keys are those of the signal table
      Add(key, "signal", presence, "");
      return;
    }
    Add(key, "mapping", presence, "");
    DocWriter sub(out_, section_.empty() ? key : section_,
                  section_.empty() ? "" : prefix_ + key + ".");
    visit(sub);
  }
  template <typename T, typename F>
  void MapList(const std::string& key, const std::vector<T>&, F&& visit) {
    Add(key, "list of signals", "[]", "");
    DocWriter sub(out_, "signal", "");
    T item;
    visit(sub, item);
  }
  template <typename T>
  void List(const std::string& key, const std::vector<T>&, Presence p) {
    Add(key, "list", p == kRequired ? "required" : "[]", "");
  }

 private:
  static std::string RuleText(const Rule& r, bool integral) {
    switch (r.kind) {
      case Rule::Kind::kRange:
        return RangeText(r, integral);
      case Rule::Kind::kName:
        return std::string("1 .. 64 characters, [A-Za-z0-9] then [A-Za-z0-9_.-") + r.extra + "]";
      case Rule::Kind::kChoice: {
        std::string out;
        for (const char* n : r.names)
          out += std::string(out.empty() ? "" : " \\| ") + "`" + n + "`";
        return out;
      }
      case Rule::Kind::kNone:
        break;
    }
    return "";
  }
  void Add(const std::string& key, std::string type, std::string text, std::string rule,
           bool legacy = false) {
    out_.push_back(
        {section_, prefix_ + key, std::move(type), std::move(text), std::move(rule), legacy});
  }
  std::vector<FieldDoc>& out_;
  std::string section_, prefix_;
};

}  // namespace

std::vector<FieldDoc> DescribeScenarioFields() {
  std::vector<FieldDoc> out;
  DocWriter writer(out, "", "");
  const Scenario defaults;
  VisitScenario(writer, defaults);
  return out;
}

}  // namespace ecovil::core
