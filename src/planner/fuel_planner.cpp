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

// What Evaluate uses besides the plan: E23's samples, E26's k, E24's limits (null: not checked,
// the extremes are written to accel_lo / accel_hi instead), E28/E29 (coast: the coast-then-brake
// stop piece may replace the last piece) and E30.
struct EvalSpec {
  int samples = 24;
  int k = 1;
  const Limits* limits = nullptr;
  bool coast = false;
  double brake_decel_mps2 = 2.0;
  double departure_time_s = 0.0;  // absolute; <= t0: no E30 test
  double departure_min_speed_mps = 0.0;
};

// E28 for the last piece; fills `out` (the plan's coast fields) and returns its E23 fuel, +inf when
// the shape does not exist or leaves E24.
double CoastPieceFuel(double l, double dt, double v_a, double cap, const FuelRateModel& rate,
                      const EvalSpec& spec, CoastBrake* out) {
  const double b = spec.brake_decel_mps2;
  const CoastBrake cb = MakeCoastBrake(l, dt, v_a, b);
  if (!cb.ok) return kInf;
  if (cb.switch_speed_mps > cap * (1.0 + kFeasTol) || v_a > cap * (1.0 + kFeasTol)) return kInf;
  if (spec.limits &&
      (cb.coast_accel_mps2 < spec.limits->accel_min_mps2 ||
       cb.coast_accel_mps2 > spec.limits->accel_max_mps2 || -b < spec.limits->accel_min_mps2))
    return kInf;
  // E23 on each phase (the MidSUV switches fall between phases, not inside the brake's samples).
  const int m_brake = std::max(4, spec.samples / 4);
  const double h_c = cb.coast_s / spec.samples;
  const double brake_s = dt - cb.coast_s;
  const double h_b = brake_s / m_brake;
  double g = 0.0;
  for (int q = 0; q < spec.samples; ++q)
    g +=
        rate(std::max(v_a + cb.coast_accel_mps2 * (q + 0.5) * h_c, 0.0), cb.coast_accel_mps2) * h_c;
  for (int q = 0; q < m_brake && brake_s > 0.0; ++q)
    g += rate(std::max(cb.switch_speed_mps - b * (q + 0.5) * h_b, 0.0), -b) * h_b;
  if (out) *out = cb;
  return g;
}

EvalSpec SpecOf(const TimingProblem& p, const FuelPlanOptions& o, const Limits* limits) {
  EvalSpec e;
  e.samples = o.samples_per_segment;
  e.k = o.splits_per_segment;
  e.limits = limits;
  e.coast = o.stop_coast && p.fixed_final_speed && p.final_speed_mps == 0.0;
  e.brake_decel_mps2 = o.stop_brake_decel_mps2;
  e.departure_time_s = o.departure_time_s > 0.0 ? p.t0_s + o.departure_time_s : p.t0_s;
  e.departure_min_speed_mps = o.departure_min_speed_mps;
  return e;
}

