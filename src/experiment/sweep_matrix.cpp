// The matrix file (SCENARIOS.md "Experiment matrix"): strict loading, expansion into runs and the
// identity / worker arguments of one run.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>
#include <set>

#include "core/config_error.h"
#include "core/strict_yaml.h"
#include "experiment/run.h"
#include "experiment/sweep.h"
#include "experiment/sweep_internal.h"

namespace ecovil::experiment {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace sweep_detail {

std::string RangeLabel(double r_m) {
  char buf[32];
  if (r_m == std::floor(r_m))
    std::snprintf(buf, sizeof buf, "%.0f", r_m);
  else
    std::snprintf(buf, sizeof buf, "%g", r_m);
  return buf;
}

}  // namespace sweep_detail

using sweep_detail::RangeLabel;

namespace {

bool IsName(const std::string& s) { return std::regex_match(s, std::regex("[A-Za-z0-9-]+")); }

// Keys of a YAML mapping in document order (StrictMap reads values, this lists what is there).
std::vector<std::string> KeysOf(const YAML::Node& n) {
  std::vector<std::string> keys;
  for (const auto& kv : n) keys.push_back(kv.first.as<std::string>());
  return keys;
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
  for (const auto& t : m.traffic)
    traffic.push_back({{"name", t.name},
                       {"automated_ids", t.automated_ids},
                       {"controller", t.controller ? core::ToString(*t.controller) : "auto"}});
  ordered_json egos = ordered_json::array();
  for (auto e : m.ego_controllers) egos.push_back(core::ToString(e));
  return {{"name", m.name},     {"source_file", m.source_file}, {"routes", routes},
          {"traffic", traffic}, {"ego_controllers", egos},      {"v2i_ranges_m", m.v2i_ranges_m},
          {"seeds", m.seeds},   {"plot_seeds", m.plot_seeds},   {"output_dir", m.output_dir},
          {"controller_variants", VariantsJson(m)}};
}

std::string RunSpec::RangeText() const { return v2i_range_m ? RangeLabel(*v2i_range_m) : "n/a"; }

std::string RunSpec::Id() const {
  return route + "_" + traffic + "_" + core::ToString(ego) + "_r" +
         (v2i_range_m ? RangeLabel(*v2i_range_m) : "na") + "_s" + std::to_string(seed) +
         (variant.empty() ? "" : "_" + variant);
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
      if (tn[name].IsMap()) {  // name: {vehicles: [..], controller: auto|av|cav|cav-q|glosa}
        core::StrictMap level = traffic.Map(name);
        t.automated_ids = level.List<int>("vehicles", true);
        const std::string c = level.Optional<std::string>("controller", "auto");
        if (c != "auto") {
          const auto k = core::ParseDriverKind(c);
          if (!k || *k == core::DriverKind::kHuman)
            level.Fail("controller",
                       "unknown controller '" + c + "' (auto, av, cav, cav-q or glosa)");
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

  for (const auto& e : m.List<std::string>("ego_controllers", true)) {
    const auto k = core::ParseDriverKind(e);
    if (!k)
      m.Fail("ego_controllers", "unknown controller '" + e + "' (hv, av, cav, cav-q or glosa)");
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
  out.output_dir = m.Required<std::string>("output_dir");
  if (out.output_dir.empty()) m.Fail("output_dir", "must not be empty");
  m.Finish();
  // An upper bound of ExpandMatrix's size, checked before anything is expanded.
  const double runs = static_cast<double>(out.routes.size()) * static_cast<double>(out.traffic.size()) *
                      static_cast<double>(out.ego_controllers.size()) *
                      static_cast<double>(out.v2i_ranges_m.size()) * static_cast<double>(out.seeds.size());
  if (runs > static_cast<double>(kMaxMatrixRuns)) {
    m.Fail("seeds", "the matrix has up to " + RangeLabel(runs) + " runs, more than " +
                        std::to_string(kMaxMatrixRuns));
  }
  return out;
}

std::vector<RunSpec> ExpandMatrix(const SweepMatrix& m) {
  std::vector<RunSpec> runs;
  for (const auto& route : m.routes) {
    for (const auto& traffic : m.traffic) {
      for (const auto ego : m.ego_controllers) {
        std::vector<std::optional<double>> ranges;
        if (RangeMatters(ego, traffic)) {
          for (double r : m.v2i_ranges_m) ranges.emplace_back(r);
        } else {
          ranges.emplace_back(std::nullopt);  // runs once, range n/a
        }
        // Controller variants matter only with an automated vehicle present.
        std::vector<const ControllerVariant*> variants;
        const bool automated = !core::IsHumanDriven(ego) || !traffic.automated_ids.empty();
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
            s.ego = ego;
            s.v2i_range_m = range;
            s.seed = seed;
            s.plot =
                std::find(m.plot_seeds.begin(), m.plot_seeds.end(), seed) != m.plot_seeds.end();
            runs.push_back(std::move(s));
          }
          }
        }
      }
    }
  }
  return runs;
}

}  // namespace ecovil::experiment
