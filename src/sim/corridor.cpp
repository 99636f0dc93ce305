#include "sim/corridor.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/file_io.h"
#include "sim/sumocfg.h"

namespace ecovil::sim {

namespace {

// libsumo throws TraCIException / FatalTraCIError, and sometimes plain std::exception (STACK.md).
template <typename F>
auto Sumo(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const libsumo::TraCIException& e) {
    throw std::runtime_error(std::string("SUMO error in ") + what + ": " + e.what());
  } catch (const libsumo::FatalTraCIError& e) {
    throw std::runtime_error(std::string("SUMO fatal error in ") + what + ": " + e.what());
  }
}

// SUMO's registry of output files (utils/iodevices/OutputDevice.h in SUMO's sources; exported by
// libsumocpp, no header ships with it). Used only to end a GUI run, see ~Corridor.
}  // namespace
}  // namespace ecovil::sim
class OutputDevice {
 public:
  // NOLINTNEXTLINE(readability-identifier-naming): SUMO's own name
  static void closeAll(bool keepErrorRetrievers);
};
namespace ecovil::sim {
namespace {

bool Valid(double v) { return v > libsumo::INVALID_DOUBLE_VALUE + 1.0; }

}  // namespace

Corridor::Corridor(const core::Scenario& scenario, CorridorOptions options)
    : scenario_(scenario), options_(std::move(options)) {
  setenv("SUMO_HOME", "/usr/share/sumo", 0);  // PHEMlight classes need it (STACK.md)
  // SUMO splits its file-list options (-r, --additional-files) at commas: such a path would be
  // misread, so it is refused here with a clear message rather than failing inside SUMO.
  if (options_.work_dir.find(',') != std::string::npos) {
    throw std::invalid_argument("run directory '" + options_.work_dir + "' contains a comma, which SUMO cannot take");
  }
  std::filesystem::create_directories(options_.work_dir);
  scenario_.corridor = scenario_.Describe();  // resolved by LoadScenario; built in code: here
  std::string routes;
  std::string additional;
  if (scenario_.imported) {
    const auto no_comma = [](const std::string& path) {
      if (path.find(',') != std::string::npos) {
        throw std::invalid_argument("'" + path +
                                    "' contains a comma, which SUMO's file lists cannot take");
      }
      return path;
    };
    net_ = PrepareImportedNetwork(scenario_, options_.work_dir + "/net");
    routes = no_comma(net_.routes_file);
    for (const auto& d : scenario_.network.demand) routes += "," + no_comma(d);
    for (const auto& a : scenario_.network.additional)
      additional += (additional.empty() ? "" : ",") + no_comma(a);
    // After the user's files, so that their programs are loaded when the recording attaches.
    additional += (additional.empty() ? "" : ",") + no_comma(net_.tls_record_file);
    speed_mode_ = kSpeedModeImported;
  } else {
    net_ = BuildNetwork(scenario_, options_.work_dir + "/net");
    routes = net_.routes_file;
  }
  now_ms_ = scenario_.BeginMs();
  multi_lane_ = scenario_.RoadLanes() > 1;
  lane_change_mode_ =
      scenario_.controllers.lane_policy == "sumo" ? kLaneChangeModeSumo : kLaneChangeModeKeep;

  const double step_s = core::ToSeconds(scenario_.step_ms);
  const std::string begin =
      scenario_.imported ? std::to_string(scenario_.network.begin_s) : std::string("0");
  // clang-format off
  std::vector<std::string> args = {
      "sumo", "-n", net_.net_file, "-r", routes,
      "--step-length", std::to_string(step_s),
      "--begin", begin,
      "--end", std::to_string(scenario_.max_duration_s + core::ToSeconds(scenario_.BeginMs())),
      "--seed", std::to_string(scenario_.seed),
      "--no-step-log", "true",
      "--time-to-teleport", "-1",
      "--collision.action", "warn",
      "--collision.check-junctions", "true",
      "--collision.mingap-factor", "0",  // a collision is bumper overlap, not a gap below minGap
      "--xml-validation", "never",
      "--log", options_.work_dir + "/sumo.log",
      "--device.emissions.probability", "1",
  };
  // clang-format on
  if (!additional.empty()) args.insert(args.end(), {"--additional-files", additional});
  if (options_.fcd_output) {
    const std::string fcd = options_.work_dir + (options_.fcd_gzip ? "/fcd.xml.gz" : "/fcd.xml");
    args.insert(args.end(), {"--fcd-output", fcd, "--fcd-output.acceleration", "true"});
  }
  if (options_.tripinfo_output) {
    args.insert(args.end(), {"--tripinfo-output", options_.work_dir + "/tripinfo.xml"});
    // The network's own traffic is summarised from tripinfo: those still driving at the end count.
    if (scenario_.imported) args.insert(args.end(), {"--tripinfo-output.write-unfinished", "true"});
  }
  if (options_.write_sumocfg) {
    std::ofstream cfg(options_.work_dir + "/run.sumocfg", std::ios::binary);
    cfg << SumoConfigXml(args, options_.work_dir);
    if (!cfg) throw std::runtime_error("cannot write " + options_.work_dir + "/run.sumocfg");
  }
  if (options_.gui.enabled) {
    // Without a display FOX fails inside SUMO and the process dies with a heap error: say so first.
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0') {
      throw std::runtime_error(
          "--gui needs a display, and DISPLAY is not set (on a machine without one: "
          "xvfb-run -a ecovil ... --gui --gui-screenshot shot.png)");
    }
    // libsumo's GUI mode (the Debian build links sumo-gui): same simulation, drawn as it steps.
    args.front() = "sumo-gui";
    args.insert(args.end(), {"--window-size", "1280,720"});
    // SUMO 1.15's libsumo::GUI::start copies the arguments into a new char*[n], and FOX's
    // FXApp::init then writes one pointer past its end (valgrind: "invalid write of size 8, 0 bytes
    // after a block of size 8n"). glibc's chunk padding absorbs that write only when n is even;
    // with an odd count it overwrote the next chunk's header and the process aborted later in
    // free()
    // (`serve --gui` with a long --out). So the count is kept even: "--start" alone or with "true".
    if (args.size() % 2 == 0) {
      args.insert(args.end(), {"--start", "true"});
    } else {
      args.push_back("--start");
    }
  }
  Sumo("start", [&] { libsumo::Simulation::start(args); });
  running_ = true;

