// The in-tree dual active-set solver against Ipopt on random instances of the AV MPC QP.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "control/av_mpc.h"
#include "reference/qp_ipopt.h"

namespace ecovil::control {
namespace {

// Tolerances of the comparison (what matters: cost and feasibility, not the raw inputs).
constexpr double kObjectiveRelTol = 1e-6;   // |f_qp - f_ipopt| / max(1, |f_ipopt|)
constexpr double kViolationTol = 1e-6;      // max_i (A x - b)_i of the in-tree solution

ControllerInput RandomMpcInput(std::mt19937& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  ControllerInput in;
  in.now_ms = 0;
  in.position_m = uni(-100.0, 1000.0);
  in.speed_mps = uni(0.0, 22.0);
  in.accel_mps2 = uni(-3.0, 2.0);
  in.speed_limit_mps = uni(8.0, 20.0);
  if (u01(rng) < 0.7) {
    // Some leaders are close and braking hard: the soft position bound is violated and its
    // heavy slack weight matters.
    in.leader = LeaderObservation{uni(0.5, 120.0), uni(0.0, 22.0), uni(-4.5, 2.0)};
  }
  if (u01(rng) < 0.7) {
    SignalAhead s;
    s.position_m = in.position_m + uni(1.0, 400.0);
    const double r = u01(rng);
    s.state = r < 0.4 ? LightState::kRed : (r < 0.7 ? LightState::kAmber : LightState::kGreen);
    s.next_change_ms = in.now_ms + core::FromSeconds(uni(0.5, 30.0));
    (void)AddSignal(in, s);
  }
  return in;
}

TEST(QpSolverVsIpopt, AgreesOnRandomMpcInstances) {
  std::mt19937 rng(20261212);
  AvMpc mpc;
  QpSolver solver(mpc.qp().num_vars, mpc.qp().num_constraints);
  constexpr int kInstances = 250;
  int compared = 0, with_active_slack = 0;
  double best_signed = 0.0;  // most negative (f_ours - f_ipopt) / scale: in-tree lower
  double worst_rel = 0.0, worst_violation = 0.0, worst_ipopt_violation = 0.0;
  for (int i = 0; i < kInstances; ++i) {
    const ControllerInput in = RandomMpcInput(rng);
    mpc.BuildQp(in);
    const QpProblem& p = mpc.qp();
    const QpSolution& ours = solver.Solve(p);
    const reference::QpIpoptResult ref = reference::SolveQpWithIpopt(p);
    ASSERT_EQ(ours.status, core::SolveStatus::kSolved) << "instance " << i;
    ASSERT_EQ(ref.status, core::SolveStatus::kSolved) << "instance " << i << " " << ref.ipopt_status;
    const double rel = std::abs(ours.objective - ref.objective) / std::max(1.0, std::abs(ref.objective));
    EXPECT_LT(rel, kObjectiveRelTol) << "instance " << i << " ours " << ours.objective << " ipopt "
                                     << ref.objective;
    EXPECT_LT(ours.max_violation, kViolationTol) << "instance " << i;
    // The in-tree optimum is never worse than Ipopt's beyond the tolerance.
    EXPECT_LT(ours.objective - ref.objective, kObjectiveRelTol * std::max(1.0, std::abs(ref.objective)));
    worst_rel = std::max(worst_rel, rel);
    best_signed = std::min(best_signed, (ours.objective - ref.objective) / std::max(1.0, std::abs(ref.objective)));
    worst_violation = std::max(worst_violation, ours.max_violation);
    worst_ipopt_violation = std::max(worst_ipopt_violation, ref.max_violation);
    const int n = mpc.options().horizon_steps;
    if (ours.x(n) > 1e-6 || ours.x(n + 1) > 1e-6 || ours.x(n + 2) > 1e-6) ++with_active_slack;
    ++compared;
  }
  std::printf("compared %d instances (%d with an active slack): worst objective rel diff %.3e "
              "(in-tree lower by up to %.3e), "
              "worst violation in-tree %.3e, Ipopt %.3e\n",
              compared, with_active_slack, worst_rel, -best_signed, worst_violation, worst_ipopt_violation);
  EXPECT_EQ(compared, kInstances);
  EXPECT_GT(with_active_slack, 10);  // the heavy-weight regime is exercised
}

TEST(QpSolverVsIpopt, BothReportInfeasibleHardInputBounds) {
  // The MPC QP with contradictory hard input bounds (u_min > u_max): no slack can help.
  std::mt19937 rng(99);
  AvMpc mpc;
  QpSolver solver(mpc.qp().num_vars, mpc.qp().num_constraints);
  const int n = mpc.options().horizon_steps;
  for (int i = 0; i < 20; ++i) {
    mpc.BuildQp(RandomMpcInput(rng));
    QpProblem p = mpc.qp();
    const int k = i % n;
    p.bounds(0 * n + k) = -1.0;  // u_k <= -1
    p.bounds(1 * n + k) = -1.0;  // -u_k <= -1, u_k >= 1
    EXPECT_EQ(solver.Solve(p).status, core::SolveStatus::kInfeasible) << "instance " << i;
    reference::QpIpoptOptions io;
    io.max_iter = 300;
    io.expect_infeasible = true;
    const reference::QpIpoptResult ref = reference::SolveQpWithIpopt(p, io);
    std::printf("instance %d: in-tree %s, Ipopt %s (max violation %.3g)\n", i,
                std::string(core::ToString(solver.Solve(p).status)).c_str(), ref.ipopt_status.c_str(),
                ref.max_violation);
    // Ipopt either proves infeasibility or stops without a feasible point (u_k >= 1 and u_k <= -1
    // leave a violation of at least 1 on one of the two rows).
    EXPECT_NE(ref.status, core::SolveStatus::kSolved) << "instance " << i;
    EXPECT_GE(ref.max_violation, 1.0 - 1e-6) << "instance " << i;
  }
}

}  // namespace
}  // namespace ecovil::control
