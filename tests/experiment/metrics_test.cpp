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

}  // namespace
}  // namespace ecovil::experiment