  const int n = scenario_.virtual_vehicles + 1;
  vehicles_.resize(n);
  behaviours_.resize(n);
  speed_mode_set_.assign(n, false);
  min_gap_m_.assign(n, kAutomatedMinGap_m);  // the automated vTypes' minGap
  const auto humans = core::DrawHumanDrivers(scenario_);
  for (int k = 1; k <= n; ++k) {
    auto& v = vehicles_[k - 1];
    const bool ego = k == n;
    v.id = ego ? std::string(kEgoId) : std::to_string(k);
    v.kind = ego ? scenario_.ego_kind : scenario_.VirtualKind(k);
    for (const auto& d : humans) {
      if (d.vehicle_id == v.id) min_gap_m_[k - 1] = d.cc0_m;
    }
  }
  for (const auto& [tls, program] : scenario_.network.tls_program) {
    Sumo("setProgram",
         [&, &tls = tls, &program = program] { libsumo::TrafficLight::setProgram(tls, program); });
  }
  for (const auto& sig : scenario_.corridor.signals) {
    programs_.push_back({sig.id, sig.position_m, sig.link_index});
    tls_.try_emplace(sig.id);
  }
  Refresh();
}

void Corridor::WriteCollisionEvents() const {
  if (!scenario_.imported && collision_events_.empty()) return;
  std::ostringstream out;
  out << "time_s,collider,victim,type,lane,pos_m,string,hosted_demand\n";
  for (const auto& e : collision_events_) {
    out << core::ToSeconds(e.time_ms) << ',' << e.collider << ',' << e.victim << ',' << e.type
        << ',' << e.lane << ',' << e.pos_m << ',' << (e.string ? 1 : 0) << ',' << (e.hosted ? 1 : 0)
        << '\n';
  }
  core::WriteFileAtomic(options_.work_dir + "/collisions.csv", out.str());
}

