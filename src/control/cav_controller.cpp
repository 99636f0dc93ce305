#include "control/cav_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/check.h"
#include "planner/speed_limits.h"

namespace ecovil::control {

namespace {
constexpr double kNoBound = std::numeric_limits<double>::infinity();

// Time to cover `distance_m` from speed v with constant acceleration a (speed kept >= 0);
// +inf when the vehicle stops first.
double ArrivalTime(double distance_m, double v, double a) {
  if (distance_m <= 0.0) return 0.0;
  if (std::abs(a) < 1e-9) return v > 1e-9 ? distance_m / v : kNoBound;
  const double disc = v * v + 2.0 * a * distance_m;
  if (disc < 0.0) return kNoBound;  // decelerating to rest before the line
  return (-v + std::sqrt(disc)) / a;
}

// Largest acceleration over the next step after which the vehicle can still stop within
// distance d braking at b: (v + a dt)^2 <= 2 b (d - v dt - a dt^2 / 2), a quadratic in a. Unlike
// -v^2 / (2 d) it lets a vehicle at rest (or far from the line) accelerate. No real root: -inf
// (too close to stop at b).
double BrakingDistanceBound(double distance_m, double v, double dt_s, double decel_mps2) {
  const double qa = dt_s * dt_s;
  const double qb = 2.0 * v * dt_s + decel_mps2 * dt_s * dt_s;
  const double qc = v * v - 2.0 * decel_mps2 * distance_m + 2.0 * decel_mps2 * v * dt_s;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return -kNoBound;
  return (-qb + std::sqrt(disc)) / (2.0 * qa);
}

// Safety bound for a stationary target d ahead: the braking-distance bound at the comfort
// deceleration b, but never harsher than the constant deceleration -v^2 / (2 d) that stops exactly
// at the target (used once b no longer suffices). d near 0 is the singular point of -v^2 / (2 d):
// within 0.5 m (or past the target) brake fully while moving and hold at rest.
double SafetyBound(double distance_m, double v, double dt_s, double decel_mps2, double min_accel_mps2,
                   double hold_speed_mps) {
  if (distance_m <= 0.5) return v > hold_speed_mps ? min_accel_mps2 : 0.0;
  const double exact_stop = -v * v / (2.0 * distance_m);
  return std::max({BrakingDistanceBound(distance_m, v, dt_s, decel_mps2), exact_stop, min_accel_mps2});
}

// cav-fuel: below this speed the vehicle is standing (the departure rule in RefineForFuel).
constexpr double kStandstillMps = 0.5;

// The MidSUV rate at grade 0 for planner::SolveFuelTiming; context = a control::FuelModelParams.
double MidSuvRate(double speed_mps, double accel_mps2, const void* context) {
  return FuelRate(speed_mps, accel_mps2, 0.0, *static_cast<const FuelModelParams*>(context));
}
}  // namespace

const char* ToString(TrafficSituation s) {
  switch (s) {
    case TrafficSituation::kNone: return "none";
    case TrafficSituation::kUpstream: return "upstream";
    case TrafficSituation::kDownstream: return "downstream";
    case TrafficSituation::kBoth: return "both";
  }
  return "?";
}

bool CavOptions::IsValid(std::string* why) const {
  using core::Invalid;
  if (!(traffic_perception_m >= 0.0) || !std::isfinite(traffic_perception_m))
    return Invalid(why, "traffic_perception_m", "must be finite and >= 0");
  const std::pair<const char*, const planner::Tuning*> tunings[] = {
      {"tuning_upstream", &tuning_upstream},
      {"tuning_both", &tuning_both},
      {"tuning_downstream", &tuning_downstream},
      {"tuning_no_traffic", &tuning_no_traffic}};
  for (const auto& [name, tuning] : tunings) {
    if (!core::NestedValid(*tuning, name, why)) return false;
  }
  if (!(stop_sign_decel_mps2 > 0.0)) return Invalid(why, "stop_sign_decel_mps2", "must be > 0");
  if (!(light_decel_mps2 > 0.0)) return Invalid(why, "light_decel_mps2", "must be > 0");
  if (control_step_ms <= 0) return Invalid(why, "control_step_ms", "must be > 0");
  if (!(planner.v2i_range_m >= 0.0)) return Invalid(why, "planner.v2i_range_m", "must be >= 0");
  if (!(hold_speed_mps >= 0.0)) return Invalid(why, "hold_speed_mps", "must be >= 0");
  if (!core::NestedValid(queue, "queue", why)) return false;
  if (!core::NestedValid(fuel_plan, "fuel_plan", why)) return false;
  return core::NestedValid(av, "av", why);
}

CavController::CavController(const CavOptions& options)
    : options_(options), planner_(options.planner), av_(options.av) {
  core::RequireValid(options_, "CavOptions");
  options_.planner.step_s = core::ToSeconds(options_.control_step_ms);
  options_.planner.accel_min_mps2 = std::max(options_.planner.accel_min_mps2, options_.av.limits.min_accel_mps2);
  planner_ = planner::Planner(options_.planner);
  planner_speed_limit_mps_ = options_.planner.speed_limit_mps;
}

void CavController::Reset() {
  has_plan_ = false;
  fuel_counts_ = {};
  av_.Reset();
  planner_ = planner::Planner(options_.planner);
}

void CavController::ChooseTuning(const ControllerInput& in) {
  const double d = options_.traffic_perception_m;
  const bool up = in.follower && in.follower->gap_m <= d;
  const bool down = in.leader && in.leader->gap_m <= d;
  info_.situation = up && down ? TrafficSituation::kBoth
                    : up       ? TrafficSituation::kUpstream
                    : down     ? TrafficSituation::kDownstream
                               : TrafficSituation::kNone;
  if (options_.tuning_policy == TuningPolicy::kFixed) {
    info_.tuning = planner_.tuning();
    return;
  }
  switch (info_.situation) {
    case TrafficSituation::kBoth: info_.tuning = options_.tuning_both; break;
    case TrafficSituation::kUpstream: info_.tuning = options_.tuning_upstream; break;
    case TrafficSituation::kDownstream: info_.tuning = options_.tuning_downstream; break;
    case TrafficSituation::kNone: info_.tuning = options_.tuning_no_traffic; break;
  }
  (void)planner_.SetTuning(info_.tuning);  // validated in CavOptions::IsValid
}

CavFuelRefinement RefineCavPlanForFuel(const planner::PlanResult& plan,
                                       const planner::VehicleState& state, double step_s,
                                       const CavOptions& options, planner::FuelPlan& fuel) {
  // cav-fuel: start E27 from the acceleration-optimal plan of this replan (only a trajectory the
  // planner would drive itself: a best-effort or fallback plan is not refined).
  CavFuelRefinement r;
  if (plan.source != planner::PlanSource::kTrajectory || !core::IsUsable(plan.timing.status))
    return r;
  r.refined = true;
  const planner::TimingProblem& problem = plan.selection.problem;
  const double dt = step_s;
  const double v0 = std::max(state.v_mps, 0.0);
  planner::FuelPlanOptions fuel_options = options.fuel_plan;
  if (v0 < kStandstillMps) {
    // E30: from rest the search itself keeps the departure rule below (the plan's speed after one
    // step at least the analytic plan's), so it refines a departure instead of having it dropped.
    // The analytic plan's own speed there (a_FF is formed from it), so an accepted trial's a_FF is
    // never below the analytic one; the start plan is not tested against E30.
    fuel_options.departure_time_s = state.t_s + dt - problem.t0_s;
    fuel_options.departure_min_speed_mps = planner::EvaluateTrajectory(plan, state.t_s + dt).v_mps;
  }
  fuel = planner::SolveFuelTiming(problem, plan.timing, {&MidSuvRate, &options.fuel_model},
                                  fuel_options);
  // a_FF as the planner forms it: the mean acceleration of the refined profile over the next step.
  const double a_ff =
      core::IsUsable(fuel.status)
          ? (planner::SampleFuelPlan(problem, fuel, state.t_s + dt).speed_mps - v0) / dt
          : std::numeric_limits<double>::quiet_NaN();
  if (!std::isfinite(a_ff)) return r;  // the analytic plan drives
  // From rest the refined plan may not leave later than the analytic one. Under MidSUV standing
  // costs the floor rate, as creeping does, so each replan of a standing vehicle finds departing
  // a little later as cheap and the receding horizon keeps postponing it (measured: standing 55 s
  // at a line inside its green, +18 s travel time on Peachtree behind cav-fuel traffic, seed 4).
  if (v0 < kStandstillMps && a_ff < plan.a_ff_mps2) return r;
  r.tracked = true;
  r.a_ff_mps2 = a_ff;
  return r;
}

void CavController::RefineForFuel(const planner::VehicleState& state) {
  const planner::PlanResult& plan = info_.plan;
  const CavFuelRefinement r =
      RefineCavPlanForFuel(plan, state, options_.planner.step_s, options_, info_.fuel);
  if (!r.refined) {
    ++fuel_counts_.not_refined;
    return;
  }
  fuel_counts_.evaluations += info_.fuel.evaluations;
  if (!r.tracked) {
    ++fuel_counts_.fallbacks;  // the analytic plan drives
    return;
  }
  const double a_ff = r.a_ff_mps2;
  const planner::PlannerOptions& o = options_.planner;
  ++fuel_counts_.tracked;
  info_.fuel_tracked = true;
  info_.a_ff_mps2 = a_ff;
  // E14 with the refined a_FF, as Planner::Plan forms it from the analytic one.
  const double v_limit = planner::SpeedLimitAt(o.speed_limits, o.speed_limit_mps, state.s_m);
  info_.a_ref_mps2 = planner::LimitReference(a_ff, plan.a_cf_mps2, plan.has_leader,
                                             std::max(state.v_mps, 0.0), v_limit, o)
                         .a_ref_mps2;
}

void CavController::BuildPreview(const ControllerInput& in) {
  // Every signal ahead reaches the planner: with SPaT (connected) or as a known position without
  // windows (beyond the V2I range), so that the horizon never ends at a stop sign behind lights the
  // CAV cannot see (PLANNER.md §1).
  preview_.num_signals = 0;
  if (options_.queue_aware) EstimateQueues(in, options_.queue, queue_);
  const int count = std::clamp(in.num_signals, 0, kMaxSignalsAhead);
  for (int i = 0; i < count; ++i) {
    const SignalAhead& s = in.signals[i];
    if (s.position_m <= in.position_m) continue;  // passed
    planner::SignalSpat spat = planner::ToPlannerSpat(s);
    if (options_.queue_aware) {
      ApplyQueueEstimate(queue_, i, options_.planner.dt_grn0_s, options_.planner.dt_grnf_s, 1.0,
                         spat);
    }
    if (!planner::AddSignal(preview_, spat)) break;
  }
}

ControllerOutput CavController::Step(const ControllerInput& in, core::SimTimeMs step_ms) {
  // V2I range 0: no preview, the CAV is the AV.
  if (options_.planner.v2i_range_m <= 0.0) {
    info_.used_av = true;
    return av_.Step(in, step_ms);
  }
  info_.used_av = false;
  ControllerOutput out;
  const bool finite = std::isfinite(in.position_m) && std::isfinite(in.speed_mps) &&
                      std::isfinite(in.speed_limit_mps);
  const double v = finite ? std::max(in.speed_mps, 0.0) : 0.0;
  const double step_s = core::ToSeconds(std::max<core::SimTimeMs>(step_ms, 1));
  const AccelLimits& lim = options_.av.limits;
  if (!finite) {
    out.status = core::SolveStatus::kInvalidInput;
    out.mode = DrivingMode::kStopping;
    out.accel_mps2 = std::max(lim.min_accel_mps2, -v / step_s);
    out.command_mps2 = lim.min_accel_mps2;
    return out;
  }

  // Planner at its own period (E1-E14); a_ref held in between.
  const core::SimTimeMs since_ms = in.now_ms - plan_time_ms_;
  if (!has_plan_ || since_ms < 0 || since_ms >= options_.control_step_ms) {
    if (in.speed_limit_mps != planner_speed_limit_mps_ && in.speed_limit_mps > 0.0) {
      options_.planner.speed_limit_mps = in.speed_limit_mps;  // new limit: rebuild (rare)
      planner_ = planner::Planner(options_.planner);
      planner_speed_limit_mps_ = in.speed_limit_mps;
    }
    ChooseTuning(in);
    BuildPreview(in);
    std::optional<planner::LeadState> lead;
    if (in.leader) {
      lead = planner::LeadState{in.position_m + in.leader->gap_m, in.leader->speed_mps,
                                in.leader->accel_mps2};
    }
    const double stop_sign_m = in.stop_sign_position_m ? *in.stop_sign_position_m : -1.0;
    const planner::VehicleState state{core::ToSeconds(in.now_ms), in.position_m, v};
    info_.plan = planner_.Plan(state, preview_, stop_sign_m, lead);
    info_.a_ref_mps2 = info_.plan.a_ref_mps2;
    info_.a_ff_mps2 = info_.plan.a_ff_mps2;
    info_.fuel_tracked = false;
    if (options_.fuel_aware) RefineForFuel(state);
    has_plan_ = true;
    plan_time_ms_ = in.now_ms;
  }
  double a = info_.a_ref_mps2;
  out.status = info_.plan.status;
  out.mode = info_.plan.has_leader && info_.plan.a_cf_mps2 < info_.a_ff_mps2
                 ? DrivingMode::kCarFollowing
                 : DrivingMode::kFreeFlow;

  // Safety net 1: the AV's reactive light rule on the next signal within its lookahead.
  const LightDecision light = EvaluateLightRule(in, core::ToSeconds(options_.av.control_step_ms),
                                                options_.av.lights);
  info_.light_stop = light.stop;
  info_.green_before_arrival = false;
  double bound = kNoBound;
  if (light.stop) {
    const SignalAhead& sig = in.signals[light.signal_index];
    // With SPaT: no bound if the light turns green before the vehicle reaches the line holding a_ref.
    double next_green_s = kNoBound;
    const double now_s = core::ToSeconds(in.now_ms);
    for (int w = 0; w < std::min(sig.num_windows, planner::kMaxWindows); ++w) {
      // The latest onset (actuated: the green may come that late; fixed time: the onset).
      const double start_s = core::ToSeconds(sig.windows[w].latest_start_ms);
      if (start_s > now_s) {
        next_green_s = start_s - now_s;
        break;
      }
    }
    // The current state must agree: at red the change is to green, so neither source may say
    // earlier than the other (a stale or inconsistent SPaT never opens the light).
    if (sig.state == LightState::kRed)
      next_green_s = std::max(next_green_s, sig.TimeToChangeS(in.now_ms));
    const double arrival_s = ArrivalTime(light.distance_m, v, a);
    info_.green_before_arrival = next_green_s < kNoBound && arrival_s >= next_green_s;
    if (!info_.green_before_arrival) {
      bound = SafetyBound(light.stop_position_m - in.position_m, v, step_s, options_.light_decel_mps2,
                          lim.min_accel_mps2, options_.hold_speed_mps);
      if (light.brake_now) bound = std::min(bound, options_.av.lights.close_brake_accel_mps2);
    }
  }
  // Safety net 2: a reported stop sign.
  if (in.stop_sign_position_m && *in.stop_sign_position_m > in.position_m) {
    bound = std::min(bound, SafetyBound(*in.stop_sign_position_m - options_.av.stop_sign_margin_m - in.position_m,
                                        v, step_s, options_.stop_sign_decel_mps2, lim.min_accel_mps2,
                                        options_.hold_speed_mps));
  }
  info_.a_safety_mps2 = bound;
  info_.safety_active = bound < a;
  if (info_.safety_active) {
    a = bound;
    out.mode = DrivingMode::kStopping;
  }
  // Acceleration limits (hard input bounds and WOT lines) and no negative speed.
  a = lim.Clamp(a, v);
  out.command_mps2 = a;
  out.accel_mps2 = std::max(a, -v / step_s);
  return out;
}

}  // namespace ecovil::control
