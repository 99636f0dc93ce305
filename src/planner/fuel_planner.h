#pragma once
// Fuel-aware timing (docs/planner-fuel.md, E23-E31): the same selected green windows, entering-time
// bounds and closed-form segments (E6, E16 under the speed cap) as SolveTiming, but the entering
// times, the entering speeds and -- at a stop -- the arrival time are chosen for the fuel of the
// stitched trajectory under a fuel-rate model passed in (the planner layer does not include the
// control layer's MidSUV model: the caller hands over a function pointer and its context).
// Fixed capacity, no allocation, no exceptions.

#include <string>

#include "core/status.h"
#include "planner/segment.h"
#include "planner/timing_problem.h"

namespace ecovil::planner {

// Fuel rate [g/s] at speed v [m/s] and acceleration a [m/s^2] (grade 0). `context` is the caller's
// (e.g. a control::FuelModelParams); the function must be pure and must not allocate.
struct FuelRateModel {
  double (*rate_gps)(double speed_mps, double accel_mps2, const void* context) = nullptr;
  const void* context = nullptr;
  [[nodiscard]] double operator()(double speed_mps, double accel_mps2) const {
    return rate_gps(speed_mps, accel_mps2, context);
  }
};

inline constexpr int kMaxFuelSplits = 3;
inline constexpr int kMaxFuelKnots = kMaxPoints * (kMaxFuelSplits + 1);  // knots after the start

struct FuelPlanOptions {
  int samples_per_segment = 24;         // E23: midpoint samples per segment
  double initial_time_step_s = 1.0;     // E27: first trial step of an entering / arrival time
  double initial_speed_step_mps = 1.0;  // E27: first trial step of an entering speed
  double min_time_step_s = 1e-3;        // E27: the search ends when the time step is below this
  int max_evaluations = 4000;           // E27: fuel evaluations per solve
  double accel_min_mps2 = -4.5;         // E24: vehicle limits (widened to the start plan's range)
  double accel_max_mps2 = 2.0;
  bool early_stop = true;      // E25: at a stop sign, the arrival time may precede t_f
  int splits_per_segment = 1;  // E26: virtual knots per segment (0..kMaxFuelSplits)
  // E28/E29: at a stop sign the last piece may instead coast at a constant acceleration and then
  // brake at stop_brake_decel_mps2 to stand at the line (the cheaper of the two shapes is used).
  bool stop_coast = true;
  double stop_brake_decel_mps2 = 2.0;  // b > 0 (the CAV's stop-sign comfort deceleration)
  // E30: with departure_time_s > 0 the plan's speed at t0 + departure_time_s must be at least
  // departure_min_speed_mps (cav-fuel from rest: never leave later than the analytic plan).
  double departure_time_s = 0.0;
  double departure_min_speed_mps = 0.0;
  // E31: with virtual knots, first search the real knots alone (each segment one piece, at most a
  // quarter of max_evaluations) and start the full search from the cheaper of its resampled result
  // and the start plan.
  bool coarse_to_fine = true;

  // samples_per_segment in 1..256, splits_per_segment in 0..kMaxFuelSplits, max_evaluations >= 1,
  // steps > 0 and finite, accel_min < 0 < accel_max, stop_brake_decel > 0, departure_time >= 0
  // (planner/fuel_planner.cpp).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

struct FuelPlan {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  // Entering times and speeds; t_enter_s[N] is the arrival at the end point (E25: <= t_f at a stop,
  // the vehicle stands still from there to t_f; = t_f with a free end), caps in v_cap_mps, cost =
  // the E18 effort of the pieces. With virtual knots (E26) the profile between two signals is not
  // one segment: sample it with SampleFuelPlan, not SolutionSegment.
  TimingSolution timing;
  // E26: the knots the profile passes (after the start): signals, virtual knots (evenly spaced in
  // position inside each segment) and the end point; between two knots the E6 / E16 profile.
  int num_knots = 0;
  std::array<double, kMaxFuelKnots> knot_position_m{};
  std::array<double, kMaxFuelKnots> knot_time_s{};
  std::array<double, kMaxFuelKnots> knot_speed_mps{};
  std::array<double, kMaxFuelKnots> knot_cap_mps{};  // cap of the piece ending at the knot
  double arrival_s = 0.0;                            // t_arr
  // E28: the last piece (last knot before the stop -> the stop) coasts at coast_accel_mps2 for
  // coast_s, then brakes at brake_decel_mps2 (> 0) to v = 0 at t_arr; false: the E6 / E16 piece.
  bool stop_coast = false;
  double coast_s = 0.0;
  double coast_accel_mps2 = 0.0;
  double brake_decel_mps2 = 0.0;
  double fuel_g = 0.0;        // E23 at the result
  double start_fuel_g = 0.0;  // E23 at the start plan (the acceleration-optimal one)
  int evaluations = 0;
};

// E23 of a plan's knots (E24 checked with the options' acceleration limits), +inf if E24 fails.
[[nodiscard]] double PlanFuel(const TimingProblem& problem, const FuelPlan& plan,
                              const FuelRateModel& rate, const FuelPlanOptions& options = {});

// E27 from `start` (a usable SolveTiming solution of `problem`, e.g. the planner's plan): never
// returns a plan with more E23 fuel than the start. kSolved when the search converged (time step
// below min_time_step_s), kMaxIterations at the evaluation cap (the best plan so far, usable),
// kInvalidInput for a bad problem / start / options / model, kInfeasible if the start itself fails
// E24 (speeds outside the caps).
[[nodiscard]] FuelPlan SolveFuelTiming(const TimingProblem& problem, const TimingSolution& start,
                                       const FuelRateModel& rate,
                                       const FuelPlanOptions& options = {});

// E28: coast at a constant acceleration a_c for coast_s, then brake at b to rest, covering
// length_m in duration_s from start_speed_mps; ok false when no such profile exists (coast_s
// outside (0, duration], the speed at the switch negative or the system singular).
struct CoastBrake {
  bool ok = false;
  double coast_s = 0.0;
  double coast_accel_mps2 = 0.0;
  double switch_speed_mps = 0.0;  // v at the end of the coast
};
[[nodiscard]] CoastBrake MakeCoastBrake(double length_m, double duration_s, double start_speed_mps,
                                        double brake_decel_mps2);

// The fuel plan's speed and acceleration at absolute time t (standing still after the arrival).
struct FuelPlanState {
  double position_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};
[[nodiscard]] FuelPlanState SampleFuelPlan(const TimingProblem& problem, const FuelPlan& plan,
                                           double t_s);

}  // namespace ecovil::planner