Corridor::~Corridor() {
  try {
    WriteCollisionEvents();
  } catch (...) {
    // best effort from a destructor: the counts are in the summary either way
  }
  if (running_ && options_.gui.enabled) {
    // SUMO 1.15's GUI::close (from Simulation::close) can wait forever: ~GUIApplicationWindow joins
    // the GUI thread while it sleeps in FOX's event loop with no event to wake it. Complete and
    // close the output files (FCD, tripinfo, log) instead and leave the window to the process's
    // end, which must then be std::_Exit (GuiOptions).
    try {
      OutputDevice::closeAll(false);
    } catch (...) {
      // as below
    }
    return;
  }
  if (running_) {
    try {
      libsumo::Simulation::close();
    } catch (...) {
      // closing must not throw from a destructor; SUMO already reported through its log
    }
  }
}

std::string Corridor::SumoVersion() {
  try {
    return libsumo::Simulation::getVersion().second;
  } catch (...) {
    return "unknown";
  }
}

void Corridor::SetBehaviour(const std::string& vehicle_id, std::unique_ptr<HostedBehaviour> behaviour) {
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    if (vehicles_[i].id == vehicle_id) {
      behaviours_[i] = std::move(behaviour);
      return;
    }
  }
  throw std::invalid_argument("no vehicle '" + vehicle_id + "' in the corridor");
}

void Corridor::InjectEgo(double x_m, double y_m, double heading_deg, double speed_mps) {
  ego_input_ = EgoInput::kPose;
  ego_x_m_ = x_m;
  ego_y_m_ = y_m;
  ego_heading_deg_ = heading_deg;
  ego_speed_mps_ = std::max(0.0, speed_mps);
}

void Corridor::InjectEgoAtRoute(double s_m, double speed_mps) {
  ego_input_ = EgoInput::kRoute;
  ego_s_m_ = s_m;
  ego_speed_mps_ = std::max(0.0, speed_mps);
}

std::pair<std::string, double> Corridor::RouteLaneAt(double s_m,
                                                     const std::string& current_lane) const {
  const auto& c = scenario_.corridor;
  std::size_t k = 0;
  while (k + 1 < c.edges.size() && s_m >= c.edges[k + 1].start_m) ++k;
  const core::RouteEdge& e = c.edges[k];
  if (s_m > e.start_m + e.length_m) {
    // Inside the junction after edge k: the junction lane that starts last at or before s_m (the
    // one the vehicle is on, when it is on one of them).
    const core::InternalLaneOffset* best = nullptr;
    for (const auto& l : c.internal_lanes) {
      if (l.start_m < e.start_m + e.length_m - 1e-9 || l.start_m > s_m) continue;
      if (best == nullptr || l.start_m > best->start_m || l.lane_id == current_lane) best = &l;
    }
    if (best != nullptr) return {best->lane_id, s_m - best->start_m};
  }
  // On edge k: its current lane there, else the string's lane on the first edge (lane 0 beyond).
  std::string lane = current_lane;
  if (lane.rfind(e.id + "_", 0) != 0)
    lane = e.id + "_" + std::to_string(k == 0 ? c.string_lane : 0);
  return {lane, std::clamp(s_m - e.start_m, 0.0, e.length_m)};
}

void Corridor::CommandEgoSpeed(double speed_mps) {
  ego_input_ = EgoInput::kSpeed;
  ego_speed_mps_ = std::max(0.0, speed_mps);
}

