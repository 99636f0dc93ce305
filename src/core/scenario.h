#pragma once
// A corridor scenario (SCENARIOS.md), loaded strictly from YAML and validated once.
// Positions are along the route [m] (the network's x axis); times on the scenario clock [s]
// (t = 0 is simulation start).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/corridor.h"
#include "core/signal.h"
#include "core/sim_time.h"

namespace ecovil::core {

// HV, AV, CAV, the queue-aware CAV (control/queue_estimate.h), the human with SUMO's green-light
// advisory (device.glosa, docs/controllers.md) and the fuel-aware CAV (planner/fuel_planner.h).
enum class DriverKind {
  kHuman,
  kAutomated,
  kConnectedAutomated,
  kGlosa,
  kConnectedAutomatedQueue,
  kConnectedAutomatedFuel
};
[[nodiscard]] const char* ToString(
    DriverKind k);  // "hv", "av", "cav", "glosa", "cav-q", "cav-fuel"
[[nodiscard]] std::optional<DriverKind> ParseDriverKind(const std::string& s);
// Driven by SUMO's W99 with its own drawn driver (traffic.human_heterogeneity), no hosted
// controller: hv, and glosa (the same driver with SUMO's device.glosa adapting its speed factor).
[[nodiscard]] constexpr bool IsHumanDriven(DriverKind k) {
  return k == DriverKind::kHuman || k == DriverKind::kGlosa;
}
// A connected vehicle (receives SPaT within the V2I range): cav, cav-q and cav-fuel.
[[nodiscard]] constexpr bool IsConnected(DriverKind k) {
  return k == DriverKind::kConnectedAutomated || k == DriverKind::kConnectedAutomatedQueue ||
         k == DriverKind::kConnectedAutomatedFuel;
}

// A fixed-time signal with one movement: green, amber, red, repeating.
struct SignalSpec {
  std::string id;
  double position_m = 0.0;  // stop line along the route
  double cycle_s = 0.0;
  double green_s = 0.0;
  double amber_s = 0.0;
  double red_s = 0.0;
  double green_onset_s = 0.0;  // one green onset on the scenario clock (any cycle)

