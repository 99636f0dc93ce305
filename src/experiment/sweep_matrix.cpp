// The matrix file (SCENARIOS.md "Experiment matrix"): strict loading, expansion into runs and the
// identity / worker arguments of one run.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "core/build_info.h"
#include "core/config_error.h"
#include "core/install_paths.h"
#include "core/strict_yaml.h"
#include "experiment/run.h"
#include "experiment/sweep.h"
#include "experiment/sweep_internal.h"

namespace ecovil::experiment {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace sweep_detail {

std::string RangeLabel(double r_m) { return ExactLabel(r_m); }

}  // namespace sweep_detail

using sweep_detail::RangeLabel;

std::string ExactLabel(double v) {
  if (!std::isfinite(v)) return std::to_string(v);  // "nan", "inf": only ever in an error message
  char buf[400];
  // Fewest decimals that read back as the same double: 300 -> "300", 1234.5678 -> "1234.5678".
  for (int decimals = 0; decimals <= 340; ++decimals) {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (s == "-0") s = "0";
  return s;
}

namespace {

bool IsName(const std::string& s) { return std::regex_match(s, std::regex("[A-Za-z0-9-]+")); }

// Keys of a YAML mapping in document order (StrictMap reads values, this lists what is there).
std::vector<std::string> KeysOf(const YAML::Node& n) {
  std::vector<std::string> keys;
  for (const auto& kv : n) keys.push_back(kv.first.as<std::string>());
  return keys;
}

// The labels of a list of ranges or shares, as run ids and runs.csv spell them.
std::vector<std::string> Labels(const std::vector<double>& values) {
  std::vector<std::string> out;
  for (double v : values) out.push_back(ExactLabel(v));
  return out;
}

ordered_json VariantsJson(const SweepMatrix& m) {
  ordered_json a = ordered_json::array();
  for (const auto& v : m.controller_variants) a.push_back({{"name", v.name}, {"overrides", v.overrides}});
  return a;
}

}  // namespace

ordered_json sweep_detail::MatrixJson(const SweepMatrix& m, const std::string& sumo_version) {
  ordered_json routes = ordered_json::array();
  for (const auto& r : m.routes) {
    RunOptions none;
    routes.push_back({{"name", r.name},
                      {"scenario_file", r.scenario_file},
                      {"scenario", ordered_json::parse(ResolvedConfigJson(
                                       r.scenario, none, sumo_version))["scenario"]},
                      // The measurement window's length, whichever producer made the corridor.
                      {"window_length_m", r.scenario.WindowEndPosition() -
                                              r.scenario.Describe().signals.front().position_m}});
  }
  ordered_json traffic = ordered_json::array();
  for (const auto& t : m.traffic) {
    // A penetration level lists the first route's ids here, every route's below.
    ordered_json level = {
        {"name", t.name},
        {"automated_ids",
         t.automated_share && !m.routes.empty()
             ? PenetrationIds(*t.automated_share, m.routes.front().scenario.virtual_vehicles)
             : t.automated_ids},
        {"controller", t.controller ? core::ToString(*t.controller) : "auto"}};
    if (t.automated_share) {
      // The ids each route ran with (PenetrationIds: evenly spaced, the same for every seed).
      ordered_json by_route = ordered_json::object();
      for (const auto& r : m.routes)
        by_route[r.name] = PenetrationIds(*t.automated_share, r.scenario.virtual_vehicles);
      level["automated_share"] = ExactLabel(*t.automated_share);
      level["automated_ids_by_route"] = by_route;
      level["automated_ids_rule"] =
          "k = round(share * N) of the N virtual vehicles, id_i = floor((i + 0.5) N / k) + 1";
    }
    traffic.push_back(level);
  }
  ordered_json egos = ordered_json::array();
  for (auto e : m.ego_controllers) egos.push_back(core::ToString(e));
  ordered_json j = {{"name", m.name},
                    {"source_file", m.source_file},
                    {"routes", routes},
                    {"traffic", traffic},
                    {"ego_controllers", egos},
                    {"v2i_ranges_m", m.v2i_ranges_m},
                    {"seeds", m.seeds},
                    {"plot_seeds", m.plot_seeds},
                    {"output_dir", m.output_dir},
                    {"controller_variants", VariantsJson(m)},
                    {"demand_automated_shares", m.demand_automated_shares},
                    {"v2i_range_labels", Labels(m.v2i_ranges_m)},
                    {"demand_automated_share_labels", Labels(m.demand_automated_shares)},
                    {"automated_shares", m.automated_shares},
                    {"automated_share_labels", Labels(m.automated_shares)},
                    {"outputs", m.compact_outputs ? "compact" : "full"},
                    {"run_key", RunKeyColumns(m)}};
  if (!m.lanes.empty())
    j["lanes"] = m.lanes;  // only with the axis: other matrices' sweep.json unchanged
  return j;
}

std::vector<std::string> RunKeyColumns(const SweepMatrix& matrix) {
  std::vector<std::string> cols;
  for (const char* c : kRunKeyColumns) {
    if (std::string(c) != "lanes" || !matrix.lanes.empty()) cols.emplace_back(c);
  }
  return cols;
}

std::vector<int> PenetrationIds(double share, int virtual_vehicles) {
  const int n = std::max(0, virtual_vehicles);
  const int k = std::clamp(static_cast<int>(std::lround(share * n)), 0, n);
  std::vector<int> ids;
  // id_i = floor((i + 0.5) N / k) + 1, in integers: (2i + 1) N / (2k) + 1.
  for (int i = 0; i < k; ++i) ids.push_back((2 * i + 1) * n / (2 * k) + 1);
  return ids;
}

std::string RunSpec::PenetrationText() const {
  if (automated_share) return ExactLabel(*automated_share);
  if (virtual_vehicles <= 0) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g",
                static_cast<double>(automated_ids.size()) / static_cast<double>(virtual_vehicles));
  return buf;
}

std::string RunSpec::RangeText() const { return v2i_range_m ? RangeLabel(*v2i_range_m) : "n/a"; }

std::string RunSpec::Id() const {
  return route + "_" + traffic + "_" + core::ToString(ego) + "_r" +
         (v2i_range_m ? RangeLabel(*v2i_range_m) : "na") + "_s" + std::to_string(seed) +
         (variant.empty() ? "" : "_" + variant) +
         (demand_automated_share ? "_share" + ExactLabel(*demand_automated_share) : "") +
         (lanes ? "_lanes" + std::to_string(*lanes) : "");
}

std::vector<std::string> RunSpec::Key() const {
  std::vector<std::string> k = {
      route,       traffic, core::ToString(ego),
      RangeText(), variant, demand_automated_share ? ExactLabel(*demand_automated_share) : ""};
  if (lanes) k.push_back(std::to_string(*lanes));  // kRunKeyColumns: lanes before the seed
  k.push_back(std::to_string(seed));
  return k;
}

namespace {

// FNV-1a 64 of a file's bytes, as hex; "missing" when it cannot be read.
std::string FileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "missing";
  std::uint64_t h = 1469598103934665603ULL;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ULL;
    }
  }
  char out[20];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace

