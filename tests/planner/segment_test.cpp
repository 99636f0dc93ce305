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

// ---- Speed-bounded segment (docs/planner-bounds.md E15-E19) -------------------------------------

// A case whose E6 cubic overshoots the cap: 420 m in 26 s from 12 to 10 m/s peaks at 18.8 m/s.
constexpr double kL = 420.0, kXi = 26.0, kVa = 12.0, kVb = 10.0, kCap = 17.8;

double SimpsonCost(const SegmentPolynomial& seg, int m = 20000) {
  double sum = 0.0;
  for (int k = 0; k <= m; ++k) {
    const double w = (k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    const double u = SegmentAccel(seg, seg.duration_s * k / m);
    sum += w * 0.5 * u * u;
  }
  return sum * seg.duration_s / m / 3.0;
}

TEST(BoundedSegment, InsideTheBoundsIsTheFreeSegment) {
  const SegmentCostTerms t = BoundedSegmentCost(250.0, 21.0, 8.0, 14.0, 0.0, 17.8);
  ASSERT_TRUE(t.feasible);
  EXPECT_EQ(t.bound, 0);
  EXPECT_DOUBLE_EQ(t.cost, SegmentCost(250.0, 21.0, 8.0, 14.0));
  EXPECT_DOUBLE_EQ(t.d_xi, SegmentCostDurationDerivative(250.0, 21.0, 8.0, 14.0));
  EXPECT_EQ(MakeBoundedSegment(250.0, 21.0, 8.0, 14.0, 0.0, 17.8).bound, 0);
}

TEST(BoundedSegment, CapProfileMeetsBoundaryConditionsAndTouchesTheCapTangentially) {
  ASSERT_GT(SegmentSpeedRange(kL, kXi, kVa, kVb).max_mps, kCap + 0.5);  // the case is meaningful
  const SegmentPolynomial seg = MakeBoundedSegment(kL, kXi, kVa, kVb, 0.0, kCap, 5.0, 100.0);
  ASSERT_EQ(seg.bound, 1);
  EXPECT_GT(seg.arc_end_s - seg.arc_start_s, 1.0);  // a real flat arc
  EXPECT_NEAR(SegmentSpeed(seg, 0.0), kVa, 1e-9);
  EXPECT_NEAR(SegmentSpeed(seg, kXi), kVb, 1e-9);
  EXPECT_NEAR(SegmentPosition(seg, 0.0), 100.0, 1e-9);
  EXPECT_NEAR(SegmentPosition(seg, kXi), 100.0 + kL, 1e-9);
  // u continuous (zero) at both junctions, speed at the cap in between, never above it.
  EXPECT_NEAR(SegmentAccel(seg, seg.arc_start_s - 1e-9), 0.0, 1e-6);
  EXPECT_NEAR(SegmentAccel(seg, seg.arc_end_s + 1e-9), 0.0, 1e-6);
  EXPECT_NEAR(SegmentSpeed(seg, 0.5 * (seg.arc_start_s + seg.arc_end_s)), kCap, 1e-12);
  double peak = 0.0;
  for (int k = 0; k <= 10000; ++k) peak = std::max(peak, SegmentSpeed(seg, kXi * k / 10000.0));
  EXPECT_LE(peak, kCap + 1e-12);
  // Position is the integral of speed (midpoint rule).
  double s = 0.0;
  const int m = 200000;
  for (int k = 0; k < m; ++k) s += SegmentSpeed(seg, kXi * (k + 0.5) / m) * kXi / m;
  EXPECT_NEAR(s, kL, 1e-6);
  // E18 is the integral of u^2/2 of the E16 profile.
  EXPECT_NEAR(BoundedSegmentCost(kL, kXi, kVa, kVb, 0.0, kCap).cost, SimpsonCost(seg), 1e-6);
  // ... and cheaper than nothing it could be: above the free cost, which violates the cap.
  EXPECT_GT(BoundedSegmentCost(kL, kXi, kVa, kVb, 0.0, kCap).cost, SegmentCost(kL, kXi, kVa, kVb));
}

TEST(BoundedSegment, FloorProfileWaitsAtRest) {
  // 60 m in 40 s from 10 m/s to 8 m/s: the free cubic goes well below zero.
  ASSERT_LT(SegmentSpeedRange(60.0, 40.0, 10.0, 8.0).min_mps, -1.0);
  const SegmentPolynomial seg = MakeBoundedSegment(60.0, 40.0, 10.0, 8.0, 0.0, kCap);
  ASSERT_EQ(seg.bound, -1);
  EXPECT_NEAR(SegmentPosition(seg, 40.0), 60.0, 1e-9);
  EXPECT_NEAR(SegmentSpeed(seg, 40.0), 8.0, 1e-9);
  double low = 1e9;
  for (int k = 0; k <= 10000; ++k) low = std::min(low, SegmentSpeed(seg, 40.0 * k / 10000.0));
  EXPECT_GE(low, -1e-12);
  const SegmentCostTerms t = BoundedSegmentCost(60.0, 40.0, 10.0, 8.0, 0.0, kCap);
  EXPECT_NEAR(t.cost, SimpsonCost(seg), 1e-6);
  EXPECT_DOUBLE_EQ(t.d_xi, 0.0);  // waiting longer at rest costs nothing
}

TEST(BoundedSegment, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> speed(0.5, 17.0), len(50.0, 500.0), dur(4.0, 60.0);
  int checked[2] = {0, 0};
  for (int trial = 0; trial < 3000 && (checked[0] < 40 || checked[1] < 40); ++trial) {
    const double l = len(rng), xi = dur(rng), va = speed(rng), vb = speed(rng);
    const SegmentCostTerms t = BoundedSegmentCost(l, xi, va, vb, 0.0, kCap);
    if (!t.feasible || t.bound == 0) continue;
    const double h = 1e-6;
    auto at = [&](double dx, double da, double db) {
      return BoundedSegmentCost(l, xi + dx, va + da, vb + db, 0.0, kCap);
    };
    // Stay away from the cusp a, b -> 0 and from a switch of form inside the stencil.
    const SegmentCostTerms p[6] = {at(h, 0, 0), at(-h, 0, 0), at(0, h, 0), at(0, -h, 0), at(0, 0, h), at(0, 0, -h)};
    bool same = std::abs(kCap - va) > 0.05 && std::abs(kCap - vb) > 0.05;
    for (const SegmentCostTerms& q : p) same = same && q.feasible && q.bound == t.bound;
    if (!same) continue;
    const double scale = 1.0 + std::abs(t.cost);
    EXPECT_NEAR(t.d_xi, (p[0].cost - p[1].cost) / (2 * h), 1e-5 * scale);
    EXPECT_NEAR(t.d_va, (p[2].cost - p[3].cost) / (2 * h), 1e-5 * scale);
    EXPECT_NEAR(t.d_vb, (p[4].cost - p[5].cost) / (2 * h), 1e-5 * scale);
    const double scale2 = 1.0 + std::abs(t.d_va_va) + std::abs(t.d_xi_xi);
    EXPECT_NEAR(t.d_xi_xi, (p[0].d_xi - p[1].d_xi) / (2 * h), 1e-4 * scale2);
    EXPECT_NEAR(t.d_xi_va, (p[2].d_xi - p[3].d_xi) / (2 * h), 1e-4 * scale2);
    EXPECT_NEAR(t.d_xi_vb, (p[4].d_xi - p[5].d_xi) / (2 * h), 1e-4 * scale2);
    EXPECT_NEAR(t.d_va_va, (p[2].d_va - p[3].d_va) / (2 * h), 1e-4 * scale2);
    EXPECT_NEAR(t.d_va_vb, (p[4].d_va - p[5].d_va) / (2 * h), 1e-4 * scale2);
    EXPECT_NEAR(t.d_vb_vb, (p[4].d_vb - p[5].d_vb) / (2 * h), 1e-4 * scale2);
    ++checked[t.bound > 0 ? 0 : 1];
  }
  EXPECT_GE(checked[0], 40);
  EXPECT_GE(checked[1], 40);
}

TEST(BoundedSegment, CostAndSlopesAreContinuousWhereTheFlatArcAppears) {
  // Sweep the duration through the point where the free cubic's peak reaches the cap: the bounded
  // cost and its first derivatives change continuously (E18 -> E7 with t2 - t1 -> 0).
  const double l = 400.0, va = 12.0, vb = 10.0;
  int prev_form = -2;
  double xi_switch = 0.0;
  for (double xi = 24.0; xi < 32.0; xi += 1e-4) {
    const int form = BoundedSegmentCost(l, xi, va, vb, 0.0, kCap).bound;
    if (prev_form == 1 && form == 0) {
      xi_switch = xi;
      break;
    }
    prev_form = form;
  }
  ASSERT_GT(xi_switch, 0.0);
  const SegmentCostTerms lo = BoundedSegmentCost(l, xi_switch - 1e-4, va, vb, 0.0, kCap);
  const SegmentCostTerms hi = BoundedSegmentCost(l, xi_switch, va, vb, 0.0, kCap);
  ASSERT_EQ(lo.bound, 1);
  ASSERT_EQ(hi.bound, 0);
  EXPECT_NEAR(lo.cost + 1e-4 * lo.d_xi, hi.cost, 1e-6);
  EXPECT_NEAR(lo.d_xi, hi.d_xi, 1e-3);
  EXPECT_NEAR(lo.d_va, hi.d_va, 1e-3);
  EXPECT_NEAR(lo.d_vb, hi.d_vb, 1e-3);
}

// The cusp data the inner solver uses (E19): sqrt(a), sqrt(b) and K / (3 D), whose quotients are
// the unbounded parts of the curvature terms; the in-place form returns the same terms.
TEST(BoundedSegment, CuspDataIsTheUnboundedPartOfTheCurvature) {
  const double a = kCap - kVa, b = kCap - kVb, d = kCap * kXi - kL;
  const double k = std::pow(a, 1.5) + std::pow(b, 1.5);
  const SegmentCostTerms t = BoundedSegmentCost(kL, kXi, kVa, kVb, 0.0, kCap);
  ASSERT_EQ(t.bound, 1);
  EXPECT_NEAR(t.root_a, std::sqrt(a), 1e-12);
  EXPECT_NEAR(t.root_b, std::sqrt(b), 1e-12);
  EXPECT_NEAR(t.cusp, k / (3.0 * d), 1e-12 * t.cusp);
  EXPECT_NEAR(t.d_va_va, a / d + t.cusp / t.root_a, 1e-12 * t.d_va_va);
  EXPECT_NEAR(t.d_vb_vb, b / d + t.cusp / t.root_b, 1e-12 * t.d_vb_vb);
  // Entering at the cap: the root is 0 and the curvature term uses the floor.
  const SegmentCostTerms at_cap = BoundedSegmentCost(kL, kXi, kCap, kVb, 0.0, kCap);
  ASSERT_EQ(at_cap.bound, 1);
  EXPECT_EQ(at_cap.root_a, 0.0);
  EXPECT_NEAR(at_cap.d_va_va, at_cap.cusp / kCuspRootFloor, 1e-9 * at_cap.d_va_va);
  // A free segment has no cusp.
  const SegmentCostTerms free = BoundedSegmentCost(100.0, 20.0, 5.0, 5.0, 0.0, kCap);
  EXPECT_EQ(free.bound, 0);
  EXPECT_EQ(free.cusp, 0.0);
  SegmentCostTerms in_place;
  in_place.cusp = 7.0;  // overwritten
  for (const double vb : {kVb, 5.0, kCap, 30.0}) {
    const SegmentCostTerms by_value = BoundedSegmentCost(kL, kXi, kVa, vb, 0.0, kCap);
    BoundedSegmentCost(kL, kXi, kVa, vb, 0.0, kCap, in_place);
    EXPECT_EQ(in_place.feasible, by_value.feasible) << vb;
    EXPECT_EQ(in_place.bound, by_value.bound) << vb;
    EXPECT_EQ(in_place.cost, by_value.cost) << vb;
    EXPECT_EQ(in_place.d_xi_va, by_value.d_xi_va) << vb;
    EXPECT_EQ(in_place.d_vb_vb, by_value.d_vb_vb) << vb;
    EXPECT_EQ(in_place.cusp, by_value.cusp) << vb;
  }
}

TEST(BoundedSegment, ReportsSegmentsThatCannotBeCoveredUnderTheCap) {
  // 400 m in 22 s needs more than 17.8 m/s on average.
  const SegmentCostTerms t = BoundedSegmentCost(400.0, 22.0, 12.0, 10.0, 0.0, kCap);
  EXPECT_FALSE(t.feasible);
  EXPECT_TRUE(std::isinf(t.cost));
  EXPECT_FALSE(BoundedSegmentCost(400.0, 30.0, 19.0, 10.0, 0.0, kCap).feasible);  // starts above the cap
  const SegmentPolynomial seg = MakeBoundedSegment(400.0, 22.0, 12.0, 10.0, 0.0, kCap);
  EXPECT_EQ(seg.bound, 0);  // the E6 cubic, so callers still get a finite profile
}

}  // namespace
}  // namespace ecovil::planner