void Corridor::ApplyEgoInput() {
  const EgoInput input = ego_input_;
  ego_input_ = EgoInput::kNone;
  if (input == EgoInput::kNone || vehicles_.empty()) return;
  const std::size_t i = vehicles_.size() - 1;  // the ego is last
  if (!vehicles_[i].present) return;
  const std::string& id = vehicles_[i].id;
  try {
    if (!speed_mode_set_[i]) {
      libsumo::Vehicle::setSpeedMode(id, 32);
      if (multi_lane_) libsumo::Vehicle::setLaneChangeMode(id, kLaneChangeModeEgo);
      speed_mode_set_[i] = true;
    }
    // keepRoute=2: map onto the closest lane of the network, keep the route (STACK.md).
    if (input == EgoInput::kPose) {
      libsumo::Vehicle::moveToXY(id, "", 0, ego_x_m_, ego_y_m_, ego_heading_deg_, 2);
    }
    if (input == EgoInput::kRoute) {
      const auto [lane, pos] = RouteLaneAt(ego_s_m_, libsumo::Vehicle::getLaneID(id));
      libsumo::Vehicle::moveTo(id, lane, pos);
    }
    libsumo::Vehicle::setSpeed(id, ego_speed_mps_);
  } catch (const std::exception&) {
    ++ego_input_errors_;
  }
}

void Corridor::Step() {
  const double step_s = core::ToSeconds(scenario_.step_ms);
  ApplyEgoInput();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    if (!behaviours_[i] || !vehicles_[i].present) continue;
    const auto& self = vehicles_[i];
    if (!speed_mode_set_[i]) {
      Sumo("setSpeedMode", [&] { libsumo::Vehicle::setSpeedMode(self.id, speed_mode_); });
      if (multi_lane_) {
        Sumo("setLaneChangeMode",
             [&] { libsumo::Vehicle::setLaneChangeMode(self.id, lane_change_mode_); });
      }
      speed_mode_set_[i] = true;
    }
    const double a = behaviours_[i]->CommandAccel(BehaviourInputFor(self));
    const double v_cmd = std::max(0.0, self.speed_mps + a * step_s);
    Sumo("setSpeed", [&] { libsumo::Vehicle::setSpeed(self.id, v_cmd); });
  }
  if (scenario_.imported) StepDemand(step_s);
  Sumo("simulationStep", [] { libsumo::Simulation::step(); });
  now_ms_ += scenario_.step_ms;
  Refresh();
  if (options_.gui.enabled) UpdateGui();
}

BehaviourInput Corridor::BehaviourInputFor(const VehicleState& self) const {
  const VehicleState* leader = nullptr;
  const VehicleState* follower = nullptr;
  for (const auto& o : vehicles_) {
    if (!o.present) continue;
    if (o.id == self.leader_id) leader = &o;
    if (o.leader_id == self.id && (follower == nullptr || o.gap_m < follower->gap_m)) follower = &o;
  }
  // Imported networks: the leader and follower may be the network's own traffic (lane-aware,
  // SUMO's), and the speed limit is the current edge's (the generated road has one limit).
  for (const auto& o : others_) {
    if (leader == nullptr && o.id == self.leader_id) leader = &o;
    if (o.leader_id == self.id && (follower == nullptr || o.gap_m < follower->gap_m)) follower = &o;
  }
  const auto& c = scenario_.corridor;
  const double limit = self.route_index >= 0 && self.route_index < static_cast<int>(c.edges.size())
                           ? c.edges[static_cast<std::size_t>(self.route_index)].speed_mps
                           : c.speed_limit_mps;
  return {now_ms_,       core::ToSeconds(scenario_.step_ms),
          &self,         leader,
          &spat_,        limit,
          c.stop_sign_m, follower,
          &vehicles_};
}

