// `ecovil compare` and `ecovil run --baseline` (compare.h): two run directories' summary.json and
// config.json side by side. RUN_A is the baseline; a saving is always printed next to its
// travel-time change.

#include "app/compare.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "app/cli_checks.h"

namespace ecovil::app {
namespace {

using nlohmann::json;

struct RunFiles {
  std::string dir;
  std::string summary_path;
  std::string config_path;
  json summary;
  json config;
};

json ReadJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw CompareError(path + ": cannot read (" + std::strerror(errno) +
                       "); is this a run directory?");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return json::parse(ss.str());
  } catch (const json::exception& e) {
    throw CompareError(path + ": not JSON (" + e.what() + ")");
  }
}

RunFiles Load(const std::string& dir) {
  RunFiles r;
  r.dir = dir;
  r.summary_path = dir + "/summary.json";
  r.config_path = dir + "/config.json";
  r.summary = ReadJson(r.summary_path);
  r.config = ReadJson(r.config_path);
  return r;
}

// The value at a '.'-separated key, or a CompareError "<file>: <key>: missing".
const json& At(const json& root, const std::string& file, const std::string& key) {
  const json* j = &root;
  std::size_t start = 0;
  while (start <= key.size()) {
    const std::size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!j->is_object() || !j->contains(part)) throw CompareError(file + ": " + key + ": missing");
    j = &(*j)[part];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return *j;
}

double Number(const json& root, const std::string& file, const std::string& key) {
  const json& j = At(root, file, key);
  if (!j.is_number()) throw CompareError(file + ": " + key + ": not a number");
  return j.get<double>();
}

std::string Dump(const json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); }

bool Near(double a, double b) { return std::fabs(a - b) <= 1e-6 * std::max(1.0, std::fabs(a)); }

// The route as the run resolved it: each edge (id, start, length) and each signal (id, position).
// Throws when the run's differs from the baseline's.
void CheckSameRoute(const RunFiles& a, const RunFiles& b) {
  const std::string key = "derived.corridor";
  auto refuse = [&](const std::string& what) {
    throw CompareError(b.config_path + ": " + key + ": another route than the baseline's (" +
                       a.config_path + "): " + what + "; the comparison would be meaningless");
  };
  for (const char* list : {"edges", "signals"}) {
    const json& la = At(a.config, a.config_path, key + "." + list);
    const json& lb = At(b.config, b.config_path, key + "." + list);
    if (la.size() != lb.size())
      refuse(std::to_string(lb.size()) + " " + list + " vs " + std::to_string(la.size()));
    for (std::size_t i = 0; i < la.size(); ++i) {
      for (const char* field : {"id", "start_m", "length_m", "position_m"}) {
        const bool ha = la[i].contains(field);
        const bool hb = lb[i].contains(field);
        if (!ha && !hb) continue;
        if (ha != hb || la[i][field] != lb[i][field]) {
          if (ha && hb && la[i][field].is_number() && lb[i][field].is_number() &&
              Near(la[i][field].get<double>(), lb[i][field].get<double>()))
            continue;
          refuse(std::string(list) + "[" + std::to_string(i) + "]." + field + " " +
                 (hb ? Dump(lb[i][field]) : "missing") + " vs " +
                 (ha ? Dump(la[i][field]) : "missing"));
        }
      }
    }
  }
}

void CheckSameNumber(const RunFiles& a, const RunFiles& b, const std::string& key,
                     const std::string& what) {
  const double va = Number(a.config, a.config_path, key);
  const double vb = Number(b.config, b.config_path, key);
  if (!Near(va, vb))
    throw CompareError(b.config_path + ": " + key + ": " + Dump(At(b.config, b.config_path, key)) +
                       " vs " + Dump(At(a.config, a.config_path, key)) + " in the baseline (" +
                       a.config_path + "): " + what + "; the comparison would be meaningless");
}

// The signal plan (timing) as the scenario gives it, when it has one.
void CheckSameSignalPlan(const RunFiles& a, const RunFiles& b) {
  for (const char* key : {"signals", "start_signal"}) {
    const json& sa = At(a.config, a.config_path, "scenario");
    const json& sb = At(b.config, b.config_path, "scenario");
    const bool ha = sa.contains(key);
    const bool hb = sb.contains(key);
    if (ha != hb || (ha && sa[key] != sb[key]))
      throw CompareError(b.config_path + ": scenario." + key +
                         ": another signal plan than the baseline's (" + a.config_path +
                         "); the comparison would be meaningless");
  }
}

