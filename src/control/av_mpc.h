#pragma once
// AV: car-following MPC with reactive light handling (CONTROLLERS.md "AV"; after Ard et al.,
// Transp. Res. C 130 (2021) 103168). State z = [s, v, a], input u, lag a' = (u - a)/tau, ZOH at
// the control step; horizon N; condensed QP in the N inputs and three horizon-wide slacks, solved
// in-tree by the dense dual active-set QpSolver. Between solves the plan is played back per sim
// step. Fixed capacity: Step() does not allocate.

#include <Eigen/Core>
#include <string>

#include "control/accel_limits.h"
#include "control/controller.h"
#include "control/light_rule.h"
#include "control/qp_solver.h"

namespace ecovil::control {

inline constexpr int kMaxMpcHorizon = 40;

struct AvMpcOptions {
  int horizon_steps = 16;                 // N
  core::SimTimeMs control_step_ms = 1000;  // MPC step (a multiple of the sim step)
  double lag_time_constant_s = 0.275;     // tau, 1/tau = 3.6364 1/s
  // Cost ("original"): QA u^2 + QG (s_p - D_ref - s - TH v)^2 per step.
  double accel_weight = 850.0;            // QA [1/(m/s^2)^2]
  double gap_weight = 1.0;                // QG [1/m^2]
  double time_headway_s = 0.0;            // TH
  double reference_gap_m = 2.0;           // D_ref
  double min_gap_m = 2.0;                 // D_min (position bound)
  AccelLimits limits;                     // hard: -4.5 <= u <= u_max and the WOT lines
  double min_speed_mps = 0.0;             // soft lower speed bound
  // Slack penalties rho e + ratio * rho e^2 (e >= 0, one slack per constraint kind over the
  // horizon). The small quadratic part makes the Hessian positive definite for the dual solver.
  // Defaults as in the original driver model's rho = (position 1e7, v_max 1e10, v_min 1e3).
  double slack_position_weight = 1e7;     // per m
  double slack_min_speed_weight = 1e3;    // per m/s
  double slack_max_speed_weight = 1e10;   // per m/s
  double slack_quadratic_ratio = 1.0;     // [1/unit]
  // No leader (or one farther than this one): a virtual leader virtual_leader_headway_s * v_des ahead
  // at v_des = desired_speed_ratio * speed limit.
  double virtual_leader_headway_s = 2.0;
  double desired_speed_ratio = 1.0;
  LightRuleOptions lights;
  // A stop sign within the light lookahead is a stationary bound at sign - margin until the host
  // stops reporting it (it releases the vehicle after the stop).
  double stop_sign_margin_m = 1.0;
  QpOptions qp;
  // Event-triggered re-solve inside a control step: when the leader's acceleration differs from
  // the one the plan was built with by more than this (<= 0 disables), or when the light rule's
  // stop decision changes (resolve_on_light_change).
  double resolve_leader_accel_change_mps2 = 0.5;
  bool resolve_on_light_change = true;
  // Safe fallback when the QP output may not be used.
  double fallback_accel_mps2 = -4.5;
  // A QP stopped at qp.max_iterations returns its last iterate; the dual active-set method's
  // iterates are primal infeasible until the end, so the iterate is applied only if it violates
  // no constraint row by more than this (m, m/s or m/s^2 by row); else the safe fallback.
  double max_iterate_violation = 1e-6;

  // False (and *why = "field: problem") on a bad value; the AvMpc constructor throws
  // core::ConfigError for it (configuration time, never per step).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

// Everything the QP was built from and what it returned; kept for tests and logging.
struct AvMpcPlan {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  core::SimTimeMs solve_time_ms = 0;
  double position_m = 0.0, speed_mps = 0.0, accel_mps2 = 0.0;  // ego state at the solve
  int horizon_steps = 0;
  std::array<double, kMaxMpcHorizon> input_mps2{};       // u_0..u_{N-1}
  std::array<double, kMaxMpcHorizon> lead_position_m{};  // s_p,1..s_p,N (absolute)
  std::array<double, kMaxMpcHorizon> bound_position_m{};  // min(s_p,k - D_min, s_stop)
  double slack_position_m = 0.0, slack_min_speed_mps = 0.0, slack_max_speed_mps = 0.0;
  double cost = 0.0;          // full objective including the constant tracking term
  int qp_iterations = 0;
  double qp_max_violation = 0.0;  // max_i (A x - b)_i of the QP's output, clipped at 0
  bool iterate_rejected =
      false;  // a kMaxIterations iterate over max_iterate_violation (status kNumericalError)
  DrivingMode mode = DrivingMode::kFreeFlow;
  LightDecision light;
  bool real_leader = false;
  bool stop_sign_bound = false;       // the stop sign bound was in effect
  bool has_leader_input = false;      // a leader observation was present at the solve
  double leader_accel_mps2 = 0.0;     // its acceleration then
};

class AvMpc final : public Controller {
 public:
  explicit AvMpc(const AvMpcOptions& options = {});

  [[nodiscard]] ControllerOutput Step(const ControllerInput& input, core::SimTimeMs step_ms) override;
  void Reset() override { has_plan_ = false; }
  [[nodiscard]] std::string_view name() const override { return "av_mpc"; }

  // Builds and solves the QP for `input` now (Step() calls this once per control step).
  [[nodiscard]] core::SolveStatus Solve(const ControllerInput& input);

  [[nodiscard]] const AvMpcPlan& plan() const { return plan_; }
  [[nodiscard]] const QpProblem& qp() const { return problem_; }
  [[nodiscard]] const AvMpcOptions& options() const { return options_; }

  // Fills qp() for `input` without solving (used by the Ipopt cross-check).
  void BuildQp(const ControllerInput& input);

 private:
  void PrecomputeCondensedModel();
  void PredictLeader(const ControllerInput& input);

  AvMpcOptions options_;
  int n_ = 0;       // horizon N
  double dt_s_ = 1.0;
  // Condensed prediction, k = 1..N at index k-1: s_k = ps_k . z0 + Gs(k, :) u, same for v.
  Eigen::MatrixXd free_s_, free_v_;  // N x 3
  Eigen::MatrixXd gain_s_, gain_v_;  // N x N (lower triangular)
  QpProblem problem_;
  QpSolver solver_;
  AvMpcPlan plan_;
  bool has_plan_ = false;
  double tracking_constant_ = 0.0;
};

}  // namespace ecovil::control
