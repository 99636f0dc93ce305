#pragma once
// The Ipopt TNLP behind reference/transcription.h. Exposed (as an implementation header) so that
// the tests can evaluate the hand-coded derivatives against finite differences; use
// SolveTranscription.

#include <IpTNLP.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "reference/transcription.h"

namespace ecovil::reference::detail {

using Ipopt::Index;
using Ipopt::Number;

inline constexpr double kIpoptInf = 2e19;               // Ipopt treats |bound| >= 1e19 as "none"
inline constexpr double kMinIntervalDuration_s = 1e-3;  // guard: keeps every h_b > 0 (xi near 0)

inline double ToIpoptBound(double b) {
  if (b == kUnbounded) return kIpoptInf;
  if (b == -kUnbounded) return -kIpoptInf;
  return b;
}

// Local variables of one interval k (nodes k, k+1, in segment b): the two boundary times of its
// segment and the node states. Index into the 8-vector used for Jacobian rows and Hessian blocks.
enum Local : int { kTa = 0, kTb, kS0, kV0, kU0, kS1, kV1, kU1, kNumLocal };

// Structurally non-zero (a, b) pairs of the Lagrangian Hessian of one interval (a <= b).
inline constexpr std::array<std::pair<int, int>, 12> kHessPairs{{{kTa, kTa},
                                                                 {kTa, kTb},
                                                                 {kTb, kTb},
                                                                 {kTa, kV0},
                                                                 {kTb, kV0},
                                                                 {kTa, kU0},
                                                                 {kTb, kU0},
                                                                 {kTa, kU1},
                                                                 {kTb, kU1},
                                                                 {kU0, kU0},
                                                                 {kU0, kU1},
                                                                 {kU1, kU1}}};

// Extra (a, b) pairs of one interval's Hessian when a running cost L(v, u) is present (trapezoidal
// term h (L_k + L_k+1) / 2: second derivatives in (v, u) at both nodes and their products with h).
inline constexpr std::array<std::pair<int, int>, 10> kRunningCostPairs{{{kV0, kV0},
                                                                        {kV0, kU0},
                                                                        {kU0, kU0},
                                                                        {kV1, kV1},
                                                                        {kV1, kU1},
                                                                        {kU1, kU1},
                                                                        {kTa, kV1},
                                                                        {kTb, kV1},
                                                                        {kTa, kV0},
                                                                        {kTb, kV0}}};

// Decision-variable layout:
//   x[kTimeOffset + b]          T_b, b = 0..S                  (boundary times)
//   x[node_offset_ + 3 k + 0]   s_k, k = 0..M-1, M = S K + 1   (position)
//   x[node_offset_ + 3 k + 1]   v_k                            (speed)
//   x[node_offset_ + 3 k + 2]   u_k                            (acceleration, linear between nodes)
// Constraint layout:
//   g[2 k + 0] = v_{k+1} - v_k - h (u_k + u_{k+1}) / 2                       = 0   (k = 0..M-2)
//   g[2 k + 1] = s_{k+1} - s_k - h v_k - h^2 (2 u_k + u_{k+1}) / 6           = 0
//   then one row T_b - T_{b-1} >= min_duration per segment with a free end   (duration rows)
//   then, optionally, s_{M-1} + c v_{M-1} = rhs                              (terminal line)
// Objective: sum_k h (u_k^2 + u_k u_{k+1} + u_{k+1}^2) / 6  = integral of u^2/2 (E5, E11).
class DoubleIntegratorNlp final : public Ipopt::TNLP {
 public:
  DoubleIntegratorNlp(const TranscriptionProblem& p, int k, TranscriptionResult* out)
      : p_(p), k_(k), s_(static_cast<int>(p.time_lo_s.size()) - 1), out_(out) {
    m_nodes_ = s_ * k_ + 1;
    node_offset_ = s_ + 1;
    n_ = node_offset_ + 3 * m_nodes_;
    for (int b = 1; b <= s_; ++b) {
      if (!IsFixedTime(b - 1) || !IsFixedTime(b)) duration_rows_.push_back(b);
    }
    m_ = 2 * (m_nodes_ - 1) + static_cast<int>(duration_rows_.size()) + (p_.terminal_line ? 1 : 0);
    BuildHessianStructure();
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = 2 * kNumLocal * (m_nodes_ - 1) + 2 * static_cast<int>(duration_rows_.size()) +
                (p_.terminal_line ? 2 : 0);
    nnz_h_lag = static_cast<Index>(hess_rows_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    for (int b = 0; b <= s_; ++b) {
      x_l[b] = p_.time_lo_s[b];
      x_u[b] = p_.time_hi_s[b];
    }
    for (int k = 0; k < m_nodes_; ++k) {
      const int i = node_offset_ + 3 * k;
      x_l[i] = -kIpoptInf;
      x_u[i] = kIpoptInf;
      x_l[i + 1] = ToIpoptBound(p_.speed_min_mps);
      x_u[i + 1] = ToIpoptBound(p_.speed_max_mps);
      x_l[i + 2] = ToIpoptBound(p_.accel_min_mps2);
      x_u[i + 2] = ToIpoptBound(p_.accel_max_mps2);
    }
    // Fixed node values (Ipopt turns equal bounds into parameters).
    for (int b = 0; b <= s_; ++b) {
      if (std::isfinite(p_.position_m[b])) {
        const int i = SIndex(b * k_);
        x_l[i] = x_u[i] = p_.position_m[b];
      }
    }
    x_l[VIndex(0)] = x_u[VIndex(0)] = p_.v0_mps;
    if (p_.fixed_final_speed)
      x_l[VIndex(m_nodes_ - 1)] = x_u[VIndex(m_nodes_ - 1)] = p_.final_speed_mps;

    int row = 0;
    for (; row < 2 * (m_nodes_ - 1); ++row) g_l[row] = g_u[row] = 0.0;
    for (int b : duration_rows_) {
      g_l[row] = MinDuration(b);
      g_u[row] = kIpoptInf;
      ++row;
    }
    if (p_.terminal_line) g_l[row] = g_u[row] = p_.terminal_rhs_m;
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    for (int b = 0; b <= s_; ++b)
      x[b] = std::clamp(p_.time_guess_s[b], p_.time_lo_s[b], p_.time_hi_s[b]);
    // Constant speed on each segment between the guessed boundary positions, u = 0.
    for (int b = 1; b <= s_; ++b) {
      const double dt = std::max(x[b] - x[b - 1], kMinIntervalDuration_s);
      const double ds = p_.position_guess_m[b] - p_.position_guess_m[b - 1];
      for (int j = (b == 1 ? 0 : 1); j <= k_; ++j) {
        const int node = (b - 1) * k_ + j;
        x[SIndex(node)] = p_.position_guess_m[b - 1] + ds * j / k_;
        x[VIndex(node)] = ds / dt;
        x[UIndex(node)] = 0.0;
      }
    }
    x[VIndex(0)] = p_.v0_mps;
    if (!p_.node_guess_v_mps.empty()) {
      for (int node = 0; node < m_nodes_; ++node) {
        x[SIndex(node)] = p_.node_guess_s_m[node];
        x[VIndex(node)] = p_.node_guess_v_mps[node];
        x[UIndex(node)] = p_.node_guess_u_mps2[node];
      }
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = 0.0;
    for (int k = 0; k + 1 < m_nodes_; ++k) {
      const double h = IntervalDuration(x, k);
      const double u0 = x[UIndex(k)], u1 = x[UIndex(k + 1)];
      obj += p_.u2_weight * h * (u0 * u0 + u0 * u1 + u1 * u1) / 6.0;
    }
    if (p_.running_cost) {
      // Trapezoidal rule: sum_k h (L_k + L_k+1) / 2.
      for (int k = 0; k + 1 < m_nodes_; ++k) {
        const double h = IntervalDuration(x, k);
        const double l0 = p_.running_cost(x[VIndex(k)], x[UIndex(k)], nullptr, nullptr);
        const double l1 = p_.running_cost(x[VIndex(k + 1)], x[UIndex(k + 1)], nullptr, nullptr);
        obj += 0.5 * h * (l0 + l1);
      }
    }
    return std::isfinite(obj);
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    std::fill(grad, grad + n_, 0.0);
    for (int k = 0; k + 1 < m_nodes_; ++k) {
      const int b = SegmentOf(k);
      const double h = IntervalDuration(x, k);
      const double u0 = x[UIndex(k)], u1 = x[UIndex(k + 1)];
      const double q = u0 * u0 + u0 * u1 + u1 * u1;
      const double w = p_.u2_weight;
      grad[b - 1] += -w * q / (6.0 * k_);  // dh/dT_{b-1} = -1/K
      grad[b] += w * q / (6.0 * k_);       // dh/dT_b = +1/K
      grad[UIndex(k)] += w * h * (2.0 * u0 + u1) / 6.0;
      grad[UIndex(k + 1)] += w * h * (u0 + 2.0 * u1) / 6.0;
    }
    if (p_.running_cost) {
      for (int k = 0; k + 1 < m_nodes_; ++k) {
        const int b = SegmentOf(k);
        const double h = IntervalDuration(x, k);
        double dv0 = 0.0, du0 = 0.0, dv1 = 0.0, du1 = 0.0;
        const double l0 = p_.running_cost(x[VIndex(k)], x[UIndex(k)], &dv0, &du0);
        const double l1 = p_.running_cost(x[VIndex(k + 1)], x[UIndex(k + 1)], &dv1, &du1);
        grad[b - 1] += -0.5 * (l0 + l1) / k_;
        grad[b] += 0.5 * (l0 + l1) / k_;
        grad[VIndex(k)] += 0.5 * h * dv0;
        grad[UIndex(k)] += 0.5 * h * du0;
        grad[VIndex(k + 1)] += 0.5 * h * dv1;
        grad[UIndex(k + 1)] += 0.5 * h * du1;
      }
    }
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    for (int k = 0; k + 1 < m_nodes_; ++k) {
      const double h = IntervalDuration(x, k);
      const double s0 = x[SIndex(k)], v0 = x[VIndex(k)], u0 = x[UIndex(k)];
      const double s1 = x[SIndex(k + 1)], v1 = x[VIndex(k + 1)], u1 = x[UIndex(k + 1)];
      g[2 * k] = v1 - v0 - h * (u0 + u1) / 2.0;
      g[2 * k + 1] = s1 - s0 - h * v0 - h * h * (2.0 * u0 + u1) / 6.0;
    }
    int row = 2 * (m_nodes_ - 1);
    for (int b : duration_rows_) g[row++] = x[b] - x[b - 1];
    if (p_.terminal_line) {
      g[row] = x[SIndex(m_nodes_ - 1)] + p_.terminal_speed_coeff_s * x[VIndex(m_nodes_ - 1)];
    }
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* i_row, Index* j_col,
                  Number* values) override {
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k + 1 < m_nodes_; ++k) {
        const auto loc = LocalIndices(k);
        for (int r = 0; r < 2; ++r) {
          for (int a = 0; a < kNumLocal; ++a) {
            i_row[e] = 2 * k + r;
            j_col[e] = loc[a];
            ++e;
          }
        }
      }
      int row = 2 * (m_nodes_ - 1);
      for (int b : duration_rows_) {
        i_row[e] = row;
        j_col[e++] = b - 1;
        i_row[e] = row;
        j_col[e++] = b;
        ++row;
      }
      if (p_.terminal_line) {
        i_row[e] = row;
        j_col[e++] = SIndex(m_nodes_ - 1);
        i_row[e] = row;
        j_col[e++] = VIndex(m_nodes_ - 1);
      }
      return true;
    }
    const double inv_k = 1.0 / k_;
    for (int k = 0; k + 1 < m_nodes_; ++k) {
      const double h = IntervalDuration(x, k);
      const double v0 = x[VIndex(k)], u0 = x[UIndex(k)], u1 = x[UIndex(k + 1)];
      // Row g_v: d/d(Ta, Tb, s0, v0, u0, s1, v1, u1); dh/dTa = -1/K, dh/dTb = 1/K.
      const double dgv_dh = -(u0 + u1) / 2.0;
      const std::array<double, kNumLocal> gv{
          -dgv_dh * inv_k, dgv_dh * inv_k, 0.0, -1.0, -h / 2.0, 0.0, 1.0, -h / 2.0};
      // Row g_s: dg/dh = -v0 - h (2 u0 + u1) / 3.
      const double dgs_dh = -v0 - h * (2.0 * u0 + u1) / 3.0;
      const std::array<double, kNumLocal> gs{
          -dgs_dh * inv_k, dgs_dh * inv_k, -1.0, -h, -h * h / 3.0, 1.0, 0.0, -h * h / 6.0};
      for (int a = 0; a < kNumLocal; ++a) values[e++] = gv[a];
      for (int a = 0; a < kNumLocal; ++a) values[e++] = gs[a];
    }
    for (std::size_t r = 0; r < duration_rows_.size(); ++r) {
      values[e++] = -1.0;
      values[e++] = 1.0;
    }
    if (p_.terminal_line) {
      values[e++] = 1.0;
      values[e++] = p_.terminal_speed_coeff_s;
    }
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* i_row, Index* j_col, Number* values) override {
    if (values == nullptr) {
      std::copy(hess_rows_.begin(), hess_rows_.end(), i_row);
      std::copy(hess_cols_.begin(), hess_cols_.end(), j_col);
      return true;
    }
    std::fill(values, values + hess_rows_.size(), 0.0);
    const std::array<double, 2> e{-1.0 / k_, 1.0 / k_};  // dh/dTa, dh/dTb
    for (int k = 0; k + 1 < m_nodes_; ++k) {
      const double h = IntervalDuration(x, k);
      const double u0 = x[UIndex(k)], u1 = x[UIndex(k + 1)];
      const double w0 = 2.0 * u0 + u1, w1 = u0 + 2.0 * u1;
      const double sig = obj_factor * p_.u2_weight, lv = lambda[2 * k], ls = lambda[2 * k + 1];
      std::array<double, kHessPairs.size()> hv{};
      // (T, T): only g_s is non-linear in h: d2 g_s / dh2 = -(2 u0 + u1) / 3.
      hv[0] = -ls * e[0] * e[0] * w0 / 3.0;
      hv[1] = -ls * e[0] * e[1] * w0 / 3.0;
      hv[2] = -ls * e[1] * e[1] * w0 / 3.0;
      // (T, v0): d2 g_s / dh dv0 = -1.
      hv[3] = -ls * e[0];
      hv[4] = -ls * e[1];
      // (T, u0): f: (2u0+u1)/6, g_v: -1/2, g_s: -2h/3 (times dh/dT).
      hv[5] = e[0] * (sig * w0 / 6.0 - lv / 2.0 - ls * 2.0 * h / 3.0);
      hv[6] = e[1] * (sig * w0 / 6.0 - lv / 2.0 - ls * 2.0 * h / 3.0);
      // (T, u1): f: (u0+2u1)/6, g_v: -1/2, g_s: -h/3.
      hv[7] = e[0] * (sig * w1 / 6.0 - lv / 2.0 - ls * h / 3.0);
      hv[8] = e[1] * (sig * w1 / 6.0 - lv / 2.0 - ls * h / 3.0);
      // (u, u): only the objective.
      hv[9] = sig * h / 3.0;
      hv[10] = sig * h / 6.0;
      hv[11] = sig * h / 3.0;
      const int base = k * static_cast<int>(kHessPairs.size());
      for (std::size_t q = 0; q < kHessPairs.size(); ++q) values[hess_slot_[base + q]] += hv[q];
    }
    if (p_.running_cost) {
      // h (L_k + L_k+1) / 2 with h = (T_b - T_a) / K: second derivatives of L by central
      // differences.
      const int base0 = (m_nodes_ - 1) * static_cast<int>(kHessPairs.size());
      for (int k = 0; k + 1 < m_nodes_; ++k) {
        const double h = IntervalDuration(x, k);
        std::array<double, 5> d0 = RunningCostDerivatives(x[VIndex(k)], x[UIndex(k)]);
        std::array<double, 5> d1 = RunningCostDerivatives(x[VIndex(k + 1)], x[UIndex(k + 1)]);
        const double w = 0.5 * obj_factor;
        const std::array<double, kRunningCostPairs.size()> hv{
            w * h * d0[2], w * h * d0[3],    w * h * d0[4],    w * h * d1[2],    w * h * d1[3],
            w * h * d1[4], w * e[0] * d1[0], w * e[1] * d1[0], w * e[0] * d0[0], w * e[1] * d0[0]};
        // (T, u) products: add to the existing (T, u0) / (T, u1) entries.
        values[hess_slot_[k * static_cast<int>(kHessPairs.size()) + 5]] += w * e[0] * d0[1];
        values[hess_slot_[k * static_cast<int>(kHessPairs.size()) + 6]] += w * e[1] * d0[1];
        values[hess_slot_[k * static_cast<int>(kHessPairs.size()) + 7]] += w * e[0] * d1[1];
        values[hess_slot_[k * static_cast<int>(kHessPairs.size()) + 8]] += w * e[1] * d1[1];
        const int base = base0 + k * static_cast<int>(kRunningCostPairs.size());
        for (std::size_t q = 0; q < kRunningCostPairs.size(); ++q)
          values[hess_slot_[base + q]] += hv[q];
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*, const Number*,
                         Index, const Number*, const Number*, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    out_->cost = obj_value;
    out_->boundary_time_s.assign(x, x + s_ + 1);
    out_->time_s.resize(m_nodes_);
    out_->position_m.resize(m_nodes_);
    out_->speed_mps.resize(m_nodes_);
    out_->accel_mps2.resize(m_nodes_);
    for (int node = 0; node < m_nodes_; ++node) {
      const int b = node == m_nodes_ - 1 ? s_ : node / k_ + 1;
      const int j = node - (b - 1) * k_;
      out_->time_s[node] = x[b - 1] + (x[b] - x[b - 1]) * j / k_;
      out_->position_m[node] = x[SIndex(node)];
      out_->speed_mps[node] = x[VIndex(node)];
      out_->accel_mps2[node] = x[UIndex(node)];
    }
  }

 private:
  bool IsFixedTime(int b) const { return p_.time_lo_s[b] == p_.time_hi_s[b]; }
  double MinDuration(int b) const {
    return std::max(p_.min_duration_s[b - 1], kMinIntervalDuration_s);
  }
  int SIndex(int node) const { return node_offset_ + 3 * node; }
  int VIndex(int node) const { return node_offset_ + 3 * node + 1; }
  int UIndex(int node) const { return node_offset_ + 3 * node + 2; }
  int SegmentOf(int interval) const { return interval / k_ + 1; }  // 1..S
  double IntervalDuration(const Number* x, int interval) const {
    const int b = SegmentOf(interval);
    return (x[b] - x[b - 1]) / k_;
  }
  std::array<int, kNumLocal> LocalIndices(int k) const {
    const int b = SegmentOf(k);
    return {b - 1, b, SIndex(k), VIndex(k), UIndex(k), SIndex(k + 1), VIndex(k + 1), UIndex(k + 1)};
  }

  // Lower-triangular sparsity of the Lagrangian Hessian, duplicates merged; hess_slot_ maps each
  // (interval, pair) to its entry.
  void BuildHessianStructure() {
    std::map<std::pair<int, int>, int> slots;
    hess_slot_.reserve(static_cast<std::size_t>(m_nodes_) *
                       (kHessPairs.size() + kRunningCostPairs.size()));
    auto add = [&](int k, int a, int b) {
      const auto loc = LocalIndices(k);
      const int r = std::max(loc[a], loc[b]), c = std::min(loc[a], loc[b]);
      auto [it, inserted] = slots.try_emplace({r, c}, static_cast<int>(hess_rows_.size()));
      if (inserted) {
        hess_rows_.push_back(r);
        hess_cols_.push_back(c);
      }
      hess_slot_.push_back(it->second);
    };
    for (int k = 0; k + 1 < m_nodes_; ++k)
      for (const auto& [a, b] : kHessPairs) add(k, a, b);
    if (p_.running_cost) {
      for (int k = 0; k + 1 < m_nodes_; ++k)
        for (const auto& [a, b] : kRunningCostPairs) add(k, a, b);
    }
  }

  // L_v, L_u (from the callback) and L_vv, L_vu, L_uu by central differences of L_v, L_u.
  std::array<double, 5> RunningCostDerivatives(double v, double u) const {
    constexpr double kStep = 1e-5;
    double lv = 0.0, lu = 0.0, lvp = 0.0, lup = 0.0, lvm = 0.0, lum = 0.0, lvp2 = 0.0, lup2 = 0.0,
           lvm2 = 0.0, lum2 = 0.0;
    p_.running_cost(v, u, &lv, &lu);
    p_.running_cost(v + kStep, u, &lvp, &lup);
    p_.running_cost(v - kStep, u, &lvm, &lum);
    p_.running_cost(v, u + kStep, &lvp2, &lup2);
    p_.running_cost(v, u - kStep, &lvm2, &lum2);
    const double lvv = (lvp - lvm) / (2 * kStep), luu = (lup2 - lum2) / (2 * kStep);
    const double lvu = 0.5 * ((lup - lum) / (2 * kStep) + (lvp2 - lvm2) / (2 * kStep));
    return {lv, lu, lvv, lvu, luu};
  }

  const TranscriptionProblem& p_;
  int k_;
  int s_;
  TranscriptionResult* out_;
  int m_nodes_ = 0;
  int node_offset_ = 0;
  int n_ = 0;
  int m_ = 0;
  std::vector<int> duration_rows_;  // boundary b of each duration row
  std::vector<int> hess_rows_, hess_cols_, hess_slot_;
};

}  // namespace ecovil::reference::detail