struct Side {
  std::string kind;
  bool window_complete = false;
  double fuel_midsuv_g = 0.0;
  double fuel_sumo_g = 0.0;
  double travel_time_s = 0.0;
  int stops = 0;
};

Side ReadSide(const json& v, const std::string& file, const std::string& key) {
  Side s;
  s.kind = At(v, file, "kind").get<std::string>();
  const json& wc = At(v, file, "window_complete");
  if (!wc.is_boolean()) throw CompareError(file + ": " + key + ".window_complete: not a boolean");
  s.window_complete = wc.get<bool>();
  s.fuel_midsuv_g = Number(v, file, "fuel_midsuv_g");
  s.fuel_sumo_g = Number(v, file, "fuel_sumo_g");
  s.travel_time_s = Number(v, file, "travel_time_s");
  s.stops = static_cast<int>(Number(v, file, "stops"));
  return s;
}

// The vehicles of summary.json by id, in file order.
std::vector<std::pair<std::string, Side>> Vehicles(const RunFiles& r) {
  const json& list = At(r.summary, r.summary_path, "vehicles");
  if (!list.is_array()) throw CompareError(r.summary_path + ": vehicles: not a list");
  std::vector<std::pair<std::string, Side>> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "vehicles[" + std::to_string(i) + "]";
    const json& id = At(list[i], r.summary_path, "id");
    if (!id.is_string()) throw CompareError(r.summary_path + ": " + key + ".id: not a string");
    out.emplace_back(id.get<std::string>(), ReadSide(list[i], r.summary_path, key));
  }
  return out;
}

// fuel_saving_pct = (baseline - run) / baseline x 100; fuel_economy_gain_pct = (baseline / run - 1)
// x 100 (the paper's measure). Undefined (nullopt) for a vehicle whose window is incomplete in
// either run or a non-positive fuel (nothing measured).
struct FuelChange {
  double baseline_g = 0.0;
  double run_g = 0.0;
  std::optional<double> saving_pct;
  std::optional<double> gain_pct;
};

FuelChange Change(double baseline_g, double run_g, bool complete) {
  FuelChange c{baseline_g, run_g, std::nullopt, std::nullopt};
  if (complete && baseline_g > 0.0 && run_g > 0.0) {
    c.saving_pct = (baseline_g - run_g) / baseline_g * 100.0;
    c.gain_pct = (baseline_g / run_g - 1.0) * 100.0;
  }
  return c;
}

struct Row {
  std::string id;
  Side a;
  Side b;
  FuelChange midsuv;
  FuelChange sumo;
  std::optional<double> travel_time_change_s;
  bool slower_flag = false;
};

Row MakeRow(const std::string& id, const Side& a, const Side& b) {
  Row r{id, a, b, {}, {}, std::nullopt, false};
  const bool complete = a.window_complete && b.window_complete;
  r.midsuv = Change(a.fuel_midsuv_g, b.fuel_midsuv_g, complete);
  r.sumo = Change(a.fuel_sumo_g, b.fuel_sumo_g, complete);
  if (complete) r.travel_time_change_s = b.travel_time_s - a.travel_time_s;
  const bool saving =
      r.midsuv.saving_pct.value_or(0.0) > 0.0 || r.sumo.saving_pct.value_or(0.0) > 0.0;
  r.slower_flag = saving && r.travel_time_change_s.value_or(0.0) > kSlowerFlag_s;
  return r;
}

json OptionalJson(const std::optional<double>& v, double scale = 1e4) {
  return v ? json(std::round(*v * scale) / scale) : json(nullptr);
}

json FuelJson(const FuelChange& c) {
  return {{"baseline_g", c.baseline_g},
          {"run_g", c.run_g},
          {"fuel_saving_pct", OptionalJson(c.saving_pct)},
          {"fuel_economy_gain_pct", OptionalJson(c.gain_pct)}};
}

json RowJson(const Row& r) {
  return {{"id", r.id},
          {"kind_baseline", r.a.kind},
          {"kind_run", r.b.kind},
          {"window_complete_baseline", r.a.window_complete},
          {"window_complete_run", r.b.window_complete},
          {"midsuv", FuelJson(r.midsuv)},
          {"sumo", FuelJson(r.sumo)},
          {"travel_time_baseline_s", r.a.travel_time_s},
          {"travel_time_run_s", r.b.travel_time_s},
          {"travel_time_change_s", OptionalJson(r.travel_time_change_s)},
          {"stops_baseline", r.a.stops},
          {"stops_run", r.b.stops},
          {"saving_bought_by_driving_slower", r.slower_flag}};
}

