// What a sweep writes next to its runs: runs.csv, vehicles.csv (one row per run / per vehicle of
// a run, from the runs' summary.json and config.json) and sweep.json.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/build_info.h"
#include "core/file_io.h"
#include "experiment/run.h"
#include "experiment/sweep.h"
#include "experiment/sweep_internal.h"

namespace ecovil::experiment {

using nlohmann::json;
using nlohmann::ordered_json;
using sweep_detail::ReadJson;

namespace {

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string IdsText(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

// The columns runs.csv takes from a run's summary.json (kEgoColumns of them), and its vehicle rows
// (after the identity columns). A summary that is not an object, misses a field or holds a value
// of the wrong type is rejected as a whole with the reason: the run is flagged, never half-read.
constexpr int kEgoColumns = 9;  // fuel_midsuv_g .. integrity_ok, lane_change_conflicts
struct SummaryColumns {
  double simulated_s = 0.0;
  bool integrity_ok = false;
  std::string ego_cols;
  std::vector<std::string> vehicle_cols;
};

std::optional<SummaryColumns> ParseSummary(const json& j, std::string* problem) {
  try {
    if (!j.is_object()) throw std::invalid_argument("not a JSON object");
    SummaryColumns c;
    const auto num = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();  // how JSON writes NaN
      if (!v.is_number()) throw std::invalid_argument(std::string(k) + " is not a number");
      return v.get<double>();
    };
    const auto integer = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (!v.is_number_integer()) throw std::invalid_argument(std::string(k) + " is not an integer");
      return v.get<long long>();
    };
    const auto boolean = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (!v.is_boolean()) throw std::invalid_argument(std::string(k) + " is not a boolean");
      return v.get<bool>();
    };
    // A field summaries before issue 20 did not have (lane outputs): empty when absent.
    const auto optional_integer = [&](const json& o, const char* k) {
      return o.contains(k) ? std::to_string(integer(o, k)) : std::string();
    };
    const auto text = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (!v.is_string()) throw std::invalid_argument(std::string(k) + " is not a string");
      return v.get<std::string>();
    };
    c.simulated_s = num(j, "simulated_s");
    const json& e = j.at("ego");
    const json& in = j.at("integrity");
    if (!e.is_object() || !in.is_object()) throw std::invalid_argument("ego / integrity are not objects");
    c.integrity_ok = boolean(in, "ok");
    c.ego_cols = Num(num(e, "fuel_midsuv_g"), 4) + "," + Num(num(e, "fuel_sumo_g"), 4) + "," +
                 Num(num(e, "travel_time_s"), 3) + "," + std::to_string(integer(e, "stops")) + "," +
                 (boolean(in, "ego_reached_end") ? "1" : "0") + "," +
                 std::to_string(integer(in, "collisions")) + "," +
                 std::to_string(integer(in, "red_violations")) + "," +
                 (c.integrity_ok ? "1" : "0") + "," + optional_integer(in, "lane_change_conflicts");
    const json& vs = j.at("vehicles");
    if (!vs.is_array()) throw std::invalid_argument("vehicles is not an array");
    for (const auto& v : vs) {
      if (!v.is_object()) throw std::invalid_argument("a vehicle is not an object");
      c.vehicle_cols.push_back(
          Csv(text(v, "id")) + "," + Csv(text(v, "kind")) + "," +
          (boolean(v, "window_complete") ? "1" : "0") + "," + Num(num(v, "fuel_midsuv_g"), 4) +
          "," + Num(num(v, "fuel_sumo_g"), 4) + "," + Num(num(v, "travel_time_s"), 3) + "," +
          std::to_string(integer(v, "stops")) + "," + std::to_string(integer(v, "collisions")) +
          "," + std::to_string(integer(v, "red_violations")) + "," +
          optional_integer(v, "lane_changes") + "," + optional_integer(v, "overtaken_by"));
    }
    return c;
  } catch (const std::exception& ex) {  // json::exception (missing key) or the checks above
    if (problem) *problem = std::string("summary.json unusable: ") + ex.what();
    return std::nullopt;
  }
}

// "av_time_headway_s,cav_tuning" of a run, from its resolved config (empty when missing).
std::string ControllerColumns(const std::string& run_dir) {
  const auto cfg = ReadJson(run_dir + "/config.json");
  if (!cfg || !cfg->contains("scenario") || !(*cfg)["scenario"].contains("controllers")) return ",";
  const auto& c = (*cfg)["scenario"]["controllers"];
  double th = NAN;
  std::string tuning;
  try {
    th = c.at("av").at("time_headway_s").get<double>();
    tuning = c.at("cav").at("tuning").get<std::string>();
  } catch (const json::exception&) {
    return ",";
  }
  return Num(th, 3) + "," + Csv(tuning);
}

