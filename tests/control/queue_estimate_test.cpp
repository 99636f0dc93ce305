#include "control/queue_estimate.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "control/cav_controller.h"
#include "core/config_error.h"
#include "testing/alloc_counter.h"

namespace ecovil::control {
namespace {

constexpr double kLine_m = 500.0;

QueueModel Textbook() {  // h_s = 2 s, L = 2 s
  QueueModel m;
  m.saturation_headway_s = 2.0;
  m.startup_lost_time_s = 2.0;
  return m;
}

// Ego at 300 m, one connected signal at 500 m: red now (t = 10 s), green windows [30, 60), [90,
// 120).
ControllerInput RedSignalInput() {
  ControllerInput in;
  in.now_ms = 10000;
  in.position_m = 300.0;
  in.speed_mps = 10.0;
  SignalAhead s;
  s.position_m = kLine_m;
  s.state = LightState::kRed;
  s.next_change_ms = in.now_ms + 20000;
  s.num_windows = 2;
  s.windows[0] = {30000, 60000};
  s.windows[1] = {90000, 120000};
  EXPECT_TRUE(AddSignal(in, s));
  return in;
}

// n vehicles standing at the line, 7.5 m apart (front bumpers), the first 0.5 m behind it.
void AddStandingQueue(ControllerInput& in, int n) {
  for (int k = 0; k < n; ++k) ASSERT_TRUE(AddVehicleAhead(in, {kLine_m - 0.5 - 7.5 * k, 0.0}));
}

TEST(QueueEstimate, StandingQueueAtRedDischargesAtOnsetPlusLostTimePlusNHeadways) {
  const QueueModel m = Textbook();
  for (int n : {1, 3, 6}) {
    ControllerInput in = RedSignalInput();
    AddStandingQueue(in, n);
    QueueEstimate q;
    EstimateQueues(in, m, q);
    EXPECT_EQ(q.queued[0][0], n);
    EXPECT_NEAR(q.discharge_s[0][0], 30.0 + m.startup_lost_time_s + n * m.saturation_headway_s,
                1e-9)
        << n;
    // The CAV enters one headway behind the last of them; the next window has no queue.
    EXPECT_NEAR(q.enter_s[0][0], q.discharge_s[0][0] + m.saturation_headway_s, 1e-9);
    EXPECT_EQ(q.discharge_s[0][1], kNoQueue);
    EXPECT_DOUBLE_EQ(q.enter_s[0][1], 90.0);
  }
}

TEST(QueueEstimate, MovingVehiclesThatArriveAtRedJoinTheQueueBehindTheStandingOnes) {
  const QueueModel m = Textbook();
  ControllerInput in = RedSignalInput();
  AddStandingQueue(in, 2);
  ASSERT_TRUE(AddVehicleAhead(in, {400.0, 10.0}));  // free arrival at 20 s, in the red
  QueueEstimate q;
  EstimateQueues(in, m, q);
  EXPECT_EQ(q.queued[0][0], 3);
  EXPECT_NEAR(q.discharge_s[0][0], 30.0 + 2.0 + 3 * 2.0, 1e-9);
}

TEST(QueueEstimate, VehiclesMovingFreelyThroughAGreenGiveNoQueue) {
  const QueueModel m = Textbook();
  ControllerInput in = RedSignalInput();
  in.signals[0].state = LightState::kGreen;
  in.signals[0].windows[0] = {0, 60000};  // green since t = 0, until 60 s
  for (double p : {350.0, 420.0, 480.0}) ASSERT_TRUE(AddVehicleAhead(in, {p, 15.0}));
  QueueEstimate q;
  EstimateQueues(in, m, q);
  EXPECT_EQ(q.vehicles_considered[0], 3);
  EXPECT_EQ(q.queued[0][0], 0);
  EXPECT_EQ(q.discharge_s[0][0], kNoQueue);
  EXPECT_DOUBLE_EQ(q.enter_s[0][0], 0.0);
  EXPECT_DOUBLE_EQ(q.enter_s[0][1], 90.0);
}

TEST(QueueEstimate, IgnoresVehiclesBeyondPerceptionBehindTheEgoOrPastTheLine) {
  QueueModel m = Textbook();
  m.perception_m = 150.0;  // the ego at 300 m sees up to 450 m; the queue stands at 457..499.5 m
  ControllerInput in = RedSignalInput();
  AddStandingQueue(in, 6);
  ASSERT_TRUE(AddVehicleAhead(in, {520.0, 0.0}));  // past the stop line
  QueueEstimate q;
  EstimateQueues(in, m, q);
  EXPECT_EQ(q.vehicles_considered[0], 0);
  EXPECT_EQ(q.discharge_s[0][0], kNoQueue);
  m.perception_m = 300.0;
  EstimateQueues(in, m, q);
  EXPECT_EQ(q.vehicles_considered[0], 6);
  EXPECT_NEAR(q.discharge_s[0][0], 30.0 + 2.0 + 6 * 2.0, 1e-9);
}

TEST(QueueEstimate, AQueueLongerThanTheGreenSpillsIntoTheNextWindow) {
  const QueueModel m = Textbook();
  ControllerInput in = RedSignalInput();
  in.signals[0].windows[0] = {30000, 40000};  // 10 s: last crossing before 38 s
  AddStandingQueue(in, 5);                    // 34, 36 in the first window; 3 left for the next
  QueueEstimate q;
  EstimateQueues(in, m, q);
  EXPECT_EQ(q.queued[0][0], 2);
  EXPECT_NEAR(q.discharge_s[0][0], 36.0, 1e-9);
  EXPECT_EQ(q.queued[0][1], 3);
  EXPECT_NEAR(q.discharge_s[0][1], 90.0 + 2.0 + 3 * 2.0, 1e-9);
  // The preview: the first window's usable part is too short for the ego and is dropped.
  planner::SignalSpat spat;
  spat.position_m = kLine_m;
  spat.num_windows = 2;
  spat.windows[0] = {30.0, 40.0};  // in.signals[0]'s windows in seconds
  spat.windows[1] = {90.0, 120.0};
  ApplyQueueEstimate(q, 0, 1.0, 2.0, 1.0, spat);
  ASSERT_EQ(spat.num_windows, 1);
  EXPECT_NEAR(spat.windows[0].start_s + 1.0, q.enter_s[0][1], 1e-9);
  EXPECT_DOUBLE_EQ(spat.windows[0].end_s, 120.0);
}

TEST(QueueEstimate, OnlyTheStretchAfterThePreviousSignalCountsForTheNextOne) {
  const QueueModel m = Textbook();
  ControllerInput in = RedSignalInput();
  SignalAhead near = in.signals[0];
  near.position_m = 400.0;
  ASSERT_TRUE(AddSignal(in, near));                // signals: 400 m, 500 m
  ASSERT_TRUE(AddVehicleAhead(in, {399.0, 0.0}));  // queued at 400 m
  ASSERT_TRUE(AddVehicleAhead(in, {499.0, 0.0}));  // queued at 500 m
  ASSERT_TRUE(AddVehicleAhead(in, {491.5, 0.0}));
  QueueEstimate q;
  EstimateQueues(in, m, q);
  EXPECT_EQ(q.vehicles_considered[0], 1);
  EXPECT_EQ(q.vehicles_considered[1], 2);
  EXPECT_NEAR(q.discharge_s[1][0], 30.0 + 2.0 + 2 * 2.0, 1e-9);
}

TEST(QueueEstimate, AnEgoStandingInTheQueueItselfKeepsTheWindowsAsSpatGivesThem) {
  // The ego stands at the tail of the queue (7.5 m behind the last of 4 vehicles): its leaders pace
  // its launch, so Q4 must not shift its entering time (the window start stays the green onset);
  // the same ego rolling up at 10 m/s gets the shift.
  const QueueModel m = Textbook();
  ControllerInput standing = RedSignalInput();
  AddStandingQueue(standing, 4);
  standing.position_m = kLine_m - 0.5 - 7.5 * 4;
  standing.speed_mps = 0.0;
  QueueEstimate q;
  EstimateQueues(standing, m, q);
  EXPECT_TRUE(q.ego_in_queue[0]);
  EXPECT_EQ(q.queued[0][0], 4);  // the queue is still estimated (diagnostics)
  EXPECT_DOUBLE_EQ(q.enter_s[0][0], 30.0);

  ControllerInput rolling = standing;
  rolling.position_m = kLine_m - 0.5 - 7.5 * 4 - 60.0;
  rolling.speed_mps = 10.0;
  EstimateQueues(rolling, m, q);
  EXPECT_FALSE(q.ego_in_queue[0]);
  EXPECT_GT(q.enter_s[0][0], 30.0 + 4 * m.saturation_headway_s);
}

TEST(QueueModel, RejectsNonPositiveHeadwayNamingTheField) {
  QueueModel m;
  std::string why;
  EXPECT_TRUE(m.IsValid(&why));
  m.saturation_headway_s = 0.0;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("saturation_headway_s"), std::string::npos) << why;
  CavOptions o;
  o.queue.perception_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("queue.perception_m"), std::string::npos) << why;
  EXPECT_THROW(CavController{o}, core::ConfigError);
}

TEST(CavQ, EntersAfterTheQueueInsteadOfAtTheOnsetAndDoesNotAllocate) {
  ControllerInput in = RedSignalInput();
  in.speed_mps = 12.0;
  AddStandingQueue(in, 6);  // discharged at 44 s, the CAV may enter from 46 s
  CavOptions o;
  o.queue = Textbook();
  o.planner.v2i_range_m = 600.0;
  CavController cav(o);
  o.queue_aware = true;
  CavController cavq(o);
  EXPECT_EQ(cavq.name(), "cav-q");
  (void)cav.Step(in, 100);
  ecovil::testing::AllocationCounter count;
  (void)cavq.Step(in, 100);
  EXPECT_EQ(count.count(), 0);
  ASSERT_GE(cav.info().plan.selection.num_signals, 1);
  ASSERT_GE(cavq.info().plan.selection.num_signals, 1);
  const double t_cav = cav.info().plan.timing.t_enter_s[0];
  const double t_q = cavq.info().plan.timing.t_enter_s[0];
  EXPECT_LT(t_cav, 46.0);
  EXPECT_GE(t_q, 46.0 - 1e-6);
}

}  // namespace
}  // namespace ecovil::control