std::string Pct(const std::optional<double>& v) {
  if (!v) return "n/a";
  double x = std::round(*v * 100.0) / 100.0;
  if (x == 0.0) x = 0.0;  // no "-0.00"
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.2f", x);
  return buf;
}

std::string Format(const char* fmt, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

std::string FuelText(const char* model, const FuelChange& c) {
  return std::string(model) + " " + Format("%.2f", c.baseline_g) + " -> " +
         Format("%.2f", c.run_g) + " g (fuel_saving_pct " + Pct(c.saving_pct) +
         " %, fuel_economy_gain_pct " + Pct(c.gain_pct) + " %)";
}

std::string RunLabel(const RunFiles& r) {
  std::string s = r.dir + " (" + Dump(At(r.summary, r.summary_path, "scenario")) + ", ego " +
                  Dump(At(r.summary, r.summary_path, "ego_controller")) + ", seed " +
                  Dump(At(r.summary, r.summary_path, "seed")) + ")";
  return s;
}

}  // namespace

void CheckComparableRunDir(const std::string& dir, const std::string& out_dir) {
  (void)Load(dir);
  std::error_code ec;
  if (std::filesystem::equivalent(dir, out_dir, ec))
    throw CompareError(dir +
                       ": --baseline: the run's own output directory (the run would overwrite it)");
}

