#pragma once
// The SUMO adapter: one corridor simulation in this process through libsumo (one per process,
// STACK.md). Builds the network, starts SUMO, applies hosted behaviours, steps, and reads back every
// vehicle and signal once per step. libsumo errors are translated here.

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/scenario.h"
#include "core/sim_time.h"
#include "sim/network.h"
#include "sim/spat.h"

namespace ecovil::sim {

struct VehicleState {
  std::string id;
  core::DriverKind kind = core::DriverKind::kHuman;
  bool present = false;  // in the network this step
  bool arrived = false;  // left the network at the end of the route
  double s_m = 0.0;      // front bumper along the route (= network x)
  double x_m = 0.0, y_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double sumo_fuel_mgps = 0.0;  // SUMO's emission model (getFuelConsumption, mg/s in 1.15)
  std::string leader_id;        // empty when none within the lookahead
  double gap_m = -1.0;          // bumper-to-bumper gap to the leader (minGap excluded), -1 if none
  int route_index = -1;         // imported networks: index of its edge on the route (SUMO's)
  int lane = 0;                 // lane index on its edge, 0 = rightmost (SUMO's getLaneIndex)
};

// What a hosted (automated) vehicle's controller sees each step.
struct BehaviourInput {
  core::SimTimeMs now_ms = 0;
  double step_s = 0.1;
  const VehicleState* self = nullptr;
  const VehicleState* leader = nullptr;      // nullptr when none
  const std::vector<SignalSpat>* signals = nullptr;  // all signals, ascending position
  double speed_limit_mps = 0.0;
  double stop_sign_m = 0.0;
  const VehicleState* follower = nullptr;  // the vehicle whose leader is `self` (single lane)
  const std::vector<VehicleState>* vehicles = nullptr;  // every vehicle (present or not), id order
};

// A vehicle behaviour hosted in SUMO: returns the commanded acceleration for the next step.
// Applied with setSpeed(v + a dt) under speed mode 32 (CONTROLLERS.md); the behaviour clamps.
class HostedBehaviour {
 public:
  virtual ~HostedBehaviour() = default;
  virtual double CommandAccel(const BehaviourInput& in) = 0;
};

// Live view (docs/watching-and-reopening.md): libsumo's own GUI mode, sumo-gui drawn in this
// process. After a GUI run the corridor closes SUMO's output files but not the GUI (SUMO 1.15's
// GUI teardown can hang): the process must end with std::_Exit once its own outputs are written.
struct GuiOptions {
  bool enabled = false;
  int delay_ms = 100;             // wall time per step, paced by the corridor (100 at 0.1 s steps: real time)
  std::string screenshot_file;    // non-empty: a screenshot of the view at screenshot_s
  double screenshot_s = 60.0;
};

struct CorridorOptions {
  std::string work_dir;          // network, SUMO log and outputs go here
  bool fcd_output = true;        // <work_dir>/fcd.xml
  bool tripinfo_output = true;   // <work_dir>/tripinfo.xml
  bool fcd_gzip = false;         // <work_dir>/fcd.xml.gz instead (SUMO compresses by the name)
  bool write_sumocfg = true;     // <work_dir>/run.sumocfg: reopens the run in plain sumo / sumo-gui
  double leader_lookahead_m = 250.0;
  GuiOptions gui{};  // off by default
  // Imported networks with network.demand_automated: builds the behaviour of a demand vehicle the
  // seeded draw hosts (kind = the share's controller); empty: the demand stays SUMO's.
  std::function<std::unique_ptr<HostedBehaviour>(const std::string& id, core::DriverKind kind)>
      demand_behaviour;
};

// SUMO speed modes (CONTROLLERS.md, docs/own-corridor.md). On the generated road a hosted vehicle
// runs under 32: its commanded speed is taken as it is (the controllers keep their own limits and
// stop at red). On an imported network junctions have foes (cross streets, turning demand): a
// hosted vehicle runs under SUMO's default 31, so the commanded speed is an upper bound that SUMO
// lowers for a leader (safe speed), for right of way at and inside junctions and at a red light.
// Measured: under 8 (right of way without the safe-speed bound) hosted CAVs turning left with
// a permissive green collided inside netgenerate grid junctions (tools/bench_imported.sh).
inline constexpr int kSpeedModeGenerated = 32;
inline constexpr int kSpeedModeImported = 31;
// SUMO lane-change modes (bits: strategic 0-1, cooperative 2-3, speed gain 4-5, keep right 6-7,
// respect others 8-9, sublane 10-11) of hosted vehicles on a road with several lanes:
// controllers.lane_policy "keep" = strategic changes only (those its route needs), respecting
// others' gaps; "sumo" = SUMO's default 1621 (LC2013 changes for speed and keeps right too). The
// VIL ego changes no lane by itself: the car's pose picks its lane.
inline constexpr int kLaneChangeModeKeep = 0b010'10'00'00'00'01;  // 1537
inline constexpr int kLaneChangeModeSumo = 1621;
inline constexpr int kLaneChangeModeEgo = 0;

// Signals ahead a hosted demand vehicle is given (as many as the planner's preview lists,
// planner::kMaxRouteSignals; the controller uses the nearest of them).
inline constexpr std::size_t kMaxSignalsAhead = 16;

class Corridor {
 public:
  Corridor(const core::Scenario& scenario, CorridorOptions options);
  ~Corridor();
  Corridor(const Corridor&) = delete;
  Corridor& operator=(const Corridor&) = delete;