  // Green onset of the cycle that contains time t (onset <= t < onset + cycle).
  [[nodiscard]] double CycleStartAt(double t_s) const;
  // The programme's light at time t.
  [[nodiscard]] LightState StateAt(double t_s) const;
  bool operator==(const SignalSpec&) const = default;
};

// Wiedemann 99 parameters (CONTROLLERS.md); cc0 is SUMO's minGap.
struct W99Parameters {
  double cc0_m = 1.50, cc1_s = 0.90, cc2_m = 4.00, cc3_s = -8.00, cc4_mps = -0.35, cc5_mps = 0.35,
         cc6 = 11.44, cc7_mps2 = 0.25, cc8_mps2 = 3.50, cc9_mps2 = 1.50;
  static W99Parameters Vissim() { return {}; }
  static W99Parameters Sumo() { return {2.5, 1.30, 8.00, -12.00, -0.25, 0.35, 6.00, 0.25, 2.00, 1.50}; }
  bool operator==(const W99Parameters&) const = default;
};

// Human drivers that differ (CONTROLLERS.md, HV): each human draws its own desired-speed factor and
// W99 standstill distance (CC0) and headway time (CC1) from truncated normal distributions, seeded
// by (scenario seed, vehicle id) so a seed is a set of drivers and the same vehicle id gets the same
// driver whatever the other vehicles' kinds. All sd = 0: identical clones of the parameter set.
struct HumanHeterogeneity {
  double speed_factor_sd = 0.10;   // N(1.0, sd) truncated to [1 - 2 sd, 1 + 2 sd]; times the limit
  double cc0_sd_m = 0.30;          // N(cc0, sd) truncated to [cc0 - 2 sd, cc0 + 2 sd], >= 0.5 m
  double cc1_sd_s = 0.15;          // N(cc1, sd) truncated to [cc1 - 2 sd, cc1 + 2 sd], >= 0.3 s
  // Lane changing (multi-lane roads, SUMO's LC2013): N(mean, sd) truncated to mean +- 2 sd, the
  // speed-gain and keep-right terms >= 0, the cooperative term in [0, 1]. Drawn after the terms
  // above from the same stream, so adding them left every one-lane driver as it was.
  double lc_speed_gain_sd = 0.30;
  double lc_keep_right_sd = 0.30;
  double lc_cooperative_sd = 0.15;
  bool operator==(const HumanHeterogeneity&) const = default;
};

// Lane changing on roads with more than one lane (`traffic.lane_change`): the humans' LC2013
// terms (the means of their draws; 1 is SUMO's default eagerness) and the smallest gap a lane
// change may leave to the new leader or follower before the run counts it as a conflict.
struct LaneChangeParameters {
  double speed_gain = 1.0;   // lcSpeedGain: eagerness to change for speed, 0..10
  double keep_right = 1.0;   // lcKeepRight: eagerness to return right, 0..10
  double cooperative = 1.0;  // lcCooperative: willingness to make room, 0..1
  double min_gap_m = 2.0;    // bumper-to-bumper gap below which a change is a conflict, 0..20
  bool operator==(const LaneChangeParameters&) const = default;
};

// One human's drawn parameters.
struct HumanDriver {
  std::string vehicle_id;  // "1".."N" or "ego"
  double speed_factor = 1.0;
  double cc0_m = 1.5;
  double cc1_s = 0.9;
  double lc_speed_gain = 1.0;  // LC2013 terms (only written for a road with several lanes)
  double lc_keep_right = 1.0;
  double lc_cooperative = 1.0;
};

struct OutputSpec {
  std::string dir = "runs/default";
  bool fcd = true;
  bool fcd_gzip = false;  // fcd.xml.gz instead of fcd.xml (SUMO compresses natively)
  bool tripinfo = true;
  bool trajectories = true;
  bool plans = true;  // plans.csv: every replan of the hosted CAVs (experiment/recorder.h)
  bool plot = true;
  bool operator==(const OutputSpec&) const = default;
};

// Vehicle-in-the-loop settings (VIL.md): the transform from the car's track frame to the network,
// network = R(rotation) * track + offset, with the rotation counter-clockwise (mathematical) and
// headings navigational (north = 0, clockwise): heading_network = heading_track - rotation.
struct VilSpec {
  double track_offset_x_m = 0.0;
  double track_offset_y_m = 0.0;
  double track_rotation_deg = 0.0;
  double surroundings_range_m = 300.0;  // vehicles within this distance of the ego are published
  // Multi-lane roads: the car's lateral offset in its track frame, measured to the left of the
  // rightmost lane's right border (the start pose lies on that lane's centre line, w/2 left of
  // it), selects its lane, lane_width_m per lane (src/vil/frame.h "Lanes").
  double lane_width_m = 3.2;  // SUMO's default lane width; 2 .. 6
  bool operator==(const VilSpec&) const = default;
};

// A seeded share of the network's own demand hosted as automated vehicles
// (network.demand_automated).
struct DemandAutomatedSpec {
  double share =
      0.0;  // 0..1: each demand vehicle is hosted with this probability, seeded by (seed, id)
  DriverKind controller = DriverKind::kConnectedAutomated;  // av, cav, cav-q or cav-fuel
  bool operator==(const DemandAutomatedSpec&) const = default;
};

// A user's SUMO network in place of the generated road (`network:`, docs/own-corridor.md). Paths
// are resolved against the scenario file's folder at load; the route is from_edge -> to_edge
// (fastest path, as SUMO routes) or the explicit route_edges.
struct NetworkSpec {
  std::string sumo_net;
  std::vector<std::string> additional;
  std::map<std::string, std::string> tls_program;  // TLS id -> program id set at start
  std::string from_edge, to_edge;
  std::vector<std::string> route_edges;
  std::vector<std::string> demand;
  double begin_s = 0.0;  // SUMO's begin time: the demand's clock and the run's t = begin
  DemandAutomatedSpec demand_automated;
  bool operator==(const NetworkSpec&) const = default;
};

// E4 planner tuning (PLANNER.md), as plain values.
struct TuningSpec {
  double r_des = 0.9;
  double dt_des_s = 5.0;
  double dt_fea_s = 20.0;
  bool operator==(const TuningSpec&) const = default;
};

// Controller options (`controllers:` section): plain values, validated here (ranges) and mapped onto
// control::AvMpcOptions / control::CavOptions by the experiment layer. Every key is optional.
struct ControllersSpec {
  // AV car-following MPC (CONTROLLERS.md "AV"). The time headway is a calibration that changes the
  // AV's savings a lot: the original cost has TH = 0; hosted in SUMO the default is 1 s (TH = 0
  // collided with W99 leaders braking at -4.5 m/s^2). Reports state it.
  double av_time_headway_s = 1.0;     // TH [s], 0..5
  double av_accel_weight = 850.0;     // QA, > 0
  double av_gap_weight = 1.0;         // QG, >= 0
  double av_reference_gap_m = 2.0;    // D_ref, 0..50
  double av_min_gap_m = 2.0;          // D_min, 0..50
  // CAV (PLANNER.md): "auto" picks the E4 tuning per vehicle and replan from the traffic it
  // perceives within cav_traffic_perception_m; a named tuning or "custom" fixes it.
  std::string cav_tuning = "auto";    // auto | upstream | upstream_downstream | no_traffic | low_speed | custom
  TuningSpec cav_custom_tuning;       // used when cav_tuning == custom
  double cav_traffic_perception_m = 100.0;  // 0..1000
  double cav_time_gap_s = 1.2;        // tau_des of the CF level, 0..5
  double cav_standstill_gap_m = 2.0;  // s_s, 0..20
  double cav_stop_comfort_decel_mps2 = 3.0;  // b_des of the stop-sign final time (E2), 0.5..4.5
  // All hosted vehicles (AV and CAV) at the all-way stop.
  double stop_sign_wait_s = 0.5;      // 0..10
  // Hosted vehicles on a road with several lanes: "keep" changes lane only when its route needs
  // it (SUMO's strategic changes), "sumo" lets SUMO's LC2013 change for speed and keep right too.
  std::string lane_policy = "keep";  // keep | sumo
  bool operator==(const ControllersSpec&) const = default;
};

// Names accepted for ControllersSpec::cav_tuning.
[[nodiscard]] bool IsCavTuningName(const std::string& s);
// Stated ranges, checked at load (ValidateScenario; README "Scenarios"). Names (scenario name,
// signal ids, the SUMO emission class) are 1..64 characters of [A-Za-z0-9] then [A-Za-z0-9_.-]
// ('/' too in the emission class); the node ids below are reserved.
inline constexpr std::uint32_t kMaxSeed = 2147483647;   // SUMO's --seed is a signed int
inline constexpr std::int64_t kDefaultMaxSteps = 100000;  // max_duration_s / step_ms, unless raised
inline constexpr std::int64_t kMaxStepsLimit = 10000000;  // the most `max_steps:` may raise it to
inline constexpr double kMaxDuration_s = 86400.0;
inline constexpr double kMaxCycle_s = 3600.0;            // cycle and every phase
inline constexpr double kMaxAbsOnset_s = 172800.0;       // green onsets (after the time base)
inline constexpr double kMaxAbsPosition_m = 100000.0;    // every position along the route
inline constexpr double kMaxRoute_m = 100000.0;          // road start .. road end
inline constexpr double kMaxV2iRange_m = 10000.0;        // V2I and surroundings ranges
inline constexpr std::size_t kMaxSignals = 200;
inline constexpr const char* kReservedIds[] = {"road_start", "stop_sign", "road_end"};

struct Scenario {
  std::string name;
  std::string source_file;
  std::uint32_t seed = 1;                     // 0 .. kMaxSeed
  SimTimeMs step_ms = 100;                    // 1 .. 1000
  double max_duration_s = 600.0;              // one step .. kMaxDuration_s, at most max_steps steps
  std::int64_t max_steps = kDefaultMaxSteps;  // optional key `max_steps`, 1 .. kMaxStepsLimit

