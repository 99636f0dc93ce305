#pragma once
// Eco-speed planner of the CAV (PLANNER.md): preview horizon -> green window selector (E1-E4) ->
// bi-level PMP reference trajectory (E5-E9) for a_FF, analytic car following (E10-E13) for a_CF,
// ensemble (E14). Call Plan() every control step from the current state (receding / shrinking
// horizon); it does not allocate and never throws.

#include <array>
#include <optional>
#include <string>

#include "core/status.h"
#include "planner/car_following.h"
#include "planner/segment.h"
#include "planner/signal_preview.h"
#include "planner/speed_limits.h"
#include "planner/timing_solver.h"
#include "planner/window_selector.h"

namespace ecovil::planner {

struct PlannerOptions {
  double v2i_range_m = 1200.0;     // l_lt.prv [m]; 0 = not connected
  double speed_limit_mps = 17.8;   // v_max where no speed-limit zone applies
  SpeedLimitProfile speed_limits;  // optional zones (E1 sub-segments); none: speed_limit_mps everywhere
  double r_des = 0.9;
  double dt_grn0_s = 1.0;
  double dt_grnf_s = 2.0;
  double dt_des_s = 5.0;
  double dt_fea_s = 20.0;
  double virtual_point_m = 100.0;  // Delta_s_vp
  double stop_time_factor = 1.5;   // stop-sign final segment rule, see SelectorOptions
  double stop_comfort_decel_mps2 = 3.0;  // b_des of the same rule (SelectorOptions)
  double cf_horizon_s = 3.0;       // t_st.prv
  double time_gap_s = 1.2;         // tau_des
  double standstill_gap_m = 2.0;   // s_s
  double accel_min_mps2 = -4.5;    // E14 clamp
  double accel_max_mps2 = 2.0;
  double step_s = 0.1;             // control step for v_ref = v + a_ref dt
  double fallback_decel_mps2 = 2.0;  // comfort braking of the safe fallback (stop at the next stop line)
  double commit_decel_mps2 = 3.0;    // point of no return at a green first signal (SelectorOptions)
  double min_segment_time_s = 0.05;  // floor on xi_min (signal at the current position, xi near 0)
  TimingOptions timing;            // outer solver tolerances

  // False (and *why = "field: problem") if the options are unusable; the Planner constructor
  // throws core::ConfigError for them.
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

// The traffic-related tuning of PLANNER.md E4 (r_des, dt_des, dt_fea), chosen per vehicle at every
// replan from what it perceives (control::CavController) or fixed by configuration.
struct Tuning {
  double r_des = 0.9;
  double dt_des_s = 5.0;
  double dt_fea_s = 20.0;

