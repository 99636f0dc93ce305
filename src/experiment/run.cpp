#include "experiment/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "control/fuel_model.h"
#include "core/build_info.h"
#include "core/file_io.h"
#include "core/install_paths.h"
#include "core/process.h"
#include "experiment/corridor_run.h"

namespace ecovil::experiment {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

void WriteText(const std::string& path, const std::string& text) { core::WriteFileAtomic(path, text); }

// Fixed precision so that outputs compare byte for byte.
double Round(double v, int digits) {
  const double f = std::pow(10.0, digits);
  return std::round(v * f) / f;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

std::string GitRevision() {
  // The revision the binary was built from, with its dirty flag (generated at build time), not that
  // of whatever checkout sits at the build's source path when it runs.
  return core::BuildRevisionText();
}

// The network's own traffic (imported corridors): SUMO's fuel model (the cross-check class), per
// vehicle and per km, travel time and time loss; the hosted share apart.
static ordered_json NetworkJson(const core::Scenario& sc, const RunResult& r) {
  ordered_json j = {{"hosted_share", sc.network.demand_automated.share},
                    {"hosted_controller", core::ToString(sc.network.demand_automated.controller)},
                    {"hosted_vehicles", static_cast<int>(r.hosted_demand_ids.size())},
                    {"background_collisions", r.background_collisions},
                    {"fuel_model", sc.sumo_emission_class}};
  if (r.network) {
    const core::TripTotals& t = *r.network;
    j["demand_vehicles"] = t.vehicles;
    j["fuel_sumo_g_per_vehicle"] = Round(t.FuelPerVehicleG(), 4);
    j["fuel_sumo_g_per_km"] = Round(t.FuelPerKmG(), 4);
    j["travel_time_s_per_vehicle"] = Round(t.TravelTimePerVehicleS(), 4);
    j["time_loss_s_per_vehicle"] = Round(t.TimeLossPerVehicleS(), 4);
    j["distance_km"] = Round(t.distance_m * 1e-3, 3);
    j["hosted_fuel_sumo_g_per_km"] = Round(t.HostedFuelPerKmG(), 4);
  }
  return j;
}

static ordered_json CorridorJson(const core::CorridorDescription& c) {
  ordered_json edges = ordered_json::array();
  for (const auto& e : c.edges) {
    edges.push_back({{"id", e.id},
                     {"start_m", e.start_m},
                     {"length_m", e.length_m},
                     {"lanes", e.lanes},
                     {"speed_mps", e.speed_mps}});
  }
  ordered_json signals = ordered_json::array();
  for (const auto& g : c.signals) {
    signals.push_back({{"id", g.id},
                       {"position_m", g.position_m},
                       {"link_index", g.link_index},
                       {"lane_link_index", g.lane_link_index},
                       {"actuated", g.actuated},
                       {"program_id", g.program_id}});
  }
  return {{"imported", c.imported},
          {"net_file", c.net_file},
          {"start_m", c.start_m},
          {"end_m", c.end_m},
          {"stop_sign_m", c.stop_sign_m},
          {"string_lane", c.string_lane},
          {"edges", edges},
          {"signals", signals}};
}

static ordered_json HumanDriversJson(const core::Scenario& sc) {
  ordered_json a = ordered_json::array();
  for (const auto& d : core::DrawHumanDrivers(sc)) {
    ordered_json driver = {{"id", d.vehicle_id},
                           {"speed_factor", d.speed_factor},
                           {"cc0_m", d.cc0_m},
                           {"cc1_s", d.cc1_s}};
    // Lane changing terms (LC2013), used and listed only on a road with several lanes.
    if (sc.RoadLanes() > 1) {
      driver["lc_speed_gain"] = d.lc_speed_gain;
      driver["lc_keep_right"] = d.lc_keep_right;
      driver["lc_cooperative"] = d.lc_cooperative;
    }
    a.push_back(std::move(driver));
  }
  return a;
}

std::string ResolvedConfigJson(const core::Scenario& sc, const RunOptions& options,
                               const std::string& sumo_version,
                               std::optional<double> window_start_s) {
  // "scenario": every key of the scenario format with the value in force, written from the
  // loader's field list (LoadScenario reads it back); "derived": what the run computed from it.
  ordered_json j = {
      {"scenario", ordered_json::parse(core::ScenarioToJson(sc))},
      {"derived",
       {{"source_file", sc.source_file},
        {"w99",
         {{"cc0_m", sc.w99.cc0_m},
          {"cc1_s", sc.w99.cc1_s},
          {"cc2_m", sc.w99.cc2_m},
          {"cc3_s", sc.w99.cc3_s},
          {"cc4_mps", sc.w99.cc4_mps},
          {"cc5_mps", sc.w99.cc5_mps},
          {"cc6", sc.w99.cc6},
          {"cc7_mps2", sc.w99.cc7_mps2},
          {"cc8_mps2", sc.w99.cc8_mps2},
          {"cc9_mps2", sc.w99.cc9_mps2}}},
        {"human_distributions",
         "truncated normal at +-2 sd: speed factor around 1, CC0 and CC1 around the w99 set; on "
         "several lanes the LC2013 terms around traffic.lane_change (>= 0, cooperative <= 1)"},
        {"human_drivers", HumanDriversJson(sc)},
        {"fuel_primary_model", "MidSUV"},
        {"measurement_window",
         {{"start_s", window_start_s ? ordered_json(*window_start_s)
                      : sc.imported  ? ordered_json(nullptr)  // known once SUMO runs the programme
                                     : ordered_json(sc.StartGreenTime())},
          {"end_position_m", sc.WindowEndPosition()}}},
        {"corridor", CorridorJson(sc.corridor)}}},
      {"versions", VersionsJson(sumo_version)},
      {"command_line", options.command_line},
  };
  return j.dump(2) + "\n";
}

nlohmann::ordered_json VersionsJson(const std::string& sumo_version) {
  return {{"ecovil", core::build::kVersion},
          {"git_revision", GitRevision()},
          {"build_type", core::build::kBuildType},
          {"sumo", sumo_version},
          {"cyclonedds", core::build::kCycloneDdsVersion},
          {"ipopt", core::build::kIpoptVersion}};
}

void RemoveStaleRunOutputs(const std::string& run_dir) {
  for (const char* name : kRunOutputFiles) {
    core::RemoveIfExists(run_dir + "/" + name);
    core::RemoveIfExists(run_dir + "/" + name + ".tmp");
  }
}

RunResult RunScenario(const core::Scenario& sc, const RunOptions& options) {
  // The harness a VIL session uses too: set-up, outputs, and the finish (SUMO closed, its files
  // checked, summary.json last).
  CorridorRun run(sc, HeadlessSetup(options));
  sim::Corridor& corridor = run.corridor();
  const auto max_ms = sc.BeginMs() + core::FromSeconds(sc.max_duration_s);
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<double> step_wall_us;
  step_wall_us.reserve(static_cast<std::size_t>(max_ms / sc.step_ms) + 1);
  while (corridor.now_ms() < max_ms && !corridor.AllArrived()) {
    const auto t0 = std::chrono::steady_clock::now();
    corridor.Step();
    const auto t1 = std::chrono::steady_clock::now();
    step_wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    run.Observe();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return run.Finish(wall_s, std::move(step_wall_us));
}

std::string FormatTrajectoryTime(core::SimTimeMs now_ms, core::SimTimeMs step_ms) {
  const int decimals = step_ms % 100 == 0 ? 1 : step_ms % 10 == 0 ? 2 : 3;
  const long long divisor = decimals == 1 ? 100 : decimals == 2 ? 10 : 1;
  const long long ms = std::llabs(static_cast<long long>(now_ms));
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%lld.%0*lld", now_ms < 0 ? "-" : "", ms / 1000, decimals,
                (ms % 1000) / divisor);
  return buf;
}

void AppendTrajectoryRows(core::SimTimeMs now_ms, core::SimTimeMs step_ms,
                          const std::vector<sim::VehicleState>& vehicles, std::string* out) {
  std::string& line = *out;
  const std::string time = FormatTrajectoryTime(now_ms, step_ms);
  for (const auto& v : vehicles) {
    if (!v.present) continue;
    line += time + "," + v.id + "," + core::ToString(v.kind) + "," + Fixed(v.s_m, 3) + "," +
            Fixed(v.x_m, 3) + "," + Fixed(v.y_m, 3) + "," + Fixed(v.speed_mps, 4) + "," +
            Fixed(v.accel_mps2, 4) + "," + Fixed(control::FuelRate(v.speed_mps, v.accel_mps2), 5) +
            "," + Fixed(v.sumo_fuel_mgps * 1e-3, 5) + "," + v.leader_id + "," + Fixed(v.gap_m, 3) +
            "," + std::to_string(v.lane) + "\n";
  }
}

void WriteRunOutputs(const core::Scenario& sc, const RunOptions& options, const RunResult& r) {
  // The window start the run found (imported: the start signal's green as SUMO ran its programme).
  WriteText(r.run_dir + "/config.json",
            ResolvedConfigJson(sc, options, r.sumo_version, r.ego().window_start_s));
  // Seconds per lane index, at the summary's time precision.
  const auto lane_times = [](const VehicleMetrics& m) {
    ordered_json a = ordered_json::array();
    for (double t : m.time_in_lane_s) a.push_back(Round(t, 3));
    return a;
  };
  ordered_json veh = ordered_json::array();
  for (const auto& m : r.vehicles) {
    veh.push_back({{"id", m.id},
                   {"kind", core::ToString(m.kind)},
                   {"window_complete", m.window_complete},
                   {"travel_time_s", Round(m.travel_time_s, 3)},
                   {"fuel_midsuv_g", Round(m.fuel_midsuv_g, 4)},
                   {"fuel_sumo_g", Round(m.fuel_sumo_g, 4)},
                   {"stops", m.stops},
                   {"collisions", m.collisions},
                   {"red_violations", m.red_violations},
                   {"signal_crossings", m.signal_crossings},
                   {"lane_changes", m.lane_changes},
                   {"time_in_lane_s", lane_times(m)},
                   {"overtaken_by", m.overtaken_by}});
  }
  const auto& e = r.ego();
  ordered_json summary = {
      {"scenario", sc.name},
      {"seed", sc.seed},
      {"ego_controller", core::ToString(sc.ego_kind)},
      {"simulated_s", Round(r.simulated_s, 3)},
      {"ego",
       {{"fuel_midsuv_g", Round(e.fuel_midsuv_g, 4)},
        {"fuel_sumo_g", Round(e.fuel_sumo_g, 4)},
        {"travel_time_s", Round(e.travel_time_s, 3)},
        {"stops", e.stops},
        {"lane_changes", e.lane_changes},
        {"time_in_lane_s", lane_times(e)},
        {"overtaken_by", e.overtaken_by}}},
      // "ok" is collisions, red-light violations and the ego's arrival; lane_change_conflicts is
      // reported beside them and does not decide it.
      {"integrity",
       {{"collisions", r.collisions},
        {"red_violations", r.red_violations},
        {"lane_change_conflicts", r.lane_change_conflicts},
        {"ego_reached_end", r.ego_reached_end},
        {"ok", r.IntegrityOk()}}},
      {"vehicles", veh},
  };
  // Per hosted controller (the VIL ego's reference controller too): steps by command source, so
  // that a plan the vehicle drove (best effort, SPaT exhausted) is not counted as a failure.
  ordered_json controllers = ordered_json::array();
  for (const auto& c : r.controllers) {
    controllers.push_back({{"id", c.id},
                           {"kind", core::ToString(c.kind)},
                           {"fallback_steps", c.fallback_steps},
                           {"best_effort_steps", c.best_effort_steps},
                           {"spat_exhausted_steps", c.spat_exhausted_steps}});
  }
  summary["controllers"] = controllers;
  if (sc.imported) summary["network"] = NetworkJson(sc, r);
  WriteText(r.run_dir + "/summary.txt", FormatSummaryTable(sc, r));
  // Run-dependent fields live apart from the deterministic outputs.
  ordered_json info = {{"wall_s", r.wall_s}, {"steps", r.steps}};
  WriteText(r.run_dir + "/run_info.json", info.dump(2) + "\n");

  if (options.plot && sc.output.plot) {
    const std::string script = core::ToolScript("plot_timespace.py");
    core::ProcessOptions po;
    po.log_path = r.run_dir + "/plot.log";
    if (!core::RunProcess({core::build::kPython, script, r.run_dir}, po).ok()) {
      std::fprintf(stderr, "warning: time-space diagram not written (see %s/plot.log)\n", r.run_dir.c_str());
    }
    // Speed / acceleration / fuel panels of the ego (tools/plot_run.py), no shell either.
    core::ProcessOptions panels_po;
    panels_po.log_path = r.run_dir + "/plot_run.log";
    if (!core::RunProcess({core::build::kPython, core::ToolScript("plot_run.py"), r.run_dir}, panels_po).ok()) {
      std::fprintf(stderr, "warning: run panels not written (see %s/plot_run.log)\n", r.run_dir.c_str());
    }
  }
  // summary.json last and atomically: its presence marks a complete run (ecovil sweep resumes on it).
  WriteText(r.run_dir + "/summary.json", summary.dump(2) + "\n");
}

std::string FormatSummaryTable(const core::Scenario& sc, const RunResult& r) {
  std::ostringstream o;
  o << "ecovil run: scenario " << sc.name << ", seed " << sc.seed << ", ego "
    << core::ToString(sc.ego_kind) << ", window from t = " << Fixed(r.ego().window_start_s, 1)
    << " s to s = " << Fixed(sc.WindowEndPosition(), 1) << " m\n";
  // The AV/CAV calibration is part of every result that shows AV or CAV numbers (CONTROLLERS.md).
  o << "controllers: V2I range " << Fixed(sc.v2i_range_m, 0) << " m, AV time headway "
    << Fixed(sc.controllers.av_time_headway_s, 2) << " s, CAV tuning " << sc.controllers.cav_tuning
    << "; fuel cross-check " << sc.sumo_emission_class << "\n";
  // Several lanes: each vehicle's lane changes and the humans that overtook it too (a one-lane
  // table is as it was).
  const bool lanes = sc.RoadLanes() > 1;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-8s %-4s %14s %12s %14s %6s %5s %5s", "vehicle", "kind",
                "fuel_midsuv_g", "fuel_sumo_g", "travel_time_s", "stops", "coll", "red");
  o << buf;
  if (lanes) {
    std::snprintf(buf, sizeof buf, " %12s %12s", "lane_changes", "overtaken_by");
    o << buf;
  }
  o << "\n";
  for (const auto& m : r.vehicles) {
    std::snprintf(buf, sizeof buf, "%-8s %-4s %14.2f %12.2f %14s %6d %5d %5d", m.id.c_str(),
                  core::ToString(m.kind), m.fuel_midsuv_g, m.fuel_sumo_g,
                  m.window_complete ? Fixed(m.travel_time_s, 1).c_str() : "incomplete", m.stops,
                  m.collisions, m.red_violations);
    o << buf;
    if (lanes) {
      std::snprintf(buf, sizeof buf, " %12d %12d", m.lane_changes, m.overtaken_by);
      o << buf;
    }
    o << "\n";
  }
  if (sc.imported && r.network) {
    const core::TripTotals& t = *r.network;
    char line[320];
    std::snprintf(
        line, sizeof line,
        "network: %d demand vehicles (%zu hosted as %s), fuel %.1f g/vehicle, %.1f g/km (%s), "
        "travel time %.1f s/vehicle, collisions outside the string %d\n",
        t.vehicles, r.hosted_demand_ids.size(),
        core::ToString(sc.network.demand_automated.controller), t.FuelPerVehicleG(), t.FuelPerKmG(),
        sc.sumo_emission_class.c_str(), t.TravelTimePerVehicleS(), r.background_collisions);
    o << line;
  }
  o << "integrity: collisions " << r.collisions << ", red-light violations " << r.red_violations
    << ", ego reached the window end: " << (r.ego_reached_end ? "yes" : "NO") << " -> "
    << (r.IntegrityOk() ? "OK" : "FAILED") << "\n";
  if (lanes) {
    o << "lane changes into a gap below " << Fixed(sc.lane_change.min_gap_m, 1)
      << " m (reported, not part of the verdict): " << r.lane_change_conflicts << "\n";
  }
  return o.str();
}

}  // namespace ecovil::experiment
