#include "core/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "core/config_error.h"
#include "core/strict_yaml.h"

namespace ecovil::core {

const char* ToString(DriverKind k) {
  switch (k) {
    case DriverKind::kHuman: return "hv";
    case DriverKind::kAutomated: return "av";
    case DriverKind::kConnectedAutomated: return "cav";
  }
  return "?";
}

std::optional<DriverKind> ParseDriverKind(const std::string& s) {
  if (s == "hv") return DriverKind::kHuman;
  if (s == "av") return DriverKind::kAutomated;
  if (s == "cav") return DriverKind::kConnectedAutomated;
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
  std::vector<SignalSpec> all{start_signal};
  all.insert(all.end(), signals.begin(), signals.end());
  return all;
}

double Scenario::StartGreenTime() const {
  double g = start_signal.CycleStartAt(0.0);
  if (g < 0.0) g += start_signal.cycle_s;
  return g;
}

double Scenario::WindowEndPosition() const {
  return start_signal.position_m + 0.99 * (stop_sign_m - start_signal.position_m);
}

DriverKind Scenario::VirtualKind(int id) const {
  if (std::find(automated_ids.begin(), automated_ids.end(), id) == automated_ids.end()) {
    return DriverKind::kHuman;
  }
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

std::vector<HumanDriver> DrawHumanDrivers(const Scenario& s) {
  std::vector<HumanDriver> out;
  const HumanHeterogeneity& h = s.human_heterogeneity;
  for (int k = 1; k <= s.virtual_vehicles + 1; ++k) {
    const bool ego = k == s.virtual_vehicles + 1;
    if ((ego ? s.ego_kind : s.VirtualKind(k)) != DriverKind::kHuman) continue;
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
    out.push_back(d);
  }
  return out;
}

bool IsCavTuningName(const std::string& s) {
  return s == "auto" || s == "upstream" || s == "upstream_downstream" || s == "no_traffic" || s == "low_speed" ||
         s == "custom";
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

void CheckInterval(const std::string& file, const std::string& key, double v, double lo, double hi,
                   bool lo_open = false) {
  if (!std::isfinite(v) || v > hi || (lo_open ? v <= lo : v < lo)) {
    throw ConfigError(file, key,
                      "must be in " + std::string(lo_open ? "(" : "[") + std::to_string(lo) + ", " +
                          std::to_string(hi) + "], got " + std::to_string(v));
  }
}

void ValidateControllers(const std::string& f, const ControllersSpec& c) {
  CheckInterval(f, "controllers.av.time_headway_s", c.av_time_headway_s, 0.0, 5.0);
  CheckInterval(f, "controllers.av.accel_weight", c.av_accel_weight, 0.0, 1e6, true);
  CheckInterval(f, "controllers.av.gap_weight", c.av_gap_weight, 0.0, 1e6);
  CheckInterval(f, "controllers.av.reference_gap_m", c.av_reference_gap_m, 0.0, 50.0);
  CheckInterval(f, "controllers.av.min_gap_m", c.av_min_gap_m, 0.0, 50.0);
  if (!IsCavTuningName(c.cav_tuning)) {
    throw ConfigError(f, "controllers.cav.tuning",
                      "unknown tuning '" + c.cav_tuning +
                          "' (auto, upstream, upstream_downstream, no_traffic, low_speed or custom)");
  }
  CheckInterval(f, "controllers.cav.custom_tuning.r_des", c.cav_custom_tuning.r_des, 0.0, 1.0, true);
  CheckInterval(f, "controllers.cav.custom_tuning.dt_des_s", c.cav_custom_tuning.dt_des_s, 0.0, 120.0);
  CheckInterval(f, "controllers.cav.custom_tuning.dt_fea_s", c.cav_custom_tuning.dt_fea_s, 0.0, 120.0);
  CheckInterval(f, "controllers.cav.traffic_perception_m", c.cav_traffic_perception_m, 0.0, 1000.0);
  CheckInterval(f, "controllers.cav.time_gap_s", c.cav_time_gap_s, 0.0, 5.0);
  CheckInterval(f, "controllers.cav.standstill_gap_m", c.cav_standstill_gap_m, 0.0, 20.0);
  CheckInterval(f, "controllers.cav.stop_comfort_decel_mps2", c.cav_stop_comfort_decel_mps2, 0.5, 4.5);
  CheckInterval(f, "controllers.stop_sign_wait_s", c.stop_sign_wait_s, 0.0, 10.0);
}

void ReadControllers(StrictMap m, ControllersSpec& c, double& v2i_range_m, bool& has_range) {
  if (m.Has("v2i_range_m")) {
    v2i_range_m = m.Required<double>("v2i_range_m");
    has_range = true;
  }
  c.stop_sign_wait_s = m.Optional<double>("stop_sign_wait_s", c.stop_sign_wait_s);
  if (m.Has("av")) {
    StrictMap av = m.Map("av");
    c.av_time_headway_s = av.Optional<double>("time_headway_s", c.av_time_headway_s);
    c.av_accel_weight = av.Optional<double>("accel_weight", c.av_accel_weight);
    c.av_gap_weight = av.Optional<double>("gap_weight", c.av_gap_weight);
    c.av_reference_gap_m = av.Optional<double>("reference_gap_m", c.av_reference_gap_m);
    c.av_min_gap_m = av.Optional<double>("min_gap_m", c.av_min_gap_m);
    av.Finish();
  }
  if (m.Has("cav")) {
    StrictMap cav = m.Map("cav");
    c.cav_tuning = cav.Optional<std::string>("tuning", c.cav_tuning);
    if (!IsCavTuningName(c.cav_tuning)) {
      cav.Fail("tuning", "unknown tuning '" + c.cav_tuning +
                             "' (auto, upstream, upstream_downstream, no_traffic, low_speed or custom)");
    }
    if (cav.Has("custom_tuning")) {
      StrictMap t = cav.Map("custom_tuning");
      c.cav_custom_tuning.r_des = t.Required<double>("r_des");
      c.cav_custom_tuning.dt_des_s = t.Required<double>("dt_des_s");
      c.cav_custom_tuning.dt_fea_s = t.Required<double>("dt_fea_s");
      t.Finish();
    } else if (c.cav_tuning == "custom") {
      cav.Fail("custom_tuning", "tuning 'custom' needs custom_tuning: {r_des, dt_des_s, dt_fea_s}");
    }
    c.cav_traffic_perception_m = cav.Optional<double>("traffic_perception_m", c.cav_traffic_perception_m);
    c.cav_time_gap_s = cav.Optional<double>("time_gap_s", c.cav_time_gap_s);
    c.cav_standstill_gap_m = cav.Optional<double>("standstill_gap_m", c.cav_standstill_gap_m);
    c.cav_stop_comfort_decel_mps2 = cav.Optional<double>("stop_comfort_decel_mps2", c.cav_stop_comfort_decel_mps2);
    cav.Finish();
  }
  m.Finish();
}

SignalSpec ReadSignal(StrictMap m, double time_base_s) {
  SignalSpec s;
  s.id = m.Required<std::string>("id");
  s.position_m = m.Required<double>("position_m");
  s.cycle_s = m.Required<double>("cycle_s");
  s.green_s = m.Required<double>("green_s");
  s.amber_s = m.Required<double>("amber_s");
  s.red_s = m.Required<double>("red_s");
  s.green_onset_s = m.Required<double>("green_onset_s") + time_base_s;
  m.Finish();
  return s;
}

void CheckFinite(const std::string& file, const std::string& key, double v) {
  if (!std::isfinite(v)) throw ConfigError(file, key, "must be a finite number");
}

std::string Text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// lo <= v <= hi, finite (the stated ranges of SCENARIOS.md / scenario.h).
void CheckRange(const std::string& file, const std::string& key, double v, double lo, double hi) {
  CheckFinite(file, key, v);
  if (v < lo || v > hi) throw ConfigError(file, key, Text(v) + " outside " + Text(lo) + " .. " + Text(hi));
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

void ValidateSignal(const std::string& file, const std::string& key, const SignalSpec& s) {
  CheckRange(file, key + ".position_m", s.position_m, -kMaxAbsPosition_m, kMaxAbsPosition_m);
  CheckRange(file, key + ".green_onset_s", s.green_onset_s, -kMaxAbsOnset_s, kMaxAbsOnset_s);
  CheckName(file, key + ".id", s.id);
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
  // SUMO programs are integer milliseconds.
  for (const auto& [name, v] : durations) {
    if (std::abs(v * 1000.0 - std::round(v * 1000.0)) > 1e-6) {
      throw ConfigError(file, key + "." + name, "must be a whole number of milliseconds");
    }
  }
}

}  // namespace

void ValidateScenario(const Scenario& s) {
  const std::string& f = s.source_file;
  CheckName(f, "name", s.name);
  if (s.seed > kMaxSeed) throw ConfigError(f, "seed", std::to_string(s.seed) + " outside 0 .. 2147483647");
  if (s.step_ms <= 0 || s.step_ms > 1000) throw ConfigError(f, "step_ms", "must be in 1..1000");
  if (s.max_steps < 1 || s.max_steps > kMaxStepsLimit) {
    throw ConfigError(f, "max_steps", std::to_string(s.max_steps) + " outside 1 .. " + std::to_string(kMaxStepsLimit));
  }
  CheckRange(f, "max_duration_s", s.max_duration_s, 0.0, kMaxDuration_s);
  if (FromSeconds(s.max_duration_s) < s.step_ms) {
    throw ConfigError(f, "max_duration_s", Text(s.max_duration_s) + " s is shorter than one step (" +
                                               std::to_string(s.step_ms) + " ms)");
  }
  const std::int64_t steps = (FromSeconds(s.max_duration_s) + s.step_ms - 1) / s.step_ms;
  if (steps > s.max_steps) {
    throw ConfigError(f, "max_duration_s",
                      Text(s.max_duration_s) + " s at step_ms " + std::to_string(s.step_ms) + " is " +
                          std::to_string(steps) + " steps, more than max_steps " + std::to_string(s.max_steps) +
                          " (raise max_steps explicitly for longer runs)");
  }
  if (!(s.speed_limit_mps > 0.0 && s.speed_limit_mps < 70.0)) {
    throw ConfigError(f, "road.speed_limit_mps", "must be in (0, 70)");
  }
  CheckRange(f, "road.network_start_m", s.network_start_m, -kMaxAbsPosition_m, kMaxAbsPosition_m);
  CheckRange(f, "road.stop_sign_m", s.stop_sign_m, -kMaxAbsPosition_m, kMaxAbsPosition_m);
  CheckFinite(f, "road.after_stop_m", s.after_stop_m);
  if (!(s.after_stop_m >= 5.0)) throw ConfigError(f, "road.after_stop_m", "must be at least 5 m");
  CheckRange(f, "road.after_stop_m", s.after_stop_m, 5.0, 1000.0);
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
    std::vector<std::string> nodes{"road_start", s.start_signal.id};
    for (const auto& sig : s.signals) nodes.push_back(sig.id);
    nodes.insert(nodes.end(), {"stop_sign", "road_end"});
    std::set<std::string> edges;
    for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
      if (!edges.insert(nodes[i] + "_" + nodes[i + 1]).second) {
        throw ConfigError(f, "signals", "ids '" + nodes[i] + "' and '" + nodes[i + 1] +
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
  if (s.virtual_vehicles < 0 || s.virtual_vehicles > 100) {
    throw ConfigError(f, "traffic.virtual_vehicles", "must be in 0..100");
  }
  std::set<int> automated;
  for (int id : s.automated_ids) {
    if (id < 1 || id > s.virtual_vehicles) {
      throw ConfigError(f, "traffic.automated_ids", "id " + std::to_string(id) + " is not a virtual vehicle");
    }
    if (!automated.insert(id).second) {
      throw ConfigError(f, "traffic.automated_ids", "id " + std::to_string(id) + " listed twice");
    }
  }
  CheckRange(f, "traffic.v2i_range_m", s.v2i_range_m, 0.0, kMaxV2iRange_m);
  if (!(s.vehicle_length_m > 1.0 && s.vehicle_length_m < 20.0)) {
    throw ConfigError(f, "traffic.vehicle_length_m", "must be in (1, 20)");
  }
  if (!(s.queue_spacing_m >= s.vehicle_length_m + 0.5)) {
    throw ConfigError(f, "traffic.queue_spacing_m", "must exceed the vehicle length by at least 0.5 m");
  }
  CheckRange(f, "traffic.queue_spacing_m", s.queue_spacing_m, 0.0, 100.0);
  CheckName(f, "fuel.sumo_emission_class", s.sumo_emission_class, "/");
  if (s.output.dir.empty()) throw ConfigError(f, "output.dir", "must not be empty");
  if (s.output.dir.size() > 1024) throw ConfigError(f, "output.dir", "longer than 1024 characters");
  for (char c : s.output.dir) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f || c == ',') {
      throw ConfigError(f, "output.dir", "holds a control character or a comma (SUMO splits file lists at commas)");
    }
  }
  if (!std::isfinite(s.vil.track_offset_x_m) || !std::isfinite(s.vil.track_offset_y_m) ||
      !std::isfinite(s.vil.track_rotation_deg)) {
    throw ConfigError(f, "vil", "track transform must be finite");
  }
  CheckRange(f, "vil.track_offset_x_m", s.vil.track_offset_x_m, -1e7, 1e7);
  CheckRange(f, "vil.track_offset_y_m", s.vil.track_offset_y_m, -1e7, 1e7);
  CheckRange(f, "vil.track_rotation_deg", s.vil.track_rotation_deg, -360.0, 360.0);
  if (!(s.vil.surroundings_range_m > 0.0)) throw ConfigError(f, "vil.surroundings_range_m", "must be > 0");
  ValidateControllers(f, s.controllers);
  CheckInterval(f, "traffic.human_heterogeneity.speed_factor_sd", s.human_heterogeneity.speed_factor_sd, 0.0, 0.2);
  CheckInterval(f, "traffic.human_heterogeneity.cc0_sd_m", s.human_heterogeneity.cc0_sd_m, 0.0, 1.0);
  CheckInterval(f, "traffic.human_heterogeneity.cc1_sd_s", s.human_heterogeneity.cc1_sd_s, 0.0, 0.5);
  CheckRange(f, "vil.surroundings_range_m", s.vil.surroundings_range_m, 0.0, kMaxV2iRange_m);
}

Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = LoadYamlFile(path);
  for (const auto& o : overrides) ApplyOverride(root, o);
  StrictMap top(root, path, "");
  Scenario s;
  s.source_file = path;
  s.name = top.Required<std::string>("name");
  const long long seed = top.Required<long long>("seed");
  if (seed < 0 || seed > kMaxSeed) top.Fail("seed", std::to_string(seed) + " outside 0 .. 2147483647");
  s.seed = static_cast<std::uint32_t>(seed);
  s.step_ms = top.Optional<SimTimeMs>("step_ms", s.step_ms);
  s.max_duration_s = top.Optional<double>("max_duration_s", s.max_duration_s);
  s.max_steps = top.Optional<std::int64_t>("max_steps", s.max_steps);

  StrictMap road = top.Map("road");
  s.speed_limit_mps = road.Required<double>("speed_limit_mps");
  s.network_start_m = road.Required<double>("network_start_m");
  s.stop_sign_m = road.Required<double>("stop_sign_m");
  s.after_stop_m = road.Optional<double>("after_stop_m", s.after_stop_m);
  road.Finish();

  const double time_base_s = top.Optional<double>("signal_time_base_s", 0.0);
  CheckRange(path, "signal_time_base_s", time_base_s, -kMaxAbsOnset_s / 2, kMaxAbsOnset_s / 2);
  s.start_signal = ReadSignal(top.Map("start_signal"), time_base_s);
  for (auto& m : top.MapList("signals")) s.signals.push_back(ReadSignal(m, time_base_s));

  StrictMap traffic = top.Map("traffic");
  s.virtual_vehicles = traffic.Required<int>("virtual_vehicles");
  s.automated_ids = traffic.List<int>("automated_ids", false);
  const std::string ego = traffic.Required<std::string>("ego_controller");
  const auto kind = ParseDriverKind(ego);
  if (!kind) traffic.Fail("ego_controller", "unknown controller '" + ego + "' (hv, av or cav)");
  s.ego_kind = *kind;
  // The V2I range lives in controllers: (v2i_range_m); traffic.v2i_range_m is still read, not both.
  const bool range_in_traffic = traffic.Has("v2i_range_m");
  if (range_in_traffic) s.v2i_range_m = traffic.Required<double>("v2i_range_m");
  s.vehicle_length_m = traffic.Optional<double>("vehicle_length_m", s.vehicle_length_m);
  s.queue_spacing_m = traffic.Optional<double>("queue_spacing_m", s.queue_spacing_m);
  s.human_parameter_set = traffic.Optional<std::string>("human_parameters", s.human_parameter_set);
  if (s.human_parameter_set == "vissim") {
    s.w99 = W99Parameters::Vissim();
  } else if (s.human_parameter_set == "sumo") {
    s.w99 = W99Parameters::Sumo();
  } else {
    traffic.Fail("human_parameters", "unknown parameter set '" + s.human_parameter_set + "' (vissim or sumo)");
  }
  if (traffic.Has("human_heterogeneity")) {
    StrictMap h = traffic.Map("human_heterogeneity");
    s.human_heterogeneity.speed_factor_sd = h.Optional<double>("speed_factor_sd", s.human_heterogeneity.speed_factor_sd);
    s.human_heterogeneity.cc0_sd_m = h.Optional<double>("cc0_sd_m", s.human_heterogeneity.cc0_sd_m);
    s.human_heterogeneity.cc1_sd_s = h.Optional<double>("cc1_sd_s", s.human_heterogeneity.cc1_sd_s);
    h.Finish();
  }
  traffic.Finish();

  bool range_in_controllers = false;
  if (top.Has("controllers")) ReadControllers(top.Map("controllers"), s.controllers, s.v2i_range_m, range_in_controllers);
  if (range_in_traffic && range_in_controllers) {
    throw ConfigError(path, "controllers.v2i_range_m", "given twice (also traffic.v2i_range_m); keep one");
  }
  if (!range_in_traffic && !range_in_controllers) {
    throw ConfigError(path, "controllers.v2i_range_m", "missing required key (the V2I range of connected vehicles)");
  }

  if (top.Has("fuel")) {
    StrictMap fuel = top.Map("fuel");
    s.sumo_emission_class = fuel.Optional<std::string>("sumo_emission_class", s.sumo_emission_class);
    fuel.Finish();
  }
  if (top.Has("output")) {
    StrictMap out = top.Map("output");
    s.output.dir = out.Optional<std::string>("dir", s.output.dir);
    s.output.fcd = out.Optional<bool>("fcd", s.output.fcd);
    s.output.fcd_gzip = out.Optional<bool>("fcd_gzip", s.output.fcd_gzip);
    s.output.tripinfo = out.Optional<bool>("tripinfo", s.output.tripinfo);
    s.output.trajectories = out.Optional<bool>("trajectories", s.output.trajectories);
    s.output.plot = out.Optional<bool>("plot", s.output.plot);
    out.Finish();
  }
  if (top.Has("vil")) {
    StrictMap vil = top.Map("vil");
    s.vil.track_offset_x_m = vil.Optional<double>("track_offset_x_m", s.vil.track_offset_x_m);
    s.vil.track_offset_y_m = vil.Optional<double>("track_offset_y_m", s.vil.track_offset_y_m);
    s.vil.track_rotation_deg = vil.Optional<double>("track_rotation_deg", s.vil.track_rotation_deg);
    s.vil.surroundings_range_m = vil.Optional<double>("surroundings_range_m", s.vil.surroundings_range_m);
    vil.Finish();
  }
  top.Finish();
  ValidateScenario(s);
  return s;
}

}  // namespace ecovil::core