  // Takes ownership; the vehicle runs under speed mode 32 from its insertion on.
  void SetBehaviour(const std::string& vehicle_id, std::unique_ptr<HostedBehaviour> behaviour);

  // Vehicle-in-the-loop ego input for the next Step() only (VIL.md "One tick", step 2), applied
  // before the hosted behaviours when the ego is in the network. InjectEgo places it at a network
  // pose (moveToXY(ego, "", 0, x, y, heading_deg, keepRoute=2)) and sets its speed; CommandEgoSpeed
  // only sets its speed (held before the first sample, braking while the car is stale). The ego
  // runs under speed mode 32 from its first input on; give it no hosted behaviour. A SUMO error
  // here is counted (ego_input_errors), not thrown: the session goes on.
  void InjectEgo(double x_m, double y_m, double heading_deg, double speed_mps);
  void CommandEgoSpeed(double speed_mps);
  // Imported networks (VIL.md's mapping: distance along the track = distance along the route):
  // places the ego's front bumper on the route at `s_m` (in its current lane on the edge there,
  // or on the junction lane there; SUMO's moveTo) and sets its speed.
  void InjectEgoAtRoute(double s_m, double speed_mps);
  [[nodiscard]] int ego_input_errors() const { return ego_input_errors_; }

  // Applies the hosted behaviours, advances SUMO one step, refreshes vehicles and SPaT.
  void Step();

  [[nodiscard]] core::SimTimeMs now_ms() const { return now_ms_; }
  [[nodiscard]] const std::vector<VehicleState>& vehicles() const { return vehicles_; }
  // The ego, the last vehicle of the string (valid from construction on, present or not).
  [[nodiscard]] const VehicleState& ego() const { return vehicles_.back(); }
  // What the hosted behaviour of `self` (an element of vehicles()) sees this step: its leader by
  // SUMO's getLeader, its nearest follower, the SPaT, the speed limit and the stop sign.
  [[nodiscard]] BehaviourInput BehaviourInputFor(const VehicleState& self) const;
  [[nodiscard]] const std::vector<SignalSpat>& spat() const { return spat_; }
  [[nodiscard]] int collisions_this_step() const { return collisions_this_step_; }
  [[nodiscard]] const std::vector<std::string>& colliding_ids() const { return colliding_ids_; }
  [[nodiscard]] bool AllArrived() const;
  [[nodiscard]] const core::Scenario& scenario() const { return scenario_; }

  // The SUMO version string libsumo reports.
  [[nodiscard]] static std::string SumoVersion();
  // Imported networks: demand vehicles hosted so far (network.demand_automated), collisions SUMO
  // reported among vehicles outside the string.
  [[nodiscard]] const std::vector<std::string>& hosted_demand_ids() const {
    return hosted_demand_ids_;
  }
  [[nodiscard]] int background_collisions() const { return background_collisions_; }
  // Of them, collisions of a hosted demand vehicle (counted in the run's integrity).
  [[nodiscard]] int hosted_demand_collisions() const { return hosted_demand_collisions_; }
  // Every collision SUMO reported, once per event (a pair still overlapping the next step is the
  // same event): who, where, and whether the string or a hosted demand vehicle was involved.
  struct CollisionEvent {
    core::SimTimeMs time_ms = 0;
    std::string collider, victim, type, lane;
    double pos_m = 0.0;
    bool string = false;  // a vehicle of the string took part
    bool hosted = false;  // a hosted demand vehicle took part
  };
  [[nodiscard]] const std::vector<CollisionEvent>& collision_events() const {
    return collision_events_;
  }
  // <work_dir>/collisions.csv, one row per event (imported networks always; generated ones only
  // with a collision). Also written when the corridor closes.
  void WriteCollisionEvents() const;
  [[nodiscard]] bool gui() const { return options_.gui.enabled; }