  // r_des in (0, 1], dt_des_s and dt_fea_s finite and >= 0 (Planner::SetTuning, CavOptions).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};
// The paper's reference tunings. "Upstream" traffic is traffic behind the vehicle.
inline constexpr Tuning kTuningUpstream{0.9, 5.0, 2.0};
inline constexpr Tuning kTuningUpstreamDownstream{0.9, 1.0, 2.0};
inline constexpr Tuning kTuningNoTraffic{0.9, 5.0, 20.0};
inline constexpr Tuning kTuningLowSpeedNoTraffic{0.7, 5.0, 20.0};

struct VehicleState {
  double t_s = 0.0;
  double s_m = 0.0;
  double v_mps = 0.0;
};

struct LeadState {
  double position_m = 0.0;  // rear of the preceding vehicle
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

enum class PlanSource {
  kTrajectory,  // a_FF from the PMP trajectory
  kBestEffort,  // the speed guard could not meet 0 <= v <= v_max (timing kInfeasible): a_FF from the
                // least-violating trajectory; the commanded speed is still clamped to [0, v_max]
  kFallback,    // no usable trajectory: brake to rest at the next stop line / end point at rest,
                // except a first signal that is green and reachable now (then, as on an open road,
                // approach v_des; the light rule of the host stays the safety net)
};
// "trajectory", "best_effort", "fallback" (the plan and Python outputs).
[[nodiscard]] const char* ToString(PlanSource s);

struct PlanResult {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;  // overall: usable plan or fallback
  core::SolveStatus timing_status = core::SolveStatus::kInvalidInput;
  core::SolveStatus cf_status = core::SolveStatus::kInvalidInput;
  PlanSource source = PlanSource::kFallback;
  WindowSelection selection;      // horizon, selected (usable) windows, E1-E4 bounds, problem
  TimingSolution timing;          // entering times and speeds, cost
  int num_segments = 0;           // N + 1
  std::array<SegmentPolynomial, kMaxPoints> segments{};
  bool has_leader = false;
  CarFollowingSolution car_following;
  double a_ff_mps2 = 0.0;         // mean acceleration of the stitched trajectory over the next step
  double a_cf_mps2 = 0.0;         // E13 u(0); equals a_ff when there is no leader
  double a_ref_mps2 = 0.0;        // E14 min(a_FF, a_CF), clamped to the acceleration bounds
  double v_ref_mps = 0.0;         // v + a_ref dt, clamped to [0, limit at the current position]
  double cost = 0.0;              // E9 objective
};

class Planner {
 public:
  // Throws std::invalid_argument for invalid options (configuration time, never per step).
  explicit Planner(const PlannerOptions& options = {});

  // One planning step. `stop_sign_m` < 0: none ahead. Never throws, never allocates.
  // No state is kept between calls (the final time is recomputed from v_des at every replan,
  // PLANNER.md E2), so planning can start from any state.
  [[nodiscard]] PlanResult Plan(const VehicleState& state, const SignalPreview& signals,
                                double stop_sign_m, const std::optional<LeadState>& leader);

  // Switches the E4 tuning for the next Plan() calls (per-vehicle, per-replan choice). Returns false
  // and keeps the current tuning when `tuning` is out of range. Does not allocate.
  bool SetTuning(const Tuning& tuning);
  [[nodiscard]] Tuning tuning() const { return {options_.r_des, options_.dt_des_s, options_.dt_fea_s}; }

  // Back to the configured tuning (new trip, teleport); the planner keeps no other state.
  void Reset() { (void)SetTuning(configured_); }

  const PlannerOptions& options() const { return options_; }

 private:
  PlannerOptions options_;
  SelectorOptions selector_;
  Tuning configured_;
};

// E14 (PLANNER.md): a_ref = min(a_FF, a_CF) (a_CF only with a leader; a non-finite result brakes
// at fallback_decel), clamped to [accel_min, accel_max], then lowered so that v_ref = v0 + a_ref dt
// (dt = options.step_s) stays within [0, v_limit]. Planner::Plan and cav-fuel's refined a_FF
// (control::CavController) both form a_ref here.
struct ReferenceCommand {
  double a_ref_mps2 = 0.0;
  double v_ref_mps = 0.0;
};
[[nodiscard]] ReferenceCommand LimitReference(double a_ff_mps2, double a_cf_mps2, bool has_leader,
                                              double v0_mps, double v_limit_mps,
                                              const PlannerOptions& options);

// a_FF of the safe fallback (no usable trajectory) for a finite state: brake at the constant
// deceleration that stops at the first line of the horizon (or its end point at rest), unless that
// first signal is green now and reachable before its usable window ends; then, as on an open road,
// approach v_des over the car-following horizon.
[[nodiscard]] double FallbackAcceleration(const VehicleState& state, double v0, const WindowSelection& selection,
                                          const SignalPreview& signals, const PlannerOptions& options);

// The stitched free-flow trajectory at absolute time t (clamped to [t0, t_f]).
struct TrajectoryPoint {
  double s_m = 0.0;
  double v_mps = 0.0;
  double a_mps2 = 0.0;
};
[[nodiscard]] TrajectoryPoint EvaluateTrajectory(const PlanResult& plan, double t_s);

}  // namespace ecovil::planner
