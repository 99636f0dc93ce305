// Command sources of a hosted controller (issue 24, item 5): a plan the CAV drives although its
// status is not usable (best effort, SPaT exhausted) is counted apart from the safe fallback.

#include "experiment/controller_behaviour.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "control/av_mpc.h"
#include "control/cav_controller.h"
#include "testing/alloc_counter.h"

namespace ecovil::experiment {
namespace {

control::ControllerOutput Output(core::SolveStatus status) {
  control::ControllerOutput o;
  o.status = status;
  return o;
}

TEST(ClassifyCommand, UsableOutputsAreSolutionsWhateverThePlan) {
  planner::PlanResult plan;
  plan.source = planner::PlanSource::kFallback;
  EXPECT_EQ(ClassifyCommand(Output(core::SolveStatus::kSolved), nullptr), CommandSource::kSolution);
  EXPECT_EQ(ClassifyCommand(Output(core::SolveStatus::kMaxIterations), &plan),
            CommandSource::kSolution);
}

TEST(ClassifyCommand, DrivenBestEffortAndSpatExhaustedPlansAreNotFallbacks) {
  planner::PlanResult best;
  best.status = core::SolveStatus::kInfeasible;
  best.source = planner::PlanSource::kBestEffort;
  best.selection.ends_at_stop_sign = true;
  best.selection.problem.fixed_final_speed = true;
  EXPECT_EQ(ClassifyCommand(Output(best.status), &best), CommandSource::kBestEffort);

  planner::PlanResult exhausted;  // the horizon ends at rest on a signal's line
  exhausted.status = core::SolveStatus::kInfeasible;
  exhausted.source = planner::PlanSource::kTrajectory;
  exhausted.selection.ends_at_stop_sign = false;
  exhausted.selection.problem.fixed_final_speed = true;
  EXPECT_EQ(ClassifyCommand(Output(exhausted.status), &exhausted), CommandSource::kSpatExhausted);

  planner::PlanResult fallback;
  fallback.status = core::SolveStatus::kNumericalError;
  fallback.source = planner::PlanSource::kFallback;
  EXPECT_EQ(ClassifyCommand(Output(fallback.status), &fallback), CommandSource::kFallback);
  // Not the planner's output (the AV, or the CAV standing in for it): the status decides.
  EXPECT_EQ(ClassifyCommand(Output(core::SolveStatus::kInfeasible), nullptr),
            CommandSource::kFallback);
}

// One signal 300 m ahead, red, whose SPaT lists a single green that ends before the CAV can
// reach it: the planner stops the CAV at the line (a trajectory to rest, status kInfeasible).
TEST(ControllerBehaviour, CountsASpatExhaustedStopApartFromTheFallback) {
  control::CavOptions o;
  o.planner.v2i_range_m = 500.0;
  HostedOptions ho;
  ho.v2i_range_m = 500.0;
  ControllerBehaviour b(std::make_unique<control::CavController>(o), ho);
  sim::VehicleState self;
  self.id = "ego";
  self.s_m = 0.0;
  self.speed_mps = 10.0;
  self.present = true;
  std::vector<sim::SignalSpat> signals(1);
  signals[0].id = "s1";
  signals[0].position_m = 300.0;
  signals[0].state = core::LightState::kRed;
  signals[0].next_change_ms = 5'000;
  signals[0].num_windows = 1;
  signals[0].windows[0] = {5'000, 10'000};
  sim::BehaviourInput in;
  in.now_ms = 0;
  in.step_s = 0.1;
  in.self = &self;
  in.signals = &signals;
  in.speed_limit_mps = 17.8;
  in.stop_sign_m = 1000.0;
  (void)b.CommandAccel(in);
  EXPECT_FALSE(core::IsUsable(b.last_output().status));
  EXPECT_EQ(b.last_source(), CommandSource::kSpatExhausted);
  EXPECT_EQ(b.command_counts().spat_exhausted_steps, 1);
  EXPECT_EQ(b.fallback_steps(), 0) << "a stop the CAV drives is not a failure";
  EXPECT_LT(b.last_output().command_mps2, 0.0);  // slowing for the red
}

// The plan log (plans.csv) takes a row group at every replan: at 50 ms steps the CAV's planner runs
// every other step (control_step_ms 100); the AV has no planner. Counting does not allocate.
TEST(ControllerBehaviour, CountsAReplanEveryControlPeriodWithoutAllocating) {
  control::CavOptions o;
  o.planner.v2i_range_m = 500.0;
  HostedOptions ho;
  ho.v2i_range_m = 500.0;
  ControllerBehaviour cav(std::make_unique<control::CavController>(o), ho);
  ControllerBehaviour av(std::make_unique<control::AvMpc>(control::AvMpcOptions{}), ho);
  EXPECT_NE(cav.cav(), nullptr);
  EXPECT_EQ(av.cav(), nullptr);
  sim::VehicleState self;
  self.id = "ego";
  self.speed_mps = 10.0;
  self.present = true;
  std::vector<sim::SignalSpat> signals(1);
  signals[0].id = "s1";
  signals[0].position_m = 300.0;
  signals[0].num_windows = 1;
  signals[0].windows[0] = {0, 60'000};
  sim::BehaviourInput in;
  in.step_s = 0.05;
  in.self = &self;
  in.signals = &signals;
  in.speed_limit_mps = 17.8;
  in.stop_sign_m = 1000.0;
  (void)cav.CommandAccel(in);  // warm-up
  (void)av.CommandAccel(in);
  const ecovil::testing::AllocationCounter allocations;
  for (int k = 1; k <= 10; ++k) {
    in.now_ms = 50 * k;
    self.s_m = 0.5 * k;
    (void)cav.CommandAccel(in);
    (void)av.CommandAccel(in);
  }
  EXPECT_EQ(allocations.count(), 0);
  EXPECT_EQ(cav.replans(), 1 + 5);  // at 0, 100, ..., 500 ms
  EXPECT_EQ(cav.last_replan().time_ms, 500);
  EXPECT_DOUBLE_EQ(cav.last_replan().s_m, 5.0);
  EXPECT_EQ(cav.last_replan().source, CommandSource::kSolution);
  EXPECT_EQ(cav.cav()->info().plan.selection.num_signals, 1);
  EXPECT_EQ(av.replans(), 0);
}

}  // namespace
}  // namespace ecovil::experiment