// E23 + E24 for the knots of `plan`; +inf if E24 fails. `coast_out` (may be null) receives the
// E28 piece when E29 chose it for the last piece (ok false: the E6 / E16 piece).
double Evaluate(const TimingProblem& p, const FuelPlan& plan, const FuelRateModel& rate,
                const EvalSpec& spec, double* accel_lo = nullptr, double* accel_hi = nullptr,
                CoastBrake* coast_out = nullptr) {
  const int n = p.num_signals;
  const int k = spec.k;
  const int samples = spec.samples;
  const Limits* limits = spec.limits;
  if (coast_out) *coast_out = CoastBrake{};
  double fuel_g = 0.0;
  double t_prev = p.t0_s, s_prev = p.s0_m, v_prev = p.v0_mps;
  double t_real_prev = p.t0_s;
  const bool departure = spec.departure_time_s > p.t0_s;
  for (int j = 0; j < plan.num_knots; ++j) {
    const int i = SegmentOfKnot(j, k);
    const bool real = IsRealKnot(j, k);
    const bool last = j + 1 == plan.num_knots;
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
    if (!last && (v < 0.0 || v > (real ? SpeedCapOf(p, i) : cap))) return kInf;
    // (At cap dt = l exactly only the constant speed cap fits: the speed-range test below keeps
    // it.)
    if (!(cap * dt - l >= -kFeasTol * l)) return kInf;
    // The E6 / E16 piece: +inf when it leaves E24.
    double piece_g = kInf;
    const SegmentPolynomial seg = MakeBoundedSegment(l, dt, v_prev, v, 0.0, cap);
    const double u0 = SegmentAccel(seg, 0.0), u1 = SegmentAccel(seg, dt);
    const SpeedRange range = SegmentSpeedRange(seg);
    bool cubic_ok =
        range.min_mps >= -kFeasTol * (1.0 + cap) && range.max_mps <= cap * (1.0 + kFeasTol);
    if (limits) {
      if (std::min(u0, u1) < limits->accel_min_mps2 || std::max(u0, u1) > limits->accel_max_mps2)
        cubic_ok = false;
    } else {
      if (accel_lo) *accel_lo = std::min({*accel_lo, u0, u1});
      if (accel_hi) *accel_hi = std::max({*accel_hi, u0, u1});
    }
    if (cubic_ok) {
      // E23: composite midpoint rule on the piece.
      const double h = dt / samples;
      double g = 0.0;
      for (int q = 0; q < samples; ++q) {
        const double tau = (q + 0.5) * h;
        g += rate(std::max(SegmentSpeed(seg, tau), 0.0), SegmentAccel(seg, tau));
      }
      piece_g = g * h;
    }
    bool coast_chosen = false;
    if (last && spec.coast) {  // E29: the cheaper of E6 / E16 and E28 (v = 0 at the stop)
      CoastBrake cb;
      const double g = CoastPieceFuel(l, dt, v_prev, cap, rate, spec, &cb);
      if (g < piece_g) {
        piece_g = g;
        coast_chosen = true;
        if (coast_out) *coast_out = cb;
      }
    }
    if (!Finite(piece_g)) return kInf;
    // E30: the speed at the departure check time, on the piece that contains it.
    if (departure && spec.departure_time_s > t_prev && spec.departure_time_s <= t) {
      const double tau = spec.departure_time_s - t_prev;
      double v_check = SegmentSpeed(seg, tau);
      if (coast_chosen) {
        const CoastBrake cb = MakeCoastBrake(l, dt, v_prev, spec.brake_decel_mps2);
        v_check = tau <= cb.coast_s
                      ? v_prev + cb.coast_accel_mps2 * tau
                      : cb.switch_speed_mps - spec.brake_decel_mps2 * (tau - cb.coast_s);
      }
      if (v_check < spec.departure_min_speed_mps) return kInf;
    }
    fuel_g += piece_g;
    t_prev = t;
    s_prev = plan.knot_position_m[j];
    v_prev = v;
  }
  // E25: standing still from the arrival to t_f.
  const double dwell_s = p.t_final_s - t_prev;
  if (dwell_s < -kFeasTol * (1.0 + std::abs(p.t_final_s))) return kInf;
  if (departure && spec.departure_time_s > t_prev && spec.departure_min_speed_mps > 0.0)
    return kInf;  // standing at the check time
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

CoastBrake MakeCoastBrake(double l, double dt, double v_a, double b) {
  // E28: coast for tau at a_c, then brake at b to rest at dt:
  //   tau + v_b / b = dt,  v_b = v_a + a_c tau,  l = v_a tau + a_c tau^2 / 2 + v_b^2 / (2 b)
  //   => tau = (2 l - b dt^2) / (v_a - b dt),  v_b = b (dt - tau),  a_c = (v_b - v_a) / tau.
  // Singular at v_a = b dt (braking at b from the start takes exactly dt; then l must be
  // v_a dt / 2 and the switch is undetermined) and at tau -> 0 (a_c undefined): no profile.
  CoastBrake cb;
  const double den = v_a - b * dt;
  if (!(b > 0.0) || !(dt > 0.0) || !(l > 0.0) || std::abs(den) < 1e-9 * (1.0 + v_a)) return cb;
  const double tau = (2.0 * l - b * dt * dt) / den;
  if (!(tau > 1e-6 * dt) || tau > dt * (1.0 + kFeasTol)) return cb;
  cb.coast_s = std::min(tau, dt);
  cb.switch_speed_mps = std::max(b * (dt - cb.coast_s), 0.0);
  cb.coast_accel_mps2 = (cb.switch_speed_mps - v_a) / cb.coast_s;
  cb.ok = Finite(cb.coast_accel_mps2);
  return cb;
}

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
  if (!(stop_brake_decel_mps2 > 0.0) || !Finite(stop_brake_decel_mps2))
    return fail("stop_brake_decel_mps2: must be finite and > 0");
  if (!(departure_time_s >= 0.0) || !Finite(departure_time_s))
    return fail("departure_time_s: must be finite and >= 0");
  if (!Finite(departure_min_speed_mps)) return fail("departure_min_speed_mps: must be finite");
  return true;
}

