#include "control/qp_solver.h"

#include <gtest/gtest.h>

#include <random>

#include "testing/alloc_counter.h"

namespace ecovil::control {
namespace {

// Random strictly convex QP with a known feasible point x_feas (so the QP is feasible).
QpProblem RandomFeasibleQp(std::mt19937& rng, int n, int m) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  QpProblem p;
  p.Resize(n, m);
  Eigen::MatrixXd f(n, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) f(i, k) = gauss(rng);
  p.hessian = f * f.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i) p.gradient(i) = 5.0 * gauss(rng);
  Eigen::VectorXd x_feas(n);
  for (int i = 0; i < n; ++i) x_feas(i) = gauss(rng);
  for (int r = 0; r < m; ++r) {
    for (int k = 0; k < n; ++k) p.constraints(r, k) = gauss(rng);
    p.bounds(r) = p.constraints.row(r).dot(x_feas) + unit(rng);
  }
  return p;
}

// KKT residuals: stationarity H x + g + A' lambda = 0, lambda >= 0, complementarity.
void ExpectKkt(const QpProblem& p, const QpSolution& s, double tol) {
  const int n = p.num_vars, m = p.num_constraints;
  const Eigen::VectorXd x = s.x.head(n);
  const Eigen::VectorXd lambda = s.multipliers.head(m);
  const Eigen::MatrixXd h = p.hessian.selfadjointView<Eigen::Lower>();
  const Eigen::VectorXd grad = h * x + p.gradient + p.constraints.transpose() * lambda;
  EXPECT_LT(grad.lpNorm<Eigen::Infinity>(), tol * (1.0 + p.gradient.lpNorm<Eigen::Infinity>()));
  if (m == 0) return;
  EXPECT_GE(lambda.minCoeff(), -tol);
  const Eigen::VectorXd slack = p.bounds - p.constraints * x;
  EXPECT_GE(slack.minCoeff(), -tol);
  for (int i = 0; i < m; ++i) EXPECT_LT(std::abs(lambda(i) * slack(i)), tol * (1.0 + lambda(i)));
}

TEST(QpSolver, SatisfiesKktOnRandomFeasibleProblems) {
  std::mt19937 rng(7);
  QpSolver solver(20, 120);
  int nontrivial = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 19;
    const int m = (trial * 7) % 121;
    const QpProblem p = RandomFeasibleQp(rng, n, m);
    const QpSolution& s = solver.Solve(p);
    ASSERT_EQ(s.status, core::SolveStatus::kSolved) << "trial " << trial;
    ExpectKkt(p, s, 1e-7);
    if (s.num_active > 0) ++nontrivial;
  }
  EXPECT_GT(nontrivial, 200);  // the test exercises the active set, not only unconstrained minima
}

TEST(QpSolver, UnconstrainedMinimumWithoutRows) {
  QpProblem p;
  p.Resize(2, 0);
  p.hessian << 2.0, 0.0, 0.0, 4.0;
  p.gradient << -2.0, -4.0;
  QpSolver solver(4, 4);
  const QpSolution& s = solver.Solve(p);
  ASSERT_EQ(s.status, core::SolveStatus::kSolved);
  EXPECT_NEAR(s.x(0), 1.0, 1e-12);
  EXPECT_NEAR(s.x(1), 1.0, 1e-12);
}

TEST(QpSolver, ReportsContradictoryBoundsAsInfeasible) {
  QpProblem p;
  p.Resize(2, 3);
  p.hessian.setIdentity();
  p.constraints << 1.0, 0.0,   // x0 <= -1
      -1.0, 0.0,               // x0 >= 1
      0.0, 1.0;                // x1 <= 5
  p.bounds << -1.0, -1.0, 5.0;
  QpSolver solver(2, 3);
  EXPECT_EQ(solver.Solve(p).status, core::SolveStatus::kInfeasible);
}

TEST(QpSolver, ReportsInfeasibleIntersectionOfThreeHalfPlanes) {
  // x + y <= 0, -x <= -1, -y <= -1 (x >= 1, y >= 1): empty.
  QpProblem p;
  p.Resize(2, 3);
  p.hessian.setIdentity();
  p.gradient << 1.0, -3.0;
  p.constraints << 1.0, 1.0, -1.0, 0.0, 0.0, -1.0;
  p.bounds << 0.0, -1.0, -1.0;
  QpSolver solver(2, 3);
  EXPECT_EQ(solver.Solve(p).status, core::SolveStatus::kInfeasible);
}

TEST(QpSolver, RejectsIndefiniteHessianAndNonFiniteData) {
  QpSolver solver(2, 1);
  QpProblem p;
  p.Resize(2, 1);
  p.hessian << 1.0, 0.0, 0.0, -1.0;
  EXPECT_EQ(solver.Solve(p).status, core::SolveStatus::kInvalidInput);
  p.hessian.setIdentity();
  p.bounds(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.Solve(p).status, core::SolveStatus::kInvalidInput);
  QpProblem big;
  big.Resize(3, 1);
  big.hessian.setIdentity();
  EXPECT_EQ(solver.Solve(big).status, core::SolveStatus::kInvalidInput);
}

TEST(QpSolver, MaxIterationsIsReported) {
  std::mt19937 rng(3);
  const QpProblem p = RandomFeasibleQp(rng, 10, 60);
  QpSolver solver(10, 60);
  QpOptions opt;
  opt.max_iterations = 1;
  const QpSolution& s = solver.Solve(p, opt);
  if (s.iterations >= 1 && s.num_active >= 1) {
    EXPECT_EQ(s.status, core::SolveStatus::kMaxIterations);
  }
  opt.max_iterations = 500;
  EXPECT_EQ(solver.Solve(p, opt).status, core::SolveStatus::kSolved);
}

TEST(QpSolver, SolveDoesNotAllocate) {
  std::mt19937 rng(11);
  const QpProblem p = RandomFeasibleQp(rng, 19, 115);
  QpSolver solver(19, 115);
  long allocations = 0;
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  int active = 0;
  {
    ecovil::testing::AllocationCounter counter;
    const QpSolution& s = solver.Solve(p);
    status = s.status;
    active = s.num_active;
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(status, core::SolveStatus::kSolved);
  EXPECT_GT(active, 0);
}

}  // namespace
}  // namespace ecovil::control
