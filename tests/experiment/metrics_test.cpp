#include "experiment/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control/fuel_model.h"

namespace ecovil::experiment {
namespace {

core::Scenario Peachtree() { return core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml"); }

sim::SignalSpat Spat(const std::string& id, double pos, char sumo_state) {
  sim::SignalSpat s;
  s.id = id;
  s.position_m = pos;
  s.state = core::LightStateFromSumo(sumo_state);
  return s;
}

sim::VehicleState Vehicle(double s_m, double v_mps, double a_mps2 = 0.0) {
  sim::VehicleState v;
  v.id = "ego";
  v.present = true;
  v.s_m = s_m;
  v.speed_mps = v_mps;
  v.accel_mps2 = a_mps2;
  v.sumo_fuel_mgps = 500.0;
  return v;
}

// Issue 10: a run or VIL session that ends before its first step (serve --duration-s 0.04, Ctrl-C
// at once, a header-only recording) reported r.ego() on an empty vector and crashed.
TEST(MetricsAccumulator, HoldsEveryVehicleBeforeTheFirstStep) {
  auto sc = Peachtree();
  sc.automated_ids = {2};
  const MetricsAccumulator m(sc);
  ASSERT_EQ(m.metrics().size(), static_cast<std::size_t>(sc.virtual_vehicles + 1));
  EXPECT_EQ(m.metrics().front().id, "1");
  EXPECT_EQ(m.metrics()[1].kind, core::DriverKind::kConnectedAutomated);
  EXPECT_EQ(m.metrics().back().id, "ego");
  EXPECT_FALSE(m.metrics().back().window_complete);
  EXPECT_EQ(m.total_collisions(), 0);
}

TEST(MetricsAccumulator, WindowRunsFromStartGreenToNinetyNinePercent) {
  const auto sc = Peachtree();  // window from t = 35 s to s = 1407.5 m
  MetricsAccumulator m(sc);
  const double dt = 0.1;
  // At rest before green, then 10 m/s from the start signal at t = 35 s.
  for (int k = 1; k <= 350; ++k) m.Observe(k * dt, {Vehicle(169.0, 0.0)}, {}, {});
  double s = 169.0;
  int k = 350;
  while (!m.metrics()[0].window_complete && k < 5000) {
    ++k;
    s += 10.0 * dt;
    m.Observe(k * dt, {Vehicle(s, 10.0)}, {}, {});
  }
  const auto& e = m.metrics()[0];
  ASSERT_TRUE(e.window_complete);
  const double expected_time = (1407.5 - 169.0) / 10.0;
  EXPECT_NEAR(e.travel_time_s, expected_time, 0.11);
  // Only the window's steps count: 0.476 g/s at 10 m/s (spot value), SUMO's 0.5 g/s.
  const int steps = static_cast<int>(std::lround(e.travel_time_s / dt));
  EXPECT_NEAR(e.fuel_midsuv_g, steps * dt * control::FuelRate(10.0, 0.0), 1e-6);
  EXPECT_NEAR(e.fuel_sumo_g, steps * dt * 0.5, 1e-6);
  EXPECT_EQ(e.stops, 0);  // the standstill at the red start signal is before the window
  // Nothing accrues after the window end.
  const double fuel = e.fuel_midsuv_g;
  m.Observe((k + 1) * dt, {Vehicle(s + 1.0, 10.0)}, {}, {});
  EXPECT_DOUBLE_EQ(m.metrics()[0].fuel_midsuv_g, fuel);
}

TEST(MetricsAccumulator, CountsEachStandstillOnce) {
  const auto sc = Peachtree();
  MetricsAccumulator m(sc);
  double t = 40.0, s = 200.0;
  const auto drive = [&](double v, int steps) {
    for (int i = 0; i < steps; ++i) {
      t += 0.1;
      s += v * 0.1;
      m.Observe(t, {Vehicle(s, v)}, {}, {});
    }
  };
  drive(8.0, 50);
  drive(0.0, 30);   // stop 1
  drive(0.5, 5);    // creeping is not moving again
  drive(0.0, 5);
  drive(8.0, 20);
  drive(0.05, 20);  // stop 2
  drive(8.0, 20);
  EXPECT_EQ(m.metrics()[0].stops, 2);
}

TEST(MetricsAccumulator, CrossingOnRedIsAViolationButAmberToRedIsNot) {
  const auto sc = Peachtree();
  MetricsAccumulator m(sc);
  m.Observe(40.0, {Vehicle(455.0, 10.0)}, {Spat("s1", 460.0, 'r')}, {});
  m.Observe(40.1, {Vehicle(461.0, 10.0)}, {Spat("s1", 460.0, 'r')}, {});
  EXPECT_EQ(m.metrics()[0].red_violations, 1);
  ASSERT_EQ(m.metrics()[0].signal_crossings.size(), 1u);
  EXPECT_EQ(m.metrics()[0].signal_crossings[0], "s1");

  MetricsAccumulator amber(sc);
  amber.Observe(40.0, {Vehicle(455.0, 10.0)}, {Spat("s1", 460.0, 'y')}, {});
  amber.Observe(40.1, {Vehicle(461.0, 10.0)}, {Spat("s1", 460.0, 'r')}, {});
  EXPECT_EQ(amber.metrics()[0].red_violations, 0);

  MetricsAccumulator green(sc);
  green.Observe(40.0, {Vehicle(455.0, 10.0)}, {Spat("s1", 460.0, 'G')}, {});
  green.Observe(40.1, {Vehicle(461.0, 10.0)}, {Spat("s1", 460.0, 'G')}, {});
  EXPECT_EQ(green.total_red_violations(), 0);
}

TEST(MetricsAccumulator, AttributesCollisionsToTheVehicles) {
  const auto sc = Peachtree();
  MetricsAccumulator m(sc);
  auto a = Vehicle(300.0, 5.0);
  auto b = Vehicle(295.0, 5.0);
  b.id = "13";
  m.Observe(50.0, {b, a}, {}, {"ego"});
  m.Observe(50.1, {b, a}, {}, {"ego", "13"});
  EXPECT_EQ(m.Find("ego")->collisions, 2);
  EXPECT_EQ(m.Find("13")->collisions, 1);
  EXPECT_EQ(m.total_collisions(), 3);
}

// Issue 20: lanes. A vehicle of the string in a lane, at s_m, of a kind.
sim::VehicleState InLane(const std::string& id, core::DriverKind kind, double s_m, int lane,
                         double v_mps = 10.0) {
  auto v = Vehicle(s_m, v_mps);
  v.id = id;
  v.kind = kind;
  v.lane = lane;
  return v;
}

core::Scenario TwoLanePeachtree() {
  auto sc = Peachtree();
  sc.lanes = 2;
  return sc;
}

TEST(MetricsAccumulator, CountsLaneChangesAndTimePerLaneInsideTheWindow) {
  const auto sc = TwoLanePeachtree();  // window from t = 35 s
  MetricsAccumulator m(sc);
  ASSERT_EQ(m.metrics().back().time_in_lane_s.size(), 2u);
  int k = 340;  // t = 34.0 s
  double s = 200.0;
  const auto drive = [&](int lane, int steps) {
    for (int i = 0; i < steps; ++i) {
      ++k;
      s += 1.0;
      m.Observe(k * 0.1, {InLane("ego", core::DriverKind::kHuman, s, lane)}, {}, {});
    }
  };
  drive(1, 5);  // 34.1 .. 34.5: before the window, in lane 1
  drive(0,
        10);  // a change before the window counts too; 34.6 .. 35.0 outside, 35.1 .. 35.5 in lane 0
  drive(1, 20);  // 2 s in lane 1
  drive(0, 7);   // 0.7 s in lane 0
  const auto& e = m.metrics().back();
  EXPECT_EQ(e.lane_changes, 3);
  EXPECT_NEAR(e.time_in_lane_s[0], 0.5 + 0.7, 1e-9);
  EXPECT_NEAR(e.time_in_lane_s[1], 2.0, 1e-9);
  EXPECT_EQ(m.lane_change_conflicts(), 0);  // no leader, no follower
}

TEST(MetricsAccumulator, OneLaneRoadHasOneLaneTimeEqualToTheTravelTime) {
  const auto sc = Peachtree();
  MetricsAccumulator m(sc);
  double s = 169.0;
  int k = 350;
  while (!m.metrics()[0].window_complete && k < 5000) {
    ++k;
    s += 1.0;
    m.Observe(k * 0.1, {Vehicle(s, 10.0)}, {}, {});
  }
  const auto& e = m.metrics()[0];
  ASSERT_TRUE(e.window_complete);
  ASSERT_EQ(e.time_in_lane_s.size(), 1u);
  EXPECT_NEAR(e.time_in_lane_s[0], e.travel_time_s, 1e-6);
  EXPECT_EQ(e.lane_changes, 0);
  EXPECT_EQ(e.overtaken_by, 0);
}

TEST(MetricsAccumulator, CountsEachHumanOvertakerOnceAndOnlyHumans) {
  const auto sc = TwoLanePeachtree();
  MetricsAccumulator m(sc);
  using K = core::DriverKind;
  double t = 40.0;
  // "1" a CAV at 300 m; "2" a human passes it twice; "3" a human stays behind; "4" an AV passes it;
  // "5" a human ahead from the start (never behind) stays ahead.
  const auto step = [&](double s2, double s3, double s4, bool two_present = true) {
    t += 0.1;
    auto h2 = InLane("2", K::kHuman, s2, 1);
    h2.present = two_present;
    m.Observe(t,
              {InLane("1", K::kConnectedAutomated, 300.0, 0), h2, InLane("3", K::kHuman, s3, 0),
               InLane("4", K::kAutomated, s4, 1), InLane("5", K::kHuman, 400.0, 1)},
              {}, {});
  };
  step(290.0, 280.0, 270.0);
  step(305.0, 281.0, 271.0);  // "2" ahead: overtook "1"
  step(295.0, 282.0, 272.0);  // behind again ("1" passed it back: a CAV, not counted for "2")
  step(310.0, 283.0, 310.0);  // ahead again: the same overtaker, still one; "4" is no human
  EXPECT_EQ(m.Find("1")->overtaken_by, 1);  // "2" once; the AV "4" and "5" (never behind) not
  EXPECT_EQ(m.Find("2")->overtaken_by, 0);  // passed back by the CAV only
  EXPECT_EQ(m.Find("3")->overtaken_by, 0);  // "2" was ahead of it all along
  EXPECT_EQ(m.Find("5")->overtaken_by, 0);

  // Only steps both are present in count: behind while present, then gone, then ahead.
  MetricsAccumulator absent(sc);
  t = 40.0;
  const auto pair = [&](double s2, bool present) {
    t += 0.1;
    auto h2 = InLane("2", K::kHuman, s2, 1);
    h2.present = present;
    absent.Observe(t, {InLane("1", K::kConnectedAutomated, 300.0, 0), h2}, {}, {});
  };
  pair(310.0, true);   // ahead from the start
  pair(290.0, false);  // "behind" while not in the network: not seen
  pair(320.0, true);
  EXPECT_EQ(absent.Find("1")->overtaken_by, 0);
}

// A cut-in: "2" changes from lane 1 into lane 0 in front of the ego, who then follows it.
int CutInConflicts(double follower_gap_m, double own_gap_m = -1.0) {
  const auto sc = TwoLanePeachtree();  // traffic.lane_change.min_gap_m 2 m
  MetricsAccumulator m(sc);
  using K = core::DriverKind;
  auto cutter = InLane("2", K::kHuman, 320.0, 1);
  auto ego = InLane("ego", K::kConnectedAutomated, 320.0 - 4.5 - follower_gap_m, 0);
  ego.leader_id = "1";
  ego.gap_m = 40.0;
  m.Observe(40.0, {cutter, ego}, {}, {});
  cutter.lane = 0;
  if (own_gap_m >= 0.0) {
    cutter.leader_id = "1";
    cutter.gap_m = own_gap_m;
  }
  ego.leader_id = "2";
  ego.gap_m = follower_gap_m;
  m.Observe(40.1, {cutter, ego}, {}, {});
  m.Observe(40.2, {cutter, ego}, {}, {});  // no change this step: nothing more
  EXPECT_EQ(m.Find("2")->lane_changes, 1);
  return m.lane_change_conflicts();
}

TEST(MetricsAccumulator, ALaneChangeIntoAGapBelowTheMinimumIsAConflict) {
  EXPECT_EQ(CutInConflicts(1.0), 1);        // the new follower 1 m behind
  EXPECT_EQ(CutInConflicts(10.0), 0);       // 10 m: fine
  EXPECT_EQ(CutInConflicts(10.0, 1.0), 1);  // 1 m to its own new leader
  EXPECT_EQ(CutInConflicts(1.0, 1.0), 1);   // both at once: one change, one conflict
  EXPECT_EQ(CutInConflicts(10.0, 2.0), 0);  // at the minimum is not below it
}

TEST(MetricsAccumulator, ImportedNetworkEdgeAndJunctionLaneIndicesAreNoLaneChange) {
  auto sc = Peachtree();
  sc.imported = true;
  sc.corridor.imported = true;
  // Edge 0: 3 lanes over 0..100 m, a junction 100..110 m, edge 1: 2 lanes 110..300 m.
  sc.corridor.edges = {{"a", 0.0, 100.0, 3, 13.9}, {"b", 110.0, 190.0, 2, 13.9}};
  ASSERT_EQ(sc.RoadLanes(), 3);
  MetricsAccumulator m(sc);
  double t = 0.0;
  const auto at = [&](double s_m, int route_index, int lane) {
    auto v = InLane("ego", core::DriverKind::kHuman, s_m, lane);
    v.route_index = route_index;
    t += 0.1;
    m.Observe(t, {v}, {}, {});
  };
  at(90.0, 0, 2);
  at(99.0, 0, 2);
  at(102.0, 0, 0);  // the junction's internal lane (index 0 of its own edge), route index still 0
  at(108.0, 0, 1);
  at(112.0, 1, 1);  // onto edge b in its lane 1: no change
  at(120.0, 1, 1);
  at(130.0, 1, 0);  // a change on edge b
  at(140.0, 1, 0);
  EXPECT_EQ(m.metrics().back().lane_changes, 1);
  // Straight from one edge onto the next with a different index (no junction reading between).
  MetricsAccumulator direct(sc);
  t = 0.0;
  const auto at2 = [&](double s_m, int route_index, int lane) {
    auto v = InLane("ego", core::DriverKind::kHuman, s_m, lane);
    v.route_index = route_index;
    t += 0.1;
    direct.Observe(t, {v}, {}, {});
  };
  at2(99.0, 0, 2);
  at2(111.0, 1, 1);
  EXPECT_EQ(direct.metrics().back().lane_changes, 0);
  EXPECT_EQ(direct.metrics().back().time_in_lane_s.size(), 3u);
}

}  // namespace
}  // namespace ecovil::experiment
