#include "control/fuel_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ecovil::control {
namespace {

constexpr double kSpotTolGps = 5e-4;  // spec values are given to 3 decimals

TEST(MidSuvFuelRate, MatchesSpecSpotValues) {
  EXPECT_NEAR(FuelRate(0.0, 0.0), 0.164, kSpotTolGps);
  EXPECT_NEAR(FuelRate(10.0, 0.0), 0.476, kSpotTolGps);
  EXPECT_NEAR(FuelRate(15.0, 0.0), 0.671, kSpotTolGps);
  EXPECT_NEAR(FuelRate(10.0, 1.0), 1.956, kSpotTolGps);
  EXPECT_NEAR(FuelRate(5.0, 2.0), 2.243, kSpotTolGps);
  EXPECT_EQ(FuelRate(15.0, -1.0), 0.0);
}

TEST(MidSuvFuelRate, IdleBranchOnlyWhenNearlyStoppedAndNotAccelerating) {
  FuelModelParams p;
  EXPECT_EQ(EvaluateFuelRate(0.05, 0.005, 0.0, p).branch, FuelBranch::kIdle);
  EXPECT_DOUBLE_EQ(EvaluateFuelRate(0.05, 0.005, 0.0, p).rate_gps, p.idle_rate_gps);
  // Pulling away from standstill is not idle and burns more.
  const FuelRateResult launch = EvaluateFuelRate(0.05, 1.5, 0.0, p);
  EXPECT_NE(launch.branch, FuelBranch::kIdle);
  EXPECT_GT(launch.rate_gps, p.idle_rate_gps);
}

TEST(MidSuvFuelRate, FuelCutAboveCutSpeedBelowCutLine) {
  FuelModelParams p;
  const double v = 12.0;
  const double cut_line = p.a0 + p.a1 * v + p.a3 * v * v;
  EXPECT_EQ(EvaluateFuelRate(v, cut_line - 1e-6, 0.0, p).branch, FuelBranch::kFuelCut);
  EXPECT_EQ(EvaluateFuelRate(v, cut_line - 1e-6, 0.0, p).rate_gps, 0.0);
  EXPECT_NE(EvaluateFuelRate(v, cut_line + 1e-3, 0.0, p).branch, FuelBranch::kFuelCut);
  EXPECT_GT(EvaluateFuelRate(v, cut_line + 1e-3, 0.0, p).rate_gps, 0.0);
  // Uphill moves the cut line down (a2 < 0): the same deceleration no longer cuts fuel.
  EXPECT_NE(EvaluateFuelRate(v, cut_line - 0.05, 0.05, p).branch, FuelBranch::kFuelCut);
}

TEST(MidSuvFuelRate, NoFuelCutAtOrBelowCutSpeedFloorInstead) {
  FuelModelParams p;
  const FuelRateResult r = EvaluateFuelRate(p.cut_speed_mps - 0.5, -2.0, 0.0, p);
  EXPECT_EQ(r.branch, FuelBranch::kFloor);
  EXPECT_DOUBLE_EQ(r.rate_gps, p.floor_rate_gps);
}

TEST(MidSuvFuelRate, QuadraticAccelTermUsesVertexClampedAccel) {
  // Below the vertex of the quadratic in a, a+ is held at the vertex: the rate becomes linear in a.
  FuelModelParams p;
  p.floor_rate_gps = -1e9;  // expose the raw polynomial
  p.cut_speed_mps = 1e9;    // no fuel cut, floor for all speeds (set to -inf above)
  const double v = 8.0;
  const double g = 0.3;     // uphill, keeps the rate positive (away from the clamp at 0)
  const double vertex = -(p.p0 + p.p1 * v + p.p2 * v * v) / (2.0 * (p.q0 + p.q1 * v));
  const double a1 = vertex - 0.5, a2 = vertex - 1.0;
  const double slope = (FuelRate(v, a1, g, p) - FuelRate(v, a2, g, p)) / (a1 - a2);
  EXPECT_NEAR(slope, p.p0 + p.p1 * v + p.p2 * v * v, 1e-9);
  // Above the vertex the rate is convex in a.
  const double b = vertex + 1.0, h = 0.1;
  const double curvature =
      FuelRate(v, b + h, g, p) - 2.0 * FuelRate(v, b, g, p) + FuelRate(v, b - h, g, p);
  EXPECT_NEAR(curvature / (h * h), 2.0 * (p.q0 + p.q1 * v), 1e-6);
}

TEST(MidSuvFuelRate, NonFiniteInputGivesFiniteRate) {
  EXPECT_TRUE(std::isfinite(FuelRate(std::nan(""), 0.0)));
  EXPECT_TRUE(std::isfinite(FuelRate(10.0, INFINITY)));
}

TEST(FuelAccumulator, IntegratesRateOverSteps) {
  FuelAccumulator acc;
  for (int i = 0; i < 100; ++i) (void)acc.Add(10.0, 0.0, 0.0, 100);  // 10 s at 10 m/s
  EXPECT_NEAR(acc.total_fuel_g(), 10.0 * FuelRate(10.0, 0.0), 1e-9);
  EXPECT_NEAR(acc.total_time_s(), 10.0, 1e-12);
  EXPECT_NEAR(acc.total_distance_m(), 100.0, 1e-9);
  EXPECT_EQ(acc.Add(10.0, 0.0, 0.0, 0), 0.0);
  acc.Reset();
  EXPECT_EQ(acc.total_fuel_g(), 0.0);
}

}  // namespace
}  // namespace ecovil::control