double PlanFuel(const TimingProblem& problem, const FuelPlan& plan, const FuelRateModel& rate,
                const FuelPlanOptions& options) {
  if (!ValidProblem(problem) || rate.rate_gps == nullptr || !options.IsValid() ||
      plan.num_knots != (problem.num_signals + 1) * (options.splits_per_segment + 1))
    return kInf;
  const Limits limits{options.accel_min_mps2, options.accel_max_mps2};
  return Evaluate(problem, plan, rate, SpecOf(problem, options, &limits));
}

namespace {

// E27's variables of a plan: every knot's time and speed but the end point's (its time too at an
// early stop), as pointers into the plan.
struct SearchVariables {
  std::array<double*, 2 * kMaxFuelKnots> var{};
  std::array<bool, 2 * kMaxFuelKnots> is_time{};
  int count = 0;
};
SearchVariables VariablesOf(FuelPlan& plan, bool early) {
  SearchVariables sv;
  for (int j = 0; j < plan.num_knots; ++j) {
    const bool last = j + 1 == plan.num_knots;
    if (!last || early) {
      sv.var[sv.count] = &plan.knot_time_s[j];
      sv.is_time[sv.count++] = true;
    }
    if (!last) {
      sv.var[sv.count] = &plan.knot_speed_mps[j];
      sv.is_time[sv.count++] = false;
    }
  }
  return sv;
}

// E27 on `plan` from its fuel f (E23 under `spec`), until the step is below min_time_step_s or
// *evaluations reaches eval_cap; returns the fuel at the result, *capped = the cap ended it.
double CompassSearch(const TimingProblem& p, FuelPlan& plan, double f, const FuelRateModel& rate,
                     const EvalSpec& spec, const FuelPlanOptions& o, bool early, int eval_cap,
                     int* evaluations, bool* capped) {
  const SearchVariables sv = VariablesOf(plan, early);
  const int m = sv.count;
  double scale = 1.0;  // common factor of all steps (halved when a sweep finds no descent)
  std::array<double, 2 * kMaxFuelKnots> before{};
  *capped = false;
  auto better = [&](double ft) { return ft < f - kImproveRel * (1.0 + std::abs(f)); };
  while (m > 0 && scale * o.initial_time_step_s >= o.min_time_step_s) {
    bool improved = false;
    for (int q = 0; q < m; ++q) before[q] = *sv.var[q];
    for (int q = 0; q < m && *evaluations < eval_cap; ++q) {
      const double step =
          scale * (sv.is_time[q] ? o.initial_time_step_s : o.initial_speed_step_mps);
      for (double sign : {1.0, -1.0}) {
        if (*evaluations >= eval_cap) break;
        const double keep = *sv.var[q];
        *sv.var[q] = keep + sign * step;
        const double ft = Evaluate(p, plan, rate, spec);
        ++*evaluations;
        if (better(ft)) {
          f = ft;
          improved = true;
          break;
        }
        *sv.var[q] = keep;
      }
    }
    if (*evaluations >= eval_cap) {
      *capped = true;
      break;
    }
    // Pattern move (Hooke-Jeeves): repeat the sweep's whole move while it lowers the fuel.
    for (int rep = 0; improved && rep < kMaxPatternMoves && *evaluations < eval_cap; ++rep) {
      for (int q = 0; q < m; ++q) {
        const double move = *sv.var[q] - before[q];
        before[q] = *sv.var[q];
        *sv.var[q] += move;
      }
      const double ft = Evaluate(p, plan, rate, spec);
      ++*evaluations;
      if (!better(ft)) {
        for (int q = 0; q < m; ++q) *sv.var[q] = before[q];
        break;
      }
      f = ft;
    }
    if (!improved) scale *= 0.5;
  }
  return f;
}

// E29's choice of the last piece at a plan's knots into its coast fields.
void RecordStopPiece(const TimingProblem& p, FuelPlan& plan, const FuelRateModel& rate,
                     const EvalSpec& spec, const FuelPlanOptions& o) {
  CoastBrake cb;
  if (spec.coast) (void)Evaluate(p, plan, rate, spec, nullptr, nullptr, &cb);
  plan.stop_coast = cb.ok;
  plan.coast_s = cb.coast_s;
  plan.coast_accel_mps2 = cb.coast_accel_mps2;
  plan.brake_decel_mps2 = cb.ok ? o.stop_brake_decel_mps2 : 0.0;
}

// Time at which a fuel plan reaches absolute position target_m inside [t_lo, t_hi] (bisection; its
// position is monotone).
double FuelPlanTimeAt(const TimingProblem& p, const FuelPlan& plan, double target_m, double t_lo,
                      double t_hi) {
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (t_lo + t_hi);
    if (SampleFuelPlan(p, plan, mid).position_m < target_m)
      t_lo = mid;
    else
      t_hi = mid;
  }
  return 0.5 * (t_lo + t_hi);
}

