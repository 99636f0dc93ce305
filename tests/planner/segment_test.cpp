// E6/E7 against hand-derived cases and a brute-force discretised minimum-energy problem.
#include "planner/segment.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

namespace ecovil::planner {
namespace {

// Brute force: min sum u_k^2 dt / 2 over K piecewise-constant inputs subject to the two boundary
// conditions of the double integrator (v(xi) = vb, s(xi) = l). Least-norm solution u = C' (C C')^-1 d.
double BruteForceCost(double l, double xi, double va, double vb, int k_steps = 4000) {
  const double dt = xi / k_steps;
  Eigen::MatrixXd c(2, k_steps);
  for (int k = 0; k < k_steps; ++k) {
    c(0, k) = dt;                          // speed change
    c(1, k) = dt * (xi - (k + 0.5) * dt);  // exact position effect of a constant u over step k
  }
  Eigen::Vector2d d(vb - va, l - va * xi);
  const Eigen::VectorXd u = c.transpose() * (c * c.transpose()).ldlt().solve(d);
  return 0.5 * u.squaredNorm() * dt;
}

TEST(Segment, MeetsBoundaryConditions) {
  const SegmentPolynomial seg = MakeSegment(250.0, 21.0, 8.0, 14.0, 10.0, 300.0);
  EXPECT_NEAR(SegmentSpeed(seg, 0.0), 8.0, 1e-12);
  EXPECT_NEAR(SegmentSpeed(seg, 21.0), 14.0, 1e-9);
  EXPECT_NEAR(SegmentPosition(seg, 0.0), 300.0, 1e-12);
  EXPECT_NEAR(SegmentPosition(seg, 21.0), 550.0, 1e-9);
}

TEST(Segment, RestToRestUnitCaseMatchesHandDerivation) {
  // l = 1, xi = 1, va = vb = 0: p1 = -12, p2 = -6, u = 6 - 12 tau, J = int (6 - 12 tau)^2 / 2 = 6.
  const SegmentPolynomial seg = MakeSegment(1.0, 1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(seg.p1_mps3, -12.0);
  EXPECT_DOUBLE_EQ(seg.p2_mps2, -6.0);
  EXPECT_DOUBLE_EQ(SegmentCost(1.0, 1.0, 0.0, 0.0), 6.0);
}

TEST(Segment, ConstantSpeedCostsNothing) {
  const SegmentPolynomial seg = MakeSegment(150.0, 10.0, 15.0, 15.0);
  EXPECT_NEAR(seg.p1_mps3, 0.0, 1e-12);
  EXPECT_NEAR(seg.p2_mps2, 0.0, 1e-12);
  EXPECT_NEAR(SegmentCost(150.0, 10.0, 15.0, 15.0), 0.0, 1e-12);
}

TEST(Segment, CostEqualsIntegralOfHalfSquaredAccel) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> speed(0.0, 18.0), len(5.0, 400.0), dur(1.0, 40.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double l = len(rng), xi = dur(rng), va = speed(rng), vb = speed(rng);
    const SegmentPolynomial seg = MakeSegment(l, xi, va, vb);
    // Composite Simpson on u(tau)^2 / 2 (exact for the quadratic integrand up to round-off).
    const int m = 200;
    double sum = 0.0;
    for (int k = 0; k <= m; ++k) {
      const double w = (k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      const double u = SegmentAccel(seg, xi * k / m);
      sum += w * 0.5 * u * u;
    }
    const double integral = sum * xi / m / 3.0;
    EXPECT_NEAR(SegmentCost(l, xi, va, vb), integral, 1e-9 * (1.0 + integral));
  }
}

TEST(Segment, IsTheMinimumEnergyTrajectory) {
  // E6/E7 against a fine-grid brute force of the double-integrator OCP.
  const double cases[][4] = {{300.0, 20.0, 0.0, 15.0}, {100.0, 12.0, 16.0, 0.0}, {250.0, 30.0, 10.0, 5.0},
                             {50.0, 2.0, 17.0, 17.0}};
  for (const auto& c : cases) {
    const double brute = BruteForceCost(c[0], c[1], c[2], c[3]);
    EXPECT_NEAR(SegmentCost(c[0], c[1], c[2], c[3]), brute, 1e-5 * (1.0 + brute)) << c[0] << " " << c[1];
  }
}

TEST(Segment, SpeedRangeMatchesDenseSampling) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> speed(0.0, 18.0), len(5.0, 400.0), dur(1.0, 40.0);
  for (int trial = 0; trial < 100; ++trial) {
    const SegmentPolynomial seg = MakeSegment(len(rng), dur(rng), speed(rng), speed(rng));
    double lo = 1e300, hi = -1e300;
    for (int k = 0; k <= 20000; ++k) {
      const double v = SegmentSpeed(seg, seg.duration_s * k / 20000.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    const SpeedRange r = SegmentSpeedRange(seg);
    EXPECT_NEAR(r.min_mps, lo, 1e-6 * (1.0 + std::abs(lo)));
    EXPECT_NEAR(r.max_mps, hi, 1e-6 * (1.0 + std::abs(hi)));
  }
}

TEST(Segment, DurationDerivativeMatchesFiniteDifference) {
  const double l = 280.0, xi = 19.0, va = 6.0, vb = 13.0, h = 1e-5;
  const double fd = (SegmentCost(l, xi + h, va, vb) - SegmentCost(l, xi - h, va, vb)) / (2.0 * h);
  EXPECT_NEAR(SegmentCostDurationDerivative(l, xi, va, vb), fd, 1e-7);
}

TEST(Segment, ZeroDurationStaysFinite) {
  const SegmentPolynomial seg = MakeSegment(10.0, 0.0, 5.0, 5.0);
  EXPECT_TRUE(std::isfinite(seg.p1_mps3));
  EXPECT_TRUE(std::isfinite(seg.p2_mps2));
  EXPECT_TRUE(std::isfinite(SegmentCost(10.0, 0.0, 5.0, 5.0)));
  EXPECT_TRUE(std::isfinite(SegmentCost(10.0, std::nan(""), 5.0, 5.0)));
}

}  // namespace
}  // namespace ecovil::planner
