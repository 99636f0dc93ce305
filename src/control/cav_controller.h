#pragma once
// CAV (CONTROLLERS.md "CAV"): the eco-speed planner (PLANNER.md) gives a_ref = min(a_FF, a_CF)
// (E14); then the AV's reactive light rule and the acceleration limits act as a safety net so the
// CAV never runs a red light, even when traffic spoils its plan. With V2I range 0 it has no
// preview and is the AV (the AV MPC drives it). Step() does not allocate.

#include <string>

#include "control/av_mpc.h"
#include "control/controller.h"
#include "control/fuel_model.h"
#include "control/queue_estimate.h"
#include "planner/fuel_planner.h"
#include "planner/planner.h"

namespace ecovil::control {

// How the CAV picks its E4 tuning (PLANNER.md E4) at every replan.
enum class TuningPolicy {
  kAuto,   // from the traffic it perceives within traffic_perception_m (see CavOptions)
  kFixed,  // planner.r_des / dt_des_s / dt_fea_s as configured
};

// cav-fuel's search options: planner::FuelPlanOptions with the evaluation cap that bounds a
// replan's cost (docs/controllers.md "cav-fuel": measured on both corridors, a capped replan takes
// at most a few ms of CPU, median 0.2-0.3 ms, against the 100 ms VIL step; the uncapped 4000 gave
// the same ego fuel within 0.05 percentage points).
inline constexpr int kCavFuelMaxEvaluations = 1000;
[[nodiscard]] inline planner::FuelPlanOptions CavFuelPlanOptions() {
  planner::FuelPlanOptions o;
  o.max_evaluations = kCavFuelMaxEvaluations;
  return o;
}

struct CavOptions {
  planner::PlannerOptions planner;        // v2i_range_m = 0: behave as the AV
  // kAuto: a vehicle within traffic_perception_m behind (upstream) and/or ahead (downstream) selects
  //   upstream only        -> upstream           (0.9, 5, 2)  the paper's "upstream traffic"
  //   upstream + downstream -> both              (0.9, 1, 2)  the paper's "upstream and downstream"
  //   downstream only      -> downstream         (0.9, 1, 2)  not in the paper: a leader blocks early
  //                                              entry (dt_des 1), a tight window keeps the schedule
  //   none                 -> no_traffic         (0.9, 5, 20) the paper's "no traffic"
  TuningPolicy tuning_policy = TuningPolicy::kAuto;
  double traffic_perception_m = 100.0;
  planner::Tuning tuning_upstream = planner::kTuningUpstream;
  planner::Tuning tuning_both = planner::kTuningUpstreamDownstream;
  planner::Tuning tuning_downstream = planner::kTuningUpstreamDownstream;
  planner::Tuning tuning_no_traffic = planner::kTuningNoTraffic;
  core::SimTimeMs control_step_ms = 100;  // planner period (10 Hz); a_ref is held in between
  AvMpcOptions av;                        // the AV (V2I range 0) and its light rule / limits
  // Safety net at a red / un-clearable amber (unless the SPaT says the light turns green before
  // the vehicle, holding a_ref, reaches the line) and at a reported stop sign: after the step the
  // vehicle must still be able to stop before the target braking at the stated deceleration
  // (braking-distance bound); once that no longer suffices, the exact-stop deceleration
  // -v^2 / (2 d) applies. At rest within 0.5 m of the target (speed below hold_speed_mps) it holds.
  double light_decel_mps2 = 2.0;
  double stop_sign_decel_mps2 = 2.0;
  double hold_speed_mps = 0.1;
  // cav-q (control/queue_estimate.h): enter each green window after the queue ahead has discharged
  // (from the vehicles ahead in ControllerInput) instead of at its onset; the paper's CAV: false.
  bool queue_aware = false;
  QueueModel queue;
  // cav-fuel (docs/planner-fuel.md E23-E31, docs/controllers.md "cav-fuel"): every replan whose
  // plan is the acceleration-optimal trajectory (PlanSource::kTrajectory) re-chooses its entering
  // times and speeds for fuel under fuel_model (planner::SolveFuelTiming from that plan) and, when
  // the result is usable, a_FF follows the refined profile; otherwise the analytic plan drives
  // (counted in CavFuelCounts). The same horizon, windows, car following (E14 min) and safety net.
  // The paper's CAV: false.
  bool fuel_aware = false;
  planner::FuelPlanOptions fuel_plan = CavFuelPlanOptions();
  FuelModelParams fuel_model;  // MidSUV, grade 0

