#pragma once
// Short-term car-following level (PLANNER.md §4, E10-E13): analytic, no allocation.

#include "core/status.h"

namespace ecovil::planner {

struct CarFollowingProblem {
  double s0_m = 0.0;                 // ego position
  double v0_mps = 0.0;               // ego speed
  double lead_position_m = 0.0;      // s_p0: the preceding vehicle's REAR (gap reference) position
  double lead_speed_mps = 0.0;       // v_p0
  double lead_accel_mps2 = 0.0;      // a_p0
  double horizon_s = 3.0;            // T = t_st.prv
  double time_gap_s = 1.2;           // tau_des = b1
  double standstill_gap_m = 2.0;     // s_s
  double desired_speed_mps = 16.02;  // v_des (E10 v_m when the leader accelerates)
};

struct CarFollowingSolution {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  double s_f_m = 0.0;                  // E13 s_f*
  double v_f_mps = 0.0;                // E13 v_f*
  double cost = 0.0;                   // E12 J at the optimum [m^2/s^3]
  double accel_mps2 = 0.0;             // a_CF = u(0) of the E6 segment (s0, v0) -> (s_f*, v_f*) over T
  double lead_position_pred_m = 0.0;   // E10 s_p(T)
};

// E10: predicted position of the preceding vehicle after T.
[[nodiscard]] double PredictLeadPosition(const CarFollowingProblem& problem);

// E12 coefficients of J(s_f, v_f) = c0 + c1 s_f^2 + c2 s_f + c3 s_f v_f + c4 v_f + c5 v_f^2.
struct CarFollowingCoefficients {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0, c3 = 0.0, c4 = 0.0, c5 = 0.0;
};
[[nodiscard]] CarFollowingCoefficients MakeCarFollowingCoefficients(double s0_m, double v0_mps,
                                                                    double horizon_s);

// E10-E13. kInvalidInput for a non-finite input or a horizon <= 0 (outputs zero acceleration).
[[nodiscard]] CarFollowingSolution SolveCarFollowing(const CarFollowingProblem& problem);

}  // namespace ecovil::planner
