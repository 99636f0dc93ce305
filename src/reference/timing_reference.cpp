#include "reference/timing_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "reference/transcription.h"

namespace ecovil::reference {
namespace {

bool IsValid(const planner::TimingProblem& p) {
  const int n = p.num_signals;
  if (n < 0 || n > planner::kMaxSignals) return false;
  if (!std::isfinite(p.t0_s) || !std::isfinite(p.s0_m) || !std::isfinite(p.v0_mps) ||
      !std::isfinite(p.t_final_s) || !std::isfinite(p.v_max_mps) || p.t_final_s <= p.t0_s) {
    return false;
  }
  if (p.fixed_final_speed && !std::isfinite(p.final_speed_mps)) return false;
  double prev_m = p.s0_m;
  for (int i = 0; i <= n; ++i) {
    if (!std::isfinite(p.position_m[i]) || p.position_m[i] < prev_m) return false;
    if (!std::isfinite(p.xi_min_s[i]) || p.xi_min_s[i] < 0.0) return false;
    prev_m = p.position_m[i];
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(p.t_min_s[i]) || !std::isfinite(p.t_max_s[i])) return false;
  }
  return true;
}

}  // namespace

TranscriptionProblem TimingTranscription(const planner::TimingProblem& problem) {
  const int n = problem.num_signals;
  const int segments = n + 1;
  // Boundaries b = 0..N+1: T_0 = t0 (fixed), T_i = t_ent,i in [t_min,n,i, t_max,n,i], T_{N+1} =
  // t_f.
  TranscriptionProblem tp;
  tp.time_lo_s.resize(segments + 1);
  tp.time_hi_s.resize(segments + 1);
  tp.time_guess_s.resize(segments + 1);
  tp.min_duration_s.resize(segments);
  tp.position_m.resize(segments + 1);
  tp.position_guess_m.resize(segments + 1);
  tp.time_lo_s[0] = tp.time_hi_s[0] = problem.t0_s;
  tp.time_lo_s[segments] = tp.time_hi_s[segments] = problem.t_final_s;
  tp.position_m[0] = problem.s0_m;
  for (int i = 1; i <= n; ++i) {
    tp.time_lo_s[i] = problem.t_min_s[i - 1];
    tp.time_hi_s[i] = problem.t_max_s[i - 1];
  }
  for (int b = 1; b <= segments; ++b) {
    tp.position_m[b] = problem.position_m[b - 1];
    tp.min_duration_s[b - 1] = problem.xi_min_s[b - 1];
  }
  // Starting guess: time proportional to distance along the horizon (clamped into the bounds by
  // the NLP), independent of the PMP solution so that agreement is a check, not an echo.
  const double length_m = problem.position_m[n] - problem.s0_m;
  for (int b = 0; b <= segments; ++b) {
    tp.position_guess_m[b] = tp.position_m[b];
    const double frac = length_m > 0.0 ? (tp.position_m[b] - problem.s0_m) / length_m
                                       : static_cast<double>(b) / segments;
    tp.time_guess_s[b] = problem.t0_s + frac * (problem.t_final_s - problem.t0_s);
  }
  tp.v0_mps = problem.v0_mps;
  tp.fixed_final_speed = problem.fixed_final_speed;
  tp.final_speed_mps = problem.final_speed_mps;
  return tp;
}

TimingReferenceResult SolveTimingReference(const planner::TimingProblem& problem,
                                           const TimingReferenceOptions& options) {
  TimingReferenceResult out;
  out.solution.num_signals = problem.num_signals;
  if (!IsValid(problem)) {
    out.solution.status = core::SolveStatus::kInvalidInput;
    return out;
  }
  const int n = problem.num_signals;
  const int segments = n + 1;

  TranscriptionProblem tp = TimingTranscription(problem);
  if (options.constrained) {
    tp.speed_min_mps = options.speed_min_mps;
    tp.speed_max_mps = problem.v_max_mps;
    tp.accel_min_mps2 = options.accel_min_mps2;
    tp.accel_max_mps2 = options.accel_max_mps2;
  }

  TranscriptionOptions to;
  to.intervals_per_segment = options.intervals_per_segment;
  to.tolerance = options.tolerance;
  to.max_iterations = options.max_iterations;
  TranscriptionResult r = SolveTranscription(tp, to);

  out.solution.status = r.status;
  out.solution.iterations = r.iterations;
  out.ipopt_status = r.ipopt_status;
  out.ipopt_status_name = r.ipopt_status_name;
  out.solve_time_s = r.solve_time_s;
  out.optimize_time_s = r.optimize_time_s;
  if (r.speed_mps.empty()) return out;  // Ipopt was not run or gave no iterate

  const int k = options.intervals_per_segment;
  out.solution.cost = r.cost;
  for (int b = 1; b <= segments; ++b) {
    out.solution.t_enter_s[b - 1] = r.boundary_time_s[b];
    out.solution.v_enter_mps[b - 1] = r.speed_mps[static_cast<std::size_t>(b * k)];
  }
  out.max_speed_mps = *std::max_element(r.speed_mps.begin(), r.speed_mps.end());
  out.min_speed_mps = *std::min_element(r.speed_mps.begin(), r.speed_mps.end());
  out.max_speed_between_nodes_mps = out.max_speed_mps;
  out.min_speed_between_nodes_mps = out.min_speed_mps;
  for (std::size_t j = 0; j + 1 < r.speed_mps.size(); ++j) {
    const double h = r.time_s[j + 1] - r.time_s[j];
    const double u0 = r.accel_mps2[j], u1 = r.accel_mps2[j + 1];
    if (h <= 0.0 || u0 * u1 >= 0.0) continue;  // no interior vertex: extremes at the nodes
    const double tau = u0 * h / (u0 - u1);     // u(tau) = 0
    const double v = r.speed_mps[j] + u0 * tau + (u1 - u0) * tau * tau / (2.0 * h);
    out.max_speed_between_nodes_mps = std::max(out.max_speed_between_nodes_mps, v);
    out.min_speed_between_nodes_mps = std::min(out.min_speed_between_nodes_mps, v);
  }
  for (double a : r.accel_mps2)
    out.max_abs_accel_mps2 = std::max(out.max_abs_accel_mps2, std::abs(a));
  out.time_s = std::move(r.time_s);
  out.position_m = std::move(r.position_m);
  out.speed_mps = std::move(r.speed_mps);
  out.accel_mps2 = std::move(r.accel_mps2);
  return out;
}

}  // namespace ecovil::reference
