// cav-q in real SUMO: the synthetic corridor's 13 W99 humans queue at s1 (300 m, red 58..97 s); the
// CAV ego behind them plans for the green onset plus its margin and runs into the discharging
// queue, the queue-aware CAV plans to enter after the queue and so brakes less.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "control/cav_controller.h"
#include "experiment/behaviours.h"
#include "sim/corridor.h"
#include "test_dirs.h"

namespace ecovil::experiment {
namespace {

struct ApproachLog {
  double s1_cross_s = -1.0;     // ego front over s1
  double min_speed_mps = 1e9;   // between the start line and s1
  double min_accel_mps2 = 1e9;  // same stretch
  double stood_s = 0.0;         // time at v < 0.1 m/s on that stretch
  double planned_s1_s = -1.0;   // the planner's entering time of s1 at 80 s
  double s1_onset_s = 97.0;
};

ApproachLog Approach(core::DriverKind kind) {
  core::Scenario sc =
      core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml");
  sc.ego_kind = kind;
  sc.automated_ids.clear();  // 13 humans ahead
  const double s1 = sc.signals.front().position_m;
  sim::Corridor c(
      sc, {ecovil::testing::FreshTestDir(std::string("cav_q_test_") + core::ToString(kind)), false,
           false});
  const auto hosted = AttachBehaviours(c, sc);
  const control::CavController* cav = nullptr;
  for (const auto& h : hosted)
    if (h.id == sim::kEgoId)
      cav = dynamic_cast<const control::CavController*>(&h.behaviour->controller());
  EXPECT_NE(cav, nullptr);
  ApproachLog log;
  double prev_s = -1e9;
  while (!c.AllArrived() && core::ToSeconds(c.now_ms()) < 200.0) {
    c.Step();
    const double t = core::ToSeconds(c.now_ms());
    const auto& e = c.vehicles().back();
    if (!e.present) continue;
    if (e.s_m > sc.start_signal.position_m && e.s_m < s1) {
      log.min_speed_mps = std::min(log.min_speed_mps, e.speed_mps);
      log.min_accel_mps2 = std::min(log.min_accel_mps2, e.accel_mps2);
      if (e.speed_mps < 0.1) log.stood_s += core::ToSeconds(sc.step_ms);
    }
    if (cav != nullptr && log.planned_s1_s < 0.0 && t >= 80.0 && e.s_m < s1 &&
        cav->info().plan.selection.num_signals >= 1) {
      log.planned_s1_s = cav->info().plan.timing.t_enter_s[0];
    }
    if (prev_s < s1 && e.s_m >= s1 && log.s1_cross_s < 0.0) log.s1_cross_s = t;
    prev_s = e.s_m;
  }
  std::printf(
      "%s: planned s1 at 80 s: %.1f s, crossed s1 at %.1f s, min speed %.2f m/s, min accel %.2f "
      "m/s^2, "
      "stood %.1f s before s1\n",
      core::ToString(kind), log.planned_s1_s, log.s1_cross_s, log.min_speed_mps, log.min_accel_mps2,
      log.stood_s);
  return log;
}

TEST(CavQInSumo, BehindTheS1QueuePlansLaterThanTheOnsetAndBrakesLessThanTheCav) {
  const ApproachLog cav = Approach(core::DriverKind::kConnectedAutomated);
  const ApproachLog q = Approach(core::DriverKind::kConnectedAutomatedQueue);
  ASSERT_GT(cav.s1_cross_s, 0.0);
  ASSERT_GT(q.s1_cross_s, 0.0);
  // Measured (seed 1): cav plans s1 at 98.0 s (onset 97 + dt_grn0), crosses at 117.5 s after
  // standing 8.7 s, min accel -1.28 m/s^2; cav-q plans 117.6 s (= 97 - 0.4 + 13 x 1.5 + 1.5,
  // Q1-Q4), crosses at 119.0 s without stopping (min speed 0.61 m/s), min accel -1.00 m/s^2.
  EXPECT_LE(cav.planned_s1_s, cav.s1_onset_s + 2.0) << "the paper's CAV plans for the onset";
  EXPECT_NEAR(q.planned_s1_s, 97.0 - 0.4 + 13 * 1.5 + 1.5, 1.0)
      << "cav-q plans for the queue's discharge";
  EXPECT_GT(cav.stood_s, 3.0) << "the CAV no longer runs into the queue: the test scenario changed";
  EXPECT_EQ(q.stood_s, 0.0) << "cav-q stopped behind the queue";
  EXPECT_GT(q.min_speed_mps, 0.3);
  EXPECT_GT(q.min_accel_mps2, cav.min_accel_mps2 + 0.1) << "cav-q should brake less";
  EXPECT_NEAR(q.s1_cross_s, cav.s1_cross_s, 3.0)
      << "behind the queue both cross about when it has cleared";
}

}  // namespace
}  // namespace ecovil::experiment
