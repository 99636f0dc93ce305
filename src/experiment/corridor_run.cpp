#include "experiment/corridor_run.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace ecovil::experiment {

namespace fs = std::filesystem;

namespace {

// SUMO writes fcd.xml / tripinfo.xml itself and closes them when the simulation closes; a file
// without its closing tag was cut short (e.g. a full disk) and must not pass as a result.
void CheckClosed(const std::string& path, const std::string& closing_tag) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(path + ": SUMO did not write this output (see sumo.log)");
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 256);
  std::string end(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(end.data(), tail);
  if (!in || end.find(closing_tag) == std::string::npos) {
    throw std::runtime_error(
        path + ": incomplete, SUMO could not finish writing it (disk full?); see sumo.log");
  }
}

}  // namespace

CorridorRunSetup HeadlessSetup(const RunOptions& options) {
  CorridorRunSetup s;
  s.run_dir = options.run_dir;
  s.write_outputs = options.write_outputs;
  s.clean_run_dir = options.write_outputs;
  s.plot = options.plot;
  s.command_line = options.command_line;
  s.gui = options.gui;
  s.wrap_behaviour = options.wrap_behaviour;
  s.ego_injected = false;
  s.check_write_every_steps = 1000;  // a full disk stops the run early
  return s;
}

ResolvedCorridorRun ResolveCorridorRun(const core::Scenario& sc, const CorridorRunSetup& setup) {
  ResolvedCorridorRun r;
  r.run_dir = setup.run_dir.empty() ? sc.output.dir : setup.run_dir;
  sim::CorridorOptions& c = r.corridor;
  c.work_dir = r.run_dir;
  c.fcd_output = setup.write_outputs && sc.output.fcd;
  c.tripinfo_output = setup.write_outputs && sc.output.tripinfo;
  c.fcd_gzip = sc.output.fcd_gzip;
  c.write_sumocfg = setup.write_outputs;
  c.gui = setup.gui;
  c.demand_behaviour = DemandBehaviours(sc);
  if (MakeController(sc.ego_kind, sc) != nullptr) {
    r.ego_controller = HostedOptionsFor(sc, sc.ego_kind, /*simulated_ego=*/!setup.ego_injected);
  }
  return r;
}

void CheckSumoOutputs(const std::string& run_dir, const sim::CorridorOptions& c) {
  if (c.fcd_output && c.fcd_gzip) {
    // Compressed by SUMO: the closing tag is not visible without inflating; it must exist and be
    // more than a gzip header (a cut .gz fails its CRC when read, e.g. by the sumocfg test).
    std::error_code ec;
    const auto size = fs::file_size(run_dir + "/fcd.xml.gz", ec);
    if (ec || size < 32)
      throw std::runtime_error(run_dir +
                               "/fcd.xml.gz: SUMO did not write this output (see sumo.log)");
  } else if (c.fcd_output) {
    CheckClosed(run_dir + "/fcd.xml", "</fcd-export>");
  }
  if (c.tripinfo_output) CheckClosed(run_dir + "/tripinfo.xml", "</tripinfos>");
}

CorridorRun::CorridorRun(const core::Scenario& scenario, CorridorRunSetup setup)
    : scenario_(scenario),
      setup_(std::move(setup)),
      resolved_(ResolveCorridorRun(scenario_, setup_)) {
  fs::create_directories(resolved_.run_dir);
  // A reused run directory: the previous run's outputs go first (summary.json before anything
  // else), so that nothing stale can sit beside the new results - nor beside a deferred VIL
  // session's recording, whose outputs the replay writes later.
  if (setup_.clean_run_dir) RemoveStaleRunOutputs(resolved_.run_dir);
  corridor_ = std::make_unique<sim::Corridor>(scenario_, resolved_.corridor);
  hosted_ = AttachBehaviours(*corridor_, scenario_, setup_.wrap_behaviour, setup_.ego_injected);
  recorder_ = std::make_unique<RunRecorder>(scenario_, resolved_.run_dir, setup_.write_outputs,
                                            setup_.check_write_every_steps, &hosted_);
}

CorridorRun::~CorridorRun() = default;

std::unique_ptr<ControllerBehaviour> CorridorRun::MakeEgoController() const {
  if (!resolved_.ego_controller) return nullptr;
  return std::make_unique<ControllerBehaviour>(MakeController(scenario_.ego_kind, scenario_),
                                               *resolved_.ego_controller);
}

RunResult CorridorRun::Result() const {
  if (finished_) return result_;
  RunResult r = recorder_->Result(*corridor_, hosted_);
  r.hosted_demand_ids = corridor_->hosted_demand_ids();
  r.background_collisions = corridor_->background_collisions();
  r.collisions +=
      corridor_->hosted_demand_collisions();  // hosted vehicles are ours, wherever they drive
  return r;
}

RunResult CorridorRun::Finish(double wall_s, std::vector<double> step_wall_us) {
  if (finished_) return result_;
  RunResult r = Result();
  r.step_wall_us = std::move(step_wall_us);
  r.wall_s = wall_s;
  finished_ = true;
  result_ = r;
  if (!setup_.write_outputs) return result_;
  corridor_.reset();  // closes SUMO: fcd.xml and tripinfo.xml are complete now
  CheckSumoOutputs(resolved_.run_dir, resolved_.corridor);
  if (resolved_.corridor.tripinfo_output && scenario_.imported) {
    std::vector<std::string> string_ids;
    for (const auto& m : r.vehicles) string_ids.push_back(m.id);
    r.network =
        core::ReadTripTotals(resolved_.run_dir + "/tripinfo.xml", string_ids, r.hosted_demand_ids);
  }
  RunOptions ro;  // what WriteRunOutputs records (config.json's command line, the plots)
  ro.run_dir = resolved_.run_dir;
  ro.plot = setup_.plot;
  ro.command_line = setup_.command_line;
  recorder_->Commit(ro, r);
  result_ = r;
  return result_;
}

}  // namespace ecovil::experiment
