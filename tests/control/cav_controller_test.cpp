#include "control/cav_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "closed_loop.h"
#include "control/av_mpc.h"
#include "testing/alloc_counter.h"

namespace ecovil::control {
namespace {

using test::LeaderTrack;
using test::RunClosedLoop;

constexpr core::SimTimeMs kStepMs = 100;

using test::PeriodicSignal;

struct CrossingLog {
  double cross_time_s = -1.0;
  bool crossed_on_red = false;
};

// Hook that lists the signal and records the crossing of its stop line.
test::InputHook SignalHook(const planner::PeriodicTiming& p, CrossingLog& log, bool with_spat = true) {
  return [&p, &log, with_spat](double t, ControllerInput& in) {
    const SignalAhead s = PeriodicSignal(p, t, with_spat);
    if (log.cross_time_s < 0.0 && in.position_m > p.position_m) {
      log.cross_time_s = t;
      log.crossed_on_red = s.state == LightState::kRed;
    }
    (void)AddSignal(in, s);
  };
}

CavOptions Cav(double v2i_range_m) {
  CavOptions o;
  o.planner.v2i_range_m = v2i_range_m;
  o.planner.speed_limit_mps = 15.0;
  return o;
}

TEST(CavController, ZeroV2iRangeDrivesExactlyAsTheAv) {
  const planner::PeriodicTiming timing{200.0, 60.0, 15.0, 25.0, 3.0};
  CavController cav(Cav(0.0));
  AvMpc av(Cav(0.0).av);
  VehicleModel ego_cav({}, {0.0, 15.0, 0.0}), ego_av({}, {0.0, 15.0, 0.0});
  CrossingLog l1, l2;
  (void)RunClosedLoop(cav, ego_cav, 40.0, kStepMs, SignalHook(timing, l1));
  (void)RunClosedLoop(av, ego_av, 40.0, kStepMs, SignalHook(timing, l2));
  EXPECT_TRUE(cav.info().used_av);
  EXPECT_EQ(ego_cav.state().position_m, ego_av.state().position_m);
  EXPECT_EQ(ego_cav.state().speed_mps, ego_av.state().speed_mps);
}

TEST(CavController, ArrivesOnGreenWithoutStoppingWhereTheAvBrakes) {
  // Red now, green from t = 15 s; at 15 m/s the line (200 m) would be reached at 13.3 s.
  const planner::PeriodicTiming timing{200.0, 60.0, 15.0, 25.0, 3.0};
  CavController cav(Cav(500.0));
  AvMpc av;
  VehicleModel ego_cav({}, {0.0, 15.0, 0.0}), ego_av({}, {0.0, 15.0, 0.0});
  CrossingLog lc, la;
  double min_speed_cav = 1e9, min_speed_av = 1e9;
  auto hook_c = SignalHook(timing, lc);
  auto hook_a = SignalHook(timing, la);
  (void)RunClosedLoop(cav, ego_cav, 40.0, kStepMs, [&](double t, ControllerInput& in) {
    hook_c(t, in);
    min_speed_cav = std::min(min_speed_cav, in.speed_mps);
  });
  (void)RunClosedLoop(av, ego_av, 40.0, kStepMs, [&](double t, ControllerInput& in) {
    hook_a(t, in);
    min_speed_av = std::min(min_speed_av, in.speed_mps);
  });
  ASSERT_GT(lc.cross_time_s, 0.0);
  ASSERT_GT(la.cross_time_s, 0.0);
  EXPECT_FALSE(lc.crossed_on_red);
  EXPECT_FALSE(la.crossed_on_red);
  EXPECT_GE(lc.cross_time_s, 15.0);
  EXPECT_GT(min_speed_cav, 5.0);          // no stop
  EXPECT_GT(min_speed_cav, min_speed_av + 1.0);  // the AV, without preview, slows down more
}

TEST(CavController, NeverRunsRedWhenALeaderSpoilsThePlan) {
  // Green until 14 s, amber to 17 s, red until 80 s. Alone, the CAV (14 m/s, line at 150 m) makes
  // the green; a leader that slows to 5 m/s (and ignores the light) delays it into the red.
  const planner::PeriodicTiming timing{150.0, 80.0, 0.0, 14.0, 3.0};
  CavController cav(Cav(500.0));
  VehicleModel ego({}, {0.0, 14.0, 0.0});
  CrossingLog log;
  LeaderTrack leader{20.0, 14.0, 0.0};
  const auto move = [](double t, double dt, LeaderTrack& l) {
    test::MoveLeader(l, (t >= 2.0 && l.speed_mps > 5.0) ? -1.5 : 0.0, dt);
  };
  const auto result = RunClosedLoop(cav, ego, 60.0, kStepMs, SignalHook(timing, log), leader, move);
  EXPECT_LT(result.max_position_m, 150.0);  // stopped before the line for the whole red
  EXPECT_LT(ego.state().speed_mps, 0.1);
  EXPECT_GT(result.min_gap_m, 0.0);
  EXPECT_LT(log.cross_time_s, 0.0);

  // Without the leader the same CAV crosses on green (so the leader did spoil the plan).
  CavController alone(Cav(500.0));
  VehicleModel ego2({}, {0.0, 14.0, 0.0});
  CrossingLog log2;
  (void)RunClosedLoop(alone, ego2, 30.0, kStepMs, SignalHook(timing, log2));
  ASSERT_GT(log2.cross_time_s, 0.0);
  EXPECT_FALSE(log2.crossed_on_red);
  EXPECT_LT(log2.cross_time_s, 17.0);
}

TEST(CavController, StopsForRedBeyondV2iRangeLikeTheAv) {
  // SPaT only within 100 m; the red at 300 m is seen through the reactive rule only.
  const planner::PeriodicTiming timing{300.0, 200.0, 100.0, 30.0, 3.0};  // red until t = 100 s
  CavController cav(Cav(100.0));
  VehicleModel ego({}, {0.0, 15.0, 0.0});
  const auto hook = [&](double t, ControllerInput& in) {
    const bool within = timing.position_m - in.position_m <= 100.0;
    (void)AddSignal(in, PeriodicSignal(timing, t, within));
  };
  const auto result = RunClosedLoop(cav, ego, 60.0, kStepMs, hook);
  EXPECT_LT(result.max_position_m, 300.0);
  EXPECT_LT(ego.state().speed_mps, 0.1);
}

TEST(CavController, MovesUpFromRestToTheRedStopLine) {
  // At rest 100 m before a red without SPaT: the safety net must not pin it at rest
  // (a -v^2 / (2 d) bound is 0 at v = 0); it closes up and stops before the line.
  const planner::PeriodicTiming timing{100.0, 200.0, 150.0, 30.0, 3.0};  // red until t = 150 s
  CavController cav(Cav(50.0));
  VehicleModel ego({}, {0.0, 0.0, 0.0});
  const auto hook = [&](double t, ControllerInput& in) {
    (void)AddSignal(in, PeriodicSignal(timing, t, timing.position_m - in.position_m <= 50.0));
  };
  const auto result = RunClosedLoop(cav, ego, 60.0, kStepMs, hook);
  EXPECT_LT(result.max_position_m, 100.0);
  // It closes up. With exact speed bounds (E15-E22) the minimum-effort plan waits at rest where
  // its roll-off to cross at green begins (measured: 80.9 m), not at the line - 5 m the old
  // penalty-guarded plan reached; it must still have moved up well away from its start.
  EXPECT_GT(ego.state().position_m, 75.0);
  EXPECT_LT(ego.state().speed_mps, 0.1);
}

TEST(CavController, MovesUpFromRestToAStopSignAndStopsThere) {
  CavController cav(Cav(300.0));
  VehicleModel ego({}, {0.0, 0.0, 0.0});
  const double sign_m = 120.0;
  const auto hook = [&](double, ControllerInput& in) { in.stop_sign_position_m = sign_m; };
  const auto result = RunClosedLoop(cav, ego, 60.0, kStepMs, hook);
  EXPECT_LE(result.max_position_m, sign_m);
  EXPECT_GT(ego.state().position_m, sign_m - 4.0);  // within the host's release distance
  EXPECT_LT(ego.state().speed_mps, 0.1);
}

TEST(CavController, ShortRangeDoesNotCrawlThroughLightsItCannotSee) {
  // Issue 8 cause 1: V2I range 150 m, signals at 300/600/900/1200 m (green for the whole run) and a
  // stop sign at 1500 m; from rest. The unconnected lights must reach the planner, so the horizon
  // recedes (virtual point) instead of ending at the stop sign 1.5 km away.
  std::vector<planner::PeriodicTiming> timings;
  for (double pos : {300.0, 600.0, 900.0, 1200.0}) timings.push_back({pos, 400.0, -10.0, 380.0, 5.0});
  CavController cav(Cav(150.0));
  VehicleModel ego({}, {0.0, 0.0, 0.0});
  const auto hook = [&](double t, ControllerInput& in) {
    for (const auto& p : timings) {
      (void)AddSignal(in, PeriodicSignal(p, t, p.position_m - in.position_m <= 150.0));
    }
    in.stop_sign_position_m = 1500.0;
  };
  const auto result = RunClosedLoop(cav, ego, 60.0, kStepMs, hook, std::nullopt, {}, 17.8);
  EXPECT_GT(ego.state().position_m, 700.0);  // 60 s near v_des = 16 m/s; the old code covered ~200 m
  EXPECT_LE(result.max_speed_mps, 17.8 + 1e-6);
}

TEST(CavController, ChoosesTheTuningFromThePerceivedTraffic) {
  CavController cav(Cav(300.0));
  ControllerInput in;
  in.speed_mps = 10.0;
  in.speed_limit_mps = 17.8;
  (void)cav.Step(in, kStepMs);
  EXPECT_EQ(cav.info().situation, TrafficSituation::kNone);
  EXPECT_DOUBLE_EQ(cav.info().tuning.dt_fea_s, 20.0);
  in.now_ms += 1000;
  in.follower = FollowerObservation{15.0, 10.0};  // leads a string of followers
  (void)cav.Step(in, kStepMs);
  EXPECT_EQ(cav.info().situation, TrafficSituation::kUpstream);
  EXPECT_DOUBLE_EQ(cav.info().tuning.dt_fea_s, 2.0);
  EXPECT_DOUBLE_EQ(cav.info().tuning.dt_des_s, 5.0);
  in.now_ms += 1000;
  in.leader = LeaderObservation{30.0, 10.0, 0.0};
  (void)cav.Step(in, kStepMs);
  EXPECT_EQ(cav.info().situation, TrafficSituation::kBoth);
  EXPECT_DOUBLE_EQ(cav.info().tuning.dt_des_s, 1.0);
  in.now_ms += 1000;
  in.follower = FollowerObservation{250.0, 10.0};  // beyond the perception distance
  (void)cav.Step(in, kStepMs);
  EXPECT_EQ(cav.info().situation, TrafficSituation::kDownstream);
  // Fixed by configuration: the planner's own values, whatever the traffic.
  CavOptions fixed = Cav(300.0);
  fixed.tuning_policy = TuningPolicy::kFixed;
  fixed.planner.dt_fea_s = 7.0;
  CavController cav_fixed(fixed);
  (void)cav_fixed.Step(in, kStepMs);
  EXPECT_DOUBLE_EQ(cav_fixed.info().tuning.dt_fea_s, 7.0);
}

TEST(CavController, BadOptionsThrow) {
  CavOptions o;
  o.control_step_ms = 0;
  EXPECT_THROW(CavController{o}, std::invalid_argument);
}

TEST(CavController, StepDoesNotAllocate) {
  const planner::PeriodicTiming t1{150.0, 60.0, 10.0, 25.0, 3.0};
  const planner::PeriodicTiming t2{450.0, 60.0, 30.0, 25.0, 3.0};
  CavController cav(Cav(600.0));
  ControllerInput in;
  in.speed_mps = 12.0;
  in.speed_limit_mps = 15.0;
  in.leader = LeaderObservation{30.0, 11.0, -0.5};
  auto fill = [&](double t) {
    in.num_signals = 0;
    (void)AddSignal(in, PeriodicSignal(t1, t));
    (void)AddSignal(in, PeriodicSignal(t2, t));
  };
  fill(0.0);
  (void)cav.Step(in, kStepMs);
  long allocations = 0;
  {
    ecovil::testing::AllocationCounter counter;
    for (int i = 1; i <= 100; ++i) {
      in.now_ms = i * kStepMs;
      in.position_m += 1.2;
      fill(core::ToSeconds(in.now_ms));
      (void)cav.Step(in, kStepMs);
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_FALSE(cav.info().used_av);
}

}  // namespace
}  // namespace ecovil::control