// The network-wide columns of an imported corridor's run (summary.json "network"), empty for a
// generated corridor or a run without a summary.
constexpr const char* kNetworkColumns =
    "network_demand_vehicles,network_hosted_vehicles,network_fuel_sumo_g_per_vehicle,"
    "network_fuel_sumo_g_per_km,network_travel_time_s_per_vehicle,network_time_loss_s_per_vehicle";
constexpr int kNetworkColumnCount = 6;

std::string NetworkColumns(const std::optional<json>& summary) {
  const std::string empty(kNetworkColumnCount - 1, ',');
  if (!summary || !summary->is_object() || !summary->contains("network")) return empty;
  const json& n = (*summary)["network"];
  if (!n.is_object() || !n.contains("demand_vehicles")) return empty;
  std::string out;
  const auto add = [&](const char* key, int digits) {
    const bool ok = n.contains(key) && n[key].is_number();
    out += (out.empty() ? "" : ",") + (ok ? Num(n[key].get<double>(), digits) : std::string());
  };
  add("demand_vehicles", 0);
  add("hosted_vehicles", 0);
  add("fuel_sumo_g_per_vehicle", 4);
  add("fuel_sumo_g_per_km", 4);
  add("travel_time_s_per_vehicle", 4);
  add("time_loss_s_per_vehicle", 4);
  return out;
}

}  // namespace

std::optional<json> sweep_detail::ReadJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

// Fills status / wall time of a run from its directory (summary.json, run_info.json). A summary
// that is present but unusable makes the run an error, with the reason in o.problem.
void sweep_detail::ReadRunFiles(RunOutcome& o) {
  o.wall_s = std::numeric_limits<double>::quiet_NaN();
  if (const auto info = ReadJson(o.run_dir + "/run_info.json");
      info && info->is_object() && info->contains("wall_s") && (*info)["wall_s"].is_number()) {
    o.wall_s = (*info)["wall_s"].get<double>();
  }
  if (const auto sum = ReadJson(o.run_dir + "/summary.json")) {
    if (const auto c = ParseSummary(*sum, &o.problem)) {
      o.simulated_s = c->simulated_s;
      o.status = c->integrity_ok ? RunStatus::kOk : RunStatus::kIntegrityFailed;
    } else {
      o.status = RunStatus::kError;
    }
  }
}