// E31: the coarse search over `plan`'s real knots (k = 0) for at most a quarter of the evaluation
// cap (its start included), its result resampled at plan's virtual knots into *fine (E26's
// positions: times where the coarse plan reaches them, its speeds there, within the caps). A cubic
// through the ends of a constant-acceleration phase is that phase, and E28 from a point of its
// coast is the rest of it, so where the virtual knots fall on cubics and coasts the resampled plan
// drives the coarse one (on an E16 arc or in the brake phase it is only close: the caller compares
// the starts). False when the coarse start fails E24 / E30 (no resampled start).
bool CoarseToFine(const TimingProblem& p, const FuelPlan& plan, const FuelRateModel& rate,
                  const EvalSpec& spec, const FuelPlanOptions& o, bool early, int* evaluations,
                  FuelPlan* fine_out) {
  const int n = p.num_signals;
  const int k = spec.k;
  FuelPlan coarse;
  coarse.num_knots = n + 1;
  for (int i = 0; i <= n; ++i) {
    const int j = i * (k + 1) + k;
    coarse.knot_position_m[i] = plan.knot_position_m[j];
    coarse.knot_time_s[i] = plan.knot_time_s[j];
    coarse.knot_speed_mps[i] = plan.knot_speed_mps[j];
    coarse.knot_cap_mps[i] = plan.knot_cap_mps[j];
  }
  EvalSpec coarse_spec = spec;
  coarse_spec.k = 0;
  const int cap = std::min(o.max_evaluations, *evaluations + std::max(2, o.max_evaluations / 4));
  double fc = Evaluate(p, coarse, rate, coarse_spec);
  ++*evaluations;
  if (!Finite(fc)) return false;
  FuelPlan& fine = *fine_out;
  fine = plan;
  bool capped = false;
  (void)CompassSearch(p, coarse, fc, rate, coarse_spec, o, early, cap, evaluations, &capped);
  coarse.arrival_s = coarse.knot_time_s[n];
  RecordStopPiece(p, coarse, rate, coarse_spec, o);
  for (int i = 0; i <= n; ++i) {
    const double t_a = i == 0 ? p.t0_s : coarse.knot_time_s[i - 1];
    for (int r = 0; r <= k; ++r) {
      const int j = i * (k + 1) + r;
      if (r == k) {
        fine.knot_time_s[j] = coarse.knot_time_s[i];
        fine.knot_speed_mps[j] = coarse.knot_speed_mps[i];
        continue;
      }
      const double t =
          FuelPlanTimeAt(p, coarse, fine.knot_position_m[j], t_a, coarse.knot_time_s[i]);
      fine.knot_time_s[j] = t;
      fine.knot_speed_mps[j] =
          std::clamp(SampleFuelPlan(p, coarse, t).speed_mps, 0.0, fine.knot_cap_mps[j]);
    }
  }
  return true;
}

}  // namespace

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
  // (The start is the E6 / E16 plan itself: neither E28 nor E30 at this evaluation.)
  EvalSpec start_spec = SpecOf(p, o, nullptr);
  start_spec.coast = false;
  start_spec.departure_time_s = p.t0_s;
  double f = Evaluate(p, plan, rate, start_spec, &lo, &hi);
  if (!Finite(f)) {
    plan.status = core::SolveStatus::kInfeasible;
    return plan;
  }
  limits.accel_min_mps2 = std::min(limits.accel_min_mps2, lo);
  limits.accel_max_mps2 = std::max(limits.accel_max_mps2, hi);
  plan.start_fuel_g = f;
  int evaluations = 1;
  const EvalSpec spec = SpecOf(p, o, &limits);
  // E29 at the start knots: the E28 stop piece where it is cheaper (never above the start).
  // (Every later evaluation uses E29 too, so f is E29's at the current knots from here on; at a
  // cap of one evaluation f stays the start's E6 / E16 fuel and so does the last piece.)
  const bool coast_priced = spec.coast && evaluations < o.max_evaluations;
  if (coast_priced) {
    const double fc = Evaluate(p, plan, rate, spec);
    ++evaluations;
    if (fc < f) f = fc;
  }
  const bool early = EarlyStop(p, o);
  bool capped = false;
  if (o.coarse_to_fine && k > 0 && evaluations < o.max_evaluations) {
    // E31: first the coarse search (the real knots only, k = 0: each segment one piece) from the
    // start, then its result resampled at the virtual knots; the fine search starts from the
    // cheaper of that and the start plan.
    FuelPlan fine;
    if (CoarseToFine(p, plan, rate, spec, o, early, &evaluations, &fine) &&
        evaluations < o.max_evaluations) {
      const double ff = Evaluate(p, fine, rate, spec);
      ++evaluations;
      if (ff < f) {
        plan = fine;
        f = ff;
      }
    }
  }
  f = CompassSearch(p, plan, f, rate, spec, o, early, o.max_evaluations, &evaluations, &capped);
  plan.evaluations = evaluations;
  plan.status = capped ? core::SolveStatus::kMaxIterations : core::SolveStatus::kSolved;
  plan.fuel_g = f;
  plan.arrival_s = plan.knot_time_s[plan.num_knots - 1];
  // E29's choice of the last piece at the result (the same evaluation as the search's).
  if (coast_priced) RecordStopPiece(p, plan, rate, spec, o);
  FillTiming(p, plan, k);
  // The acceleration cost (sum of E18 over the pieces) of the chosen plan.
  double cost = 0.0;
  for (int j = 0; j < plan.num_knots; ++j) {
    if (plan.stop_coast && j + 1 == plan.num_knots) {  // E28: u constant on each phase
      const double dt = plan.knot_time_s[j] - (j == 0 ? p.t0_s : plan.knot_time_s[j - 1]);
      cost += 0.5 * (plan.coast_accel_mps2 * plan.coast_accel_mps2 * plan.coast_s +
                     plan.brake_decel_mps2 * plan.brake_decel_mps2 * (dt - plan.coast_s));
      continue;
    }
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
  if (plan.stop_coast && j == last) {  // E28: coast, then brake to rest at t_arr
    const double t_a = last == 0 ? p.t0_s : plan.knot_time_s[last - 1];
    const double s_a = last == 0 ? p.s0_m : plan.knot_position_m[last - 1];
    const double v_a = last == 0 ? p.v0_mps : plan.knot_speed_mps[last - 1];
    const double tau = std::max(t_s - t_a, 0.0);
    const double tc = std::min(tau, plan.coast_s);
    st.position_m = s_a + v_a * tc + 0.5 * plan.coast_accel_mps2 * tc * tc;
    st.speed_mps = v_a + plan.coast_accel_mps2 * tc;
    st.accel_mps2 = plan.coast_accel_mps2;
    if (tau > plan.coast_s) {
      const double tb = tau - plan.coast_s;
      st.position_m += st.speed_mps * tb - 0.5 * plan.brake_decel_mps2 * tb * tb;
      st.speed_mps = std::max(st.speed_mps - plan.brake_decel_mps2 * tb, 0.0);
      st.accel_mps2 = -plan.brake_decel_mps2;
    }
    return st;
  }
  const SegmentPolynomial seg = Piece(p, plan, j);
  const double tau = t_s - seg.start_time_s;
  st.position_m = SegmentPosition(seg, tau);
  st.speed_mps = SegmentSpeed(seg, tau);
  st.accel_mps2 = SegmentAccel(seg, tau);
  return st;
}

}  // namespace ecovil::planner
