#include "planner/fuel_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "planner/timing_solver.h"

namespace ecovil::planner {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kFeasTol = 1e-9;      // relative slack of the E24 tests (round-off)
constexpr double kImproveRel = 1e-12;  // E27: a trial counts as better below this margin
constexpr int kMaxSamples = 256;
constexpr int kMaxPatternMoves = 16;  // E27: repeats of a successful sweep's move

bool Finite(double x) { return std::isfinite(x); }

double SegmentLength(const TimingProblem& p, int i) {
  return p.position_m[i] - (i == 0 ? p.s0_m : p.position_m[i - 1]);
}
double SegmentLimit(const TimingProblem& p, int i) {
  return p.segment_v_max_mps[i] > 0.0 ? p.segment_v_max_mps[i] : p.v_max_mps;
}
// Cap of segment i: its limit (segment 1: at least v0), as in the bounded stage of SolveTiming.
double SegmentCapOf(const TimingProblem& p, int i) {
  return i == 0 ? std::max(SegmentLimit(p, 0), p.v0_mps) : SegmentLimit(p, i);
}
// Upper bound of entering speed v_j (index j = 0..N-1): the lower of the two adjacent limits.
double SpeedCapOf(const TimingProblem& p, int j) {
  return std::min(SegmentLimit(p, j), SegmentLimit(p, j + 1));
}

bool EarlyStop(const TimingProblem& p, const FuelPlanOptions& o) {
  return o.early_stop && p.fixed_final_speed && p.final_speed_mps == 0.0;
}

// E24 acceleration limits: the options' limits widened to the start plan's range.
struct Limits {
  double accel_min_mps2 = 0.0;
  double accel_max_mps2 = 0.0;
};

// E26 knot layout: knot j = i (k + 1) + r lies in segment i (r = 0..k); r = k is the segment's end
// (signal i + 1, or the end point for i = N), the others are virtual, evenly spaced in position.
int SegmentOfKnot(int j, int k) { return j / (k + 1); }
bool IsRealKnot(int j, int k) { return j % (k + 1) == k; }

// The piece ending at knot j of a plan (E6 / E16 between two knots), in absolute time / position.
SegmentPolynomial Piece(const TimingProblem& p, const FuelPlan& plan, int j) {
  const double t_a = j == 0 ? p.t0_s : plan.knot_time_s[j - 1];
  const double s_a = j == 0 ? p.s0_m : plan.knot_position_m[j - 1];
  const double v_a = j == 0 ? p.v0_mps : plan.knot_speed_mps[j - 1];
  return MakeBoundedSegment(plan.knot_position_m[j] - s_a, plan.knot_time_s[j] - t_a, v_a,
                            plan.knot_speed_mps[j], 0.0, plan.knot_cap_mps[j], t_a, s_a);
}

// E23 + E24 for the knots of `plan`; +inf if E24 fails. With `limits` null the acceleration limits
// are not checked and the plan's extremes are written to accel_lo / accel_hi instead.
double Evaluate(const TimingProblem& p, const FuelPlan& plan, const FuelRateModel& rate,
                int samples, int k, const Limits* limits, double* accel_lo = nullptr,
                double* accel_hi = nullptr) {
  const int n = p.num_signals;
  double fuel_g = 0.0;
  double t_prev = p.t0_s, s_prev = p.s0_m, v_prev = p.v0_mps;
  double t_real_prev = p.t0_s;
  for (int j = 0; j < plan.num_knots; ++j) {
    const int i = SegmentOfKnot(j, k);
    const bool real = IsRealKnot(j, k);
    const double t = plan.knot_time_s[j];
    const double v = plan.knot_speed_mps[j];
    const double cap = plan.knot_cap_mps[j];
    const double dt = t - t_prev;
    const double l = plan.knot_position_m[j] - s_prev;
    // E24: E1 / E4 on the real knots' times, 0 <= v <= cap at every knot, each piece can be covered
    // under its cap (cap dt >= l, else no profile stays below it), the acceleration limits at both
    // ends of each piece (u is monotone on E6 and on each arc of E16: its extremes are at the
    // ends).
    if (!(dt > 0.0)) return kInf;
    if (real) {
      if (!(t - t_real_prev >= p.xi_min_s[i] * (1.0 - kFeasTol))) return kInf;
      if (i < n && (t < p.t_min_s[i] - kFeasTol * (1.0 + std::abs(p.t_min_s[i])) ||
                    t > p.t_max_s[i] + kFeasTol * (1.0 + std::abs(p.t_max_s[i]))))
        return kInf;
      t_real_prev = t;
    }
    if (j + 1 < plan.num_knots && (v < 0.0 || v > (real ? SpeedCapOf(p, i) : cap))) return kInf;
    // (At cap dt = l exactly only the constant speed cap fits: the speed-range test below keeps
    // it.)
    if (!(cap * dt - l >= -kFeasTol * l)) return kInf;
    const SegmentPolynomial seg = MakeBoundedSegment(l, dt, v_prev, v, 0.0, cap);
    const double u0 = SegmentAccel(seg, 0.0), u1 = SegmentAccel(seg, dt);
    if (limits) {
      if (std::min(u0, u1) < limits->accel_min_mps2 || std::max(u0, u1) > limits->accel_max_mps2)
        return kInf;
    } else {
      if (accel_lo) *accel_lo = std::min({*accel_lo, u0, u1});
      if (accel_hi) *accel_hi = std::max({*accel_hi, u0, u1});
    }
    const SpeedRange range = SegmentSpeedRange(seg);
    if (range.min_mps < -kFeasTol * (1.0 + cap) || range.max_mps > cap * (1.0 + kFeasTol))
      return kInf;
    // E23: composite midpoint rule on the piece.
    const double h = dt / samples;
    double piece_g = 0.0;
    for (int q = 0; q < samples; ++q) {
      const double tau = (q + 0.5) * h;
      piece_g += rate(std::max(SegmentSpeed(seg, tau), 0.0), SegmentAccel(seg, tau));
    }
    fuel_g += piece_g * h;
    t_prev = t;
    s_prev = plan.knot_position_m[j];
    v_prev = v;
  }
  // E25: standing still from the arrival to t_f.
  const double dwell_s = p.t_final_s - t_prev;
  if (dwell_s < -kFeasTol * (1.0 + std::abs(p.t_final_s))) return kInf;
  if (dwell_s > 0.0) fuel_g += dwell_s * rate(0.0, 0.0);
  return Finite(fuel_g) ? fuel_g : kInf;
}

// Time at which segment `seg` (local time) reaches local position `target_m` (bisection; the
// profile's speed is >= 0, so its position is monotone).
double TimeAtPosition(const SegmentPolynomial& seg, double target_m) {
  double lo = 0.0, hi = seg.duration_s;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (SegmentPosition(seg, mid) - seg.start_position_m < target_m)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

// The real knots' times and speeds into plan.timing (t_enter_s[N] = arrival).
void FillTiming(const TimingProblem& p, FuelPlan& plan, int k) {
  for (int j = 0; j < plan.num_knots; ++j) {
    if (!IsRealKnot(j, k)) continue;
    const int i = SegmentOfKnot(j, k);
    plan.timing.t_enter_s[i] = plan.knot_time_s[j];
    plan.timing.v_enter_mps[i] = plan.knot_speed_mps[j];
    plan.timing.v_cap_mps[i] = SegmentCapOf(p, i);
  }
}

bool ValidProblem(const TimingProblem& p) {
  if (p.num_signals < 0 || p.num_signals > kMaxSignals) return false;
  if (!Finite(p.t0_s) || !Finite(p.s0_m) || !Finite(p.v0_mps) || !Finite(p.t_final_s) ||
      !(p.v_max_mps > 0.0) || !Finite(p.v_max_mps) || p.v0_mps < 0.0)
    return false;
  for (int i = 0; i <= p.num_signals; ++i)
    if (!Finite(p.position_m[i]) || !(SegmentLength(p, i) >= 0.0)) return false;
  return p.t_final_s > p.t0_s;
}

}  // namespace

bool FuelPlanOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (splits_per_segment < 0 || splits_per_segment > kMaxFuelSplits)
    return fail("splits_per_segment: must be in 0..3");
  if (samples_per_segment < 1 || samples_per_segment > kMaxSamples)
    return fail("samples_per_segment: must be in 1..256");
  if (max_evaluations < 1) return fail("max_evaluations: must be >= 1");
  if (!(initial_time_step_s > 0.0) || !Finite(initial_time_step_s))
    return fail("initial_time_step_s: must be finite and > 0");
  if (!(initial_speed_step_mps > 0.0) || !Finite(initial_speed_step_mps))
    return fail("initial_speed_step_mps: must be finite and > 0");
  if (!(min_time_step_s > 0.0) || !Finite(min_time_step_s))
    return fail("min_time_step_s: must be finite and > 0");
  if (!(accel_min_mps2 < 0.0) || !Finite(accel_min_mps2))
    return fail("accel_min_mps2: must be finite and < 0");
  if (!(accel_max_mps2 > 0.0) || !Finite(accel_max_mps2))
    return fail("accel_max_mps2: must be finite and > 0");
  return true;
}