std::string RouteInputsJson(const SweepRoute& route) {
  ordered_json j = ordered_json::object();
  j[route.scenario_file] = FileHash(route.scenario_file);
  if (route.scenario.imported) {
    const auto& n = route.scenario.network;
    j[n.sumo_net] = FileHash(n.sumo_net);
    for (const auto& f : n.additional) j[f] = FileHash(f);
    for (const auto& f : n.demand) j[f] = FileHash(f);
  }
  return j.dump();
}

std::string BinaryRevision(const std::string& executable) {
  if (!core::BuildDirty()) return core::BuildRevisionText();
  std::error_code ec;
  const std::string path = fs::canonical(executable, ec).string();
  return core::BuildRevisionText() + " binary " + FileHash(ec ? executable : path);
}

std::string RunFingerprint(const RunSpec& spec, const std::string& inputs_json,
                           const std::string& binary_revision) {
  ordered_json j = {{"revision", binary_revision},
                    {"versions",
                     {{"sumo", core::build::kSumoVersion},
                      {"cyclonedds", core::build::kCycloneDdsVersion},
                      {"ipopt", core::build::kIpoptVersion}}},
                    {"arguments", spec.WorkerArgs("<run dir>")},
                    {"inputs", ordered_json::parse(inputs_json)}};
  return j.dump(2) + "\n";
}