  double speed_limit_mps = 17.8;
  double network_start_m = 0.0;  // where the road begins (queue storage before the start signal)
  int lanes = 1;                 // road.lanes: lanes per direction of the generated road, 1..4
  double stop_sign_m = 0.0;      // all-way stop at the end
  double after_stop_m = 30.0;    // short edge after the stop sign

  SignalSpec start_signal;          // red, then green: the string queues at it
  std::vector<SignalSpec> signals;  // the corridor's signals, ascending position

  int virtual_vehicles = 13;               // ids 1..N from the front; the ego is last
  std::vector<int> automated_ids;          // virtual vehicles that are AV (range 0) or CAV
  // What the automated_ids vehicles run (traffic.automated_controller): nullopt = "auto", the rule
  // of SCENARIOS.md (AV at V2I range 0, CAV above); av, cav, cav-q, cav-fuel or glosa fixes it (the
  // CAV kinds at range 0 drive as the AV).
  std::optional<DriverKind> automated_controller;
  DriverKind ego_kind = DriverKind::kHuman;
  double v2i_range_m = 300.0;
  double vehicle_length_m = 4.5;
  double queue_spacing_m = 7.5;
  std::string human_parameter_set = "vissim";  // or "sumo"
  W99Parameters w99;
  HumanHeterogeneity human_heterogeneity;  // traffic.human_heterogeneity
  LaneChangeParameters lane_change;        // traffic.lane_change
  std::string sumo_emission_class = "PHEMlight5/PC_EU4_G";  // cross-check (tools/fuel_crosscheck.py)