void Corridor::UpdateGui() {
  // sumo-gui's own --delay does not act in libsumo's GUI mode (measured: 300 steps at 10 ms took
  // 1.1 s): pace the steps here, from the previous step's deadline, never catching up after a stall.
  if (options_.gui.delay_ms > 0) {
    const auto now = std::chrono::steady_clock::now();
    const auto period = std::chrono::milliseconds(options_.gui.delay_ms);
    gui_next_step_ = gui_next_step_ + period < now ? now : gui_next_step_ + period;
    std::this_thread::sleep_until(gui_next_step_);
  }
  // Follow the ego with a 240 m wide view once it is in; a screenshot at the requested time.
  const VehicleState& ego = this->ego();
  try {
    if (!gui_tracking_ && ego.present) {
      libsumo::GUI::setBoundary(DEFAULT_VIEW, ego.x_m - 120.0, ego.y_m - 40.0, ego.x_m + 120.0, ego.y_m + 40.0);
      libsumo::GUI::trackVehicle(DEFAULT_VIEW, ego.id);
      gui_tracking_ = true;
    }
    if (!gui_screenshot_taken_ && !options_.gui.screenshot_file.empty() &&
        now_ms_ >= core::FromSeconds(options_.gui.screenshot_s)) {
      libsumo::GUI::screenshot(DEFAULT_VIEW, options_.gui.screenshot_file);
      gui_screenshot_taken_ = true;
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("SUMO GUI error: ") + e.what());
  }
}

void Corridor::Refresh() {
  const auto ids = Sumo("getIDList", [] { return libsumo::Vehicle::getIDList(); });
  arrived_ids_ = Sumo("getArrivedIDList", [] { return libsumo::Simulation::getArrivedIDList(); });
  const auto& arrived = arrived_ids_;
  for (std::size_t vi = 0; vi < vehicles_.size(); ++vi) {
    VehicleState& v = vehicles_[vi];
    const bool present = std::find(ids.begin(), ids.end(), v.id) != ids.end();
    if (!present) {
      if (v.present || std::find(arrived.begin(), arrived.end(), v.id) != arrived.end()) v.arrived = true;
      v.present = false;
      v.speed_mps = 0.0;
      v.accel_mps2 = 0.0;
      v.sumo_fuel_mgps = 0.0;
      v.leader_id.clear();
      v.gap_m = -1.0;
      continue;
    }
    v.present = true;
    const auto pos = Sumo("getPosition", [&] { return libsumo::Vehicle::getPosition(v.id); });
    v.x_m = pos.x;
    v.y_m = pos.y;
    if (scenario_.imported) {
      RefreshImported(v);
    } else {
      v.s_m = pos.x;  // the road runs along x: route position = x
    }
    v.speed_mps = Sumo("getSpeed", [&] { return libsumo::Vehicle::getSpeed(v.id); });
    v.accel_mps2 = Sumo("getAcceleration", [&] { return libsumo::Vehicle::getAcceleration(v.id); });
    if (multi_lane_)
      v.lane = Sumo("getLaneIndex", [&] { return libsumo::Vehicle::getLaneIndex(v.id); });
    const double fuel = Sumo("getFuelConsumption", [&] { return libsumo::Vehicle::getFuelConsumption(v.id); });
    v.sumo_fuel_mgps = Valid(fuel) ? fuel : 0.0;
    const auto lead = Sumo("getLeader", [&] { return libsumo::Vehicle::getLeader(v.id, options_.leader_lookahead_m); });
    v.leader_id = lead.first;
    // getLeader's distance excludes the follower's minGap; report the bumper-to-bumper gap.
    if (lead.first.empty()) {
      v.gap_m = -1.0;
    } else {
      v.gap_m = lead.second + min_gap_m_[vi];
    }
  }
  collisions_this_step_ = Sumo("getCollidingVehiclesNumber", [] { return libsumo::Simulation::getCollidingVehiclesNumber(); });
  colliding_ids_ = collisions_this_step_ > 0
                       ? Sumo("getCollidingVehiclesIDList", [] { return libsumo::Simulation::getCollidingVehiclesIDList(); })
                       : std::vector<std::string>{};
  RecordCollisions();
  if (scenario_.imported) {
    for (const auto& id : colliding_ids_) {
      if (IsStringVehicle(id)) continue;
      ++background_collisions_;
      if (IsHostedDemand(id)) ++hosted_demand_collisions_;
    }
    // Leaders and followers of hosted vehicles outside the string (the network's traffic, a
    // hosted demand vehicle among it): their state this step.
    others_.clear();
    for (std::size_t vi = 0; vi < vehicles_.size(); ++vi) {
      const VehicleState& v = vehicles_[vi];
      if (!v.present) continue;
      if (!v.leader_id.empty() && !IsStringVehicle(v.leader_id)) {
        VehicleState o;
        FillBackground(v.leader_id, o);
        others_.push_back(o);
      }
      if (behaviours_[vi] != nullptr) {
        const auto f = Sumo("getFollower", [&] {
          return libsumo::Vehicle::getFollower(v.id, options_.leader_lookahead_m);
        });
        if (!f.first.empty() && !IsStringVehicle(f.first)) {
          VehicleState o;
          FillBackground(f.first, o);
          o.leader_id = v.id;
          o.gap_m = f.second + kAutomatedMinGap_m;
          others_.push_back(o);
        }
      }
    }
  }
  RefreshSpat();
}

