// Unit tests of the stand-in car's model, controller, option checks and fault schedule (no DDS).

#include "standin/standin_car.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bridge/writer_guard.h"

namespace ecovil::standin {
namespace {

TEST(StandinOptions, ParsesDropoutAndJumpPairs) {
  const Dropout d = ParseDropout("1.5:2");
  EXPECT_DOUBLE_EQ(d.start_s, 1.5);
  EXPECT_DOUBLE_EQ(d.duration_s, 2.0);
  const JumpInjection j = ParseJump("3:-12.5");
  EXPECT_DOUBLE_EQ(j.at_s, 3.0);
  EXPECT_DOUBLE_EQ(j.offset_m, -12.5);
  for (const char* bad : {"abc", "1:", ":2", "1:2:3", "1;2", "nan:1"})
    EXPECT_THROW((void)ParseDropout(bad), std::invalid_argument) << bad;
}

TEST(StandinOptions, RejectsImpossibleValuesNamingTheOption) {
  auto message = [](const StandinOptions& o) {
    try {
      Validate(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  StandinOptions o;
  EXPECT_EQ(message(o), "");
  o.rate_hz = 0.0;
  EXPECT_NE(message(o).find("--rate-hz"), std::string::npos);
  o = {};
  o.rate_hz = 500.0;  // 2 ms period < 5 ms model step
  EXPECT_NE(message(o).find("--model-step-ms"), std::string::npos);
  o = {};
  o.dropouts.push_back({1.0, 0.0});
  EXPECT_NE(message(o).find("--dropout"), std::string::npos);
  o = {};
  o.ego_id = "";
  EXPECT_NE(message(o).find("--ego-id"), std::string::npos);
  o = {};
  o.phase_lead_ms = 100.0;  // a whole period at 10 Hz
  EXPECT_NE(message(o).find("--phase-lead-ms"), std::string::npos);
  o.phase_lead_ms = 3.0;
  EXPECT_EQ(message(o), "");
}

TEST(FaultSchedule, DropoutIsHalfOpenAndEventsFireOnce) {
  StandinOptions o;
  o.dropouts.push_back({1.0, 0.5});
  o.nan_at_s = {2.0};
  o.jumps.push_back({3.0, 7.0});
  o.restarts_at_s = {4.0};
  FaultSchedule f(o);
  EXPECT_FALSE(f.InDropout(999));
  EXPECT_TRUE(f.InDropout(1000));
  EXPECT_TRUE(f.InDropout(1499));
  EXPECT_FALSE(f.InDropout(1500));
  EXPECT_FALSE(f.TakeNan(1999));
  EXPECT_TRUE(f.TakeNan(2050));
  EXPECT_FALSE(f.TakeNan(2100));
  EXPECT_EQ(f.TakeJump(2999), 0.0);
  EXPECT_EQ(f.TakeJump(3000), 7.0);
  EXPECT_EQ(f.TakeJump(3100), 0.0);
  EXPECT_FALSE(f.TakeRestart(3999));
  EXPECT_TRUE(f.TakeRestart(4000));
  EXPECT_FALSE(f.TakeRestart(4000));
}

TEST(StandinCar, TracksAConstantReferenceSpeedWithinTheAccelerationLimits) {
  StandinOptions o;
  StandinCar car(o);
  bridge::EgoReference ref;
  ref.speed_mps = 15.0;
  const control::AccelLimits limits = o.vehicle.limits;
  for (core::SimTimeMs t = 0; t < 20'000; t += o.model_step_ms) {
    car.OnReference(ref, t);
    const double v = car.state().speed_mps;
    const double u = car.Step(t, o.model_step_ms);
    EXPECT_LE(u, limits.MaxAt(v) + 1e-12);
    EXPECT_GE(u, limits.min_accel_mps2 - 1e-12);
    EXPECT_LE(car.state().accel_mps2, limits.max_accel_mps2 + 1e-9);
  }
  EXPECT_NEAR(car.state().speed_mps, 15.0, 0.01);
}

TEST(StandinCar, AccelerationLagsTheCommandWithTau) {
  // From rest with a constant command the acceleration reaches 1 - e^-1 = 63 % after tau.
  StandinOptions o;
  o.controller = ControllerKind::kCruise;
  o.cruise_speed_mps = 1.0;
  o.speed_gain_1ps = 1.0;  // u = 1.0 at v = 0, falling slowly as v grows
  o.model_step_ms = 1;
  StandinCar car(o);
  core::SimTimeMs t = 0;
  for (; t < 275; ++t) (void)car.Step(t, 1);
  const double v = car.state().speed_mps;
  EXPECT_GT(car.state().accel_mps2, 0.55 * (1.0 - v));
  EXPECT_LT(car.state().accel_mps2, 0.70);
}

TEST(StandinCar, BrakesToAStandstillWhenTheReferenceTimesOut) {
  StandinOptions o;
  o.initial_speed_mps = 10.0;
  o.reference_timeout_s = 0.5;
  StandinCar car(o);
  for (core::SimTimeMs t = 0; t < 500; t += o.model_step_ms) (void)car.Step(t, o.model_step_ms);
  EXPECT_NEAR(car.state().speed_mps, 10.0, 1e-9) << "holds the initial speed within the timeout";
  double previous = car.state().speed_mps;
  for (core::SimTimeMs t = 500; t < 10'000; t += o.model_step_ms) {
    (void)car.Step(t, o.model_step_ms);
    EXPECT_LE(car.state().speed_mps, previous + 1e-12);
    EXPECT_GE(car.state().speed_mps, 0.0);
    previous = car.state().speed_mps;
  }
  EXPECT_TRUE(car.reference_timed_out());
  EXPECT_EQ(car.state().speed_mps, 0.0);
}

TEST(StandinCar, MeasuresThePoseInTheTrackFrame) {
  StandinOptions o;
  o.initial_position_m = 50.0;
  o.origin_x_m = 10.0;
  o.origin_y_m = 20.0;
  o.heading_deg = 0.0;  // track runs north
  StandinCar car(o);
  const bridge::EgoState s = car.Measure();
  EXPECT_NEAR(s.x_m, 10.0, 1e-12);
  EXPECT_NEAR(s.y_m, 70.0, 1e-12);
  EXPECT_TRUE(s.has_route_position);
  EXPECT_EQ(s.route_position_m, 50.0);
  EXPECT_EQ(s.heading_deg, 0.0);
  EXPECT_EQ(s.vehicle_id, std::string_view("ego"));
}

TEST(StandinCar, NoiseIsSeededAndHasTheRequestedSpread) {
  StandinOptions o;
  o.initial_speed_mps = 10.0;
  o.noise_speed_mps = 0.2;
  o.seed = 42;
  StandinCar a(o), b(o);
  o.seed = 43;
  StandinCar c(o);
  double sum = 0.0, sum_sq = 0.0;
  bool differs = false;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double va = a.Measure().speed_mps;
    EXPECT_EQ(va, b.Measure().speed_mps);
    differs = differs || va != c.Measure().speed_mps;
    sum += va - 10.0;
    sum_sq += (va - 10.0) * (va - 10.0);
  }
  EXPECT_TRUE(differs);
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum_sq / n - mean * mean), 0.2, 0.02);
}

TEST(LaneSchedule, ParsesEntriesAndRefusesBadOnesNamingTheOption) {
  const std::vector<LaneChange> s = ParseLaneSchedule("0:1,12.5:0,20:3");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0].at_s, 0.0);
  EXPECT_EQ(s[0].lane, 1);
  EXPECT_DOUBLE_EQ(s[1].at_s, 12.5);
  EXPECT_EQ(s[1].lane, 0);
  EXPECT_EQ(s[2].lane, 3);
  for (const char* bad : {"", "5", "5:", ":1", "5:1.5", "5:-1", "5:4", "-1:0", "nan:1", "5:1,5:0",
                          "6:1,5:0", "5:1,", "5:1;6:0", "5:x", "1e7:1"}) {
    try {
      (void)ParseLaneSchedule(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--lane-schedule"), std::string::npos) << e.what();
    }
  }
}

TEST(LaneSchedule, ValidateRefusesALaneWidthOutsideTwoToSix) {
  StandinOptions o;
  for (const double bad : {1.99, 6.01, std::nan("")}) {
    o.lane_width_m = bad;
    EXPECT_THROW(Validate(o), std::invalid_argument) << bad;
  }
  o.lane_width_m = 2.0;
  EXPECT_NO_THROW(Validate(o));
  o.lane_schedule = {{3.0, 1}, {2.0, 0}};  // not increasing
  EXPECT_THROW(Validate(o), std::invalid_argument);
}

TEST(LaneSchedule, MovesSmoothlyToTheScheduledLaneOverThreeSeconds) {
  StandinOptions o;
  o.lane_width_m = 3.5;
  o.lane_schedule = {{10.0, 2}};
  const LaneSchedule lanes(o);
  EXPECT_DOUBLE_EQ(lanes.OffsetM(0), 0.5 * 3.5);       // lane 0 before the change
  EXPECT_DOUBLE_EQ(lanes.OffsetM(10'000), 0.5 * 3.5);  // the change starts at rest
  EXPECT_DOUBLE_EQ(lanes.OffsetM(11'500), 1.5 * 3.5);  // half way at half time (symmetric)
  EXPECT_DOUBLE_EQ(lanes.OffsetM(13'000), 2.5 * 3.5);
  EXPECT_DOUBLE_EQ(lanes.OffsetM(60'000), 2.5 * 3.5);
  // Monotonic, no step larger than the peak lateral speed allows (15/8 * 7 m / 3 s per ms).
  double prev = lanes.OffsetM(10'000);
  const double max_step_m = 15.0 / 8.0 * 7.0 / 3.0 * 1e-3 * 1.0001;
  for (core::SimTimeMs t = 10'001; t <= 13'000; ++t) {
    const double y = lanes.OffsetM(t);
    EXPECT_GE(y, prev);
    EXPECT_LE(y - prev, max_step_m) << t;
    prev = y;
  }
  // Lateral speed ~0 at both ends: the first and last ms move far less than the mean rate.
  EXPECT_LT(lanes.OffsetM(10'001) - lanes.OffsetM(10'000), 1e-6);
  EXPECT_LT(lanes.OffsetM(13'000) - lanes.OffsetM(12'999), 1e-6);
}

TEST(LaneSchedule, AChangeAtZeroIsTheStartLaneAndAnInterruptedChangeHasNoJump) {
  StandinOptions o;  // width 3.2
  o.lane_schedule = {{0.0, 1}, {5.0, 0}, {6.0, 2}};
  const LaneSchedule lanes(o);
  EXPECT_DOUBLE_EQ(lanes.OffsetM(0), 1.5 * 3.2);
  EXPECT_DOUBLE_EQ(lanes.OffsetM(5'000), 1.5 * 3.2);
  // At 6 s the change to lane 0 is a third done; the change to lane 2 starts from there.
  const double at_6 = lanes.OffsetM(5'999);
  EXPECT_LT(at_6, 1.5 * 3.2);
  EXPECT_GT(at_6, 0.5 * 3.2);
  EXPECT_NEAR(lanes.OffsetM(6'000), at_6, 1e-2);
  EXPECT_DOUBLE_EQ(lanes.OffsetM(9'000), 2.5 * 3.2);
}

TEST(LaneSchedule, TheCarDrivesTheOffsetToTheLeftOfTheTrackAndNoScheduleIsNoOffset) {
  StandinOptions o;
  o.initial_position_m = 50.0;
  o.origin_x_m = 10.0;
  o.origin_y_m = -1.6;
  o.heading_deg = 90.0;  // track runs east: left is +y
  {
    StandinCar car(o);
    const bridge::EgoState s = car.Measure();
    double x = 0.0, y = 0.0;
    car.TrackToMap(50.0, &x, &y);
    EXPECT_EQ(s.x_m, x);  // exactly the pose on the track line
    EXPECT_EQ(s.y_m, y);
    EXPECT_NEAR(y, -1.6, 1e-12);
    EXPECT_EQ(car.lateral_offset_m(), 0.0);
  }
  o.lane_schedule = {{0.0, 1}};
  StandinCar car(o);
  const bridge::EgoState s = car.Measure();
  EXPECT_NEAR(s.x_m, 60.0, 1e-12);
  EXPECT_NEAR(s.y_m, -1.6 + 1.5 * 3.2, 1e-12);
  EXPECT_EQ(s.heading_deg, 90.0);
  EXPECT_EQ(s.route_position_m, 50.0);  // the lateral offset does not move it along the track
  // Heading north: left is -x.
  o.heading_deg = 0.0;
  StandinCar north(o);
  const bridge::EgoState n = north.Measure();
  EXPECT_NEAR(n.x_m, 10.0 - 1.5 * 3.2, 1e-12);
  EXPECT_NEAR(n.y_m, -1.6 + 50.0, 1e-12);
}

TEST(PhaseTarget, AlignsToTheDeadlineOnModelStepsAndRefusesStampsFarFromNow) {
  PhaseClock c;
  c.now_wall_ns = 1'700'000'000'000'000'000;
  c.now_loop_ns = 2'000'000'000;
  c.step_ns = 5'000'000;
  c.period_ns = 100'000'000;
  // Deadline 80 ms ahead, lead 10 ms: measure at +70 ms (a whole step).
  EXPECT_EQ(PhaseTarget(c.now_wall_ns + 80'000'000, 10'000'000, c), c.now_loop_ns + 70'000'000);
  // Not on a step: rounded down. Already past: the next period.
  EXPECT_EQ(PhaseTarget(c.now_wall_ns + 83'000'000, 10'000'000, c), c.now_loop_ns + 70'000'000);
  EXPECT_EQ(PhaseTarget(c.now_wall_ns + 5'000'000, 10'000'000, c), c.now_loop_ns + 95'000'000);
  // 0.9 s behind: a few periods later in one step, still after now.
  const auto late = PhaseTarget(c.now_wall_ns - 900'000'000, 0, c);
  ASSERT_TRUE(late.has_value());
  EXPECT_GT(*late, c.now_loop_ns);
  EXPECT_LE(*late, c.now_loop_ns + c.period_ns);
  // A day ahead (stalled publishing), zero (spun the loop), the int64 extremes: refused.
  for (const std::int64_t bad :
       {c.now_wall_ns + 86'400'000'000'000, std::int64_t{0},
        std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min()}) {
    EXPECT_FALSE(PhaseTarget(bad, 10'000'000, c).has_value()) << bad;
  }
  c.now_wall_ns = std::numeric_limits<std::int64_t>::min();
  EXPECT_FALSE(PhaseTarget(std::numeric_limits<std::int64_t>::max(), 0, c).has_value());
}

// The car's SPaT / surroundings / status readers follow the reference binding (issue 21).
TEST(WriterGuardFollower, AdmitsOnlyTheParticipantBoundOnTheLeader) {
  bridge::WriterGuardOptions lo;
  lo.key = "ego";
  lo.what = "ego reference";
  lo.same_participant_only = true;
  lo.release_when_gone = true;
  bridge::WriterGuard leader(lo, 0, 8);
  bridge::WriterGuardOptions fo;
  fo.any_key = true;
  fo.what = "SPaT";
  fo.follow = &leader;
  bridge::WriterGuard spat(fo, 0, 8);
  std::array<std::uint8_t, 16> server{}, rogue{};
  server.fill(0x11);
  rogue.fill(0x22);
  ASSERT_TRUE(leader.Verify(1, server));
  ASSERT_TRUE(leader.Verify(2, rogue));
  ASSERT_TRUE(spat.Verify(10, server));
  ASSERT_TRUE(spat.Verify(20, rogue));
  // Before a binding, a participant with a writer on the leader's topic is taken (no rule set).
  EXPECT_TRUE(spat.Admit("S1", 8, 10, 0));
  ASSERT_TRUE(leader.Admit("ego", 8, 1, 0));  // the server's reference binds
  EXPECT_TRUE(spat.Admit("S1", 8, 10, 1));
  EXPECT_TRUE(spat.Admit("S9", 8, 10, 2));                 // any signal id
  EXPECT_FALSE(spat.Admit("S1", 8, 20, 3));                // the rogue's forged SPaT
  EXPECT_FALSE(spat.Admit("S1", 8, 30, 4));                // an unmatched writer
  EXPECT_FALSE(leader.Admit("ego", 8, 2, 5'000'000'000));  // no hand-over to the rogue
  const bridge::WriterGuardCounters c = spat.Counters();
  EXPECT_EQ(c.admitted, 3u);
  EXPECT_EQ(c.foreign_writer, 1u);
  EXPECT_EQ(c.unverified_writer, 1u);
  EXPECT_EQ(c.claimants, 1u);
}

}  // namespace
}  // namespace ecovil::standin