  ControllersSpec controllers;  // optional `controllers:` section

  OutputSpec output;
  VilSpec vil;  // optional `vil:` section

  // `network:` instead of road:/start_signal:/signals: (issue 19).
  bool imported = false;
  NetworkSpec network;
  // The resolved corridor (core/corridor.h): filled by LoadScenario from either producer; a
  // scenario built in code gets it from Describe(), which the SUMO adapter calls when empty.
  CorridorDescription corridor;

  // All signals of the generated road in order of position: the start signal first (empty for
  // an imported network, whose signals are corridor.signals).
  [[nodiscard]] std::vector<SignalSpec> AllSignals() const;
  // Start of the measurement window: the start signal's first green onset at or after t = 0.
  // Imported networks: known only once SUMO runs the program (< 0 here; the metrics take it from
  // the start signal's SPaT at the first step).
  [[nodiscard]] double StartGreenTime() const;
  // Route position where the measurement window ends: 99% of start signal -> stop sign (imported:
  // -> the stop sign if the route has one, else the route's end).
  [[nodiscard]] double WindowEndPosition() const;
  // The start time of the run on SUMO's clock [ms] (network.begin_s; 0 for the generated road).
  [[nodiscard]] SimTimeMs BeginMs() const { return imported ? FromSeconds(network.begin_s) : 0; }
  // Where the road begins and ends along the route, and the stop line the string queues behind
  // (generated: network_start_m, stop sign + after_stop_m, the start signal; imported: the route's
  // first edge start, its end, and the first edge's end). The string's front is 5 m before it.
  [[nodiscard]] double RoadStartM() const { return imported ? corridor.start_m : network_start_m; }
  [[nodiscard]] double RoadEndM() const {
    return imported ? corridor.end_m : stop_sign_m + after_stop_m;
  }
  [[nodiscard]] double QueueHeadM() const;
  // The most lanes an edge of the route has (generated: road.lanes; imported: the network's).
  [[nodiscard]] int RoadLanes() const;
  // Is demand vehicle `id` hosted (network.demand_automated)? Seeded by (seed, id) with the
  // generator of the humans' draws, so independent of departure order.
  [[nodiscard]] bool DemandVehicleHosted(const std::string& id) const;
  // The corridor description: `corridor` when resolved, else the generated road's.
  [[nodiscard]] CorridorDescription Describe() const;
  // DriverKind of virtual vehicle `id` (1-based) given the V2I range rule of SCENARIOS.md.
  [[nodiscard]] DriverKind VirtualKind(int id) const;
  bool operator==(const Scenario&) const = default;
};

// The drawn parameters of every human of the scenario (virtual HVs and an HV ego), in id order.
// Deterministic in (seed, vehicle id, heterogeneity, w99).
[[nodiscard]] std::vector<HumanDriver> DrawHumanDrivers(const Scenario& s);

// Loads and validates a scenario; throws ConfigError naming file, key and problem.
// `overrides` are "dotted.key=value" assignments applied to the YAML document before it is read
// (e.g. "controllers.av.time_headway_s=0", the CLI's --set and the sweep's controller variants);
// the value is parsed as YAML, so the strict loader checks it like a key in the file.
[[nodiscard]] Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides = {});

// Validates a scenario built in code (LoadScenario calls this); throws ConfigError.
void ValidateScenario(const Scenario& s);

// The scenario as a document of the loader's own format, every key with the value in force (JSON,
// which is YAML: LoadScenario reads it back to an equal Scenario, source_file aside). Written from
// the field list the loader reads (scenario.cpp); config.json's "scenario".
[[nodiscard]] std::string ScenarioToJson(const Scenario& s);

// One key of the field list as the docs state it (docs/scenario-format.md's tables are generated
// from these by tools/scenario_doc). `section`: "" (top level), "road", "signal", "traffic", ...;
// `key`: the dotted path below it ("av.time_headway_s").
struct FieldDoc {
  std::string section, key;
  std::string type;          // "integer", "number", "string", "true/false", "list", "mapping", ...
  std::string default_text;  // "required", "optional" (a section) or the default Scenario's value
  std::string rule;          // "1 .. 1000", "(0, 70)", "`a` \| `b`", "" for none
  bool legacy = false;       // an older place of a key that moved
};
[[nodiscard]] std::vector<FieldDoc> DescribeScenarioFields();

}  // namespace ecovil::core