double sweep_detail::Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(idx));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// runs.csv and vehicles.csv, each written whole (temporary file, fsync, rename); a run whose
// summary is missing or unusable gets empty result columns, the same number as a complete row.
void sweep_detail::WriteTables(const SweepResult& res) {
  std::string runs =
      "run_id,route,traffic,automated_ids,ego_controller,v2i_range_m,seed,status,exit_code,"
      "ego_fuel_midsuv_g,ego_fuel_sumo_g,ego_travel_time_s,ego_stops,ego_reached_end,collisions,"
      "red_violations,integrity_ok,lane_change_conflicts,simulated_s,wall_s,real_time_factor,"
      "worker_wall_s,run_dir,"
      "log,controller_variant,av_time_headway_s,cav_tuning,demand_automated_share," +
      std::string(kNetworkColumns) + ",automated_share\n";
  std::string veh =
      "run_id,route,traffic,ego_controller,v2i_range_m,seed,vehicle_id,kind,window_complete,"
      "fuel_midsuv_g,fuel_sumo_g,travel_time_s,stops,collisions,red_violations,lane_changes,"
      "overtaken_by,controller_variant,"
      "demand_automated_share\n";
  // The lanes axis (SweepMatrix::lanes): a last column "lanes" in both tables, only when the matrix
  // has the axis (every run then carries its count); other matrices' tables keep their columns.
  const bool lanes_axis = std::any_of(res.runs.begin(), res.runs.end(),
                                      [](const RunOutcome& o) { return o.spec.lanes.has_value(); });
  if (lanes_axis) {
    runs.insert(runs.size() - 1, ",lanes");
    veh.insert(veh.size() - 1, ",lanes");
  }
  for (const auto& o : res.runs) {
    const auto& s = o.spec;
    const std::string id_cols = Csv(o.spec.Id()) + "," + s.route + "," + s.traffic;
    const std::string range = s.RangeText();
    const std::string share = s.Key()[5];
    const std::string lanes_col =
        lanes_axis ? "," + (s.lanes ? std::to_string(*s.lanes) : std::string()) : std::string();
    std::string ego_cols(kEgoColumns - 1, ',');
    const auto sum = ReadJson(o.run_dir + "/summary.json");
    const auto cols = sum ? ParseSummary(*sum, nullptr) : std::nullopt;
    if (cols && o.status != RunStatus::kError && o.status != RunStatus::kCrashed) {
      ego_cols = cols->ego_cols;
      for (const auto& v : cols->vehicle_cols) {
        veh += id_cols + "," + core::ToString(s.ego) + "," + range + "," + std::to_string(s.seed) +
               "," + v + "," + s.variant + "," + share + lanes_col + "\n";
      }
    }
    const double rtf = (std::isfinite(o.wall_s) && o.wall_s > 0.0) ? o.simulated_s / o.wall_s : NAN;
    std::ostringstream row;
    row << id_cols << "," << Csv(IdsText(s.automated_ids)) << "," << core::ToString(s.ego) << ","
        << range << "," << s.seed << "," << ToString(o.status) << "," << o.exit_code << ","
        << ego_cols << "," << Num(o.simulated_s, 3) << "," << Num(o.wall_s, 3) << "," << Num(rtf, 2)
        << "," << Num(o.worker_wall_s, 3) << "," << Csv(o.run_dir) << "," << Csv(o.log_path) << ","
        << s.variant << "," << ControllerColumns(o.run_dir) << "," << share << ","
        << NetworkColumns(cols && o.status != RunStatus::kError && o.status != RunStatus::kCrashed
                              ? sum
                              : std::nullopt)
        << "," << s.PenetrationText() << lanes_col << "\n";
    runs += row.str();
  }
  core::WriteFileAtomic(res.out_dir + "/runs.csv", runs);
  core::WriteFileAtomic(res.out_dir + "/vehicles.csv", veh);
}

void sweep_detail::WriteSweepJson(const SweepMatrix& matrix, const SweepOptions& options,
                                  const SweepResult& res, int total,
                                  const std::vector<double>& rtf) {
  ordered_json failures = ordered_json::array();
  for (const auto& o : res.runs) {
    if (o.status == RunStatus::kOk) continue;
    failures.push_back({{"run_id", o.spec.Id()},
                        {"status", ToString(o.status)},
                        {"exit_code", o.exit_code},
                        {"problem", o.problem},
                        {"run_dir", o.run_dir},
                        {"log", o.log_path}});
  }
  // SUMO's version as the runs recorded it (libsumo reports it at run time).
  std::string sumo_version = core::build::kSumoVersion;
  for (const auto& o : res.runs) {
    const auto cfg = ReadJson(o.run_dir + "/config.json");
    if (cfg && cfg->is_object() && cfg->contains("versions") && (*cfg)["versions"].is_object() &&
        (*cfg)["versions"].contains("sumo") && (*cfg)["versions"]["sumo"].is_string()) {
      sumo_version = (*cfg)["versions"]["sumo"].get<std::string>();
      break;
    }
  }
  ordered_json sweep = {
      {"matrix", MatrixJson(matrix, sumo_version)},
      {"versions", VersionsJson(sumo_version)},
      {"command_line", options.command_line},
      {"jobs", options.jobs},
      {"runs",
       {{"total", total},
        {"executed", res.executed},
        {"skipped", res.skipped},
        {"integrity_failures", res.integrity_failures},
        {"worker_failures", res.worker_failures}}},
      {"failures", failures},
      {"wall_s_this_invocation", res.wall_s},
      {"real_time_factor",
       {{"runs", rtf.size()},
        {"median", rtf.empty() ? 0.0 : Percentile(rtf, 0.5)},
        {"min", rtf.empty() ? 0.0 : *std::min_element(rtf.begin(), rtf.end())},
        {"max", rtf.empty() ? 0.0 : *std::max_element(rtf.begin(), rtf.end())}}},
  };
  core::WriteFileAtomic(res.out_dir + "/sweep.json", sweep.dump(2) + "\n");
}

bool IsRunComplete(const std::string& run_dir) {
  const auto j = ReadJson(run_dir + "/summary.json");
  return j && ParseSummary(*j, nullptr).has_value();
}

}  // namespace ecovil::experiment