void Corridor::RefreshTls(const std::string& id, TlsTrack& t) {
  const std::string program =
      Sumo("getProgram", [&] { return libsumo::TrafficLight::getProgram(id); });
  if (program != t.program_id || t.phases.empty()) {
    // First sight, or a program switched during the run: follow the one in force.
    const auto logics =
        Sumo("getAllProgramLogics", [&] { return libsumo::TrafficLight::getAllProgramLogics(id); });
    const libsumo::TraCILogic* logic = nullptr;
    for (const auto& l : logics) {
      if (l.programID == program) logic = &l;
    }
    if (logic == nullptr && !logics.empty()) logic = &logics.front();
    if (logic == nullptr)
      throw std::runtime_error("signal '" + id + "' has no program in the network");
    t.program_id = program;
    t.phases.clear();
    t.link_phases.clear();
    t.ranged = false;
    for (const auto& ph : logic->phases) {
      TlsPhase p;
      p.duration_ms = core::FromSeconds(ph->duration);
      if (Valid(ph->minDur) && ph->minDur >= 0.0) p.min_ms = core::FromSeconds(ph->minDur);
      if (Valid(ph->maxDur) && ph->maxDur >= 0.0) p.max_ms = core::FromSeconds(ph->maxDur);
      p.state = ph->state;
      t.ranged = t.ranged || (p.min_ms >= 0 && p.max_ms >= 0 && p.min_ms != p.max_ms);
      t.phases.push_back(std::move(p));
    }
    t.phase = -1;
  }
  const int phase = Sumo("getPhase", [&] { return libsumo::TrafficLight::getPhase(id); });
  if (phase != t.phase) {
    t.phase_start_ms = t.phase < 0 ? -1 : now_ms_;  // unknown at first sight: from the schedule
    t.phase = phase;
  }
  t.next_switch_ms = core::FromSeconds(
      Sumo("getNextSwitch", [&] { return libsumo::TrafficLight::getNextSwitch(id); }));
}

SignalSpat Corridor::SpatFor(TlsTrack& t, int link_index) const {
  // The link's phases are built once per program (RefreshTls clears them on a switch): the
  // per-step path only looks them up.
  auto it = t.link_phases.find(link_index);
  if (it == t.link_phases.end()) {
    std::vector<ProgramPhase> phases;
    phases.reserve(t.phases.size());
    for (const auto& ph : t.phases) {
      const bool has = link_index >= 0 && link_index < static_cast<int>(ph.state.size());
      ProgramPhase p;
      p.duration_ms = ph.duration_ms;
      p.state =
          core::LightStateFromSumo(has ? ph.state[static_cast<std::size_t>(link_index)] : 'r');
      p.min_duration_ms = ph.min_ms;
      p.max_duration_ms = ph.max_ms;
      phases.push_back(p);
    }
    it = t.link_phases.emplace(link_index, std::move(phases)).first;
  }
  const core::SimTimeMs start =
      t.ranged && t.phase_start_ms >= 0 ? t.phase_start_ms : kUnknownPhaseStart;
  return BuildSpat(it->second, t.phase, t.next_switch_ms, now_ms_, 3, start);
}

