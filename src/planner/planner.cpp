#include "planner/planner.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/check.h"

namespace ecovil::planner {

const char* ToString(PlanSource s) {
  switch (s) {
    case PlanSource::kTrajectory:
      return "trajectory";
    case PlanSource::kBestEffort:
      return "best_effort";
    case PlanSource::kFallback:
      return "fallback";
  }
  return "unknown";
}

namespace {
bool Finite(double x) { return std::isfinite(x); }
}  // namespace

Planner::Planner(const PlannerOptions& o) : options_(o) {
  core::RequireValid(o, "PlannerOptions");
  selector_.commit_decel_mps2 = o.commit_decel_mps2;
  selector_.min_segment_time_s = o.min_segment_time_s;
  selector_.v2i_range_m = o.v2i_range_m;
  selector_.speed_limit_mps = o.speed_limit_mps;
  selector_.speed_limits = o.speed_limits;
  selector_.r_des = o.r_des;
  selector_.dt_grn0_s = o.dt_grn0_s;
  selector_.dt_grnf_s = o.dt_grnf_s;
  selector_.dt_des_s = o.dt_des_s;
  selector_.dt_fea_s = o.dt_fea_s;
  selector_.virtual_point_m = o.virtual_point_m;
  selector_.stop_time_factor = o.stop_time_factor;
  selector_.stop_comfort_decel_mps2 = o.stop_comfort_decel_mps2;
  configured_ = {o.r_des, o.dt_des_s, o.dt_fea_s};
}

bool Planner::SetTuning(const Tuning& t) {
  if (!t.IsValid()) return false;
  options_.r_des = selector_.r_des = t.r_des;
  options_.dt_des_s = selector_.dt_des_s = t.dt_des_s;
  options_.dt_fea_s = selector_.dt_fea_s = t.dt_fea_s;
  return true;
}

double FallbackAcceleration(const VehicleState& state, double v0, const WindowSelection& selection,
                            const SignalPreview& signals, const PlannerOptions& o) {
  const TimingProblem& p = selection.problem;
  const double dt = o.step_s;
  const double v_des = o.r_des * SpeedLimitAt(o.speed_limits, o.speed_limit_mps, state.s_m);
  bool stop_ahead = p.num_signals > 0 || p.fixed_final_speed;
  if (p.num_signals > 0) {
    // Never brake to rest in front of a first signal that is green now and reachable before its
    // window ends (at v_des, or at the current speed if faster): the fallback would stop the
    // vehicle on a green line and the light rule would then hold it a whole cycle.
    const SignalSpat& first = signals.signals[selection.signal_index[0]];
    const double gap_m = p.position_m[0] - state.s_m;
    const double reach_s = gap_m / std::max({v0, v_des, 0.1});
    for (int w = 0; w < std::min(first.num_windows, kMaxWindows); ++w) {
      const TimeWindow& win = first.windows[w];
      if (win.start_s <= state.t_s && state.t_s + reach_s < win.end_s - o.dt_grnf_s) {
        stop_ahead = false;
        break;
      }
    }
  }
  if (stop_ahead) {
    const double gap_m = p.position_m[0] - state.s_m;
    // Constant deceleration v^2 / (2 d) that stops at the line (d guarded away from zero).
    return gap_m > 0.5 ? -v0 * v0 / (2.0 * gap_m) : -o.fallback_decel_mps2;
  }
  return (v_des - v0) / std::max(o.cf_horizon_s, dt);  // open road or a passable green: approach v_des
}

PlanResult Planner::Plan(const VehicleState& state, const SignalPreview& signals, double stop_sign_m,
                         const std::optional<LeadState>& leader) {
  const PlannerOptions& o = options_;
  PlanResult r;
  const double v0 = Finite(state.v_mps) ? std::max(0.0, state.v_mps) : 0.0;
  ECOVIL_DEMAND(o.step_s > 0.0);  // PlannerOptions::IsValid, checked by the constructor
  const double dt = o.step_s;

  r.selection = SelectWindows(state.t_s, state.s_m, v0, signals, stop_sign_m, selector_);
  const bool state_ok = Finite(state.t_s) && Finite(state.s_m) && Finite(state.v_mps);
  bool trajectory_ok = false;
  if (state_ok && r.selection.status != core::SolveStatus::kInvalidInput) {
    r.timing = SolveTiming(r.selection.problem, o.timing);
    r.timing_status = r.timing.status;
    // A speed-guard failure still leaves a finite least-violating trajectory (best effort).
    const bool best_effort = r.timing.status == core::SolveStatus::kInfeasible && r.timing.speed_guard_active;
    if (core::IsUsable(r.timing.status) || best_effort) {
      r.num_segments = r.selection.num_signals + 1;
      for (int i = 0; i < r.num_segments; ++i) r.segments[i] = SolutionSegment(r.selection.problem, r.timing, i);
      // a_FF: mean acceleration of the stitched trajectory over the next step (exact for the ZOH
      // command; a segment shorter than dt is stepped through).
      r.a_ff_mps2 = (EvaluateTrajectory(r, state.t_s + dt).v_mps - v0) / dt;
      r.cost = r.timing.cost;
      trajectory_ok = Finite(r.a_ff_mps2);
      r.source = best_effort ? PlanSource::kBestEffort : PlanSource::kTrajectory;
    }
  } else {
    r.timing_status = core::SolveStatus::kInvalidInput;
  }

  if (trajectory_ok) {
    r.status = r.selection.status == core::SolveStatus::kSolved ? r.timing.status : r.selection.status;
  } else {
    // Safe fallback: brake to rest at the next stop line (or end point at rest); on an open road,
    // approach v_des over the car-following horizon.
    r.source = PlanSource::kFallback;
    r.num_segments = 0;
    r.status = state_ok ? r.timing_status : core::SolveStatus::kInvalidInput;
    if (r.status == core::SolveStatus::kSolved) r.status = core::SolveStatus::kNumericalError;
    r.a_ff_mps2 = state_ok ? FallbackAcceleration(state, v0, r.selection, signals, o) : -o.fallback_decel_mps2;
  }

  // Car-following level (E10-E13).
  r.a_cf_mps2 = r.a_ff_mps2;
  if (leader.has_value() && state_ok) {
    r.has_leader = true;
    CarFollowingProblem cf;
    cf.s0_m = state.s_m;
    cf.v0_mps = v0;
    cf.lead_position_m = leader->position_m;
    cf.lead_speed_mps = leader->speed_mps;
    cf.lead_accel_mps2 = leader->accel_mps2;
    cf.horizon_s = o.cf_horizon_s;
    cf.time_gap_s = o.time_gap_s;
    cf.standstill_gap_m = o.standstill_gap_m;
    cf.desired_speed_mps = r.selection.v_des_mps > 0.0 ? r.selection.v_des_mps : o.r_des * o.speed_limit_mps;
    r.car_following = SolveCarFollowing(cf);
    r.cf_status = r.car_following.status;
    if (r.cf_status == core::SolveStatus::kSolved) {
      r.a_cf_mps2 = r.car_following.accel_mps2;
    } else {
      r.a_cf_mps2 = -o.fallback_decel_mps2;  // leader data unusable: brake gently
    }
  }

  const double v_limit =
      state_ok ? SpeedLimitAt(o.speed_limits, o.speed_limit_mps, state.s_m) : o.speed_limit_mps;
  const ReferenceCommand cmd =
      LimitReference(r.a_ff_mps2, r.a_cf_mps2, r.has_leader, v0, v_limit, o);
  r.a_ref_mps2 = cmd.a_ref_mps2;
  r.v_ref_mps = cmd.v_ref_mps;
  return r;
}

ReferenceCommand LimitReference(double a_ff_mps2, double a_cf_mps2, bool has_leader, double v0_mps,
                                double v_limit_mps, const PlannerOptions& o) {
  // E14: a_ref = min(a_FF, a_CF), limited to the acceleration bounds; the commanded speed
  // v + a_ref dt stays in [0, v_max].
  const double dt = o.step_s;
  double a = has_leader ? std::min(a_ff_mps2, a_cf_mps2) : a_ff_mps2;
  if (!Finite(a)) a = -o.fallback_decel_mps2;
  a = std::clamp(a, o.accel_min_mps2, o.accel_max_mps2);
  double v_next = v0_mps + a * dt;
  if (v_next > v_limit_mps) {
    // Brake towards the limit as far as the bounds allow; the speed command itself is capped (a
    // vehicle already faster than v_max + |a_min| dt gets v_ref = v_max with a_ref = a_min).
    a = std::max(o.accel_min_mps2, (v_limit_mps - v0_mps) / dt);
    v_next = v_limit_mps;
  }
  if (v_next < 0.0) {
    v_next = 0.0;
    a = std::max(o.accel_min_mps2, -v0_mps / dt);
  }
  return {a, v_next};
}

TrajectoryPoint EvaluateTrajectory(const PlanResult& plan, double t_s) {
  TrajectoryPoint pt;
  if (plan.num_segments <= 0) return pt;
  int i = 0;
  while (i + 1 < plan.num_segments && t_s > plan.segments[i].start_time_s + plan.segments[i].duration_s) ++i;
  const SegmentPolynomial& seg = plan.segments[i];
  const double tau = std::clamp(t_s - seg.start_time_s, 0.0, seg.duration_s);
  pt.s_m = SegmentPosition(seg, tau);
  pt.v_mps = SegmentSpeed(seg, tau);
  pt.a_mps2 = SegmentAccel(seg, tau);
  return pt;
}

}  // namespace ecovil::planner
