// Car-following level E10-E13 against hand-derived predictions and a brute-force 1-D minimisation.
#include "planner/car_following.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planner/segment.h"

namespace ecovil::planner {
namespace {

CarFollowingProblem Base() {
  CarFollowingProblem p;
  p.s0_m = 100.0;
  p.v0_mps = 12.0;
  p.lead_position_m = 130.0;
  p.lead_speed_mps = 10.0;
  p.lead_accel_mps2 = 0.0;
  p.desired_speed_mps = 16.0;
  return p;
}

TEST(LeadPrediction, ConstantSpeedLeaderKeepsItsSpeed) {
  const CarFollowingProblem p = Base();
  EXPECT_NEAR(PredictLeadPosition(p), 130.0 + 10.0 * 3.0, 1e-12);
}

TEST(LeadPrediction, AcceleratingLeaderSaturatesAtDesiredSpeed) {
  CarFollowingProblem p = Base();
  p.lead_accel_mps2 = 4.0;  // reaches 16 after 1.5 s, then holds it
  EXPECT_NEAR(PredictLeadPosition(p), 130.0 + 10.0 * 1.5 + 2.0 * 1.5 * 1.5 + 16.0 * 1.5, 1e-12);
}

TEST(LeadPrediction, BrakingLeaderStopsAndStays) {
  CarFollowingProblem p = Base();
  p.lead_accel_mps2 = -5.0;  // stops after 2 s, 10 m further
  EXPECT_NEAR(PredictLeadPosition(p), 140.0, 1e-12);
}

TEST(CarFollowing, CoefficientsExpandTheSegmentCost) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const double s0 = 500.0 * u(rng), v0 = 18.0 * u(rng), t = 1.0 + 4.0 * u(rng);
    const double sf = s0 + 60.0 * u(rng), vf = 18.0 * u(rng);
    const CarFollowingCoefficients c = MakeCarFollowingCoefficients(s0, v0, t);
    const double j = c.c0 + c.c1 * sf * sf + c.c2 * sf + c.c3 * sf * vf + c.c4 * vf + c.c5 * vf * vf;
    const double e7 = SegmentCost(sf - s0, t, v0, vf);
    EXPECT_NEAR(j, e7, 1e-7 * (1.0 + std::abs(e7)));
  }
}

TEST(CarFollowing, ClosedFormMatchesBruteForceAlongTheGapLine) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 30; ++k) {
    CarFollowingProblem p = Base();
    p.v0_mps = 18.0 * u(rng);
    p.lead_position_m = p.s0_m + 5.0 + 60.0 * u(rng);
    p.lead_speed_mps = 18.0 * u(rng);
    p.lead_accel_mps2 = -3.0 + 5.0 * u(rng);
    const CarFollowingSolution s = SolveCarFollowing(p);
    ASSERT_EQ(s.status, core::SolveStatus::kSolved);
    // Terminal state on the desired-gap line s_f + tau_des v_f + s_s = s_p(T).
    EXPECT_NEAR(s.s_f_m + p.time_gap_s * s.v_f_mps + p.standstill_gap_m, s.lead_position_pred_m, 1e-9);
    // Brute force: scan v_f on a fine grid, cost by E7 on the line; refine around the best.
    double best_v = 0.0, best_j = INFINITY;
    for (double lo = -60.0, hi = 60.0, step = 0.01; step > 1e-7; step *= 0.01) {
      for (double vf = lo; vf <= hi; vf += step) {
        const double sf = s.lead_position_pred_m - p.standstill_gap_m - p.time_gap_s * vf;
        const double j = SegmentCost(sf - p.s0_m, p.horizon_s, p.v0_mps, vf);
        if (j < best_j) {
          best_j = j;
          best_v = vf;
        }
      }
      lo = best_v - step;
      hi = best_v + step;
    }
    EXPECT_NEAR(s.v_f_mps, best_v, 1e-5);
    EXPECT_NEAR(s.cost, best_j, 1e-8 * (1.0 + best_j));
  }
}

TEST(CarFollowing, BrakesWhenTooCloseAndAcceleratesWhenFar) {
  CarFollowingProblem close = Base();
  close.lead_position_m = close.s0_m + 8.0;
  EXPECT_LT(SolveCarFollowing(close).accel_mps2, 0.0);
  CarFollowingProblem far = Base();
  far.lead_position_m = far.s0_m + 80.0;
  EXPECT_GT(SolveCarFollowing(far).accel_mps2, 0.0);
}

TEST(CarFollowing, AccelIsTheSegmentStartAcceleration) {
  const CarFollowingProblem p = Base();
  const CarFollowingSolution s = SolveCarFollowing(p);
  const SegmentPolynomial seg = MakeSegment(s.s_f_m - p.s0_m, p.horizon_s, p.v0_mps, s.v_f_mps);
  EXPECT_NEAR(s.accel_mps2, -seg.p2_mps2, 1e-12);
  EXPECT_NEAR(SegmentPosition(seg, p.horizon_s), s.s_f_m - p.s0_m, 1e-9);
}

TEST(CarFollowing, RejectsDegenerateInput) {
  CarFollowingProblem p = Base();
  p.horizon_s = 0.0;
  CarFollowingSolution s = SolveCarFollowing(p);
  EXPECT_EQ(s.status, core::SolveStatus::kInvalidInput);
  EXPECT_TRUE(std::isfinite(s.accel_mps2));
  p = Base();
  p.lead_speed_mps = std::nan("");
  s = SolveCarFollowing(p);
  EXPECT_EQ(s.status, core::SolveStatus::kInvalidInput);
  EXPECT_TRUE(std::isfinite(s.accel_mps2));
}

}  // namespace
}  // namespace ecovil::planner
