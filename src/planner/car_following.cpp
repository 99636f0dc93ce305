#include "planner/car_following.h"

#include <algorithm>
#include <cmath>

#include "planner/segment.h"

namespace ecovil::planner {

double PredictLeadPosition(const CarFollowingProblem& p) {
  const double horizon = p.horizon_s;
  // E10: the leader keeps its acceleration until it reaches v_m (v_des when speeding up, 0 when
  // braking), then holds v_m. a_p0 = 0: t_m = T (constant speed, the v_m term vanishes).
  const double a = p.lead_accel_mps2;
  const double v_m = a >= 0.0 ? p.desired_speed_mps : 0.0;
  double t_m = horizon;
  if (a != 0.0) t_m = std::min(horizon, std::max(0.0, (v_m - p.lead_speed_mps) / a));
  return p.lead_position_m + p.lead_speed_mps * t_m + 0.5 * a * t_m * t_m + v_m * (horizon - t_m);
}

CarFollowingCoefficients MakeCarFollowingCoefficients(double s0, double v0, double t) {
  // E12: E7 with l = s_f - s0 expanded in (s_f, v_f).
  CarFollowingCoefficients c;
  const double t2 = t * t, t3 = t2 * t;
  c.c0 = 2.0 * v0 * v0 / t + 6.0 * v0 * s0 / t2 + 6.0 * s0 * s0 / t3;
  c.c1 = 6.0 / t3;
  c.c2 = -12.0 * s0 / t3 - 6.0 * v0 / t2;
  c.c3 = -6.0 / t2;
  c.c4 = 6.0 * s0 / t2 + 2.0 * v0 / t;
  c.c5 = 2.0 / t;
  return c;
}

CarFollowingSolution SolveCarFollowing(const CarFollowingProblem& p) {
  CarFollowingSolution sol;
  const bool finite = std::isfinite(p.s0_m) && std::isfinite(p.v0_mps) && std::isfinite(p.lead_position_m) &&
                      std::isfinite(p.lead_speed_mps) && std::isfinite(p.lead_accel_mps2) &&
                      std::isfinite(p.horizon_s) && std::isfinite(p.time_gap_s) &&
                      std::isfinite(p.standstill_gap_m) && std::isfinite(p.desired_speed_mps);
  // T <= 0 makes E12 singular; a negative time gap makes the KKT denominator vanish for some b1.
  if (!finite || !(p.horizon_s > 1e-3) || p.time_gap_s < 0.0) {
    sol.status = core::SolveStatus::kInvalidInput;
    sol.s_f_m = p.s0_m;
    sol.v_f_mps = p.v0_mps;
    return sol;
  }
  const double t = p.horizon_s;
  // Positions relative to s0 keep c0..c5 well scaled (the optimum does not depend on the origin).
  const CarFollowingCoefficients c = MakeCarFollowingCoefficients(0.0, p.v0_mps, t);
  sol.lead_position_pred_m = PredictLeadPosition(p);
  const double b0 = sol.lead_position_pred_m - p.standstill_gap_m - p.s0_m;  // relative
  const double b1 = p.time_gap_s;
  // E13: on the line s_f = b0 - b1 v_f, dJ/dv_f = 0. Denominator 2 (c3 b1 - c5 - c1 b1^2) < 0 for
  // T > 0, b1 >= 0 (all three terms are negative), so it never vanishes.
  const double den = 2.0 * (c.c3 * b1 - c.c5 - c.c1 * b1 * b1);
  sol.v_f_mps = -((2.0 * c.c1 * b1 - c.c3) * b0 + (c.c2 * b1 - c.c4)) / den;
  const double s_f_rel = b0 - b1 * sol.v_f_mps;
  sol.s_f_m = p.s0_m + s_f_rel;
  sol.cost = c.c0 + c.c1 * s_f_rel * s_f_rel + c.c2 * s_f_rel + c.c3 * s_f_rel * sol.v_f_mps +
             c.c4 * sol.v_f_mps + c.c5 * sol.v_f_mps * sol.v_f_mps;
  // a_CF: u(0) = -p2 of the E6 segment (s0, v0) -> (s_f*, v_f*) over T.
  const SegmentPolynomial seg = MakeSegment(s_f_rel, t, p.v0_mps, sol.v_f_mps);
  sol.accel_mps2 = SegmentAccel(seg, 0.0);
  sol.status = std::isfinite(sol.accel_mps2) ? core::SolveStatus::kSolved : core::SolveStatus::kNumericalError;
  if (sol.status != core::SolveStatus::kSolved) sol.accel_mps2 = 0.0;
  return sol;
}

}  // namespace ecovil::planner
