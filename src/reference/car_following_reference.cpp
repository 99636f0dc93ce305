#include "reference/car_following_reference.h"

#include <cmath>
#include <limits>

#include "reference/transcription.h"

namespace ecovil::reference {

CarFollowingReferenceResult SolveCarFollowingReference(
    const CarFollowingReferenceProblem& problem, const CarFollowingReferenceOptions& options) {
  CarFollowingReferenceResult out;
  if (!std::isfinite(problem.s0_m) || !std::isfinite(problem.v0_mps) ||
      !std::isfinite(problem.horizon_s) || !std::isfinite(problem.lead_position_pred_m) ||
      !std::isfinite(problem.time_gap_s) || !std::isfinite(problem.standstill_gap_m) ||
      problem.horizon_s <= 0.0) {
    out.status = core::SolveStatus::kInvalidInput;
    return out;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double t_end_s = problem.horizon_s;  // local time, t0 = 0
  TranscriptionProblem tp;
  tp.time_lo_s = {0.0, t_end_s};
  tp.time_hi_s = {0.0, t_end_s};
  tp.time_guess_s = {0.0, t_end_s};
  tp.min_duration_s = {t_end_s};
  tp.position_m = {problem.s0_m, nan};  // s_f free, tied to v_f by the gap line
  tp.position_guess_m = {problem.s0_m, problem.s0_m + problem.v0_mps * t_end_s};
  tp.v0_mps = problem.v0_mps;
  // E11 terminal condition: s_f + tau_des v_f = s_p(T) - s_s.
  tp.terminal_line = true;
  tp.terminal_speed_coeff_s = problem.time_gap_s;
  tp.terminal_rhs_m = problem.lead_position_pred_m - problem.standstill_gap_m;

  TranscriptionOptions to;
  to.intervals_per_segment = options.intervals;
  to.tolerance = options.tolerance;
  to.max_iterations = options.max_iterations;
  const TranscriptionResult r = SolveTranscription(tp, to);
  out.status = r.status;
  out.ipopt_status = r.ipopt_status;
  out.iterations = r.iterations;
  out.solve_time_s = r.solve_time_s;
  if (r.speed_mps.empty()) return out;
  out.cost = r.cost;
  out.s_f_m = r.position_m.back();
  out.v_f_mps = r.speed_mps.back();
  out.accel_mps2 = r.accel_mps2.front();
  return out;
}

}  // namespace ecovil::reference