std::vector<std::string> RunSpec::WorkerArgs(const std::string& run_dir) const {
  std::vector<std::string> a = {"run",
                                scenario_file,
                                "--out",
                                run_dir,
                                "--seed",
                                std::to_string(seed),
                                "--ego-controller",
                                core::ToString(ego),
                                "--v2i-range",
                                RangeLabel(v2i_range_m.value_or(0.0)),
                                "--quiet"};
  if (!plot) a.push_back("--no-plot");
  if (compact_outputs) {  // SweepMatrix::compact_outputs: one trajectory record per run
    if (plot) {
      a.insert(a.end(), {"--set", "output.fcd=false"});  // trajectories.csv, which the figures read
    } else {
      a.insert(a.end(), {"--set", "output.fcd_gzip=true", "--set", "output.trajectories=false",
                         "--set", "output.plans=false"});
    }
  }
  if (automated_ids.empty()) {
    a.push_back("--no-automated");
  } else {
    a.push_back("--automated-ids");
    for (int id : automated_ids) a.push_back(std::to_string(id));
  }
  if (automated_controller) {
    a.push_back("--set");
    a.push_back(std::string("traffic.automated_controller=") +
                core::ToString(*automated_controller));
  }
  for (const auto& o : overrides) {
    a.push_back("--set");
    a.push_back(o);
  }
  if (demand_automated_share) {
    a.push_back("--set");
    a.push_back("network.demand_automated.share=" + ExactLabel(*demand_automated_share));
    a.push_back("--set");
    a.push_back(std::string("network.demand_automated.controller=") +
                core::ToString(demand_automated_controller));
  }
  if (lanes) {
    a.push_back("--set");
    a.push_back("road.lanes=" + std::to_string(*lanes));
  }
  return a;
}

bool RangeMatters(core::DriverKind ego, const TrafficLevel& traffic) {
  return core::IsConnected(ego) || ego == core::DriverKind::kGlosa ||
         !traffic.automated_ids.empty();
}