  // False (and *why = "field: problem") on a bad value; the constructor throws core::ConfigError.
  // planner is checked by the Planner (after the controller sets its step and limits).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

// What the safety net did on the last step (for tests and logs).
enum class TrafficSituation { kNone, kUpstream, kDownstream, kBoth };
[[nodiscard]] const char* ToString(TrafficSituation s);  // "none", "upstream", "downstream", "both"

struct CavStepInfo {
  planner::PlanResult plan;       // the last planner output
  TrafficSituation situation = TrafficSituation::kNone;  // as perceived at the last replan
  planner::Tuning tuning;         // used at the last replan
  double a_ref_mps2 = 0.0;        // planner's a_ref (E14)
  double a_safety_mps2 = 0.0;     // the safety-net bound (+large when inactive)
  bool safety_active = false;     // the bound was below a_ref
  bool light_stop = false;        // the AV light rule sees a stop
  bool green_before_arrival = false;  // SPaT: turns green before the vehicle arrives
  bool used_av = false;           // V2I range 0: the AV MPC drove
  // cav-fuel, last replan: the refined plan (valid when fuel_tracked), whether a_FF / a_ref
  // follow it (false: the analytic plan's, as info().plan says), and its a_FF.
  planner::FuelPlan fuel;
  bool fuel_tracked = false;
  double a_ff_mps2 = 0.0;  // the a_FF behind a_ref_mps2: plan.a_ff_mps2, or the refined plan's
};

// cav-fuel replans since construction / Reset(): refined and tracked; fell back to the analytic
// plan (status kInfeasible / kInvalidInput, a non-finite a_FF, or a standing vehicle whose refined
// plan would leave later than the analytic one); and not refined because the planner had no
// trajectory to start from (best effort / fallback).
struct CavFuelCounts {
  int tracked = 0;
  int fallbacks = 0;
  int not_refined = 0;
  int evaluations = 0;  // E23 evaluations over all refinements
};

// cav-fuel's refinement of one replan, as CavController drives it (and `ecovil reference --fuel`
// replays it): planner::SolveFuelTiming from `plan` (only a usable PlanSource::kTrajectory plan is
// refined) with options.fuel_plan under options.fuel_model into `fuel`, then the refined a_FF over
// the next step_s and the departure rule (from rest the refined plan may not leave later than the
// analytic one). tracked: the refined plan drives, with a_ff_mps2; otherwise the analytic plan
// does.
struct CavFuelRefinement {
  bool refined = false;
  bool tracked = false;
  double a_ff_mps2 = 0.0;
};
[[nodiscard]] CavFuelRefinement RefineCavPlanForFuel(const planner::PlanResult& plan,
                                                     const planner::VehicleState& state,
                                                     double step_s, const CavOptions& options,
                                                     planner::FuelPlan& fuel);

class CavController final : public Controller {
 public:
  explicit CavController(const CavOptions& options = {});

  [[nodiscard]] ControllerOutput Step(const ControllerInput& input, core::SimTimeMs step_ms) override;
  void Reset() override;
  [[nodiscard]] std::string_view name() const override {
    return options_.fuel_aware ? "cav-fuel" : options_.queue_aware ? "cav-q" : "cav";
  }

  [[nodiscard]] const CavStepInfo& info() const { return info_; }
  [[nodiscard]] const CavOptions& options() const { return options_; }
  [[nodiscard]] const QueueEstimate& queue_estimate() const {
    return queue_;
  }  // cav-q, last replan
  // The last replan (for the plan log, experiment::RunRecorder): whether there is a plan and the
  // simulation time it was made at; info().plan is that plan unless info().used_av.
  [[nodiscard]] bool has_plan() const { return has_plan_; }
  [[nodiscard]] core::SimTimeMs plan_time_ms() const { return plan_time_ms_; }
  [[nodiscard]] const CavFuelCounts& fuel_counts() const { return fuel_counts_; }

 private:
  void BuildPreview(const ControllerInput& input);
  void ChooseTuning(const ControllerInput& input);
  void RefineForFuel(const planner::VehicleState& state);

  CavOptions options_;
  planner::Planner planner_;
  AvMpc av_;
  planner::SignalPreview preview_;
  CavStepInfo info_;
  QueueEstimate queue_;
  CavFuelCounts fuel_counts_;
  bool has_plan_ = false;
  core::SimTimeMs plan_time_ms_ = 0;
  double planner_speed_limit_mps_ = 0.0;
};

}  // namespace ecovil::control
