#pragma once
// Ipopt reference for the car-following problem E11 (PLANNER.md §4): minimise the integral of u^2/2
// over [t0, t0 + T] from (s0, v0), terminal state on the desired-gap line
//     s_f + tau_des v_f + s_s = s_p(T),
// T fixed. Same transcription as reference/transcription.h (one segment, K intervals, continuous
// piecewise-linear u, exact integration): the E13 optimum (u linear in time) is representable, so
// there is no discretisation error. The predicted leader position s_p(T) (E10) is an input here.

#include <string>

#include "core/status.h"

namespace ecovil::reference {

struct CarFollowingReferenceProblem {
  double s0_m = 0.0;
  double v0_mps = 0.0;
  double horizon_s = 3.0;             // T
  double lead_position_pred_m = 0.0;  // s_p(T), E10
  double time_gap_s = 1.2;            // tau_des
  double standstill_gap_m = 2.0;      // s_s
};

struct CarFollowingReferenceOptions {
  int intervals = 30;  // K over the horizon
  double tolerance = 1e-10;
  int max_iterations = 500;
};

struct CarFollowingReferenceResult {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  int ipopt_status = 0;
  double s_f_m = 0.0;
  double v_f_mps = 0.0;
  double cost = 0.0;        // m^2/s^3
  double accel_mps2 = 0.0;  // u(t0)
  int iterations = 0;
  double solve_time_s = 0.0;
};

[[nodiscard]] CarFollowingReferenceResult SolveCarFollowingReference(
    const CarFollowingReferenceProblem& problem, const CarFollowingReferenceOptions& options = {});

}  // namespace ecovil::reference
