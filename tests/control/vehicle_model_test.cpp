#include "control/vehicle_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ecovil::control {
namespace {

TEST(VehicleModel, StepResponseMatchesAnalyticLag) {
  VehicleModelParams p;
  const double tau = p.lag_time_constant_s;
  VehicleModel model(p, {0.0, 10.0, 0.0});
  const double u = 1.0;
  for (int k = 1; k <= 40; ++k) {  // 4 s in 100 ms steps
    (void)model.Step(u, 100);
    const double t = 0.1 * k;
    const double e = std::exp(-t / tau);
    EXPECT_NEAR(model.state().accel_mps2, u * (1.0 - e), 1e-12);
    EXPECT_NEAR(model.state().speed_mps, 10.0 + u * (t - tau * (1.0 - e)), 1e-10);
    EXPECT_NEAR(model.state().position_m,
                10.0 * t + u * (0.5 * t * t - tau * t + tau * tau * (1.0 - e)), 1e-9);
  }
}

TEST(VehicleModel, TimeConstantReachesSixtyThreePercent) {
  VehicleModelParams p;
  VehicleModel model(p, {0.0, 10.0, 0.0});
  for (int i = 0; i < 275; ++i) (void)model.Step(-2.0, 1);
  EXPECT_NEAR(model.state().accel_mps2, -2.0 * (1.0 - std::exp(-1.0)), 1e-9);
}

TEST(VehicleModel, ExactDiscretisationIsStepSizeIndependent) {
  VehicleModel coarse({}, {0.0, 5.0, 0.3});
  VehicleModel fine({}, {0.0, 5.0, 0.3});
  (void)coarse.Step(1.5, 1000);
  for (int i = 0; i < 100; ++i) (void)fine.Step(1.5, 10);
  EXPECT_NEAR(coarse.state().position_m, fine.state().position_m, 1e-9);
  EXPECT_NEAR(coarse.state().speed_mps, fine.state().speed_mps, 1e-10);
  EXPECT_NEAR(coarse.state().accel_mps2, fine.state().accel_mps2, 1e-12);
}

TEST(VehicleModel, ClampsCommandToWotLinesAndBrakeLimit) {
  VehicleModelParams p;
  VehicleModel model(p, {0.0, 0.0, 0.0});
  EXPECT_NEAR(model.Step(10.0, 100), 2.0, 1e-12);  // u <= 2.0 + 0.285 * 0
  model.set_state({0.0, 20.0, 0.0});
  EXPECT_NEAR(model.Step(10.0, 100), 4.83 - 0.12075 * 20.0, 1e-12);
  model.set_state({0.0, 20.0, 0.0});
  EXPECT_NEAR(model.Step(-10.0, 100), -4.5, 1e-12);
  model.set_state({0.0, 5.0, 0.0});
  EXPECT_NEAR(model.Step(10.0, 100), 2.0 + 0.285 * 5.0, 1e-12);
}

TEST(VehicleModel, SpeedNeverNegativeAndStopsAtZeroCrossing) {
  VehicleModel model({}, {0.0, 1.0, -3.0});
  (void)model.Step(-4.0, 1000);
  EXPECT_EQ(model.state().speed_mps, 0.0);
  EXPECT_EQ(model.state().accel_mps2, 0.0);
  const double stop_pos = model.state().position_m;
  EXPECT_GT(stop_pos, 0.0);
  EXPECT_LT(stop_pos, 1.0 * 1.0);  // decelerating from 1 m/s: less than 1 m in 1 s
  for (int i = 0; i < 10; ++i) (void)model.Step(-4.0, 100);
  EXPECT_EQ(model.state().speed_mps, 0.0);
  EXPECT_EQ(model.state().position_m, stop_pos);
  // Pulling away again works.
  (void)model.Step(1.0, 1000);
  EXPECT_GT(model.state().speed_mps, 0.0);
}

TEST(VehicleModel, NonFiniteCommandBrakes) {
  VehicleModel model({}, {0.0, 10.0, 0.0});
  EXPECT_EQ(model.Step(std::nan(""), 100), -4.5);
}

}  // namespace
}  // namespace ecovil::control