void Corridor::RefreshSpat() {
  spat_.resize(programs_.size());
  for (auto& [id, t] : tls_) RefreshTls(id, t);
  for (std::size_t i = 0; i < programs_.size(); ++i) {
    const auto& p = programs_[i];
    spat_[i] = SpatFor(tls_.at(p.id), p.link_index);
    spat_[i].id = p.id;
    spat_[i].position_m = p.position_m;
  }
}

bool Corridor::IsStringVehicle(const std::string& id) const {
  return std::any_of(vehicles_.begin(), vehicles_.end(),
                     [&](const VehicleState& v) { return v.id == id; });
}

bool Corridor::IsHostedDemand(const std::string& id) const {
  return std::any_of(hosted_demand_.begin(), hosted_demand_.end(),
                     [&](const HostedDemand& h) { return h.state.id == id; });
}

void Corridor::RecordCollisions() {
  if (collisions_this_step_ == 0) {
    colliding_pairs_.clear();
    return;
  }
  const auto now = Sumo("getCollisions", [] { return libsumo::Simulation::getCollisions(); });
  std::set<std::pair<std::string, std::string>> pairs;
  for (const auto& c : now) {
    auto pair = std::minmax(c.collider, c.victim);
    pairs.emplace(pair.first, pair.second);
    if (colliding_pairs_.count({pair.first, pair.second}) > 0) continue;  // the same event
    CollisionEvent e;
    e.time_ms = now_ms_;
    e.collider = c.collider;
    e.victim = c.victim;
    e.type = c.type;
    e.lane = c.lane;
    e.pos_m = c.pos;
    e.string = IsStringVehicle(c.collider) || IsStringVehicle(c.victim);
    e.hosted = IsHostedDemand(c.collider) || IsHostedDemand(c.victim);
    collision_events_.push_back(std::move(e));
  }
  colliding_pairs_ = std::move(pairs);
}

void Corridor::FillBackground(const std::string& id, VehicleState& o) const {
  o.id = id;
  o.present = true;
  o.speed_mps = Sumo("getSpeed", [&] { return libsumo::Vehicle::getSpeed(id); });
  o.accel_mps2 = Sumo("getAcceleration", [&] { return libsumo::Vehicle::getAcceleration(id); });
}

void Corridor::RefreshImported(VehicleState& v) {
  const std::string lane = Sumo("getLaneID", [&] { return libsumo::Vehicle::getLaneID(v.id); });
  const int index = Sumo("getRouteIndex", [&] { return libsumo::Vehicle::getRouteIndex(v.id); });
  const double pos =
      Sumo("getLanePosition", [&] { return libsumo::Vehicle::getLanePosition(v.id); });
  const double s = scenario_.corridor.RoutePosition(lane, index, pos);
  // Off the route's lanes (a VIL pose mapped elsewhere): keep the last known position.
  if (std::isfinite(s)) v.s_m = s;
  v.route_index = index;
}