SweepMatrix LoadSweepMatrix(const std::string& path) {
  const YAML::Node root = core::LoadYamlFile(path);
  core::StrictMap m(root, path, "");
  SweepMatrix out;
  out.source_file = path;
  out.name = m.Required<std::string>("name");
  const fs::path base = fs::absolute(fs::path(path)).parent_path();

  // routes: name -> scenario file (relative to this file)
  {
    const YAML::Node rn = root["routes"];
    core::StrictMap routes = m.Map("routes");
    const auto keys = KeysOf(rn);
    if (keys.empty()) m.Fail("routes", "needs at least one route");
    for (const auto& name : keys) {
      if (!IsName(name)) routes.Fail(name, "route names use letters, digits and '-' only");
      SweepRoute r;
      r.name = name;
      const std::string file = routes.Required<std::string>(name);
      // error_code overload: a name too long for the file system (found by fuzz_matrix) is a
      // configuration error, not a filesystem_error escaping the loader.
      std::error_code ec;
      r.scenario_file =
          fs::weakly_canonical(fs::path(file).is_absolute() ? fs::path(file) : base / file, ec)
              .string();
      if (ec) routes.Fail(name, "scenario path '" + file + "': " + ec.message());
      try {
        r.scenario = core::LoadScenario(r.scenario_file);
      } catch (const core::ConfigError& e) {
        routes.Fail(name, std::string("scenario does not load: ") + e.what());
      }
      out.routes.push_back(std::move(r));
    }
    routes.Finish();
  }

  // traffic: name -> automated ids ([] for all human)
  {
    const YAML::Node tn = root["traffic"];
    core::StrictMap traffic = m.Map("traffic");
    const auto keys = KeysOf(tn);
    if (keys.empty()) m.Fail("traffic", "needs at least one traffic level");
    for (const auto& name : keys) {
      if (!IsName(name)) traffic.Fail(name, "traffic level names use letters, digits and '-' only");
      TrafficLevel t;
      t.name = name;
      // name: {vehicles: [..], controller: auto|av|cav|cav-q|cav-fuel|glosa}
      if (tn[name].IsMap()) {
        core::StrictMap level = traffic.Map(name);
        t.automated_ids = level.List<int>("vehicles", true);
        const std::string c = level.Optional<std::string>("controller", "auto");
        if (c != "auto") {
          const auto k = core::ParseDriverKind(c);
          if (!k || *k == core::DriverKind::kHuman)
            level.Fail("controller",
                       "unknown controller '" + c + "' (auto, av, cav, cav-q, cav-fuel or glosa)");
          t.controller = *k;
        }
        level.Finish();
      } else {
        t.automated_ids = traffic.List<int>(name, true);
      }
      std::set<int> seen;
      for (int id : t.automated_ids) {
        for (const auto& r : out.routes) {
          if (id < 1 || id > r.scenario.virtual_vehicles) {
            traffic.Fail(name, "automated id " + std::to_string(id) + " outside 1.." +
                                   std::to_string(r.scenario.virtual_vehicles) + " (route " +
                                   r.name + ")");
          }
        }
        if (!seen.insert(id).second)
          traffic.Fail(name, "automated id " + std::to_string(id) + " listed twice");
      }
      out.traffic.push_back(std::move(t));
    }
    traffic.Finish();
  }

  // automated_share: [0, 0.1, 0.3] (penetration: traffic levels "pen<share>", ids PenetrationIds)
  if (m.Has("automated_share")) {
    out.automated_shares = m.List<double>("automated_share", true);
    if (out.automated_shares.empty())
      m.Fail("automated_share", "needs at least one share (or leave the key out)");
    for (std::size_t i = 0; i < out.automated_shares.size(); ++i) {
      const double a = out.automated_shares[i];
      if (!std::isfinite(a) || a < 0.0 || a > 1.0)
        m.Fail("automated_share", "share " + ExactLabel(a) + " outside 0..1");
      for (std::size_t j = 0; j < i; ++j) {
        if (out.automated_shares[j] == a)
          m.Fail("automated_share", "share " + ExactLabel(a) + " listed twice");
        for (const auto& r : out.routes) {
          const int n = r.scenario.virtual_vehicles;
          if (PenetrationIds(out.automated_shares[j], n) == PenetrationIds(a, n)) {
            m.Fail("automated_share",
                   "shares " + ExactLabel(out.automated_shares[j]) + " and " + ExactLabel(a) +
                       " automate the same " + std::to_string(PenetrationIds(a, n).size()) +
                       " of route " + r.name + "'s " + std::to_string(n) + " virtual vehicles");
          }
        }
      }
      TrafficLevel t;
      t.name = "pen" + ExactLabel(a);
      t.automated_share = a;
      for (const auto& other : out.traffic) {
        if (other.name == t.name)
          m.Fail("automated_share", "level name " + t.name + " is also a traffic level's name");
      }
      out.traffic.push_back(std::move(t));
    }
  }

  for (const auto& e : m.List<std::string>("ego_controllers", true)) {
    const auto k = core::ParseDriverKind(e);
    if (!k)
      m.Fail("ego_controllers",
             "unknown controller '" + e + "' (hv, av, cav, cav-q, cav-fuel or glosa)");
    if (std::find(out.ego_controllers.begin(), out.ego_controllers.end(), *k) !=
        out.ego_controllers.end()) {
      m.Fail("ego_controllers", "'" + e + "' listed twice");
    }
    out.ego_controllers.push_back(*k);
  }
  if (out.ego_controllers.empty()) m.Fail("ego_controllers", "needs at least one controller");

  out.v2i_ranges_m = m.List<double>("v2i_ranges_m", true);
  if (out.v2i_ranges_m.empty()) m.Fail("v2i_ranges_m", "needs at least one range");
  for (std::size_t i = 0; i < out.v2i_ranges_m.size(); ++i) {
    const double r = out.v2i_ranges_m[i];
    if (!std::isfinite(r) || r < 0.0 || r > 10000.0)
      m.Fail("v2i_ranges_m", "range " + RangeLabel(r) + " m outside 0..10000");
    for (std::size_t j = 0; j < i; ++j) {
      if (out.v2i_ranges_m[j] == r)
        m.Fail("v2i_ranges_m", "range " + RangeLabel(r) + " listed twice");
    }
  }

  auto seeds_of = [&](const std::string& key, bool required) {
    std::vector<std::uint32_t> seeds;
    for (long long s : m.List<long long>(key, required)) {
      if (s < 0 || s > 2147483647LL)
        m.Fail(key, "seed " + std::to_string(s) + " outside 0..2147483647");
      if (std::find(seeds.begin(), seeds.end(), static_cast<std::uint32_t>(s)) != seeds.end()) {
        m.Fail(key, "seed " + std::to_string(s) + " listed twice");
      }
      seeds.push_back(static_cast<std::uint32_t>(s));
    }
    return seeds;
  };
  out.seeds = seeds_of("seeds", true);
  if (out.seeds.empty()) m.Fail("seeds", "needs at least one seed");
  out.plot_seeds = seeds_of("plot_seeds", false);

  // controller_variants: name -> {dotted controllers key: value}
  if (m.Has("controller_variants")) {
    const YAML::Node vn = root["controller_variants"];
    core::StrictMap variants = m.Map("controller_variants");
    const auto names = KeysOf(vn);
    if (names.empty()) m.Fail("controller_variants", "needs at least one variant (or leave the key out)");
    for (const auto& name : names) {
      if (!IsName(name)) variants.Fail(name, "variant names use letters, digits and '-' only");
      const YAML::Node body = vn[name];
      if (!body.IsMap()) variants.Fail(name, "expected a mapping of controllers keys, e.g. {av.time_headway_s: 0}");
      core::StrictMap fields = variants.Map(name);
      ControllerVariant v;
      v.name = name;
      for (const auto& key : KeysOf(body)) {
        const std::string value = fields.Required<std::string>(key);
        v.overrides.push_back("controllers." + key + "=" + value);
      }
      fields.Finish();
      for (const auto& r : out.routes) {
        try {
          (void)core::LoadScenario(r.scenario_file, v.overrides);
        } catch (const core::ConfigError& e) {
          variants.Fail(name, "does not apply to route " + r.name + ": " + e.what());
        }
      }
      out.controller_variants.push_back(std::move(v));
    }
    variants.Finish();
  }
  // demand_automated_share: [0, 0.1, ..] (imported corridors: a share of the network's own demand
  // hosted as automated vehicles, network.demand_automated)
  if (m.Has("demand_automated_share")) {
    out.demand_automated_shares = m.List<double>("demand_automated_share", true);
    if (out.demand_automated_shares.empty())
      m.Fail("demand_automated_share", "needs at least one share (or leave the key out)");
    for (std::size_t i = 0; i < out.demand_automated_shares.size(); ++i) {
      const double a = out.demand_automated_shares[i];
      if (!std::isfinite(a) || a < 0.0 || a > 1.0)
        m.Fail("demand_automated_share", "share " + ExactLabel(a) + " outside 0..1");
      for (std::size_t j = 0; j < i; ++j) {
        if (out.demand_automated_shares[j] == a)
          m.Fail("demand_automated_share", "share " + ExactLabel(a) + " listed twice");
      }
    }
    for (const auto& r : out.routes) {
      if (!r.scenario.imported) {
        m.Fail("demand_automated_share",
               "route " + r.name +
                   " is a generated corridor (no network: section); the share axis needs "
                   "imported corridors with demand");
      }
      if (r.scenario.network.demand.empty()) {
        m.Fail("demand_automated_share",
               "route " + r.name + " has no network.demand: there is no demand to host");
      }
      for (double a : out.demand_automated_shares) {
        try {
          (void)core::LoadScenario(
              r.scenario_file,
              {"network.demand_automated.share=" + ExactLabel(a),
               std::string("network.demand_automated.controller=") +
                   core::ToString(r.scenario.network.demand_automated.controller)});
        } catch (const core::ConfigError& e) {
          m.Fail("demand_automated_share",
                 "share " + ExactLabel(a) + " does not apply to route " + r.name + ": " + e.what());
        }
      }
    }
  }
  // lanes: [1, 2] (generated corridors: road.lanes of each run)
  if (m.Has("lanes")) {
    out.lanes = m.List<int>("lanes", true);
    if (out.lanes.empty()) m.Fail("lanes", "needs at least one lane count (or leave the key out)");
    for (std::size_t i = 0; i < out.lanes.size(); ++i) {
      const int n = out.lanes[i];
      if (n < 1 || n > 4) m.Fail("lanes", std::to_string(n) + " lanes outside 1..4");
      for (std::size_t j = 0; j < i; ++j) {
        if (out.lanes[j] == n) m.Fail("lanes", std::to_string(n) + " lanes listed twice");
      }
    }
    for (const auto& r : out.routes) {
      if (r.scenario.imported) {
        m.Fail("lanes", "route " + r.name +
                            " is an imported corridor (network: section): its lanes come from the "
                            "network (" +
                            std::to_string(r.scenario.RoadLanes()) +
                            " on its route); the lanes axis applies to generated corridors only");
      }
      for (int n : out.lanes) {
        try {
          (void)core::LoadScenario(r.scenario_file, {"road.lanes=" + std::to_string(n)});
        } catch (const core::ConfigError& e) {
          m.Fail("lanes",
                 std::to_string(n) + " lanes do not apply to route " + r.name + ": " + e.what());
        }
      }
    }
  }
  {
    const std::string outputs = m.Optional<std::string>("outputs", "compact");
    if (outputs != "compact" && outputs != "full")
      m.Fail("outputs", "unknown value '" + outputs + "' (compact or full)");
    out.compact_outputs = outputs == "compact";
  }
  out.output_dir = m.Required<std::string>("output_dir");
  if (out.output_dir.empty()) m.Fail("output_dir", "must not be empty");
  m.Finish();
  // An upper bound of ExpandMatrix's size, checked before anything is expanded.
  const double runs =
      static_cast<double>(out.routes.size()) * static_cast<double>(out.traffic.size()) *
      static_cast<double>(out.ego_controllers.size()) *
      static_cast<double>(out.v2i_ranges_m.size()) * static_cast<double>(out.seeds.size()) *
      static_cast<double>(std::max<std::size_t>(1, out.controller_variants.size())) *
      static_cast<double>(std::max<std::size_t>(1, out.demand_automated_shares.size())) *
      static_cast<double>(std::max<std::size_t>(1, out.lanes.size()));
  if (runs > static_cast<double>(kMaxMatrixRuns)) {
    m.Fail("seeds",
           "the matrix has up to " + RangeLabel(runs) +
               " runs (routes x traffic x egos x ranges x seeds x variants x shares x lanes), "
               "more than " +
               std::to_string(kMaxMatrixRuns));
  }
  return out;
}

