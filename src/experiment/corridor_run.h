#pragma once
// One corridor run, whoever drives it, set up and ended in one place: the headless run
// (RunScenario) and the VIL session (vil::Session) set up SUMO, the corridor, the hosted
// behaviours, the recorder and the outputs here, and end here, in this order: SUMO closed (its
// fcd.xml / tripinfo.xml complete), those files checked, then trajectories.csv, config.json,
// summary.txt, the plots and, last, summary.json, whose presence marks a complete run.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/scenario.h"
#include "experiment/behaviours.h"
#include "experiment/controller_behaviour.h"
#include "experiment/recorder.h"
#include "experiment/run.h"
#include "sim/corridor.h"

namespace ecovil::experiment {

// Who drives and what is written: the part of RunOptions / vil::SessionOptions the run takes.
struct CorridorRunSetup {
  std::string run_dir;  // empty: the scenario's output.dir
  bool write_outputs = true;
  // Remove a previous run's outputs from run_dir (kRunOutputFiles) before the run starts. A VIL
  // session does so also when it writes none (`serve --defer-run-outputs`: nothing stale beside
  // the new recording); a headless metrics-only run (bench) leaves the directory alone.
  bool clean_run_dir = true;
  bool plot = true;                       // also needs scenario.output.plot
  std::vector<std::string> command_line;  // recorded in config.json
  sim::GuiOptions gui;
  BehaviourWrapper wrap_behaviour;  // see RunOptions::wrap_behaviour
  // VIL: the ego is the injected car, with no hosted behaviour; its controller (MakeEgoController)
  // only produces the reference and the car realises it through its own dynamics (no lag model).
  bool ego_injected = false;
  // > 0: a failed trajectory write stops the run at the next multiple of this step count
  // (RunRecorder); 0: it surfaces at Finish (a VIL tick never throws).
  int check_write_every_steps = 0;
};

// The setups of the two drivers (the only places that turn their options into a setup).
[[nodiscard]] CorridorRunSetup HeadlessSetup(const RunOptions& options);

// What a run resolves from the scenario and its setup, before SUMO starts. The headless run and a
// VIL session of one scenario resolve the same, but for the ego's lag model (tests compare them).
struct ResolvedCorridorRun {
  std::string run_dir;
  sim::CorridorOptions corridor;  // demand_behaviour: the factory of DemandBehaviours
  // The ego's controller (the hosted one headless, the reference's in VIL); none for a human ego.
  std::optional<HostedOptions> ego_controller;
};
[[nodiscard]] ResolvedCorridorRun ResolveCorridorRun(const core::Scenario& scenario,
                                                     const CorridorRunSetup& setup);

class CorridorRun {
 public:
  // Creates the run directory, removes a previous run's outputs from it (clean_run_dir), starts
  // SUMO and attaches the behaviours. `scenario` must outlive the run.
  CorridorRun(const core::Scenario& scenario, CorridorRunSetup setup);
  ~CorridorRun();
  CorridorRun(const CorridorRun&) = delete;
  CorridorRun& operator=(const CorridorRun&) = delete;

  [[nodiscard]] const ResolvedCorridorRun& resolved() const { return resolved_; }
  [[nodiscard]] const std::string& run_dir() const { return resolved_.run_dir; }
  // Valid until Finish.
  [[nodiscard]] sim::Corridor& corridor() { return *corridor_; }
  [[nodiscard]] const sim::Corridor& corridor() const { return *corridor_; }
  // The controllers whose statistics the result carries: the hosted vehicles (the injected VIL
  // ego is not one), then any added with CountController.
  [[nodiscard]] const std::vector<HostedVehicle>& hosted() const { return hosted_; }
  // Counts a controller that is not hosted in SUMO (the VIL ego's reference controller) among the
  // run's: its per-step timing and command sources go into the result. It must outlive Finish.
  void CountController(const HostedVehicle& vehicle) { hosted_.push_back(vehicle); }

  // The ego's controller for the VIL reference (resolved().ego_controller); nullptr for a human
  // ego.
  [[nodiscard]] std::unique_ptr<ControllerBehaviour> MakeEgoController() const;

  // After each Corridor::Step(): the recorder's metrics and trajectory rows.
  void Observe() { recorder_->Observe(*corridor_); }

  // The result so far (metrics, controller statistics, hosted demand ids and collisions).
  [[nodiscard]] RunResult Result() const;

  // Ends the run: the result, then (with outputs) SUMO closed, fcd.xml / tripinfo.xml checked
  // (an incomplete file is a std::runtime_error naming it, and no summary.json is written), the
  // network totals read from tripinfo.xml, and the run outputs committed, summary.json last.
  // `wall_s` / `step_wall_us` go into the result (headless timing). After Finish the corridor
  // is gone; a second call returns the same result.
  RunResult Finish(double wall_s = 0.0, std::vector<double> step_wall_us = {});
  [[nodiscard]] bool finished() const { return finished_; }

 private:
  const core::Scenario& scenario_;
  CorridorRunSetup setup_;
  ResolvedCorridorRun resolved_;
  std::unique_ptr<sim::Corridor> corridor_;
  std::vector<HostedVehicle> hosted_;
  std::unique_ptr<RunRecorder> recorder_;  // after the corridor
  bool finished_ = false;
  RunResult result_;
};

// Checks the SUMO outputs a finished run wrote (fcd.xml or fcd.xml.gz, tripinfo.xml as
// `corridor` enabled them in `run_dir`); throws std::runtime_error naming an incomplete file.
void CheckSumoOutputs(const std::string& run_dir, const sim::CorridorOptions& corridor);

}  // namespace ecovil::experiment
