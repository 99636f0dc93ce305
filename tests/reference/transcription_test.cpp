// Ipopt direct transcription (reference/transcription.h): hand-coded derivatives against finite
// differences, closed-form single-segment optima (E7), status on bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "reference/car_following_reference.h"
#include "reference/double_integrator_nlp.h"
#include "reference/random_problems.h"
#include "reference/timing_reference.h"
#include "reference/transcription.h"

namespace ecovil::reference {
namespace {

constexpr double kRelCostTol = 1e-6;  // Ipopt tol 1e-9 on an exactly representable optimum

// E7 written out here (independent of both solvers).
double E7Cost(double l, double xi, double va, double vb) {
  return 2.0 * (va * va + va * vb + vb * vb) / xi - 6.0 * l * (va + vb) / (xi * xi) + 6.0 * l * l / (xi * xi * xi);
}

// Three segments, interior times free, free end on a gap line: every code path of the NLP.
TranscriptionProblem DerivativeProblem() {
  TranscriptionProblem p;
  p.time_lo_s = {0.0, 8.0, 20.0, 40.0};
  p.time_hi_s = {0.0, 30.0, 38.0, 40.0};
  p.time_guess_s = {0.0, 15.0, 27.0, 40.0};
  p.min_duration_s = {5.0, 5.0, 2.0};
  p.position_m = {0.0, 200.0, 450.0, std::numeric_limits<double>::quiet_NaN()};
  p.position_guess_m = {0.0, 200.0, 450.0, 600.0};
  p.v0_mps = 5.0;
  p.terminal_line = true;
  p.terminal_speed_coeff_s = 1.2;
  p.terminal_rhs_m = 610.0;
  return p;
}

TEST(DoubleIntegratorNlp, HandCodedDerivativesMatchFiniteDifferences) {
  const TranscriptionProblem p = DerivativeProblem();
  TranscriptionResult sink;
  constexpr int kIntervals = 3;
  detail::DoubleIntegratorNlp nlp(p, kIntervals, &sink);
  Ipopt::Index n = 0, m = 0, nnz_j = 0, nnz_h = 0;
  Ipopt::TNLP::IndexStyleEnum style;
  ASSERT_TRUE(nlp.get_nlp_info(n, m, nnz_j, nnz_h, style));

  // A generic point (not the solution): every term of the derivatives is non-zero.
  ProblemRng rng(7);
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = rng.Uniform(-2.0, 2.0);
  x[0] = 0.0;
  x[1] = 14.0;
  x[2] = 29.0;
  x[3] = 40.0;
  std::vector<double> lambda(m);
  for (int i = 0; i < m; ++i) lambda[i] = rng.Uniform(-1.0, 1.0);
  const double sigma = 0.7;

  const auto f_at = [&](const std::vector<double>& xx) {
    double f = 0.0;
    EXPECT_TRUE(nlp.eval_f(n, xx.data(), true, f));
    return f;
  };
  const auto g_at = [&](const std::vector<double>& xx) {
    std::vector<double> g(m);
    EXPECT_TRUE(nlp.eval_g(n, xx.data(), true, m, g.data()));
    return g;
  };
  std::vector<int> jr(nnz_j), jc(nnz_j);
  ASSERT_TRUE(nlp.eval_jac_g(n, nullptr, true, m, nnz_j, jr.data(), jc.data(), nullptr));
  const auto jac_at = [&](const std::vector<double>& xx) {
    std::vector<double> vals(nnz_j);
    EXPECT_TRUE(nlp.eval_jac_g(n, xx.data(), true, m, nnz_j, nullptr, nullptr, vals.data()));
    std::map<std::pair<int, int>, double> dense;
    for (int e = 0; e < nnz_j; ++e) dense[{jr[e], jc[e]}] += vals[e];
    return dense;
  };
  // Gradient of the Lagrangian sigma f + lambda^T g from the hand-coded first derivatives.
  const auto grad_lagrangian = [&](const std::vector<double>& xx) {
    std::vector<double> gl(n);
    EXPECT_TRUE(nlp.eval_grad_f(n, xx.data(), true, gl.data()));
    for (double& v : gl) v *= sigma;
    for (const auto& [rc, v] : jac_at(xx)) gl[rc.second] += lambda[rc.first] * v;
    return gl;
  };

  const double step = 1e-6;
  std::vector<double> grad(n);
  ASSERT_TRUE(nlp.eval_grad_f(n, x.data(), true, grad.data()));
  const auto jac = jac_at(x);
  const auto g0 = g_at(x);
  for (int j = 0; j < n; ++j) {
    std::vector<double> xp = x, xm = x;
    xp[j] += step;
    xm[j] -= step;
    EXPECT_NEAR(grad[j], (f_at(xp) - f_at(xm)) / (2 * step), 1e-6) << "df/dx" << j;
    const auto gp = g_at(xp), gm = g_at(xm);
    for (int r = 0; r < m; ++r) {
      const double fd = (gp[r] - gm[r]) / (2 * step);
      const auto it = jac.find({r, j});
      const double analytic = it == jac.end() ? 0.0 : it->second;
      EXPECT_NEAR(analytic, fd, 1e-6) << "dg" << r << "/dx" << j;
    }
  }

  std::vector<int> hr(nnz_h), hc(nnz_h);
  ASSERT_TRUE(nlp.eval_h(n, nullptr, true, sigma, m, lambda.data(), true, nnz_h, hr.data(), hc.data(), nullptr));
  std::vector<double> hv(nnz_h);
  ASSERT_TRUE(nlp.eval_h(n, x.data(), true, sigma, m, lambda.data(), true, nnz_h, nullptr, nullptr, hv.data()));
  std::map<std::pair<int, int>, double> hess;
  for (int e = 0; e < nnz_h; ++e) {
    ASSERT_GE(hr[e], hc[e]) << "lower triangle only";
    hess[{hr[e], hc[e]}] += hv[e];
  }
  for (int j = 0; j < n; ++j) {
    std::vector<double> xp = x, xm = x;
    xp[j] += step;
    xm[j] -= step;
    const auto gp = grad_lagrangian(xp), gm = grad_lagrangian(xm);
    for (int i = j; i < n; ++i) {
      const double fd = (gp[i] - gm[i]) / (2 * step);
      const auto it = hess.find({i, j});
      const double analytic = it == hess.end() ? 0.0 : it->second;
      EXPECT_NEAR(analytic, fd, 1e-5) << "H(" << i << "," << j << ")";
    }
  }
}

planner::TimingProblem SingleSegment(bool fixed_end) {
  planner::TimingProblem p;
  p.t0_s = 3.0;
  p.s0_m = 100.0;
  p.v0_mps = 12.0;
  p.num_signals = 0;
  p.position_m[0] = 400.0;
  p.xi_min_s[0] = 300.0 / 17.8;
  p.t_final_s = 3.0 + 30.0;
  p.fixed_final_speed = fixed_end;
  p.final_speed_mps = 0.0;
  return p;
}

TEST(TimingReference, SingleSegmentToStopMatchesE7ClosedForm) {
  const planner::TimingProblem p = SingleSegment(true);
  const TimingReferenceResult r = SolveTimingReference(p);
  ASSERT_EQ(r.solution.status, core::SolveStatus::kSolved) << r.ipopt_status_name;
  const double expected = E7Cost(300.0, 30.0, 12.0, 0.0);
  EXPECT_NEAR(r.solution.cost, expected, kRelCostTol * expected);
  EXPECT_NEAR(r.solution.v_enter_mps[0], 0.0, 1e-9);
  EXPECT_NEAR(r.position_m.back(), 400.0, 1e-9);
  EXPECT_GT(r.solution.iterations, 0);
}

TEST(TimingReference, SingleSegmentFreeEndMatchesNaturalCondition) {
  const planner::TimingProblem p = SingleSegment(false);
  const TimingReferenceResult r = SolveTimingReference(p);
  ASSERT_EQ(r.solution.status, core::SolveStatus::kSolved) << r.ipopt_status_name;
  // Free v_f: u(t_f) = 0 gives v_f = (3 l / xi - v0) / 2 (PLANNER.md E8 note).
  const double vf = (3.0 * 300.0 / 30.0 - 12.0) / 2.0;
  const double expected = E7Cost(300.0, 30.0, 12.0, vf);
  EXPECT_NEAR(r.solution.cost, expected, kRelCostTol * expected);
  EXPECT_NEAR(r.solution.v_enter_mps[0], vf, 1e-5);
  EXPECT_NEAR(r.accel_mps2.back(), 0.0, 1e-5);
}

TEST(TimingReference, InvalidInputGivesStatusNotCrash) {
  planner::TimingProblem p = SingleSegment(true);
  p.v0_mps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(SolveTimingReference(p).solution.status, core::SolveStatus::kInvalidInput);
  p = SingleSegment(true);
  p.num_signals = -1;
  EXPECT_EQ(SolveTimingReference(p).solution.status, core::SolveStatus::kInvalidInput);
  p.num_signals = planner::kMaxSignals + 1;
  EXPECT_EQ(SolveTimingReference(p).solution.status, core::SolveStatus::kInvalidInput);
  p = SingleSegment(true);
  p.position_m[0] = 50.0;  // behind the vehicle
  EXPECT_EQ(SolveTimingReference(p).solution.status, core::SolveStatus::kInvalidInput);
  p = SingleSegment(true);
  p.t_final_s = p.t0_s;
  EXPECT_EQ(SolveTimingReference(p).solution.status, core::SolveStatus::kInvalidInput);
  p = SingleSegment(true);
  TimingReferenceOptions bad;
  bad.intervals_per_segment = 0;
  EXPECT_EQ(SolveTimingReference(p, bad).solution.status, core::SolveStatus::kInvalidInput);
}

TEST(TimingReference, UnreachableWindowIsInfeasible) {
  planner::TimingProblem p = RandomTimingProblem(11, 0);
  ASSERT_GE(p.num_signals, 1);
  p.t_min_s[0] = p.t_max_s[0] + 1.0;  // t_min,n > t_max,n
  const TimingReferenceResult r = SolveTimingReference(p);
  EXPECT_EQ(r.solution.status, core::SolveStatus::kInfeasible);
  // A window that the speed limit cannot reach: t_max,1 < t0 + xi_min,1.
  p = RandomTimingProblem(11, 0);
  p.t_max_s[0] = p.t0_s + 0.5 * p.xi_min_s[0];
  p.t_min_s[0] = p.t0_s;
  EXPECT_EQ(SolveTimingReference(p).solution.status, core::SolveStatus::kInfeasible);
}

TEST(TimingReference, SolutionRespectsEnteringTimeBoundsAndStopLines) {
  for (int index = 0; index < 10; ++index) {
    const planner::TimingProblem p = RandomTimingProblem(3, index);
    const TimingReferenceResult r = SolveTimingReference(p);
    ASSERT_EQ(r.solution.status, core::SolveStatus::kSolved) << index << " " << r.ipopt_status_name;
    double prev_s = p.t0_s;
    for (int i = 0; i < p.num_signals; ++i) {
      const double t = r.solution.t_enter_s[i];
      EXPECT_GE(t, p.t_min_s[i] - 1e-6);
      EXPECT_LE(t, p.t_max_s[i] + 1e-6);
      EXPECT_GE(t - prev_s, p.xi_min_s[i] - 1e-6);
      prev_s = t;
    }
    EXPECT_NEAR(r.solution.t_enter_s[p.num_signals], p.t_final_s, 1e-9);
    EXPECT_NEAR(r.position_m.back(), p.position_m[p.num_signals], 1e-6);
  }
}

TEST(TimingReference, ConstrainedVariantCostsAtLeastUnconstrainedAndHonoursBounds) {
  int active = 0;
  for (int index = 0; index < 20; ++index) {
    const planner::TimingProblem p = RandomTimingProblem(5, index);
    const TimingReferenceResult free_r = SolveTimingReference(p);
    TimingReferenceOptions con;
    con.constrained = true;
    const TimingReferenceResult con_r = SolveTimingReference(p, con);
    ASSERT_EQ(free_r.solution.status, core::SolveStatus::kSolved);
    ASSERT_TRUE(core::IsUsable(con_r.solution.status)) << index << " " << con_r.ipopt_status_name;
    EXPECT_GE(con_r.solution.cost, free_r.solution.cost * (1.0 - 1e-7)) << index;
    EXPECT_LE(con_r.max_speed_mps, p.v_max_mps + 1e-6);
    EXPECT_GE(con_r.min_speed_mps, -1e-6);
    for (double a : con_r.accel_mps2) {
      EXPECT_GE(a, con.accel_min_mps2 - 1e-6);
      EXPECT_LE(a, con.accel_max_mps2 + 1e-6);
    }
    const bool free_violates = free_r.max_speed_mps > p.v_max_mps + 1e-3 || free_r.min_speed_mps < -1e-3 ||
                               free_r.max_abs_accel_mps2 > 2.5;
    if (free_violates) {
      ++active;
      EXPECT_GT(con_r.solution.cost, free_r.solution.cost) << index;
    }
  }
  RecordProperty("problems_with_active_bounds", active);
}

TEST(TimingReference, ConstrainedVariantConvergesUnderRefinement) {
  // A problem whose unconstrained optimum overshoots v_max (active speed bound): the constrained
  // optimum is not piecewise linear per segment, so the transcription has a discretisation error
  // that must shrink as K grows, and the speed between nodes must approach the bound.
  planner::TimingProblem p;
  p.t0_s = 0.0;
  p.s0_m = 0.0;
  p.v0_mps = 8.0;
  p.num_signals = 1;
  p.v_max_mps = 15.0;
  p.position_m = {400.0, 700.0};
  p.xi_min_s = {400.0 / 15.0, 300.0 / 15.0};
  p.t_min_s[0] = 28.0;  // must arrive early: the free optimum peaks above 15 m/s
  p.t_max_s[0] = 28.5;
  p.t_final_s = 60.0;
  p.fixed_final_speed = true;
  TimingReferenceOptions free_opt;
  const TimingReferenceResult free_r = SolveTimingReference(p, free_opt);
  ASSERT_EQ(free_r.solution.status, core::SolveStatus::kSolved);
  ASSERT_GT(free_r.max_speed_between_nodes_mps, p.v_max_mps + 0.1) << "the bound must be active";

  double prev_cost = 0.0, prev_change = 0.0, prev_overshoot = 0.0;
  for (int k : {6, 12, 24, 48}) {
    TimingReferenceOptions o;
    o.constrained = true;
    o.intervals_per_segment = k;
    const TimingReferenceResult r = SolveTimingReference(p, o);
    ASSERT_TRUE(core::IsUsable(r.solution.status)) << k << " " << r.ipopt_status_name;
    EXPECT_GT(r.solution.cost, free_r.solution.cost) << k;
    EXPECT_LE(r.max_speed_mps, p.v_max_mps + 1e-7) << k;
    const double overshoot = r.max_speed_between_nodes_mps - p.v_max_mps;
    EXPECT_GE(overshoot, -1e-7) << k;
    if (prev_cost > 0.0) {
      // Two effects: more control pieces (cost falls towards the continuous optimum) and more bound
      // points (cost rises); the change between successive grids must shrink.
      const double change = std::abs(r.solution.cost - prev_cost) / r.solution.cost;
      if (prev_change > 0.0) {
        EXPECT_LT(change, prev_change) << k;
      }
      EXPECT_LE(overshoot, prev_overshoot + 1e-9) << k;
      std::printf("K=%2d: J=%.9f (rel change %.2e), speed overshoot between nodes %.2e m/s\n", k,
                  r.solution.cost, change, overshoot);
      prev_change = change;
    } else {
      std::printf("K=%2d: J=%.9f, speed overshoot between nodes %.2e m/s\n", k, r.solution.cost, overshoot);
    }
    prev_cost = r.solution.cost;
    prev_overshoot = overshoot;
  }
  EXPECT_LT(prev_change, 2e-4);      // K = 24 -> 48 changes the cost by < 0.02%
  EXPECT_LT(prev_overshoot, 1e-3);   // K = 48: v stays within 1 mm/s of v_max between nodes
}

TEST(TimingReference, IpoptReturnCodesMapToSolveStatus) {
  EXPECT_EQ(StatusFromIpopt(Ipopt::Solve_Succeeded), core::SolveStatus::kSolved);
  EXPECT_EQ(StatusFromIpopt(Ipopt::Solved_To_Acceptable_Level), core::SolveStatus::kMaxIterations);
  EXPECT_EQ(StatusFromIpopt(Ipopt::Maximum_Iterations_Exceeded), core::SolveStatus::kMaxIterations);
  EXPECT_EQ(StatusFromIpopt(Ipopt::Infeasible_Problem_Detected), core::SolveStatus::kInfeasible);
  EXPECT_EQ(StatusFromIpopt(Ipopt::Invalid_Problem_Definition), core::SolveStatus::kInvalidInput);
  EXPECT_EQ(StatusFromIpopt(Ipopt::Restoration_Failed), core::SolveStatus::kNumericalError);
  EXPECT_EQ(StatusFromIpopt(Ipopt::Invalid_Number_Detected), core::SolveStatus::kNumericalError);
  EXPECT_EQ(IpoptStatusName(Ipopt::Infeasible_Problem_Detected), "Infeasible_Problem_Detected");
}

TEST(TimingReference, IterationCapIsReportedAsMaxIterations) {
  const planner::TimingProblem p = RandomTimingProblem(3, 1);
  TimingReferenceOptions o;
  o.max_iterations = 1;
  const TimingReferenceResult r = SolveTimingReference(p, o);
  EXPECT_EQ(r.ipopt_status, Ipopt::Maximum_Iterations_Exceeded);
  EXPECT_EQ(r.solution.status, core::SolveStatus::kMaxIterations);
}

TEST(TimingReference, InconsistentSpeedBoundsAreInfeasibleNotACrash) {
  const planner::TimingProblem p = RandomTimingProblem(3, 2);
  TimingReferenceOptions o;
  o.constrained = true;
  o.accel_min_mps2 = 1.0;  // min above max
  o.accel_max_mps2 = -1.0;
  EXPECT_EQ(SolveTimingReference(p, o).solution.status, core::SolveStatus::kInfeasible);
  o.accel_min_mps2 = -0.01;  // far too weak to meet the windows: Ipopt's infeasibility detection
  o.accel_max_mps2 = 0.01;
  const TimingReferenceResult r = SolveTimingReference(p, o);
  EXPECT_FALSE(core::IsUsable(r.solution.status)) << r.ipopt_status_name;
}

TEST(CarFollowingReference, InvalidInputGivesStatus) {
  CarFollowingReferenceProblem p;
  p.horizon_s = 0.0;
  EXPECT_EQ(SolveCarFollowingReference(p).status, core::SolveStatus::kInvalidInput);
  p.horizon_s = 3.0;
  p.v0_mps = std::numeric_limits<double>::infinity();
  EXPECT_EQ(SolveCarFollowingReference(p).status, core::SolveStatus::kInvalidInput);
}

}  // namespace
}  // namespace ecovil::reference