std::vector<RunSpec> ExpandMatrix(const SweepMatrix& m) {
  std::vector<std::optional<double>> shares;
  for (double a : m.demand_automated_shares) shares.emplace_back(a);
  if (shares.empty()) shares.emplace_back(std::nullopt);  // the scenarios' own share
  std::vector<std::optional<int>> lane_counts;
  for (int n : m.lanes) lane_counts.emplace_back(n);
  if (lane_counts.empty()) lane_counts.emplace_back(std::nullopt);  // the scenarios' own lanes
  std::vector<RunSpec> runs;
  for (const auto& route : m.routes) {
    const core::DriverKind hosted = route.scenario.network.demand_automated.controller;
    for (const auto& lanes : lane_counts) {
      for (const auto& level : m.traffic) {
        TrafficLevel traffic = level;  // a penetration level's ids are the route's
        if (level.automated_share)
          traffic.automated_ids =
              PenetrationIds(*level.automated_share, route.scenario.virtual_vehicles);
        for (const auto ego : m.ego_controllers) {
          for (const auto& share : shares) {
            // Hosted demand vehicles are automated; connected ones make the range matter too.
            const bool hosting = share && *share > 0.0;
            std::vector<std::optional<double>> ranges;
            if (RangeMatters(ego, traffic) || (hosting && core::IsConnected(hosted))) {
              for (double r : m.v2i_ranges_m) ranges.emplace_back(r);
            } else {
              ranges.emplace_back(std::nullopt);  // runs once, range n/a
            }
            // Controller variants matter only with an automated vehicle present.
            std::vector<const ControllerVariant*> variants;
            const bool automated =
                !core::IsHumanDriven(ego) || !traffic.automated_ids.empty() || hosting;
            if (m.controller_variants.empty()) {
              variants.push_back(nullptr);
            } else if (!automated) {
              variants.push_back(&m.controller_variants.front());
            } else {
              for (const auto& v : m.controller_variants) variants.push_back(&v);
            }
            for (const auto& range : ranges) {
              for (const ControllerVariant* variant : variants) {
                for (auto seed : m.seeds) {
                  RunSpec s;
                  if (variant != nullptr) {
                    s.variant = variant->name;
                    s.overrides = variant->overrides;
                  }
                  s.route = route.name;
                  s.scenario_file = route.scenario_file;
                  s.traffic = traffic.name;
                  s.automated_ids = traffic.automated_ids;
                  s.automated_controller = traffic.controller;
                  s.automated_share = traffic.automated_share;
                  s.virtual_vehicles = route.scenario.virtual_vehicles;
                  s.compact_outputs = m.compact_outputs;
                  s.ego = ego;
                  s.v2i_range_m = range;
                  s.seed = seed;
                  s.demand_automated_share = share;
                  s.demand_automated_controller = hosted;
                  s.lanes = lanes;
                  s.plot = std::find(m.plot_seeds.begin(), m.plot_seeds.end(), seed) !=
                           m.plot_seeds.end();
                  runs.push_back(std::move(s));
                }
              }
            }
          }
        }
      }
    }
  }
  return runs;
}

}  // namespace ecovil::experiment