double PlanFuel(const TimingProblem& problem, const FuelPlan& plan, const FuelRateModel& rate,
                const FuelPlanOptions& options) {
  if (!ValidProblem(problem) || rate.rate_gps == nullptr || !options.IsValid() ||
      plan.num_knots != (problem.num_signals + 1) * (options.splits_per_segment + 1))
    return kInf;
  const Limits limits{options.accel_min_mps2, options.accel_max_mps2};
  return Evaluate(problem, plan, rate, options.samples_per_segment, options.splits_per_segment,
                  &limits);
}

FuelPlan SolveFuelTiming(const TimingProblem& p, const TimingSolution& start,
                         const FuelRateModel& rate, const FuelPlanOptions& o) {
  FuelPlan plan;
  const int n = p.num_signals;
  if (!ValidProblem(p) || rate.rate_gps == nullptr || !o.IsValid() ||
      !core::IsUsable(start.status) || start.num_signals != n)
    return plan;  // kInvalidInput
  const int k = o.splits_per_segment;
  // E26: the knots on the start plan (the acceleration-optimal one, ending at t_f with the end
  // speed fixed: a stop sign's, or the start's own free end speed).
  plan.num_knots = (n + 1) * (k + 1);
  for (int i = 0; i <= n; ++i) {
    const SegmentPolynomial seg = SolutionSegment(p, start, i);
    const double s_a = i == 0 ? p.s0_m : p.position_m[i - 1];
    const double l = p.position_m[i] - s_a;
    for (int r = 0; r <= k; ++r) {
      const int j = i * (k + 1) + r;
      plan.knot_cap_mps[j] = SegmentCapOf(p, i);
      if (r == k) {
        plan.knot_position_m[j] = p.position_m[i];
        plan.knot_time_s[j] = i < n ? start.t_enter_s[i] : p.t_final_s;
        plan.knot_speed_mps[j] =
            i < n ? start.v_enter_mps[i]
                  : (p.fixed_final_speed ? p.final_speed_mps : start.v_enter_mps[n]);
        continue;
      }
      const double target = l * (r + 1) / (k + 1);
      const double tau = TimeAtPosition(seg, target);
      plan.knot_position_m[j] = s_a + target;
      plan.knot_time_s[j] = seg.start_time_s + tau;
      plan.knot_speed_mps[j] = std::max(SegmentSpeed(seg, tau), 0.0);
    }
  }
  plan.timing = start;
  plan.timing.bounded = true;
  FillTiming(p, plan, k);
  // E24: the limits widened to the start's own accelerations (the start stays feasible).
  Limits limits{o.accel_min_mps2, o.accel_max_mps2};
  double lo = kInf, hi = -kInf;
  double f = Evaluate(p, plan, rate, o.samples_per_segment, k, nullptr, &lo, &hi);
  if (!Finite(f)) {
    plan.status = core::SolveStatus::kInfeasible;
    return plan;
  }
  limits.accel_min_mps2 = std::min(limits.accel_min_mps2, lo);
  limits.accel_max_mps2 = std::max(limits.accel_max_mps2, hi);
  plan.start_fuel_g = f;
  plan.evaluations = 1;

  // E27 variables: every knot's time and speed but the end point's (its time too at an early stop).
  const bool early = EarlyStop(p, o);
  std::array<double*, 2 * kMaxFuelKnots> var{};
  std::array<bool, 2 * kMaxFuelKnots> is_time{};
  int m = 0;
  for (int j = 0; j < plan.num_knots; ++j) {
    const bool last = j + 1 == plan.num_knots;
    if (!last || early) {
      var[m] = &plan.knot_time_s[j];
      is_time[m++] = true;
    }
    if (!last) {
      var[m] = &plan.knot_speed_mps[j];
      is_time[m++] = false;
    }
  }
  double scale = 1.0;  // common factor of all steps (halved when a sweep finds no descent)
  plan.status = core::SolveStatus::kSolved;
  std::array<double, 2 * kMaxFuelKnots> before{};
  while (m > 0 && scale * o.initial_time_step_s >= o.min_time_step_s) {
    bool improved = false;
    for (int q = 0; q < m; ++q) before[q] = *var[q];
    for (int q = 0; q < m; ++q) {
      const double step = scale * (is_time[q] ? o.initial_time_step_s : o.initial_speed_step_mps);
      for (double sign : {1.0, -1.0}) {
        if (plan.evaluations >= o.max_evaluations) break;
        const double keep = *var[q];
        *var[q] = keep + sign * step;
        const double ft = Evaluate(p, plan, rate, o.samples_per_segment, k, &limits);
        ++plan.evaluations;
        if (ft < f - kImproveRel * (1.0 + std::abs(f))) {
          f = ft;
          improved = true;
          break;
        }
        *var[q] = keep;
      }
    }
    if (plan.evaluations >= o.max_evaluations) {
      plan.status = core::SolveStatus::kMaxIterations;
      break;
    }
    // Pattern move (Hooke-Jeeves): repeat the sweep's whole move while it lowers the fuel.
    for (int rep = 0; improved && rep < kMaxPatternMoves && plan.evaluations < o.max_evaluations;
         ++rep) {
      for (int q = 0; q < m; ++q) {
        const double move = *var[q] - before[q];
        before[q] = *var[q];
        *var[q] += move;
      }
      const double ft = Evaluate(p, plan, rate, o.samples_per_segment, k, &limits);
      ++plan.evaluations;
      if (!(ft < f - kImproveRel * (1.0 + std::abs(f)))) {
        for (int q = 0; q < m; ++q) *var[q] = before[q];
        break;
      }
      f = ft;
    }
    if (!improved) scale *= 0.5;
  }
  plan.fuel_g = f;
  plan.arrival_s = plan.knot_time_s[plan.num_knots - 1];
  FillTiming(p, plan, k);
  // The acceleration cost (sum of E18 over the pieces) of the chosen plan.
  double cost = 0.0;
  for (int j = 0; j < plan.num_knots; ++j) {
    const SegmentPolynomial piece = Piece(p, plan, j);
    const double v_a = j == 0 ? p.v0_mps : plan.knot_speed_mps[j - 1];
    cost += BoundedSegmentCost(piece.length_m, piece.duration_s, v_a, plan.knot_speed_mps[j], 0.0,
                               plan.knot_cap_mps[j])
                .cost;
  }
  plan.timing.cost = cost;
  plan.timing.status = plan.status;
  return plan;
}

FuelPlanState SampleFuelPlan(const TimingProblem& p, const FuelPlan& plan, double t_s) {
  FuelPlanState st;
  if (plan.num_knots <= 0) return st;
  const int last = plan.num_knots - 1;
  if (t_s >= plan.arrival_s) {  // standing at the stop, or cruising on past a free end
    st.speed_mps = plan.knot_speed_mps[last];
    st.position_m = plan.knot_position_m[last] + st.speed_mps * (t_s - plan.arrival_s);
    return st;
  }
  int j = 0;
  while (j < last && t_s > plan.knot_time_s[j]) ++j;
  const SegmentPolynomial seg = Piece(p, plan, j);
  const double tau = t_s - seg.start_time_s;
  st.position_m = SegmentPosition(seg, tau);
  st.speed_mps = SegmentSpeed(seg, tau);
  st.accel_mps2 = SegmentAccel(seg, tau);
  return st;
}

}  // namespace ecovil::planner
