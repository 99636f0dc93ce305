#include "control/av_mpc.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "control/vehicle_model.h"
#include "core/check.h"

namespace ecovil::control {

namespace {
// Decision-variable layout (n = N + 3):
//   x[kInput + k]   u_k, k = 0..N-1            commanded acceleration over control step k
//   x[N + kSlackPosition]    e_s   >= 0        position-bound violation (max over the horizon)
//   x[N + kSlackMinSpeed]    e_vmin >= 0       speed below v_min
//   x[N + kSlackMaxSpeed]    e_vmax >= 0       speed above v_max
constexpr int kInput = 0;
constexpr int kSlackPosition = 0;
constexpr int kSlackMinSpeed = 1;
constexpr int kSlackMaxSpeed = 2;
constexpr int kNumSlacks = 3;
// Constraint rows A x <= b (m = 7N + 3), k = 0..N-1 for the input rows, k = 1..N (at k-1) for states:
//   [0N, 1N)  u_k <= u_max
//   [1N, 2N)  -u_k <= -u_min
//   [2N, 3N)  u_k - 0.285 v_k <= 2.0           (WOT line 1; v_0 is the measured speed)
//   [3N, 4N)  u_k + 0.12075 v_k <= 4.83        (WOT line 2)
//   [4N, 5N)  s_k - e_s <= min(s_p,k - D_min, s_stop)
//   [5N, 6N)  -v_k - e_vmin <= -v_min
//   [6N, 7N)  v_k - e_vmax <= v_max
//   [7N, 7N+3) -e_j <= 0
constexpr int kRowsPerStep = 7;
// Named row blocks: block b starts at b * N.
constexpr int kRowMaxInput = 0;
constexpr int kRowMinInput = 1;
constexpr int kRowWotLow = 2;
constexpr int kRowWotHigh = 3;
constexpr int kRowPosition = 4;
constexpr int kRowMinSpeed = 5;
constexpr int kRowMaxSpeed = 6;
constexpr int kRowSlack = 7;
// Row of block `block` for input step k (0..N-1) or state step k (1..N, stored at k-1).
constexpr int InputRow(int n, int block, int k) { return block * n + k; }
constexpr int StateRow(int n, int block, int k) { return block * n + k - 1; }
constexpr int SlackRow(int n, int j) { return kRowSlack * n + j; }

int NumVars(int n) { return n + kNumSlacks; }
int NumRows(int n) { return kRowsPerStep * n + kNumSlacks; }
}  // namespace

bool AvMpcOptions::IsValid(std::string* why) const {
  using core::Invalid;
  if (horizon_steps < 1 || horizon_steps > kMaxMpcHorizon)
    return Invalid(why, "horizon_steps", "must be in [1, " + std::to_string(kMaxMpcHorizon) + "]");
  if (control_step_ms <= 0) return Invalid(why, "control_step_ms", "must be > 0");
  if (!(lag_time_constant_s >= 0.0)) return Invalid(why, "lag_time_constant_s", "must be >= 0");
  if (!(accel_weight > 0.0))
    return Invalid(why, "accel_weight", "must be > 0 (strictly convex QP)");
  if (!(gap_weight >= 0.0)) return Invalid(why, "gap_weight", "must be >= 0");
  if (!(min_gap_m >= 0.0)) return Invalid(why, "min_gap_m", "must be >= 0");
  if (!(reference_gap_m >= 0.0)) return Invalid(why, "reference_gap_m", "must be >= 0");
  if (!(limits.min_accel_mps2 < 0.0)) return Invalid(why, "limits.min_accel_mps2", "must be < 0");
  if (!(limits.max_accel_mps2 > limits.min_accel_mps2))
    return Invalid(why, "limits.max_accel_mps2", "must be > limits.min_accel_mps2");
  if (!(slack_position_weight > 0.0)) return Invalid(why, "slack_position_weight", "must be > 0");
  if (!(slack_min_speed_weight > 0.0)) return Invalid(why, "slack_min_speed_weight", "must be > 0");
  if (!(slack_max_speed_weight > 0.0)) return Invalid(why, "slack_max_speed_weight", "must be > 0");
  if (!(slack_quadratic_ratio > 0.0)) return Invalid(why, "slack_quadratic_ratio", "must be > 0");
  if (!(virtual_leader_headway_s > 0.0))
    return Invalid(why, "virtual_leader_headway_s", "must be > 0");
  if (!(desired_speed_ratio > 0.0)) return Invalid(why, "desired_speed_ratio", "must be > 0");
  if (!(lights.lookahead_m >= 0.0)) return Invalid(why, "lights.lookahead_m", "must be >= 0");
  if (!(lights.stop_margin_m >= 0.0)) return Invalid(why, "lights.stop_margin_m", "must be >= 0");
  if (!(lights.close_brake_accel_mps2 < 0.0))
    return Invalid(why, "lights.close_brake_accel_mps2", "must be < 0");
  if (!(max_iterate_violation >= 0.0) || !std::isfinite(max_iterate_violation))
    return Invalid(why, "max_iterate_violation", "must be finite and >= 0");
  return core::NestedValid(qp, "qp", why);
}

namespace {
// The constructor's options, checked before any member is sized from them.
const AvMpcOptions& Checked(const AvMpcOptions& o) {
  core::RequireValid(o, "AvMpcOptions");
  return o;
}
}  // namespace

AvMpc::AvMpc(const AvMpcOptions& options)
    : options_(Checked(options)),
      solver_(NumVars(options.horizon_steps), NumRows(options.horizon_steps)) {
  n_ = options_.horizon_steps;
  dt_s_ = core::ToSeconds(options_.control_step_ms);
  problem_.Resize(NumVars(n_), NumRows(n_));
  PrecomputeCondensedModel();
}

void AvMpc::PrecomputeCondensedModel() {
  const int n = n_;
  const double tau = options_.lag_time_constant_s;
  // Exact ZOH: z_{k+1} = Ad z_k + Bd u_k with the columns of Ad and Bd from PropagateLag.
  Eigen::Matrix3d ad;
  Eigen::Vector3d bd;
  const VehicleState unit[3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
  for (int c = 0; c < 3; ++c) {
    const VehicleState y = PropagateLag(unit[c], 0.0, dt_s_, tau);
    ad.col(c) << y.position_m, y.speed_mps, y.accel_mps2;
  }
  {
    const VehicleState y = PropagateLag({}, 1.0, dt_s_, tau);
    bd << y.position_m, y.speed_mps, y.accel_mps2;
  }
  // Phi_k = Ad^k, Gamma_k,j = Ad^(k-1-j) Bd (j < k).
  free_s_.setZero(n, 3);
  free_v_.setZero(n, 3);
  gain_s_.setZero(n, n);
  gain_v_.setZero(n, n);
  Eigen::Matrix3d phi = Eigen::Matrix3d::Identity();
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(3, n);  // state response to u after k steps
  for (int k = 1; k <= n; ++k) {
    phi = ad * phi;
    Eigen::MatrixXd next = ad * gamma;
    next.col(k - 1) += bd;
    gamma = next;
    free_s_.row(k - 1) = phi.row(0);
    free_v_.row(k - 1) = phi.row(1);
    gain_s_.row(k - 1) = gamma.row(0);
    gain_v_.row(k - 1) = gamma.row(1);
  }

  // Objective (constant Hessian), with y_k = s_k + TH v_k = f_k + h_k' u:
  //   J = sum_{k=0}^{N-1} QA u_k^2 + sum_{k=1}^{N} QG (r_k - y_k)^2
  //       + sum_j (rho_j e_j + ratio rho_j e_j^2),           r_k = s_p,k - D_ref
  //   as 1/2 x'Hx + g'x + const:  H_uu = 2 QA I + 2 QG sum_k h_k h_k',  H_ee = 2 ratio rho,
  //   g_u = -2 QG sum_k (r_k - f_k) h_k,  g_e = rho,  const = QG sum_k (r_k - f_k)^2.
  const double qa = options_.accel_weight, qg = options_.gap_weight, th = options_.time_headway_s;
  const Eigen::MatrixXd h = gain_s_ + th * gain_v_;  // row k-1 = h_k'
  problem_.hessian.setZero();
  problem_.hessian.topLeftCorner(n, n) =
      2.0 * qa * Eigen::MatrixXd::Identity(n, n) + 2.0 * qg * h.transpose() * h;
  const double rho[kNumSlacks] = {options_.slack_position_weight, options_.slack_min_speed_weight,
                                  options_.slack_max_speed_weight};
  for (int j = 0; j < kNumSlacks; ++j) {
    problem_.hessian(n + j, n + j) = 2.0 * options_.slack_quadratic_ratio * rho[j];
    problem_.gradient(n + j) = rho[j];
  }

  // Constant constraint matrix (layout above); the bounds b depend on the state and are per step.
  Eigen::MatrixXd& a = problem_.constraints;
  a.setZero();
  const AccelLimits& lim = options_.limits;
  for (int k = 0; k < n; ++k) {
    a(InputRow(n, kRowMaxInput, k), kInput + k) = 1.0;
    a(InputRow(n, kRowMinInput, k), kInput + k) = -1.0;
    a(InputRow(n, kRowWotLow, k), kInput + k) = 1.0;
    a(InputRow(n, kRowWotHigh, k), kInput + k) = 1.0;
    if (k >= 1) {  // v_k depends on u_0..u_{k-1}
      for (int j = 0; j < n; ++j) {
        a(InputRow(n, kRowWotLow, k), kInput + j) -= lim.wot_low_slope_1ps * gain_v_(k - 1, j);
        a(InputRow(n, kRowWotHigh, k), kInput + j) -= lim.wot_high_slope_1ps * gain_v_(k - 1, j);
      }
    }
  }
  for (int k = 1; k <= n; ++k) {
    for (int j = 0; j < n; ++j) {
      a(StateRow(n, kRowPosition, k), kInput + j) = gain_s_(k - 1, j);
      a(StateRow(n, kRowMinSpeed, k), kInput + j) = -gain_v_(k - 1, j);
      a(StateRow(n, kRowMaxSpeed, k), kInput + j) = gain_v_(k - 1, j);
    }
    a(StateRow(n, kRowPosition, k), n + kSlackPosition) = -1.0;
    a(StateRow(n, kRowMinSpeed, k), n + kSlackMinSpeed) = -1.0;
    a(StateRow(n, kRowMaxSpeed, k), n + kSlackMaxSpeed) = -1.0;
  }
  for (int j = 0; j < kNumSlacks; ++j) a(SlackRow(n, j), n + j) = -1.0;
}

void AvMpc::PredictLeader(const ControllerInput& in) {
  // Preceding vehicle: constant current acceleration through the lag (a stays a_p), speed
  // saturated to [0, max(v_max, v_p0)]. No leader: virtual leader h v_des ahead at v_des. The
  // effective leader is the nearer of the two, so a far real leader never pulls harder than the
  // virtual one.
  const double v_limit = std::max(in.speed_limit_mps, 0.0);
  const double v_des = options_.desired_speed_ratio * v_limit;
  const double virtual_s0 = in.position_m + options_.virtual_leader_headway_s * v_des;
  plan_.real_leader = false;
  double s = 0.0, v = 0.0, acc = 0.0, v_sat = 0.0;
  const bool has_leader = in.leader.has_value();
  if (has_leader) {
    s = in.position_m + in.leader->gap_m;
    v = std::max(in.leader->speed_mps, 0.0);
    acc = in.leader->accel_mps2;
    v_sat = std::max(v_limit, v);
  }
  for (int k = 1; k <= n_; ++k) {
    const double virtual_s = virtual_s0 + v_des * dt_s_ * k;
    double lead = virtual_s;
    if (has_leader) {
      double t_move = dt_s_;  // time with acceleration before saturation within this step
      double v_end = v + acc * dt_s_;
      if (v_end < 0.0) {
        t_move = acc < 0.0 ? v / -acc : 0.0;
        v_end = 0.0;
      } else if (v_end > v_sat) {
        t_move = acc > 0.0 ? std::max(0.0, (v_sat - v) / acc) : 0.0;
        v_end = v_sat;
      }
      s += v * t_move + 0.5 * acc * t_move * t_move + v_end * (dt_s_ - t_move);
      v = v_end;
      if (k == 1) plan_.real_leader = s <= virtual_s;
      lead = std::min(lead, s);
    }
    plan_.lead_position_m[k - 1] = lead;
  }
}

void AvMpc::BuildQp(const ControllerInput& in) {
  const int n = n_;
  plan_.horizon_steps = n;
  plan_.light = EvaluateLightRule(in, dt_s_, options_.lights);
  PredictLeader(in);

  // Relative coordinates: z0 = [0, v0, a0]; positions below are relative to the ego's s0.
  const double s0 = in.position_m;
  const double v0 = std::max(in.speed_mps, 0.0);
  const double a0 = in.accel_mps2;
  const AccelLimits& lim = options_.limits;
  const double v_max = std::max(in.speed_limit_mps, 0.0);
  const double qg = options_.gap_weight, th = options_.time_headway_s;
  Eigen::VectorXd& b = problem_.bounds;
  Eigen::VectorXd& g = problem_.gradient;

  // Stop sign: stationary bound while the host reports it within the lookahead.
  double stop_sign_rel = 0.0;
  plan_.stop_sign_bound = false;
  if (in.stop_sign_position_m && std::isfinite(*in.stop_sign_position_m)) {
    const double d = *in.stop_sign_position_m - s0;
    if (d > 0.0 && d <= options_.lights.lookahead_m) {
      plan_.stop_sign_bound = true;
      stop_sign_rel = d - options_.stop_sign_margin_m;
    }
  }

  for (int j = 0; j < n; ++j) g(kInput + j) = 0.0;
  tracking_constant_ = 0.0;
  for (int k = 1; k <= n; ++k) {
    const double fs = free_s_(k - 1, 1) * v0 + free_s_(k - 1, 2) * a0;  // free response, s
    const double fv = free_v_(k - 1, 1) * v0 + free_v_(k - 1, 2) * a0;  // free response, v
    const double lead_rel = plan_.lead_position_m[k - 1] - s0;
    // Tracking residual r_k - f_k (gradient term of the objective comment above).
    const double resid = lead_rel - options_.reference_gap_m - (fs + th * fv);
    tracking_constant_ += qg * resid * resid;
    for (int j = 0; j < k; ++j) {
      g(kInput + j) -= 2.0 * qg * resid * (gain_s_(k - 1, j) + th * gain_v_(k - 1, j));
    }
    double bound_rel = lead_rel - options_.min_gap_m;
    if (plan_.light.stop) bound_rel = std::min(bound_rel, plan_.light.stop_position_m - s0);
    if (plan_.stop_sign_bound) bound_rel = std::min(bound_rel, stop_sign_rel);
    plan_.bound_position_m[k - 1] = bound_rel + s0;
    b(StateRow(n, kRowPosition, k)) = bound_rel - fs;
    b(StateRow(n, kRowMinSpeed, k)) = -options_.min_speed_mps + fv;
    b(StateRow(n, kRowMaxSpeed, k)) = v_max - fv;
    if (k < n) {  // WOT rows for u_k use v_k (k = 1..N-1)
      b(InputRow(n, kRowWotLow, k)) = lim.wot_low_offset_mps2 + lim.wot_low_slope_1ps * fv;
      b(InputRow(n, kRowWotHigh, k)) = lim.wot_high_offset_mps2 + lim.wot_high_slope_1ps * fv;
    }
  }
  for (int k = 0; k < n; ++k) {
    b(InputRow(n, kRowMaxInput, k)) = lim.max_accel_mps2;
    b(InputRow(n, kRowMinInput, k)) = -lim.min_accel_mps2;
  }
  b(InputRow(n, kRowWotLow, 0)) = lim.wot_low_offset_mps2 + lim.wot_low_slope_1ps * v0;
  b(InputRow(n, kRowWotHigh, 0)) = lim.wot_high_offset_mps2 + lim.wot_high_slope_1ps * v0;
  for (int j = 0; j < kNumSlacks; ++j) b(SlackRow(n, j)) = 0.0;
}

core::SolveStatus AvMpc::Solve(const ControllerInput& in) {
  plan_.solve_time_ms = in.now_ms;
  plan_.position_m = in.position_m;
  plan_.speed_mps = std::max(in.speed_mps, 0.0);
  plan_.accel_mps2 = in.accel_mps2;
  plan_.horizon_steps = n_;
  plan_.has_leader_input = in.leader.has_value();
  plan_.leader_accel_mps2 = in.leader ? in.leader->accel_mps2 : 0.0;
  has_plan_ = true;
  plan_.iterate_rejected = false;
  plan_.qp_max_violation = 0.0;
  const bool finite = std::isfinite(in.position_m) && std::isfinite(in.speed_mps) &&
                      std::isfinite(in.accel_mps2) && std::isfinite(in.speed_limit_mps) &&
                      (!in.leader || (std::isfinite(in.leader->gap_m) &&
                                      std::isfinite(in.leader->speed_mps) &&
                                      std::isfinite(in.leader->accel_mps2)));
  if (!finite) {
    plan_.status = core::SolveStatus::kInvalidInput;
    plan_.light = {};
    plan_.real_leader = false;
    plan_.stop_sign_bound = false;
  } else {
    BuildQp(in);
    const QpSolution& sol = solver_.Solve(problem_, options_.qp);
    plan_.status = sol.status;
    plan_.qp_iterations = sol.iterations;
    plan_.qp_max_violation = sol.max_violation;
    // An iterate at the iteration cap is usable only if it (nearly) meets the constraints.
    plan_.iterate_rejected = sol.status == core::SolveStatus::kMaxIterations &&
                             !(sol.max_violation <= options_.max_iterate_violation);
    if (plan_.iterate_rejected) plan_.status = core::SolveStatus::kNumericalError;
    plan_.cost = sol.objective + tracking_constant_;
    for (int k = 0; k < n_; ++k) plan_.input_mps2[k] = sol.x(kInput + k);
    plan_.slack_position_m = sol.x(n_ + kSlackPosition);
    plan_.slack_min_speed_mps = sol.x(n_ + kSlackMinSpeed);
    plan_.slack_max_speed_mps = sol.x(n_ + kSlackMaxSpeed);
  }
  if (!core::IsUsable(plan_.status)) {
    for (int k = 0; k < n_; ++k) plan_.input_mps2[k] = options_.fallback_accel_mps2;
  }
  // Mode: stopping when a stationary bound (light or stop sign) is tighter than the leader's at
  // the end of the horizon.
  const double stationary_m = plan_.bound_position_m[n_ - 1];
  const bool stationary = (plan_.light.stop || plan_.stop_sign_bound) &&
                          stationary_m < plan_.lead_position_m[n_ - 1] - options_.min_gap_m;
  if (stationary || (plan_.light.stop && !plan_.real_leader)) {
    plan_.mode = DrivingMode::kStopping;
  } else if (plan_.real_leader) {
    plan_.mode = DrivingMode::kCarFollowing;
  } else {
    plan_.mode = DrivingMode::kFreeFlow;
  }
  if (!core::IsUsable(plan_.status)) plan_.mode = DrivingMode::kStopping;
  return plan_.status;
}

ControllerOutput AvMpc::Step(const ControllerInput& in, core::SimTimeMs step_ms) {
  const core::SimTimeMs control_ms = options_.control_step_ms;
  const core::SimTimeMs elapsed_ms = in.now_ms - plan_.solve_time_ms;
  bool resolve = !has_plan_ || elapsed_ms < 0 || elapsed_ms >= control_ms;
  if (!resolve && in.leader && options_.resolve_leader_accel_change_mps2 > 0.0) {
    resolve = !plan_.has_leader_input ||
              std::abs(in.leader->accel_mps2 - plan_.leader_accel_mps2) >
                  options_.resolve_leader_accel_change_mps2;
  }
  if (!resolve && options_.resolve_on_light_change && std::isfinite(in.position_m)) {
    const LightDecision now = EvaluateLightRule(in, dt_s_, options_.lights);
    resolve = now.stop != plan_.light.stop || now.signal_index != plan_.light.signal_index;
  }
  if (resolve) (void)Solve(in);

  ControllerOutput out;
  out.status = plan_.status;
  out.mode = plan_.mode;
  const double v = std::isfinite(in.speed_mps) ? std::max(in.speed_mps, 0.0) : 0.0;
  const double step_s = core::ToSeconds(std::max<core::SimTimeMs>(step_ms, 1));

  // Play the plan back: u_k held over control step k; the acceleration over this sim step is the
  // planned lag response, (v(t + dt) - v(t)) / dt from the state at the solve.
  const core::SimTimeMs since_ms = std::max<core::SimTimeMs>(in.now_ms - plan_.solve_time_ms, 0);
  const int k = static_cast<int>(std::min<core::SimTimeMs>(since_ms / control_ms, n_ - 1));
  const double tau = options_.lag_time_constant_s;
  VehicleState x{0.0, plan_.speed_mps, plan_.accel_mps2};
  for (int j = 0; j < k; ++j) x = PropagateLag(x, plan_.input_mps2[j], dt_s_, tau);
  const double into_s = core::ToSeconds(since_ms - k * control_ms);
  const double u = plan_.input_mps2[k];
  const VehicleState x1 = PropagateLag(x, u, into_s, tau);
  const VehicleState x2 = PropagateLag(x1, u, step_s, tau);
  double accel = (x2.speed_mps - x1.speed_mps) / step_s;
  double command = u;
  if (!std::isfinite(accel)) accel = options_.fallback_accel_mps2;

  // Reactive rule, every sim step: red line within one control step -> brake at -2 m/s^2.
  const LightDecision light = std::isfinite(in.position_m)
                                  ? EvaluateLightRule(in, dt_s_, options_.lights)
                                  : LightDecision{};
  if (light.brake_now) {
    accel = std::min(accel, options_.lights.close_brake_accel_mps2);
    command = std::min(command, options_.lights.close_brake_accel_mps2);
    out.mode = DrivingMode::kStopping;
  }
  command = options_.limits.Clamp(command, v);
  accel = options_.limits.Clamp(accel, v);
  accel = std::max(accel, -v / step_s);  // never ask a kinematic host for a negative speed
  out.accel_mps2 = accel;
  out.command_mps2 = command;
  return out;
}

}  // namespace ecovil::control