 private:
  void Refresh();
  void RefreshSpat();
  void UpdateGui();
  bool gui_tracking_ = false;
  std::chrono::steady_clock::time_point gui_next_step_{};
  bool gui_screenshot_taken_ = false;

  core::Scenario scenario_;
  CorridorOptions options_;
  NetworkFiles net_;
  core::SimTimeMs now_ms_ = 0;
  std::vector<VehicleState> vehicles_;
  std::vector<std::unique_ptr<HostedBehaviour>> behaviours_;  // parallel to vehicles_
  std::vector<bool> speed_mode_set_;
  std::vector<double> min_gap_m_;  // per vehicle: SUMO's minGap (a human's drawn CC0), parallel to vehicles_
  // One traffic light as SUMO runs it: the program in force, its phases, when the phase began.
  struct TlsPhase {
    core::SimTimeMs duration_ms = 0, min_ms = -1, max_ms = -1;
    std::string state;
  };
  struct TlsTrack {
    std::string program_id;
    std::vector<TlsPhase> phases;
    bool ranged = false;  // a phase with a duration range (actuated)
    std::map<int, std::vector<ProgramPhase>> link_phases;  // per link index, built once per program
    int phase = -1;
    core::SimTimeMs phase_start_ms = -1;
    core::SimTimeMs next_switch_ms = 0;
  };
  void RefreshTls(const std::string& id, TlsTrack& t);
  [[nodiscard]] SignalSpat SpatFor(TlsTrack& t, int link_index) const;
  std::map<std::string, TlsTrack> tls_;
  struct SignalProgram {
    std::string id;
    double position_m;
    int link_index = 0;
  };
  std::vector<SignalProgram> programs_;
  // Imported networks.
  void RefreshImported(VehicleState& v);
  void StepDemand(double step_s);
  int speed_mode_ = kSpeedModeGenerated;
  bool multi_lane_ = false;  // a route edge with more than one lane: lanes are read and set
  int lane_change_mode_ = kLaneChangeModeKeep;
  std::vector<VehicleState>
      others_;  // non-string leaders / followers of hosted vehicles, this step
  struct HostedDemand {
    VehicleState state;
    std::unique_ptr<HostedBehaviour> behaviour;
    double depart_pos_m = 0.0;
    std::vector<SignalSpat> spat;
  };
  std::vector<HostedDemand> hosted_demand_;
  std::vector<std::string> hosted_demand_ids_;
  int background_collisions_ = 0;
  int hosted_demand_collisions_ = 0;
  std::vector<CollisionEvent> collision_events_;
  std::set<std::pair<std::string, std::string>> colliding_pairs_;  // last step's
  void RecordCollisions();
  [[nodiscard]] bool IsHostedDemand(const std::string& id) const;
  [[nodiscard]] bool IsStringVehicle(const std::string& id) const;
  std::vector<std::string> arrived_ids_;  // SUMO's arrivals of the last step (Refresh)
  void FillBackground(const std::string& id, VehicleState& out) const;
  std::vector<SignalSpat> spat_;
  int collisions_this_step_ = 0;
  std::vector<std::string> colliding_ids_;
  bool running_ = false;
  enum class EgoInput { kNone, kPose, kSpeed, kRoute };
  void ApplyEgoInput();
  // The lane and lane position of route position s_m (imported networks; InjectEgoAtRoute).
  [[nodiscard]] std::pair<std::string, double> RouteLaneAt(double s_m,
                                                           const std::string& current_lane) const;
  EgoInput ego_input_ = EgoInput::kNone;
  double ego_x_m_ = 0.0, ego_y_m_ = 0.0, ego_heading_deg_ = 0.0, ego_speed_mps_ = 0.0,
         ego_s_m_ = 0.0;
  int ego_input_errors_ = 0;
};

}  // namespace ecovil::sim
