#include "control/av_mpc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "closed_loop.h"
#include "testing/alloc_counter.h"

namespace ecovil::control {
namespace {

using test::LeaderTrack;
using test::RunClosedLoop;
using test::Signal;

constexpr core::SimTimeMs kStepMs = 100;

TEST(AvMpc, AcceleratesTowardsSpeedLimitOnEmptyRoad) {
  AvMpc mpc;
  VehicleModel ego({}, {0.0, 5.0, 0.0});
  const auto log = RunClosedLoop(mpc, ego, 60.0, kStepMs, {});
  EXPECT_NEAR(ego.state().speed_mps, 15.0, 0.1);
  EXPECT_LT(log.max_speed_mps, 15.0 + 0.1);  // soft speed bound with the heavy v_max slack weight
  EXPECT_EQ(mpc.plan().mode, DrivingMode::kFreeFlow);
  EXPECT_EQ(mpc.plan().status, core::SolveStatus::kSolved);
}

TEST(AvMpc, StopsBeforeRedLine) {
  AvMpc mpc;
  VehicleModel ego({}, {0.0, 15.0, 0.0});
  const double line_m = 300.0;
  const auto signals = [&](double, ControllerInput& in) {
    (void)AddSignal(in, Signal(in.now_ms, line_m, LightState::kRed, 1e6));
  };
  const auto log = RunClosedLoop(mpc, ego, 60.0, kStepMs, signals);
  EXPECT_LT(log.max_position_m, line_m);
  EXPECT_LT(ego.state().speed_mps, 0.05);
  // Stops at the bound s_stop = line - 5 m (within half a metre).
  EXPECT_NEAR(ego.state().position_m, line_m - 5.0, 0.5);
  EXPECT_EQ(mpc.plan().mode, DrivingMode::kStopping);
  EXPECT_GE(log.min_accel_mps2, -4.5);
}

TEST(AvMpc, StopsForAmberItCannotClearAndGoesOnGreen) {
  AvMpc mpc;
  VehicleModel ego({}, {0.0, 15.0, 0.0});
  const double line_m = 80.0;  // 15 m/s * 4 s = 60 m < 80 m: cannot clear
  const auto signals = [&](double t, ControllerInput& in) {
    if (t < 4.0)
      (void)AddSignal(in, Signal(in.now_ms, line_m, LightState::kAmber, 4.0 - t));
    else if (t < 40.0)
      (void)AddSignal(in, Signal(in.now_ms, line_m, LightState::kRed, 40.0 - t));
    else
      (void)AddSignal(in, Signal(in.now_ms, line_m, LightState::kGreen, 80.0 - t));
  };
  auto log = RunClosedLoop(mpc, ego, 39.0, kStepMs, signals);
  EXPECT_LT(log.max_position_m, line_m);
  EXPECT_LT(ego.state().speed_mps, 0.05);
  // Continue after green (the hook sees absolute time only through the run; restart at t = 40 s).
  AvMpc mpc2;
  VehicleModel ego2(ego.params(), ego.state());
  const auto green = [&](double, ControllerInput& in) {
    (void)AddSignal(in, Signal(in.now_ms, line_m, LightState::kGreen, 40.0));
  };
  log = RunClosedLoop(mpc2, ego2, 20.0, kStepMs, green);
  EXPECT_GT(ego2.state().position_m, line_m + 50.0);
}

TEST(AvMpc, ClearsAmberItCanClear) {
  AvMpc mpc;
  VehicleModel ego({}, {0.0, 15.0, 0.0});
  const double line_m = 40.0;  // 15 m/s * 4 s = 60 m >= 40 m: clearable
  double cross_time_s = -1.0;
  const auto signals = [&](double t, ControllerInput& in) {
    if (cross_time_s < 0.0 && in.position_m > line_m) cross_time_s = t;
    if (t < 4.0)
      (void)AddSignal(in, Signal(in.now_ms, line_m, LightState::kAmber, 4.0 - t));
    else
      (void)AddSignal(in, Signal(in.now_ms, line_m, LightState::kRed, 30.0));
  };
  const auto log = RunClosedLoop(mpc, ego, 10.0, kStepMs, signals);
  ASSERT_GT(cross_time_s, 0.0);
  EXPECT_LT(cross_time_s, 4.0);
  EXPECT_GT(log.min_accel_mps2, -0.5);  // no braking for a clearable amber
}

TEST(AvMpc, FollowsHardBrakingLeaderWithoutCollision) {
  AvMpc mpc;
  VehicleModel ego({}, {0.0, 15.0, 0.0});
  LeaderTrack leader{25.0, 15.0, 0.0};
  // Leader cruises, then brakes at -4.5 m/s^2 to a stop starting mid control step (t = 10.5 s).
  const auto move = [](double t, double dt, LeaderTrack& l) {
    test::MoveLeader(l, t >= 10.5 ? -4.5 : 0.0, dt);
  };
  const auto log = RunClosedLoop(mpc, ego, 40.0, kStepMs, {}, leader, move);
  EXPECT_GT(log.min_gap_m, 0.5);
  EXPECT_LT(ego.state().speed_mps, 0.05);
  EXPECT_EQ(mpc.plan().mode, DrivingMode::kCarFollowing);
}

TEST(AvMpc, SettledFollowerSurvivesLeaderHardBraking) {
  // After 60 s of following (the "original" cost settles near D_ref), the leader brakes at
  // -3 m/s^2 to a stop, mid control step; the event-triggered re-solve reacts at once.
  AvMpc mpc;
  VehicleModel ego({}, {0.0, 12.0, 0.0});
  LeaderTrack leader{40.0, 12.0, 0.0};
  const auto move = [](double t, double dt, LeaderTrack& l) {
    test::MoveLeader(l, t >= 60.3 ? -3.0 : 0.0, dt);
  };
  const auto log = RunClosedLoop(mpc, ego, 80.0, kStepMs, {}, leader, move);
  EXPECT_GT(log.min_gap_m, 0.0);
  EXPECT_LT(ego.state().speed_mps, 0.05);
}

TEST(AvMpc, WithTimeHeadwaySurvivesLeaderEmergencyStop) {
  // With the "original" TH = 0 the settled gap is D_ref = 2 m, too short for an emergency stop at
  // the ego's own braking limit through the lag; a time headway of 1 s makes it survivable.
  AvMpcOptions o;
  o.time_headway_s = 1.0;
  AvMpc mpc(o);
  VehicleModel ego({}, {0.0, 12.0, 0.0});
  LeaderTrack leader{40.0, 12.0, 0.0};
  const auto move = [](double t, double dt, LeaderTrack& l) {
    test::MoveLeader(l, t >= 60.3 ? -4.5 : 0.0, dt);
  };
  const auto log = RunClosedLoop(mpc, ego, 80.0, kStepMs, {}, leader, move);
  EXPECT_GT(log.min_gap_m, 1.0);
  EXPECT_LT(ego.state().speed_mps, 0.05);
}

TEST(AvMpc, StopsAtStopSignWhileItIsReported) {
  AvMpc mpc;
  VehicleModel ego({}, {0.0, 12.0, 0.0});
  const double sign_m = 200.0;
  bool released = false;
  double stop_time_s = -1.0;
  double max_before_release_m = 0.0;
  const auto hook = [&](double t, ControllerInput& in) {
    if (!released) max_before_release_m = std::max(max_before_release_m, in.position_m);
    // Host rule: released after standing 2 s within 4 m of the sign.
    if (!released && in.speed_mps < 0.05 && in.position_m > sign_m - 4.0) {
      if (stop_time_s < 0.0) stop_time_s = t;
      if (t - stop_time_s >= 2.0) released = true;
    }
    if (!released) in.stop_sign_position_m = sign_m;
  };
  const auto log = RunClosedLoop(mpc, ego, 60.0, kStepMs, hook);
  EXPECT_GT(stop_time_s, 0.0);   // it stopped near the sign
  EXPECT_TRUE(released);
  EXPECT_LE(max_before_release_m, sign_m);  // never past the sign before the stop
  EXPECT_GT(ego.state().position_m, sign_m + 20.0);  // and went on afterwards
  EXPECT_GT(log.max_position_m, sign_m);
}

TEST(AvMpc, ResolvesOncePerConfigurableControlStep) {
  AvMpcOptions o;
  o.control_step_ms = 500;
  AvMpc mpc(o);
  ControllerInput in;
  in.speed_mps = 10.0;
  in.speed_limit_mps = 15.0;
  int solves = 0;
  for (int i = 0; i < 20; ++i) {  // 2 s of 100 ms sim steps, no leader, no light
    in.now_ms = i * kStepMs;
    (void)mpc.Step(in, kStepMs);
    if (mpc.plan().solve_time_ms == in.now_ms) ++solves;
  }
  EXPECT_EQ(solves, 4);
}

TEST(AvMpc, PlaybackFollowsTheLagBetweenSolves) {
  // Between solves the per-step acceleration is the planned lag response to the held u_0:
  // mean of a(t) = u + (a0 - u) exp(-t / tau) over each sim step.
  AvMpc mpc;
  ControllerInput in;
  in.speed_mps = 5.0;
  in.accel_mps2 = 0.0;
  in.speed_limit_mps = 15.0;
  const ControllerOutput first = mpc.Step(in, kStepMs);
  const double u = mpc.plan().input_mps2[0];
  ASSERT_GT(u, 0.1);  // accelerating towards the limit
  EXPECT_DOUBLE_EQ(first.command_mps2, u);
  const double tau = mpc.options().lag_time_constant_s;
  for (int i = 0; i < 10; ++i) {
    in.now_ms = i * kStepMs;
    const ControllerOutput out = mpc.Step(in, kStepMs);
    const double t0 = 0.1 * i, t1 = 0.1 * (i + 1);
    const double mean = u + (0.0 - u) * tau * (std::exp(-t0 / tau) - std::exp(-t1 / tau)) / 0.1;
    EXPECT_NEAR(out.accel_mps2, mean, 1e-9) << "sim step " << i;
    EXPECT_DOUBLE_EQ(out.command_mps2, u);
  }
}

TEST(AvMpc, BadOptionsThrowAtConstruction) {
  AvMpcOptions o;
  o.horizon_steps = 0;
  EXPECT_THROW(AvMpc{o}, std::invalid_argument);
  o = {};
  o.accel_weight = 0.0;
  EXPECT_THROW(AvMpc{o}, std::invalid_argument);
}

// A close braking leader and a red light make the dual active-set solver add several rows; with
// a cap of one iteration its last iterate still violates them.
ControllerInput CrowdedInput() {
  ControllerInput in;
  in.speed_mps = 14.0;
  in.speed_limit_mps = 15.0;
  in.leader = LeaderObservation{6.0, 8.0, -3.0};
  (void)AddSignal(in, Signal(in.now_ms, 40.0, LightState::kRed, 20.0));
  return in;
}

TEST(AvMpc, RejectsAnIterationCapIterateThatViolatesTheConstraints) {
  AvMpcOptions o;
  o.qp.max_iterations = 1;
  AvMpc mpc(o);
  const ControllerOutput out = mpc.Step(CrowdedInput(), kStepMs);
  ASSERT_GT(mpc.plan().qp_max_violation, o.max_iterate_violation);
  EXPECT_TRUE(mpc.plan().iterate_rejected);
  EXPECT_EQ(out.status, core::SolveStatus::kNumericalError);
  EXPECT_FALSE(core::IsUsable(out.status));
  EXPECT_DOUBLE_EQ(out.command_mps2, o.fallback_accel_mps2);  // the safe fallback, not the iterate
  EXPECT_EQ(out.mode, DrivingMode::kStopping);
}

TEST(AvMpc, AppliesAnIterationCapIterateWithinTheViolationTolerance) {
  AvMpcOptions o;
  o.qp.max_iterations = 1;
  o.max_iterate_violation = 1e12;  // accept any iterate: the pre-issue-13 behaviour
  AvMpc mpc(o);
  const ControllerOutput out = mpc.Step(CrowdedInput(), kStepMs);
  EXPECT_FALSE(mpc.plan().iterate_rejected);
  EXPECT_EQ(out.status, core::SolveStatus::kMaxIterations);
  EXPECT_TRUE(core::IsUsable(out.status));  // the iterate (clamped to the limits) is applied
}

TEST(AvMpc, ASolvedQpMeetsTheConstraints) {
  AvMpc mpc;
  const ControllerOutput out = mpc.Step(CrowdedInput(), kStepMs);
  EXPECT_EQ(out.status, core::SolveStatus::kSolved);
  EXPECT_LE(mpc.plan().qp_max_violation, AvMpcOptions{}.max_iterate_violation);
  EXPECT_FALSE(mpc.plan().iterate_rejected);
}

TEST(AvMpc, NonFiniteInputGivesFallbackBraking) {
  AvMpc mpc;
  ControllerInput in;
  in.speed_mps = 10.0;
  in.position_m = std::numeric_limits<double>::quiet_NaN();
  const ControllerOutput out = mpc.Step(in, kStepMs);
  EXPECT_EQ(out.status, core::SolveStatus::kInvalidInput);
  EXPECT_LT(out.command_mps2, 0.0);
}

TEST(AllocationCounter, CountsEigenHeapAllocations) {
  ecovil::testing::AllocationCounter counter;
  Eigen::VectorXd v(64);
  v.setOnes();
  EXPECT_GT(counter.count(), 0);
  EXPECT_GT(v.sum(), 0.0);
}

TEST(AvMpc, StepDoesNotAllocate) {
  AvMpc mpc;
  ControllerInput in;
  in.speed_mps = 12.0;
  in.speed_limit_mps = 15.0;
  in.leader = LeaderObservation{20.0, 10.0, -1.0};
  (void)AddSignal(in, Signal(in.now_ms, 150.0, LightState::kRed, 20.0));
  (void)mpc.Step(in, kStepMs);  // warm-up outside the counter
  long allocations = 0;
  int solves = 0;
  {
    ecovil::testing::AllocationCounter counter;
    for (int i = 1; i <= 50; ++i) {
      in.now_ms = i * kStepMs;
      in.position_m += 1.2;
      const ControllerOutput out = mpc.Step(in, kStepMs);
      if (mpc.plan().solve_time_ms == in.now_ms) ++solves;
      if (!core::IsUsable(out.status)) break;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(solves, 4);  // the counted window contains real QP solves
}

}  // namespace
}  // namespace ecovil::control
