#include "reference/fuel_reference.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "planner/segment.h"
#include "planner/timing_solver.h"
#include "reference/timing_reference.h"
#include "reference/transcription.h"

namespace ecovil::reference {
namespace {

double SmoothMax(double x, double y, double eps) {
  return 0.5 * (x + y + std::sqrt((x - y) * (x - y) + eps * eps));
}
double Logistic(double z) {
  return z > 40.0 ? 1.0 : (z < -40.0 ? 0.0 : 1.0 / (1.0 + std::exp(-z)));
}

// Fine-grid integration (midpoint rule) of both models along a trajectory given as v(t), a(t).
template <typename Sample>
TrajectoryFuel Integrate(double t0_s, double t1_s, double step_s,
                         const control::FuelModelParams& params, const SmoothFuelOptions& smoothing,
                         Sample&& sample) {
  TrajectoryFuel out;
  out.min_speed_mps = out.min_accel_mps2 = 1e300;
  out.max_speed_mps = out.max_accel_mps2 = -1e300;
  const int steps = std::max(1, static_cast<int>(std::ceil((t1_s - t0_s) / step_s)));
  const double h = (t1_s - t0_s) / steps;
  for (int k = 0; k < steps; ++k) {
    double v = 0.0, a = 0.0;
    sample(t0_s + (k + 0.5) * h, v, a);
    const control::FuelRateResult exact = control::EvaluateFuelRate(v, a, 0.0, params);
    const double g = exact.rate_gps * h;
    out.exact_g += g;
    if (a > kPhaseAccel_mps2) {
      out.accel_s += h;
      out.accel_g += g;
    } else if (a >= -kPhaseAccel_mps2) {
      out.hold_s += h;
      out.hold_g += g;
    } else {
      out.brake_s += h;
      out.brake_g += g;
    }
    if (exact.branch == control::FuelBranch::kFuelCut) out.fuel_cut_s += h;
    out.smoothed_g += SmoothedFuelRate(v, a, params, smoothing) * h;
    out.max_speed_mps = std::max(out.max_speed_mps, v);
    out.min_speed_mps = std::min(out.min_speed_mps, v);
    out.max_accel_mps2 = std::max(out.max_accel_mps2, a);
    out.min_accel_mps2 = std::min(out.min_accel_mps2, a);
  }
  return out;
}

}  // namespace

double SmoothedFuelRate(double v, double a, const control::FuelModelParams& p,
                        const SmoothFuelOptions& o) {
  const double lin = p.p0 + p.p1 * v + p.p2 * v * v;
  const double quad = p.q0 + p.q1 * v;
  // a+ = max(a, a_v), a_v = -lin / (2 quad) the vertex of the quadratic in a (no vertex at quad =
  // 0).
  const double a_plus =
      quad > 1e-9 ? SmoothMax(a, -lin / (2.0 * quad), o.accel_vertex_eps_mps2) : a;
  const double poly =
      p.c0 + p.c1 * v + p.c2 * v * v + p.c3 * v * v * v + lin * a + quad * a_plus * a_plus;
  const double low = SmoothMax(poly, p.floor_rate_gps, o.floor_eps_gps);  // v <= v_c: fc >= beta0
  const double cut_accel = p.a0 + p.a1 * v + p.a3 * v * v;  // fuel-cut line at grade 0
  // max(poly, 0) is smoothed as well: at speed poly turns negative while the cut logistic is still
  // well above 0 (at 15 m/s poly = 0 at -0.43 m/s^2, where the logistic is 0.22), and a hard max
  // there left a kink on which Ipopt stalled (Peachtree t = 120 s ended Restoration_Failed).
  const double high =
      SmoothMax(poly, 0.0, o.floor_eps_gps) * Logistic((a - cut_accel) / o.cut_width_mps2);
  const double w = Logistic((v - p.cut_speed_mps) / o.cut_speed_width_mps);
  return (1.0 - w) * low + w * high;
}

SmoothingError SmoothingErrorOnGrid(double v_max_mps, double accel_min_mps2, double accel_max_mps2,
                                    const control::FuelModelParams& p, const SmoothFuelOptions& o) {
  SmoothingError e;
  long count = 0;
  for (double v = 0.0; v <= v_max_mps + 1e-9; v += 0.05) {
    for (double a = accel_min_mps2; a <= accel_max_mps2 + 1e-9; a += 0.01) {
      const double err = std::abs(SmoothedFuelRate(v, a, p, o) - control::FuelRate(v, a, 0.0, p));
      e.max_abs_gps = std::max(e.max_abs_gps, err);
      e.mean_abs_gps += err;
      ++count;
      const double cut_accel = p.a0 + p.a1 * v + p.a3 * v * v;
      const bool near_switch = std::abs(a - cut_accel) < 10.0 * o.cut_width_mps2 ||
                               std::abs(v - p.cut_speed_mps) < 10.0 * o.cut_speed_width_mps;
      if (!near_switch) e.max_abs_away_gps = std::max(e.max_abs_away_gps, err);
    }
  }
  if (count > 0) e.mean_abs_gps /= static_cast<double>(count);
  return e;
}

FuelComparison CompareFuel(const planner::TimingProblem& problem,
                           const planner::TimingSolution& plan, const FuelReferenceOptions& o,
                           const std::vector<const planner::FuelPlan*>& more_starts) {
  FuelComparison c;
  const int n = problem.num_signals;
  const int segments = n + 1;
  const int k = std::max(1, o.intervals_per_segment);
  c.duration_s = problem.t_final_s - problem.t0_s;
  c.end_speed_mps = plan.v_enter_mps[n];

  // The acceleration-optimal plan on the fine grid (E6 / E16 per segment).
  auto plan_sample = [&](double t, double& v, double& a) {
    int i = 0;
    while (i < n && t > plan.t_enter_s[i]) ++i;
    const planner::SegmentPolynomial seg = planner::SolutionSegment(problem, plan, i);
    v = planner::SegmentSpeed(seg, t - seg.start_time_s);
    a = planner::SegmentAccel(seg, t - seg.start_time_s);
  };
  c.plan =
      Integrate(problem.t0_s, problem.t_final_s, o.eval_step_s, o.fuel, o.smoothing, plan_sample);

  TranscriptionProblem tp = TimingTranscription(problem);
  tp.fixed_final_speed = true;  // free end: the plan's end speed (same kinetic energy at t_f)
  tp.final_speed_mps = problem.fixed_final_speed ? problem.final_speed_mps : plan.v_enter_mps[n];
  // Bounds: the plan itself must be feasible, so they are widened to its range where it leaves them
  // (an E6 segment may brake or accelerate harder than the vehicle limits; v0 may exceed v_max).
  tp.speed_min_mps = 0.0;
  tp.speed_max_mps = std::max({problem.v_max_mps, problem.v0_mps, c.plan.max_speed_mps});
  tp.accel_min_mps2 = std::min(o.accel_min_mps2, c.plan.min_accel_mps2);
  tp.accel_max_mps2 = std::max(o.accel_max_mps2, c.plan.max_accel_mps2);
  c.accel_min_used_mps2 = tp.accel_min_mps2;
  c.accel_max_used_mps2 = tp.accel_max_mps2;
  tp.u2_weight = o.u2_weight;
  const control::FuelModelParams fuel = o.fuel;
  const SmoothFuelOptions smoothing = o.smoothing;
  tp.running_cost = [fuel, smoothing](double v, double u, double* dv, double* du) {
    const double f = SmoothedFuelRate(v, u, fuel, smoothing);
    if (dv || du) {  // central differences (the smoothed model is C-infinity)
      constexpr double kStep = 1e-6;
      if (dv)
        *dv = (SmoothedFuelRate(v + kStep, u, fuel, smoothing) -
               SmoothedFuelRate(v - kStep, u, fuel, smoothing)) /
              (2 * kStep);
      if (du)
        *du = (SmoothedFuelRate(v, u + kStep, fuel, smoothing) -
               SmoothedFuelRate(v, u - kStep, fuel, smoothing)) /
              (2 * kStep);
    }
    return f;
  };
  // Ipopt from a start: its entering times and its state at every node (speeds clamped into the
  // bounds, accelerations into the limits); `state` gets the node's time and segment.
  const int nodes = segments * k + 1;
  TranscriptionOptions to;
  to.intervals_per_segment = k;
  to.tolerance = o.tolerance;
  to.max_iterations = o.max_iterations;
  to.max_cpu_time_s = o.max_cpu_time_s;
  auto solve_from = [&](const double* t_enter,
                        const std::function<void(double, int, double&, double&, double&)>& state) {
    for (int b = 1; b <= n; ++b) tp.time_guess_s[b] = t_enter[b - 1];
    tp.node_guess_s_m.resize(nodes);
    tp.node_guess_v_mps.resize(nodes);
    tp.node_guess_u_mps2.resize(nodes);
    for (int node = 0; node < nodes; ++node) {
      const int b = node == nodes - 1 ? segments : node / k + 1;
      const int j = node - (b - 1) * k;
      const double ta = tp.time_guess_s[b - 1], tb = tp.time_guess_s[b];
      double s = 0.0, v = 0.0, u = 0.0;
      state(ta + (tb - ta) * j / k, std::min(b - 1, n), s, v, u);
      tp.node_guess_s_m[node] = s;
      tp.node_guess_v_mps[node] = std::clamp(v, 0.0, tp.speed_max_mps);
      tp.node_guess_u_mps2[node] = std::clamp(u, tp.accel_min_mps2, tp.accel_max_mps2);
    }
    return SolveTranscription(tp, to);
  };
  auto plan_state = [&](double t, int i, double& s, double& v, double& u) {
    const planner::SegmentPolynomial seg = planner::SolutionSegment(problem, plan, i);
    const double tau = t - seg.start_time_s;
    s = planner::SegmentPosition(seg, tau);
    v = planner::SegmentSpeed(seg, tau);
    u = planner::SegmentAccel(seg, tau);
  };
  // Ipopt's trajectory on the fine grid: u linear between nodes, v quadratic.
  auto fuel_of = [&](const TranscriptionResult& r) {
    auto opt_sample = [&](double t, double& v, double& a) {
      const auto it = std::upper_bound(r.time_s.begin(), r.time_s.end(), t);
      std::size_t j =
          it == r.time_s.begin() ? 0 : static_cast<std::size_t>(it - r.time_s.begin()) - 1;
      j = std::min(j, r.time_s.size() - 2);
      const double h = std::max(r.time_s[j + 1] - r.time_s[j], 1e-12);
      const double tau = t - r.time_s[j];
      const double u0 = r.accel_mps2[j], u1 = r.accel_mps2[j + 1];
      a = u0 + (u1 - u0) * tau / h;
      v = r.speed_mps[j] + u0 * tau + (u1 - u0) * tau * tau / (2.0 * h);
    };
    return Integrate(problem.t0_s, problem.t_final_s, o.eval_step_s, o.fuel, o.smoothing,
                     opt_sample);
  };
  // The first usable solve, then any usable one with less exact fuel, is the optimum.
  auto consider = [&](const TranscriptionResult& r, int start) {
    c.optimum_start_g.push_back(std::numeric_limits<double>::quiet_NaN());
    if (r.speed_mps.size() < 2) return;
    const TrajectoryFuel tf = fuel_of(r);
    c.optimum_start_g.back() =
        core::IsUsable(r.status) ? tf.exact_g : std::numeric_limits<double>::quiet_NaN();
    // A converged solve beats one stopped at a limit (an iterate that may not yet meet the
    // windows), which beats an unusable one; among equals the least exact fuel.
    auto rank = [](core::SolveStatus st) {
      return st == core::SolveStatus::kSolved ? 2 : core::IsUsable(st) ? 1 : 0;
    };
    const bool have = !c.optimum_time_s.empty();
    if (have && (rank(r.status) < rank(c.status) ||
                 (rank(r.status) == rank(c.status) &&
                  !(rank(r.status) > 0 && tf.exact_g < c.optimum.exact_g))))
      return;
    c.status = r.status;
    c.ipopt_status_name = r.ipopt_status_name;
    c.iterations = r.iterations;
    c.optimum_start = start;
    c.optimum_time_s = r.time_s;
    c.optimum_speed_mps = r.speed_mps;
    c.optimum_accel_mps2 = r.accel_mps2;
    c.optimum = tf;
  };
  {
    const TranscriptionResult r = solve_from(plan.t_enter_s.data(), plan_state);
    c.status = r.status;
    c.ipopt_status_name = r.ipopt_status_name;
    c.iterations = r.iterations;
    c.solve_time_s += r.solve_time_s;
    consider(r, 0);
  }
  for (std::size_t q = 0; q < more_starts.size(); ++q) {
    const planner::FuelPlan* fp = more_starts[q];
    if (fp == nullptr || !core::IsUsable(fp->status)) {
      c.optimum_start_g.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    auto fuel_state = [&](double t, int, double& s, double& v, double& u) {
      const planner::FuelPlanState st = planner::SampleFuelPlan(problem, *fp, t);
      s = st.position_m;
      v = st.speed_mps;
      u = st.accel_mps2;
    };
    const TranscriptionResult r = solve_from(fp->timing.t_enter_s.data(), fuel_state);
    c.solve_time_s += r.solve_time_s;
    consider(r, static_cast<int>(q) + 1);
  }
  if (c.optimum_time_s.empty()) return c;
  c.gap_rel =
      c.optimum.exact_g > 0.0 ? (c.plan.exact_g - c.optimum.exact_g) / c.optimum.exact_g : 0.0;
  return c;
}

TrajectoryFuel FuelOfPlan(const planner::TimingProblem& problem, const planner::FuelPlan& plan,
                          const FuelReferenceOptions& o) {
  auto sample = [&](double t, double& v, double& a) {
    const planner::FuelPlanState st = planner::SampleFuelPlan(problem, plan, t);
    v = st.speed_mps;
    a = st.accel_mps2;
  };
  return Integrate(problem.t0_s, problem.t_final_s, o.eval_step_s, o.fuel, o.smoothing, sample);
}

namespace {
double MidSuvRate(double speed_mps, double accel_mps2, const void* context) {
  return control::FuelRate(speed_mps, accel_mps2, 0.0,
                           *static_cast<const control::FuelModelParams*>(context));
}
}  // namespace

planner::FuelRateModel MidSuvRateModel(const control::FuelModelParams& params) {
  return {&MidSuvRate, &params};
}

}  // namespace ecovil::reference