Comparison CompareRuns(const std::string& baseline_dir, const std::string& run_dir) {
  const RunFiles a = Load(baseline_dir);
  const RunFiles b = Load(run_dir);
  CheckSameRoute(a, b);
  CheckSameNumber(a, b, "derived.measurement_window.start_s", "another measurement window");
  CheckSameNumber(a, b, "derived.measurement_window.end_position_m", "another measurement window");
  CheckSameNumber(a, b, "scenario.traffic.virtual_vehicles", "another virtual vehicle count");
  CheckSameSignalPlan(a, b);

  Comparison out;
  const json& seed_a = At(a.summary, a.summary_path, "seed");
  const json& seed_b = At(b.summary, b.summary_path, "seed");
  if (seed_a != seed_b)
    out.warnings.push_back(
        "another seed (" + Dump(seed_b) + " vs the baseline's " + Dump(seed_a) +
        "): the humans differ, so part of the difference is theirs, not the controller's");
  const json& name_a = At(a.summary, a.summary_path, "scenario");
  const json& name_b = At(b.summary, b.summary_path, "scenario");
  if (name_a != name_b)
    out.warnings.push_back("another scenario name (" + Dump(name_b) + " vs the baseline's " +
                           Dump(name_a) + ") on the same route, window and signal plan");

  const auto va = Vehicles(a);
  const auto vb = Vehicles(b);
  std::set<std::string> ids_a;
  std::set<std::string> ids_b;
  for (const auto& [id, s] : va) ids_a.insert(id);
  for (const auto& [id, s] : vb) ids_b.insert(id);
  if (ids_a != ids_b || !ids_a.contains("ego"))
    throw CompareError(b.summary_path + ": vehicles: other vehicle ids than the baseline's (" +
                       a.summary_path + ") or no ego; the comparison would be meaningless");
  std::vector<Row> rows;
  std::optional<Row> ego;
  for (const auto& [id, sa] : va) {
    for (const auto& [id_b, sb] : vb) {
      if (id_b != id) continue;
      rows.push_back(MakeRow(id, sa, sb));
      if (id == "ego") ego = rows.back();
    }
  }
  if (!ego->a.window_complete || !ego->b.window_complete)
    out.warnings.push_back(std::string("the ego's measurement window is incomplete in ") +
                           (!ego->a.window_complete ? "the baseline" : "the run") +
                           ": no saving computed");

  // The text: headline for the ego, then one line per vehicle.
  std::string t;
  t += "baseline (A): " + RunLabel(a) + "\n";
  t += "run      (B): " + RunLabel(b) + "\n";
  t += "fuel_saving_pct = (A - B) / A x 100; fuel_economy_gain_pct = (A / B - 1) x 100 (the "
       "paper's measure); "
       "travel time change = B - A\n";
  t += "ego (" + ego->a.kind + " -> " + ego->b.kind + "): " + FuelText("MidSUV", ego->midsuv) +
       "; " + FuelText("SUMO", ego->sumo) + "; travel time " +
       Format("%.1f", ego->a.travel_time_s) + " -> " + Format("%.1f", ego->b.travel_time_s) +
       " s (" +
       (ego->travel_time_change_s ? Format("%+.1f", *ego->travel_time_change_s)
                                  : std::string("n/a")) +
       " s); stops " + std::to_string(ego->a.stops) + " -> " + std::to_string(ego->b.stops) + "\n";
  if (ego->slower_flag)
    t += "FLAG: the ego's saving is bought by driving slower: travel time " +
         Format("%+.1f", *ego->travel_time_change_s) + " s (more than " +
         Format("%.0f", kSlowerFlag_s) + " s)\n";
  char line[512];
  std::snprintf(line, sizeof line,
                "%-8s %-9s %10s %10s %8s %8s %10s %10s %8s %8s %8s %8s %8s %6s %s\n", "vehicle",
                "kind", "midsuv_A_g", "midsuv_B_g", "saving_%", "gain_%", "sumo_A_g", "sumo_B_g",
                "saving_%", "gain_%", "time_A_s", "time_B_s", "change_s", "stops", "note");
  t += line;
  for (const Row& r : rows) {
    const std::string kind = r.a.kind == r.b.kind ? r.a.kind : r.a.kind + ">" + r.b.kind;
    std::string note;
    if (!r.a.window_complete || !r.b.window_complete) note = "window incomplete";
    if (r.slower_flag) note = "FLAG slower (> " + Format("%.0f", kSlowerFlag_s) + " s)";
    std::snprintf(line, sizeof line,
                  "%-8s %-9s %10.2f %10.2f %8s %8s %10.2f %10.2f %8s %8s %8.1f %8.1f %8s %6s %s\n",
                  r.id.c_str(), kind.c_str(), r.midsuv.baseline_g, r.midsuv.run_g,
                  Pct(r.midsuv.saving_pct).c_str(), Pct(r.midsuv.gain_pct).c_str(),
                  r.sumo.baseline_g, r.sumo.run_g, Pct(r.sumo.saving_pct).c_str(),
                  Pct(r.sumo.gain_pct).c_str(), r.a.travel_time_s, r.b.travel_time_s,
                  r.travel_time_change_s ? Format("%+.1f", *r.travel_time_change_s).c_str() : "n/a",
                  (std::to_string(r.a.stops) + ">" + std::to_string(r.b.stops)).c_str(),
                  note.c_str());
    t += line;
  }
  out.text = t;

  json j;
  auto run_json = [](const RunFiles& r) {
    return json{{"dir", r.dir},
                {"scenario", At(r.summary, r.summary_path, "scenario")},
                {"ego_controller", At(r.summary, r.summary_path, "ego_controller")},
                {"seed", At(r.summary, r.summary_path, "seed")}};
  };
  j["baseline"] = run_json(a);
  j["run"] = run_json(b);
  j["definitions"] = {
      {"fuel_saving_pct", "(baseline - run) / baseline x 100"},
      {"fuel_economy_gain_pct", "(baseline / run - 1) x 100"},
      {"travel_time_change_s", "run - baseline"},
      {"saving_bought_by_driving_slower", "a saving with travel_time_change_s > slower_flag_s"}};
  j["slower_flag_s"] = kSlowerFlag_s;
  j["warnings"] = out.warnings;
  j["ego"] = RowJson(*ego);
  j["vehicles"] = json::array();
  for (const Row& r : rows) j["vehicles"].push_back(RowJson(r));
  out.json = j.dump(2) + "\n";
  return out;
}

int PrintComparison(const std::string& command, const std::string& baseline_dir,
                    const std::string& run_dir, bool as_json) {
  try {
    const Comparison c = CompareRuns(baseline_dir, run_dir);
    for (const std::string& w : c.warnings)
      std::fprintf(stderr, "ecovil %s: warning: %s\n", command.c_str(), w.c_str());
    std::fflush(stderr);
    std::fputs(as_json ? c.json.c_str() : c.text.c_str(), stdout);
    std::fflush(stdout);
    return 0;
  } catch (const std::exception& e) {
    return ErrorExit(command, e);
  }
}

}  // namespace ecovil::app