void Corridor::StepDemand(double step_s) {
  const auto& da = scenario_.network.demand_automated;
  if (!options_.demand_behaviour || !(da.share > 0.0)) return;
  // Newly departed demand vehicles: the seeded draw decides which are hosted.
  for (const auto& id :
       Sumo("getDepartedIDList", [] { return libsumo::Simulation::getDepartedIDList(); })) {
    if (IsStringVehicle(id) || !scenario_.DemandVehicleHosted(id)) continue;
    HostedDemand h;
    h.state.id = id;
    h.state.kind = da.controller;
    h.behaviour = options_.demand_behaviour(id, da.controller);
    h.depart_pos_m = Sumo("getLanePosition", [&] { return libsumo::Vehicle::getLanePosition(id); });
    Sumo("setColor",
         [&] { libsumo::Vehicle::setColor(id, libsumo::TraCIColor(0, 158, 115, 255)); });
    Sumo("setSpeedMode", [&] { libsumo::Vehicle::setSpeedMode(id, speed_mode_); });
    if (multi_lane_) {
      Sumo("setLaneChangeMode",
           [&] { libsumo::Vehicle::setLaneChangeMode(id, lane_change_mode_); });
    }
    hosted_demand_ids_.push_back(id);
    hosted_demand_.push_back(std::move(h));
  }
  // Those that left the network at the last step are done with (arrived_ids_: Refresh's).
  hosted_demand_.erase(std::remove_if(hosted_demand_.begin(), hosted_demand_.end(),
                                      [&](const HostedDemand& h) {
                                        return std::find(arrived_ids_.begin(), arrived_ids_.end(),
                                                         h.state.id) != arrived_ids_.end();
                                      }),
                       hosted_demand_.end());
  for (auto& h : hosted_demand_) {
    VehicleState& v = h.state;
    v.present = true;
    // Inside a junction SUMO drives it: the foes' right-of-way decisions rest on SUMO's estimate of
    // when it leaves the conflict area (from its vType's acceleration), and a controller crossing
    // more gently than that estimate was run into by foes that entered on it
    // (tools/bench_imported.sh grid: hosted CAVs turning left from the wait point inside the
    // junction).
    const std::string lane = Sumo("getLaneID", [&] { return libsumo::Vehicle::getLaneID(v.id); });
    if (!lane.empty() && lane.front() == ':') {
      Sumo("setSpeed", [&] { libsumo::Vehicle::setSpeed(v.id, -1.0); });
      continue;
    }
    // Its own route: distance driven from its departure; signals ahead from SUMO (getNextTLS).
    v.s_m =
        h.depart_pos_m + Sumo("getDistance", [&] { return libsumo::Vehicle::getDistance(v.id); });
    v.speed_mps = Sumo("getSpeed", [&] { return libsumo::Vehicle::getSpeed(v.id); });
    v.accel_mps2 = Sumo("getAcceleration", [&] { return libsumo::Vehicle::getAcceleration(v.id); });
    const auto lead = Sumo("getLeader", [&] {
      return libsumo::Vehicle::getLeader(v.id, options_.leader_lookahead_m);
    });
    v.leader_id = lead.first;
    v.gap_m = lead.first.empty() ? -1.0 : lead.second + kAutomatedMinGap_m;
    VehicleState leader;
    if (!lead.first.empty()) FillBackground(lead.first, leader);
    h.spat.clear();
    for (const auto& tls : Sumo("getNextTLS", [&] { return libsumo::Vehicle::getNextTLS(v.id); })) {
      if (h.spat.size() >= kMaxSignalsAhead) break;
      auto [it, fresh] = tls_.try_emplace(tls.id);
      if (fresh) RefreshTls(tls.id, it->second);  // from the next step on with the route's lights
      SignalSpat sp = SpatFor(it->second, tls.tlIndex);
      sp.id = tls.id;
      sp.position_m = v.s_m + tls.dist;
      h.spat.push_back(sp);
    }
    const double limit =
        Sumo("getAllowedSpeed", [&] { return libsumo::Vehicle::getAllowedSpeed(v.id); });
    const BehaviourInput in{now_ms_, step_s, &v,   lead.first.empty() ? nullptr : &leader,
                            &h.spat, limit,  -1.0, nullptr,
                            nullptr};
    const double a = h.behaviour->CommandAccel(in);
    const double v_cmd = std::max(0.0, v.speed_mps + a * step_s);
    Sumo("setSpeed", [&] { libsumo::Vehicle::setSpeed(v.id, v_cmd); });
  }
}

bool Corridor::AllArrived() const {
  return std::all_of(vehicles_.begin(), vehicles_.end(), [](const VehicleState& v) { return v.arrived; });
}

}  // namespace ecovil::sim
