#include "sim/corridor.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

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
  net_ = BuildNetwork(scenario_, options_.work_dir + "/net");

  const double step_s = core::ToSeconds(scenario_.step_ms);
  std::vector<std::string> args = {
      "sumo", "-n", net_.net_file, "-r", net_.routes_file,
      "--step-length", std::to_string(step_s),
      "--begin", "0",
      "--end", std::to_string(scenario_.max_duration_s),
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
  if (options_.fcd_output) {
    const std::string fcd = options_.work_dir + (options_.fcd_gzip ? "/fcd.xml.gz" : "/fcd.xml");
    args.insert(args.end(), {"--fcd-output", fcd, "--fcd-output.acceleration", "true"});
  }
  if (options_.tripinfo_output) {
    args.insert(args.end(), {"--tripinfo-output", options_.work_dir + "/tripinfo.xml"});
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
  for (const auto& s : scenario_.AllSignals()) {
    SignalProgram p{s.id, s.position_m, {}};
    const auto logics = Sumo("getAllProgramLogics", [&] { return libsumo::TrafficLight::getAllProgramLogics(s.id); });
    if (logics.empty()) throw std::runtime_error("signal '" + s.id + "' has no program in the network");
    for (const auto& ph : logics.front().phases) {
      p.phases.push_back({core::FromSeconds(ph->duration),
                          core::LightStateFromSumo(ph->state.empty() ? 'r' : ph->state[0])});
    }
    programs_.push_back(std::move(p));
  }
  Refresh();
}

Corridor::~Corridor() {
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
      speed_mode_set_[i] = true;
    }
    // keepRoute=2: map onto the closest lane of the network, keep the route (STACK.md).
    if (input == EgoInput::kPose) {
      libsumo::Vehicle::moveToXY(id, "", 0, ego_x_m_, ego_y_m_, ego_heading_deg_, 2);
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
      Sumo("setSpeedMode", [&] { libsumo::Vehicle::setSpeedMode(self.id, 32); });
      speed_mode_set_[i] = true;
    }
    const double a = behaviours_[i]->CommandAccel(BehaviourInputFor(self));
    const double v_cmd = std::max(0.0, self.speed_mps + a * step_s);
    Sumo("setSpeed", [&] { libsumo::Vehicle::setSpeed(self.id, v_cmd); });
  }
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
  return {now_ms_,
          core::ToSeconds(scenario_.step_ms),
          &self,
          leader,
          &spat_,
          scenario_.speed_limit_mps,
          scenario_.stop_sign_m,
          follower,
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
  const auto arrived = Sumo("getArrivedIDList", [] { return libsumo::Simulation::getArrivedIDList(); });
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
    v.s_m = pos.x;  // the road runs along x: route position = x
    v.speed_mps = Sumo("getSpeed", [&] { return libsumo::Vehicle::getSpeed(v.id); });
    v.accel_mps2 = Sumo("getAcceleration", [&] { return libsumo::Vehicle::getAcceleration(v.id); });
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
  RefreshSpat();
}

void Corridor::RefreshSpat() {
  spat_.resize(programs_.size());
  for (std::size_t i = 0; i < programs_.size(); ++i) {
    const auto& p = programs_[i];
    const int phase = Sumo("getPhase", [&] { return libsumo::TrafficLight::getPhase(p.id); });
    const double next = Sumo("getNextSwitch", [&] { return libsumo::TrafficLight::getNextSwitch(p.id); });
    spat_[i] = BuildSpat(p.phases, phase, core::FromSeconds(next), now_ms_);
    spat_[i].id = p.id;
    spat_[i].position_m = p.position_m;
  }
}

bool Corridor::AllArrived() const {
  return std::all_of(vehicles_.begin(), vehicles_.end(), [](const VehicleState& v) { return v.arrived; });
}

}  // namespace ecovil::sim
