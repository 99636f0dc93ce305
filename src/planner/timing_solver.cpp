#include "planner/timing_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ecovil::planner {

namespace {

using Points = std::array<double, kMaxPoints>;
using Vec = std::array<double, kMaxSignals>;                        // entering times / directions
using Mat = std::array<std::array<double, kMaxSignals>, kMaxSignals>;  // dense n x n, n <= 8

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEarlyBoundedSwitch_mps = 0.05;  // see Minimise
constexpr double kFlatDecreaseRel = 1e-12;  // predicted decrease at the level of round-off in F
constexpr double kSaturationTol = 1e-9;      // relative: v_max xi - l <= tol l counts as xi = l / v_max
constexpr double kSaturatedSlope = 1e4;      // m^2/s^4, stands for the -infinite slope off a saturation
constexpr double kSaturationGradTol = 1e-9;  // m/s^2: a pinned speed's outside gradient counts above this
constexpr int kMaxConstraints = 3 * kMaxSignals;
// First Levenberg shift of an indefinite reduced Hessian, relative to its largest diagonal entry
// (then x10 until it factors): a smaller one leaves it nearly singular, and its huge step is cut
// anyway.
constexpr double kFirstShiftRel = 1e-3;
constexpr double kInnerFlatRel = 1e-15;  // inner problem E21: predicted decrease at round-off level
constexpr double kLeaveSaturationRel = 5e-3;  // first trial step off a saturation (see Minimise)

bool Finite(double x) { return std::isfinite(x); }

double SegmentLength(const TimingProblem& p, int i) {
  return p.position_m[i] - (i == 0 ? p.s0_m : p.position_m[i - 1]);
}

// In-place Cholesky factor L (lower triangle) of the leading n x n block, with 1 / L_jj stored on
// the diagonal (the solves then only multiply); false unless positive definite.
bool Cholesky(Mat& a, int n) {
  for (int j = 0; j < n; ++j) {
    double d = a[j][j];
    for (int k = 0; k < j; ++k) d -= a[j][k] * a[j][k];
    if (!(d > 0.0)) return false;
    const double inv = 1.0 / std::sqrt(d);
    a[j][j] = inv;
    for (int i = j + 1; i < n; ++i) {
      double s = a[i][j];
      for (int k = 0; k < j; ++k) s -= a[i][k] * a[j][k];
      a[i][j] = s * inv;
    }
  }
  return true;
}

// Solves L L' x = b in place with the factor from Cholesky().
void CholeskySolve(const Mat& l, int n, Vec& b) {
  for (int i = 0; i < n; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * b[k];
    b[i] = s * l[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= l[k][i] * b[k];
    b[i] = s * l[i][i];
  }
}

// In-place LDL' factor of the leading n x n block: L (unit lower triangle) below the diagonal,
// 1 / D_jj on it. The same test (D_jj > 0 for every j) as Cholesky() with one division and no
// square root on each column's critical path; false unless positive definite.
bool LdlFactor(Mat& a, int n) {
  Vec u{};   // u_k = L_jk D_kk for the current column j
  Vec dd{};  // D_kk
  for (int j = 0; j < n; ++j) {
    double d = a[j][j];
    for (int k = 0; k < j; ++k) {
      u[k] = a[j][k] * dd[k];
      d -= a[j][k] * u[k];
    }
    if (!(d > 0.0)) return false;
    const double inv = 1.0 / d;
    dd[j] = d;
    a[j][j] = inv;
    for (int i = j + 1; i < n; ++i) {
      double s = a[i][j];
      for (int k = 0; k < j; ++k) s -= a[i][k] * u[k];
      a[i][j] = s * inv;
    }
  }
  return true;
}

// Solves L D L' x = b in place with the factor from LdlFactor().
void LdlSolve(const Mat& l, int n, Vec& b) {
  for (int i = 0; i < n; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * b[k];
    b[i] = s;
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i] * l[i][i];
    for (int k = i + 1; k < n; ++k) s -= l[k][i] * b[k];
    b[i] = s;
  }
}

// One linear constraint a^T x >= b on the entering times x = (t_ent,1..t_ent,N) (0-based index).
//   kLower i:  x_i >= b      kUpper i:  -x_i >= b (b = -upper bound)      kOrder i: x_i - x_{i-1} >= xi_min,i
enum class Kind { kLower, kUpper, kOrder };
struct Constraint {
  Kind kind = Kind::kLower;
  int i = 0;
  double b = 0.0;
};

double Dot(const Constraint& c, const Vec& x) {
  switch (c.kind) {
    case Kind::kLower: return x[c.i];
    case Kind::kUpper: return -x[c.i];
    case Kind::kOrder: return x[c.i] - x[c.i - 1];
  }
  return 0.0;
}

// Bi-level solver state; everything fixed-capacity (no heap).
class OuterSolver {
 public:
  OuterSolver(const TimingProblem& p, const TimingOptions& o) : p_(p), o_(o), n_(p.num_signals) {
    for (int i = 0; i <= n_; ++i) length_m_[i] = SegmentLength(p, i);
    for (int i = 0; i <= n_; ++i) xi_min_s_[i] = p.xi_min_s[i];
  }

  // Switches to the speed-bounded problem (E20): F_b(t) = min over the entering speeds of the sum of
  // the bounded segment costs E18. Segment caps: the segment's limit (segment 1: at least v0, the
  // given initial speed); floors 0; each entering speed in [0, lower of the two adjacent limits]; the
  // free final speed an inner variable too. A segment shorter in time than l_i / v_max,i cannot be
  // covered below its cap: those durations are excluded by raising xi_min,i to that value.
  void EnableBounds(const Points& v_start) {
    bounded_ = true;
    num_inner_ = n_ + (p_.fixed_final_speed ? 0 : 1);
    for (int i = 0; i <= n_; ++i) {
      const double v_max = SegmentLimit(i);
      seg_hi_[i] = i == 0 ? std::max(v_max, p_.v0_mps) : v_max;
      xi_min_s_[i] = std::max(p_.xi_min_s[i], length_m_[i] / seg_hi_[i]);
    }
    for (int j = 0; j < num_inner_; ++j) {
      inner_hi_[j] = j < n_ ? std::min(SegmentLimit(j), SegmentLimit(j + 1)) : SegmentLimit(n_);
      w_[j] = std::clamp(v_start[j], 0.0, inner_hi_[j]);
    }
  }
  bool bounded() const { return bounded_; }
  double SegmentLimit(int i) const { return p_.segment_v_max_mps[i] > 0.0 ? p_.segment_v_max_mps[i] : p_.v_max_mps; }
  double SegmentCap(int i) const { return seg_hi_[i]; }

  // Durations from entering times.
  void Durations(const Vec& x, Points& xi) const {
    double prev = p_.t0_s;
    for (int i = 0; i < n_; ++i) {
      xi[i] = x[i] - prev;
      prev = x[i];
    }
    xi[n_] = p_.t_final_s - prev;
  }

  // F(x) (E9 objective, no penalty) if f, the envelope gradient if grad, and the speeds.
  bool EvalCost(const Vec& x, double* f, Vec* grad, Points& v) const {
    Points xi{};
    Durations(x, xi);
    if (bounded_) return EvalBounded(xi, f, grad, v);
    if (!o_.legacy_solver && free_cache_valid_ && xi == free_cache_xi_) {
      // The accepted line-search point is evaluated again for the derivatives, and the hand-over
      // test evaluates the point the derivatives were taken at: E8 is a function of xi alone.
      v = free_cache_v_;
      if (f) {
        *f = free_cache_f_;
        if (!Finite(*f)) return false;
      }
      return FreeGradient(xi, v, grad);
    }
    free_cache_valid_ = false;
    if (SolveEnteringSpeeds(p_, xi, v) != core::SolveStatus::kSolved) return false;
    if (!o_.legacy_solver) {
      free_cache_valid_ = true;
      free_cache_xi_ = xi;
      free_cache_v_ = v;
      free_cache_f_ = TotalCost(p_, xi, v);
    }
    if (f) {
      *f = !o_.legacy_solver ? free_cache_f_ : TotalCost(p_, xi, v);
      if (!Finite(*f)) return false;
    }
    return FreeGradient(xi, v, grad);
  }

  // Unconstrained stage: the envelope gradient at durations xi and E8 speeds v (always true).
  bool FreeGradient(const Points& xi, const Points& v, Vec* grad) const {
    if (grad) {
      // dF/dt_ent,i = dJ_i/dxi_i - dJ_{i+1}/dxi_{i+1} at fixed v* (envelope theorem, E9).
      Points dj{};
      for (int i = 0; i <= n_; ++i) {
        const double va = i == 0 ? p_.v0_mps : v[i - 1];
        dj[i] = SegmentCostDurationDerivative(length_m_[i], xi[i], va, v[i]);
      }
      for (int i = 0; i < n_; ++i) (*grad)[i] = dj[i] - dj[i + 1];
    }
    return true;
  }

  // Closed-form speed range of every segment (E6 extremes; E16 in the bounded stage) and the largest
  // violation of 0 <= v <= v_max (segment 1: v_max or the given initial speed, whichever is higher).
  double SpeedRanges(const Vec& x, const Points& v, Points* v_lo, Points* v_hi) const {
    Points xi{};
    Durations(x, xi);
    double violation = 0.0;
    for (int i = 0; i <= n_; ++i) {
      const double va = i == 0 ? p_.v0_mps : v[i - 1];
      const SpeedRange range =
          bounded_ ? SegmentSpeedRange(MakeBoundedSegment(length_m_[i], xi[i], va, v[i], 0.0, seg_hi_[i]))
                   : SegmentSpeedRange(length_m_[i], xi[i], va, v[i]);
      const double hi_true = i == 0 ? std::max(SegmentLimit(i), p_.v0_mps) : SegmentLimit(i);
      violation = std::max({violation, range.max_mps - hi_true, -range.min_mps});
      if (v_lo) (*v_lo)[i] = range.min_mps;
      if (v_hi) (*v_hi)[i] = range.max_mps;
    }
    return violation;
  }

  // Objective only (line search).
  bool Value(const Vec& x, double& f) const {
    Points v{};
    return EvalCost(x, &f, nullptr, v) && Finite(f);
  }

  // Objective, envelope gradient and exact Hessian (E22, implicit differentiation; in the
  // unconstrained stage with the E7 terms at the E8 speeds and no variable on a bound).
  bool Derivatives(const Vec& x, double& f, Vec& grad, Mat& hess) const {
    Points v{};
    if (!EvalCost(x, &f, &grad, v)) return false;
    if (bounded_) {
      // Keep the inner minimiser's sensitivity to the durations (dw/dxi = -M^-1 B, E22): the inner
      // solves of the line search start from its first-order prediction.
      predictor_valid_ =
          ImplicitHessian(terms_, fixed_, num_inner_, hess, &predictor_slope_) && Finite(f);
      if (predictor_valid_) {
        Durations(x, predictor_xi_);
        predictor_w_ = w_;
      }
      return predictor_valid_;
    }
    Points xi{};
    Durations(x, xi);
    std::array<SegmentCostTerms, kMaxPoints> t{};
    for (int i = 0; i <= n_; ++i) t[i] = FreeSegmentCost(length_m_[i], xi[i], i == 0 ? p_.v0_mps : v[i - 1], v[i]);
    const std::array<bool, kMaxPoints> none{};
    return ImplicitHessian(t, none, n_ + (p_.fixed_final_speed ? 0 : 1), hess) && Finite(f);
  }

  // ---- Speed-bounded problem (E20-E22, docs/planner-bounds.md) ------------------------------------

  // Segment i's va, vb for inner variables w (w_j = v_{j+1}; w_N = free final speed).
  double StartSpeed(int i, const Points& w) const { return i == 0 ? p_.v0_mps : w[i - 1]; }
  double EndSpeed(int i, const Points& w) const {
    return i < n_ ? w[i] : (p_.fixed_final_speed ? p_.final_speed_mps : w[n_]);
  }

  // E18/E19 terms of every segment at durations xi and inner speeds w; false if one is infeasible.
  bool SegmentTerms(const Points& xi, const Points& w, std::array<SegmentCostTerms, kMaxPoints>& t,
                    double& f) const {
    f = 0.0;
    for (int i = 0; i <= n_; ++i) {
      BoundedSegmentCost(length_m_[i], xi[i], StartSpeed(i, w), EndSpeed(i, w), 0.0, seg_hi_[i],
                         t[i]);
      if (!t[i].feasible) return false;
      f += t[i].cost;
    }
    return Finite(f);
  }

  // Inner gradient and tridiagonal Hessian of Phi(w) = sum_i J_i(xi_i, v_i-1, v_i) (E21), with the
  // bound-active variables (at 0 pushing down, at their limit pushing up) flagged.
  void InnerModel(const std::array<SegmentCostTerms, kMaxPoints>& t, const Points& w, Points& g, Points& diag,
                  Points& off, std::array<bool, kMaxPoints>& fixed) const {
    const int m = num_inner_;
    for (int j = 0; j < m; ++j) {
      g[j] = t[j].d_vb + (j < n_ ? t[j + 1].d_va : 0.0);
      diag[j] = t[j].d_vb_vb + (j < n_ ? t[j + 1].d_va_va : 0.0);
      off[j] = j + 1 < m ? t[j + 1].d_va_vb : 0.0;  // H[j][j+1]
      fixed[j] = lo_[j] >= hi_[j] || (w[j] <= lo_[j] && g[j] >= 0.0) || (w[j] >= hi_[j] && g[j] <= 0.0);
      diag[j] += CuspRelief(t[j], t[j].root_b, g[j]) +
                 (j < n_ ? CuspRelief(t[j + 1], t[j + 1].root_a, g[j]) : 0.0);
    }
  }

  // Near a cusp (a boundary speed at the flat arc's bound, sqrt(a) -> 0) the exact curvature term
  // K / (3 D sqrt(a)) (E19) is unbounded, and Newton leaves the bound only by about sqrt(a) per
  // step. Where the gradient g pushes the speed off the bound, the Newton direction evaluates that
  // term at sqrt(a) >= |g| / (4 cusp) instead: from a = 0 its step is then the minimiser of the
  // model
  // -|g| a + (4/9) (K / D) a^1.5. Near the inner optimum g -> 0 and the exact curvature is used.
  // Returns the change of the curvature (<= 0).
  static double CuspRelief(const SegmentCostTerms& t, double root, double g) {
    if (t.bound == 0 || !(t.cusp > 0.0) || !(t.bound * g > 0.0)) return 0.0;
    const double relieved = std::abs(g) / (4.0 * t.cusp);
    const double floored = std::max(root, kCuspRootFloor);
    return relieved > floored ? t.cusp / relieved - t.cusp / floored : 0.0;
  }

  // Thomas factorisation of the reduced tridiagonal matrix (fixed rows replaced by the identity):
  // diag becomes the reciprocal pivots 1 / d_j and off[j] the elimination ratio off[j] / d_j, so
  // the solves only multiply. False if a pivot is not positive (Phi is convex, so only round-off
  // can cause that).
  static bool FactorTridiagonal(Points& diag, Points& off, const std::array<bool, kMaxPoints>& fixed, int m) {
    for (int j = 0; j < m; ++j) {
      if (fixed[j]) {
        diag[j] = 1.0;
        off[j] = 0.0;
        if (j > 0) off[j - 1] = 0.0;
      }
    }
    for (int j = 0; j < m; ++j) {
      double pivot = diag[j];
      if (j > 0)
        pivot -= off[j - 1] * off[j - 1] * diag[j - 1];  // off[j-1]^2 / d_j-1 (diag[j-1] = 1/d_j-1)
      if (!(pivot > 0.0) || !Finite(pivot)) return false;
      diag[j] = 1.0 / pivot;
    }
    for (int j = 0; j + 1 < m; ++j) off[j] *= diag[j];
    return true;
  }
  // Solves with the factor above: forward b_j -= r_j-1 b_j-1, back b_j = b_j / d_j - r_j b_j+1.
  static void SolveTridiagonal(const Points& diag, const Points& off, Points& b, int m) {
    for (int j = 1; j < m; ++j) b[j] -= off[j - 1] * b[j - 1];
    b[m - 1] *= diag[m - 1];
    for (int j = m - 2; j >= 0; --j) b[j] = b[j] * diag[j] - off[j] * b[j + 1];
  }

  // E21: the convex inner problem min_w Phi(w) over the box 0 <= w_j <= hi_j by projected Newton
  // (tridiagonal reduced Hessian, Armijo backtracking), warm-started from w_. Leaves the minimiser in
  // w_, its terms in terms_ and the active set in fixed_.
  bool InnerSolve(const Points& xi, double& f) const {
    const int m = num_inner_;
    // Box of each inner variable for these durations. A saturated segment (xi_i = l_i / v_max,i up
    // to round-off: it can only be driven at v_max throughout) pins both its boundary speeds there.
    for (int j = 0; j < m; ++j) {
      lo_[j] = 0.0;
      hi_[j] = inner_hi_[j];
    }
    for (int i = 0; i <= n_; ++i) {
      saturated_[i] = seg_hi_[i] * xi[i] - length_m_[i] <= kSaturationTol * length_m_[i];
      if (!saturated_[i]) continue;
      const double v = seg_hi_[i];
      if (i == 0 && std::abs(p_.v0_mps - v) > kSpeedBoundTol_mps) return false;
      if (i == n_ && p_.fixed_final_speed && std::abs(p_.final_speed_mps - v) > kSpeedBoundTol_mps)
        return false;
      for (int j : {i - 1, i}) {
        if (j < 0 || j >= m) continue;
        if (v > hi_[j] + kSpeedBoundTol_mps || v < lo_[j] - kSpeedBoundTol_mps) return false;
        lo_[j] = hi_[j] = std::min(v, hi_[j]);
      }
    }
    if (predictor_valid_) {
      // First-order prediction from the last point with derivatives: w(xi) ~ w - Y (xi - xi_base).
      for (int j = 0; j < m; ++j) {
        double w = predictor_w_[j];
        for (int i = 0; i <= n_; ++i) w -= predictor_slope_[j][i] * (xi[i] - predictor_xi_[i]);
        w_[j] = w;
      }
    }
    for (int j = 0; j < m; ++j) w_[j] = std::clamp(w_[j], lo_[j], hi_[j]);
    if (!SegmentTerms(xi, w_, terms_, f)) {
      // The warm start may be infeasible for these durations (an entering speed that no longer fits
      // under the cap); restart from a cruise at each segment's mean speed.
      for (int j = 0; j < m; ++j) w_[j] = std::clamp(length_m_[j] / xi[j], lo_[j], hi_[j]);
      if (!SegmentTerms(xi, w_, terms_, f)) return false;
    }
    std::array<SegmentCostTerms, kMaxPoints>& trial = trial_;  // member: no per-call initialisation
    for (int it = 0; it < o_.inner_max_iterations; ++it) {
      Points g{}, diag{}, off{};
      InnerModel(terms_, w_, g, diag, off, fixed_);
      if (m == 0) return true;
      if (!FactorTridiagonal(diag, off, fixed_, m)) return false;
      Points d{};
      for (int j = 0; j < m; ++j) d[j] = fixed_[j] ? 0.0 : -g[j];
      SolveTridiagonal(diag, off, d, m);
      double step = 0.0, predicted = 0.0;
      for (int j = 0; j < m; ++j) {
        step = std::max(step, std::abs(d[j]));
        predicted -= g[j] * d[j];
      }
      // Converged: a negligible step, or a predicted decrease at the round-off level of Phi (the
      // step itself may then stay above the tolerance, the gradient being noise).
      if (step <= o_.inner_step_tol_mps || predicted <= kInnerFlatRel * (1.0 + std::abs(f)))
        return true;
      double alpha = 1.0;
      bool accepted = false;
      Points wt{};
      double ft = 0.0;
      for (int ls = 0; ls < 50; ++ls, alpha *= 0.5) {
        double slope = 0.0;
        for (int j = 0; j < m; ++j) {
          wt[j] = std::clamp(w_[j] + alpha * d[j], lo_[j], hi_[j]);
          slope += g[j] * (wt[j] - w_[j]);
        }
        if (SegmentTerms(xi, wt, trial, ft) && ft <= f + 1e-4 * slope + 1e-15 * std::abs(f)) {
          accepted = true;
          break;
        }
      }
      if (!accepted) return true;  // no further decrease at round-off level: converged
      double moved = 0.0;
      for (int j = 0; j < m; ++j) moved = std::max(moved, std::abs(wt[j] - w_[j]));
      for (int j = 0; j < m; ++j) w_[j] = wt[j];
      for (int i = 0; i <= n_; ++i) terms_[i] = trial[i];
      f = ft;
      if (moved <= o_.inner_step_tol_mps) {
        InnerModel(terms_, w_, g, diag, off, fixed_);
        return true;
      }
    }
    return true;  // iteration cap: the last (descending, feasible) iterate
  }

  // F_b(x), its envelope gradient (E22: dF/dt_ent,i = dJ_i/dxi_i - dJ_i+1/dxi_i+1 at the inner
  // minimiser) and the entering speeds.
  bool EvalBounded(const Points& xi, double* f, Vec* grad, Points& v) const {
    for (int i = 0; i <= n_; ++i)
      if (!(xi[i] > 0.0)) return false;
    // The accepted line-search point is evaluated again for the derivatives: reuse the inner
    // minimiser (w_, terms_, fixed_ and saturated_ still belong to the last call).
    double cost = 0.0;
    if (cache_valid_ && xi == cache_xi_) {
      cost = cache_f_;
    } else {
      cache_valid_ = false;
      if (!InnerSolve(xi, cost)) return false;
      cache_valid_ = true;
      cache_xi_ = xi;
      cache_f_ = cost;
    }
    if (f) *f = cost;
    for (int i = 0; i <= n_; ++i) v[i] = EndSpeed(i, w_);
    // Saturated segment (driven at v_max throughout, its boundary speeds pinned): if the rest of
    // the problem would lower a pinned speed (its share of the inner gradient is positive), a
    // longer duration lowers F like -sqrt(xi - l / v_max) (the speed leaves v_max at the rate that
    // balances the neighbours; docs/planner-bounds.md): a one-sided slope of -infinity, stood for
    // by a large finite value, so the outer problem leaves the saturation. Otherwise the E7 slope
    // of the constant profile (0) is exact and the saturation can be optimal.
    for (int i = 0; i <= n_; ++i) {
      if (!saturated_[i]) continue;
      const double rest_before = i >= 1 ? terms_[i - 1].d_vb : 0.0;  // w_i-1 seen by segment i - 1
      const double rest_after = i < n_ && i < num_inner_ ? terms_[i + 1].d_va : 0.0;  // w_i by segment i + 1
      if (rest_before > kSaturationGradTol || rest_after > kSaturationGradTol) terms_[i].d_xi = -kSaturatedSlope;
    }
    if (grad)
      for (int i = 0; i < n_; ++i) (*grad)[i] = terms_[i].d_xi - terms_[i + 1].d_xi;
    return true;
  }

  // Exact Hessian of F (E22) by implicit differentiation of the inner optimality condition:
  //   d2F/dxi2 = J_xixi - B' M^-1 B,   M = Phi_ww (free variables), B = d2 Phi / dw dxi,
  // then mapped to the entering times (xi_i = t_i - t_i-1). t: segment terms at the inner minimiser;
  // m inner variables (v_1..v_N, plus v_N+1 with a free end), `fixed` on a bound.
  bool ImplicitHessian(const std::array<SegmentCostTerms, kMaxPoints>& t,
                       const std::array<bool, kMaxPoints>& fixed, int m, Mat& hess,
                       std::array<Points, kMaxPoints>* sensitivity = nullptr) const {
    Points diag{}, off{};
    for (int j = 0; j < m; ++j) {
      diag[j] = t[j].d_vb_vb + (j < n_ ? t[j + 1].d_va_va : 0.0);
      off[j] = j + 1 < m ? t[j + 1].d_va_vb : 0.0;
    }
    if (m > 0 && !FactorTridiagonal(diag, off, fixed, m)) return false;
    // B[j][i] = d2 Phi / dw_j dxi_i: w_j is vb of segment j and va of segment j + 1. Column i has
    // b_va[i] at row i - 1 and b_vb[i] at row i (zero for a fixed or missing variable).
    Points b_va{}, b_vb{};
    for (int i = 0; i <= n_; ++i) {
      b_va[i] = i >= 1 && i - 1 < m && !fixed[i - 1] ? t[i].d_xi_va : 0.0;
      b_vb[i] = i < m && !fixed[i] ? t[i].d_xi_vb : 0.0;
    }
    // Y = M^-1 B (Thomas with the factor above), all columns at once: row j of Y is Y[j][0..n], so
    // the sweeps run along the rows and the columns' independent chains overlap.
    std::array<Points, kMaxPoints> local;
    std::array<Points, kMaxPoints>& y = sensitivity ? *sensitivity : local;
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i <= n_; ++i) y[j][i] = 0.0;
      if (j + 1 <= n_) y[j][j + 1] = b_va[j + 1];  // column j + 1 has b_va at row j
      y[j][j] = b_vb[j];                           // column j has b_vb at row j
    }
    for (int j = 1; j < m; ++j)
      for (int i = 0; i <= n_; ++i) y[j][i] -= off[j - 1] * y[j - 1][i];
    for (int j = m - 1; j >= 0; --j) {
      const double r = j + 1 < m ? off[j] : 0.0;
      for (int i = 0; i <= n_; ++i)
        y[j][i] = y[j][i] * diag[j] - (j + 1 < m ? r * y[j + 1][i] : 0.0);
    }
    // H_xi = J_xixi - B' Y (symmetric: the upper triangle is mirrored), then mapped to the entering
    // times: H[a][b] = H_xi[a][b] - H_xi[a+1][b] - H_xi[a][b+1] + H_xi[a+1][b+1].
    std::array<Points, kMaxPoints> hxi;
    for (int i = 0; i <= n_; ++i) {
      for (int k = i; k <= n_; ++k) {
        double h = i == k ? t[i].d_xi_xi : 0.0;
        if (i >= 1 && i - 1 < m) h -= b_va[i] * y[i - 1][k];
        if (i < m) h -= b_vb[i] * y[i][k];
        hxi[i][k] = hxi[k][i] = h;
      }
    }
    for (int a = 0; a < n_; ++a)
      for (int b = 0; b <= a; ++b)
        hess[a][b] = hess[b][a] = hxi[a][b] - hxi[a + 1][b] - hxi[a][b + 1] + hxi[a + 1][b + 1];
    return true;
  }

  // Start of the bounded stage: the cheapest of the unconstrained optimum and points on the way to
  // the strictly interior start (the unconstrained optimum may sit on or near xi_i = l_i / v_max,i,
  // where E18 is infinite or barrier-steep); false if the bounded cost is finite at none of them.
  bool MakeBoundedStart(Vec& x) {
    Points v{};
    double f0 = kInf;
    bool keep = EvalCost(x, &f0, nullptr, v);
    if (keep) {
      // Far enough from saturation (every segment at least 1 % short of l / v_max, or exactly
      // saturated, where E18 is finite): start here.
      Points xi{};
      Durations(x, xi);
      for (int i = 0; i <= n_; ++i) {
        const double margin = (seg_hi_[i] * xi[i] - length_m_[i]) / length_m_[i];
        if (margin < 0.01 && !saturated_[i]) keep = false;
      }
    }
    if (!keep) {
      Vec best = x;
      double best_f = f0;
      for (double theta : {0.1, 0.3, 0.6, 1.0}) {
        Vec xt = x;
        for (int i = 0; i < n_; ++i) xt[i] = x[i] + theta * (start_[i] - x[i]);
        double f = kInf;
        if (EvalCost(xt, &f, nullptr, v) && f < best_f) {
          best_f = f;
          best = xt;
        }
      }
      if (!Finite(best_f)) return false;
      x = best;
    }
    // Keep the unconstrained stage's working set where it is still active (the constraints are the
    // same up to the raised xi_min, which only differ with speed-limit zones).
    // A saturated segment that the problem wants to leave (slope -infinity, see EvalBounded) loses
    // the constraint that holds it there.
    EvalCost(x, &f0, nullptr, v);
    int kept = 0;
    for (int j = 0; j < num_working_; ++j) {
      const Constraint& c = constraints_[working_[j]];
      const int seg = c.kind == Kind::kOrder ? c.i : (c.kind == Kind::kLower ? 0 : n_);
      const bool leave = saturated_[seg] && terms_[seg].d_xi == -kSaturatedSlope &&
                         (c.kind == Kind::kOrder || (c.kind == Kind::kLower && c.i == 0) ||
                          (c.kind == Kind::kUpper && c.i == n_ - 1));
      if (!leave && std::abs(Dot(c, x) - c.b) <= 1e-9 * (1.0 + std::abs(c.b))) working_[kept++] = working_[j];
    }
    num_working_ = kept;
    return true;
  }

  const Points& inner_speeds() const { return w_; }

  // Builds the constraint list and the feasible start; false when the bounds cannot be met.
  bool Setup(Vec& x) {
    num_constraints_ = 0;
    const Points& xi_min = xi_min_s_;
    Points lo{}, hi{};
    for (int i = 0; i < n_; ++i) {
      lo[i] = p_.t_min_s[i];
      hi[i] = p_.t_max_s[i];
    }
    if (n_ > 0) {
      lo[0] = std::max(lo[0], p_.t0_s + xi_min[0]);
      hi[n_ - 1] = std::min(hi[n_ - 1], p_.t_final_s - xi_min[n_]);
    }
    // Smallest (forward) and largest (backward) feasible entering times.
    Points lower{}, upper{};
    for (int i = 0; i < n_; ++i) lower[i] = i == 0 ? lo[0] : std::max(lo[i], lower[i - 1] + xi_min[i]);
    for (int i = n_ - 1; i >= 0; --i)
      upper[i] = i == n_ - 1 ? hi[i] : std::min(hi[i], upper[i + 1] - xi_min[i + 1]);
    const double eps = 1e-9;
    if (n_ == 0) return p_.t_final_s - p_.t0_s >= xi_min[0] - (bounded_ ? 0.0 : eps);
    for (int i = 0; i < n_; ++i) {
      if (!(lower[i] <= upper[i] + eps)) return false;
      x[i] = 0.5 * (lower[i] + std::max(lower[i], upper[i]));
    }
    start_ = x;
    for (int i = 0; i < n_; ++i) {
      constraints_[num_constraints_++] = {Kind::kLower, i, lo[i]};
      constraints_[num_constraints_++] = {Kind::kUpper, i, -hi[i]};
      if (i > 0) constraints_[num_constraints_++] = {Kind::kOrder, i, xi_min[i]};
    }
    return true;
  }

  // Active-set Newton. Returns kSolved / kMaxIterations / kNumericalError.
  core::SolveStatus Minimise(Vec& x, int& iterations, int max_iterations) {
    if (n_ == 0) return core::SolveStatus::kSolved;
    const int n = n_;
    double f = 0.0, f_prev = kInf;
    Vec g{};
    Mat h{};
    bool fresh = false;  // f, g, h valid at x (a constraint was added or dropped without moving)
    int stalls = 0;
    for (int it = 0; it < max_iterations; ++it) {
      ++iterations;
      if (!fresh) {
        if (!Derivatives(x, f, g, h)) return core::SolveStatus::kNumericalError;
        fresh = true;
      }
      Vec d{}, lambda{};
      double d_max = WorkingSetStep(g, h, d, lambda);
      if (!Finite(d_max)) return core::SolveStatus::kNumericalError;
      int worst = -1;
      double worst_lambda = -o_.multiplier_tol;
      for (int j = 0; j < num_working_; ++j) {
        if (lambda[j] < worst_lambda) {
          worst_lambda = lambda[j];
          worst = j;
        }
      }
      // A small step alone is not convergence where E18 behaves like a barrier (D -> 0: the
      // curvature grows like 1/D^3 and Newton steps shrink like D), so the predicted decrease must
      // be negligible too.
      double predicted = 0.0;
      for (int i = 0; i < n; ++i) predicted -= g[i] * d[i];
      // Conversely, a step along a nearly flat direction may stay above step_tol_s while the
      // objective can no longer change measurably (round-off noise in g): converged as well.
      const bool flat = predicted <= kFlatDecreaseRel * (1.0 + std::abs(f));
      // Unconstrained stage with the bounds enforced: close to its optimum (predicted decrease
      // below 3 % relative) and clearly outside 0 <= v <= v_max, that optimum will not be used;
      // hand over to the bounded stage now instead of converging it.
      if (!bounded_ && o_.enforce_speed_bounds && it > 0 && predicted <= 3e-2 * (1.0 + std::abs(f))) {
        Points v{};
        if (EvalCost(x, nullptr, nullptr, v) &&
            SpeedRanges(x, v, nullptr, nullptr) > kEarlyBoundedSwitch_mps)
          return core::SolveStatus::kSolved;
      }
      if ((d_max <= o_.step_tol_s && predicted <= o_.decrease_tol * (1.0 + std::abs(f))) || flat) {
        if (worst < 0) {
          for (int i = 0; i < n; ++i) x[i] += d[i];
          return core::SolveStatus::kSolved;  // KKT point to the stated tolerance
        }
        working_[worst] = working_[--num_working_];  // drop the constraint, keep iterating
        continue;
      }
      if (worst >= 0) {
        // Early release: a constraint with a negative multiplier is dropped before stationarity if
        // the step without it moves off it into the feasible side (so it cannot block at once).
        const int dropped = working_[worst];
        working_[worst] = working_[num_working_ - 1];
        --num_working_;
        Vec d2{}, lambda2{};
        const double d2_max = WorkingSetStep(g, h, d2, lambda2);
        if (Finite(d2_max) && Dot(constraints_[dropped], d2) > 0.0) {
          d = d2;
          d_max = d2_max;
        } else {
          working_[num_working_++] = working_[worst];
          working_[worst] = dropped;
        }
      }
      // Ratio test: first blocking constraint outside the working set.
      double alpha_max = kInf;
      int blocking = -1;
      for (int c = 0; c < num_constraints_; ++c) {
        if (InWorkingSet(c)) continue;
        const double ad = Dot(constraints_[c], d);
        if (ad < -1e-14) {
          const double slack = std::max(0.0, Dot(constraints_[c], x) - constraints_[c].b);
          const double alpha = slack / -ad;
          if (alpha < alpha_max) {
            alpha_max = alpha;
            blocking = c;
          }
        }
      }
      double alpha = std::min(1.0, alpha_max);
      // Leaving a saturation (see EvalBounded): the gradient holds the stand-in slope, so the
      // Newton step is scaled by it, not by the cost. The first trial lengthens the saturated
      // segment by kLeaveSaturationRel of its duration instead, under the same Armijo test as every
      // step (accepting it on plain decrease once sent Newton into a region where it crawled: 0.7 m
      // before a stop line, 60 iterations ending at 12.50 instead of 8.83 m^2/s^3).
      if (bounded_) alpha = std::min(alpha, LeaveSaturationStep(d));
      bool moved = false;
      if (alpha > 0.0) {
        // Armijo backtracking. Unconstrained stage: halving. Bounded stage: the minimiser of the
        // quadratic through f(0), f'(0) and f(alpha), kept in [0.1, 0.5] alpha (a Newton step that
        // crosses a change of segment form can overshoot by orders of magnitude).
        double slope = 0.0;
        for (int i = 0; i < n; ++i) slope += g[i] * d[i];
        bool accepted = false;
        for (int ls = 0; ls < 60; ++ls) {
          Vec xt = x;
          for (int i = 0; i < n; ++i) xt[i] += alpha * d[i];
          double ft = 0.0;
          const bool finite = Value(xt, ft);
          if (finite && ft <= f + 1e-4 * alpha * slope + 1e-14 * std::abs(f)) {
            accepted = true;
            break;
          }
          double next = 0.5 * alpha;
          if (bounded_ && finite) {
            // F rose: the step left the region the model describes (e.g. off a saturation, where
            // F_b ~ -sqrt(xi - l / v_max) and the slope is the large stand-in): cut hard.
            const double curvature = ft - f - slope * alpha;  // > 0 when the Armijo test failed
            if (ft > f) {
              next = 0.1 * alpha;
            } else if (curvature > 0.0) {
              next = std::clamp(-slope * alpha * alpha / (2.0 * curvature), 0.1 * alpha, 0.5 * alpha);
            }
          }
          alpha = next;
        }
        if (!accepted) return core::SolveStatus::kMaxIterations;  // no descent: best iterate, flagged
        for (int i = 0; i < n; ++i) x[i] += alpha * d[i];
        fresh = false;
        moved = true;
      }
      if (blocking >= 0 && alpha >= alpha_max) {
        working_[num_working_++] = blocking;
        SnapToConstraint(x, constraints_[blocking]);
        fresh = false;
      }
      // Bounded stage only (F_b is C1 with a piecewise-continuous Hessian, so Newton may crawl at a
      // change of segment form): a run of iterations without relative progress ends the solve.
      if (bounded_ && moved) {
        stalls = f_prev - f <= o_.bounded_stall_rel * (1.0 + std::abs(f)) ? stalls + 1 : 0;
        if (stalls >= 3) return core::SolveStatus::kSolved;
        f_prev = f;
      }
    }
    return core::SolveStatus::kMaxIterations;
  }

  // Largest step along d that lengthens a saturated segment the problem wants to leave by at most
  // kLeaveSaturationRel of its duration (infinite if there is none, or d does not lengthen it).
  double LeaveSaturationStep(const Vec& d) const {
    double alpha = kInf;
    for (int i = 0; i <= n_; ++i) {
      if (!saturated_[i] || terms_[i].d_xi != -kSaturatedSlope) continue;
      const double rate = (i < n_ ? d[i] : 0.0) - (i > 0 ? d[i - 1] : 0.0);  // d xi_i / d alpha
      if (rate > 0.0)
        alpha = std::min(alpha, kLeaveSaturationRel * length_m_[i] / seg_hi_[i] / rate);
    }
    return alpha;
  }

  // Working-set Newton step: min g'd + d'Hd/2 s.t. A_W d = 0, in the null space of the working set.
  // Every working constraint fixes one entering time (t_ent,i = bound) or ties two neighbours
  // (t_ent,i - t_ent,i-1 = xi_min,i), so the entering times fall into chains of tied neighbours: a
  // chain with a fixed member does not move, every other chain moves as one reduced variable
  // (d_i = z_c). The reduced Hessian Z'HZ (r x r, r <= n) is factored by Cholesky; F is not convex
  // everywhere, so only if Z'HZ is not positive definite a shift Z'Z (a diagonal shift of H on
  // the null space) is added. The multipliers follow from g + H d + shift d = A_W' lambda by
  // one pass along each chain. Returns max |d_i| (infinite if the working set is degenerate: two
  // fixed members in one chain, or no shift makes the reduced Hessian positive definite).
  double WorkingSetStep(const Vec& g, const Mat& h, Vec& d, Vec& lambda) const {
    const int n = n_;
    std::array<int, kMaxSignals> fix{}, tie{}, group{};
    for (int i = 0; i < n; ++i) fix[i] = tie[i] = -1;
    for (int j = 0; j < num_working_; ++j) {
      const Constraint& c = constraints_[working_[j]];
      if (c.kind == Kind::kOrder) {
        tie[c.i] = j;
      } else {
        if (fix[c.i] >= 0) return kInf;
        fix[c.i] = j;
      }
    }
    // Chains [start, end] of tied neighbours; group -1 for a fixed chain.
    int r = 0;
    std::array<int, kMaxSignals> size{};
    for (int start = 0; start < n;) {
      int end = start, fixes = fix[start] >= 0 ? 1 : 0;
      while (end + 1 < n && tie[end + 1] >= 0) fixes += fix[++end] >= 0 ? 1 : 0;
      if (fixes > 1) return kInf;
      const int id = fixes == 0 ? r++ : -1;
      for (int i = start; i <= end; ++i) group[i] = id;
      if (id >= 0) size[id] = end - start + 1;
      start = end + 1;
    }
    Mat hr, l;  // only the leading r x r blocks are used (no full initialisation)
    Vec gr{};
    for (int a = 0; a < r; ++a)
      for (int b = 0; b < r; ++b) hr[a][b] = 0.0;
    for (int i = 0; i < n; ++i) {
      const int a = group[i];
      if (a < 0) continue;
      gr[a] += g[i];
      for (int k = 0; k < n; ++k)
        if (group[k] >= 0) hr[a][group[k]] += h[i][k];
    }
    double scale = 0.0;
    for (int i = 0; i < n; ++i) scale = std::max(scale, std::abs(h[i][i]));
    scale = std::max(scale, 1e-9);
    double shift = 0.0;
    bool factored = false;
    for (int tries = 0; tries < 40 && !factored; ++tries) {
      for (int a = 0; a < r; ++a) {
        for (int b = 0; b < r; ++b) l[a][b] = hr[a][b];
        l[a][a] += shift * size[a];
      }
      factored = o_.legacy_solver ? Cholesky(l, r) : LdlFactor(l, r);
      if (!factored) shift = shift == 0.0 ? kFirstShiftRel * scale : shift * 10.0;
    }
    if (!factored) return kInf;
    Vec dz = gr;
    if (o_.legacy_solver) {
      CholeskySolve(l, r, dz);
    } else {
      LdlSolve(l, r, dz);
    }
    double d_max = 0.0;
    for (int i = 0; i < n; ++i) {
      d[i] = group[i] >= 0 ? -dz[group[i]] : 0.0;
      d_max = std::max(d_max, std::abs(d[i]));
    }
    // Residual g + (H + shift I) d, then the multipliers chain by chain: a tie at i has +1 at i and
    // -1 at i - 1, a fix at i has +1 (lower bound) or -1 (upper bound).
    Vec res{};
    for (int i = 0; i < n; ++i) {
      double v = g[i] + shift * d[i];
      for (int k = 0; k < n; ++k) v += h[i][k] * d[k];
      res[i] = v;
    }
    for (int j = 0; j < num_working_; ++j) lambda[j] = 0.0;
    for (int start = 0; start < n;) {
      int end = start, pin = fix[start] >= 0 ? start : -1;
      while (end + 1 < n && tie[end + 1] >= 0) {
        ++end;
        if (fix[end] >= 0) pin = end;
      }
      const int last =
          pin >= 0 ? pin - 1 : end;  // forward pass: res_i = lambda_tie(i) - lambda_tie(i+1)
      double carry = 0.0;            // lambda of the tie at i (0 at the chain start)
      for (int i = start; i <= last && i + 1 <= end; ++i) {
        carry -= res[i];
        lambda[tie[i + 1]] = carry;
      }
      if (pin >= 0) {
        double back = 0.0;  // lambda of the tie at i + 1 (0 past the chain end)
        for (int i = end; i > pin; --i) {
          back += res[i];
          lambda[tie[i]] = back;
        }
        const double before = pin > start ? lambda[tie[pin]] : 0.0;
        const double sign = constraints_[working_[fix[pin]]].kind == Kind::kLower ? 1.0 : -1.0;
        lambda[fix[pin]] = sign * (res[pin] - before + back);
      }
      start = end + 1;
    }
    return d_max;
  }

  bool InWorkingSet(int c) const {
    for (int j = 0; j < num_working_; ++j)
      if (working_[j] == c) return true;
    return false;
  }

  static void SnapToConstraint(Vec& x, const Constraint& c) {
    switch (c.kind) {
      case Kind::kLower: x[c.i] = c.b; break;
      case Kind::kUpper: x[c.i] = -c.b; break;
      case Kind::kOrder: break;  // equal to b up to round-off already
    }
  }

 private:
  const TimingProblem& p_;
  const TimingOptions& o_;
  int n_;
  Points length_m_{};
  Points xi_min_s_{};  // E1 xi_min,i; in the bounded stage at least l_i / v_max,i
  Vec start_{};        // strictly interior start point from Setup()
  // Bounded stage (E20-E22).
  bool bounded_ = false;
  int num_inner_ = 0;  // inner variables: v_1..v_N (+ v_N+1 with a free end)
  Points seg_hi_{};    // cap of segment i
  Points inner_hi_{};  // upper bound of inner variable j
  mutable Points w_{};  // inner minimiser (warm start of the next inner solve)
  mutable std::array<SegmentCostTerms, kMaxPoints> terms_{};
  mutable std::array<SegmentCostTerms, kMaxPoints> trial_{};  // inner line-search trial
  mutable std::array<bool, kMaxPoints> fixed_{};
  mutable Points lo_{}, hi_{};                       // inner box for the current durations
  mutable bool cache_valid_ = false;                  // the inner state belongs to cache_xi_
  // Unconstrained stage (unless TimingOptions::legacy_solver): E8 speeds and E7 cost of the last
  // evaluated durations.
  mutable bool free_cache_valid_ = false;
  mutable Points free_cache_xi_{}, free_cache_v_{};
  mutable double free_cache_f_ = 0.0;
  mutable Points cache_xi_{};
  mutable double cache_f_ = 0.0;
  mutable std::array<bool, kMaxPoints> saturated_{};  // segment at xi = l / v_max (pinned at v_max)
  // Warm start of the inner solves (see Derivatives): sensitivity Y[j][i] = -dw_j / dxi_i at the
  // durations predictor_xi_, where the inner minimiser was predictor_w_.
  mutable bool predictor_valid_ = false;
  mutable std::array<Points, kMaxPoints> predictor_slope_{};
  mutable Points predictor_xi_{}, predictor_w_{};
  std::array<Constraint, kMaxConstraints> constraints_{};
  int num_constraints_ = 0;
  std::array<int, kMaxSignals> working_{};
  int num_working_ = 0;
};

bool ValidProblem(const TimingProblem& p) {
  if (p.num_signals < 0 || p.num_signals > kMaxSignals) return false;
  if (!Finite(p.t0_s) || !Finite(p.s0_m) || !Finite(p.v0_mps) || !Finite(p.t_final_s) || !Finite(p.v_max_mps))
    return false;
  if (p.fixed_final_speed && !Finite(p.final_speed_mps)) return false;
  for (int i = 0; i <= p.num_signals; ++i) {
    if (!Finite(p.position_m[i]) || !Finite(p.xi_min_s[i]) || p.xi_min_s[i] < 0.0) return false;
    if (SegmentLength(p, i) < 0.0) return false;
  }
  for (int i = 0; i < p.num_signals; ++i)
    if (std::isnan(p.t_min_s[i]) || std::isnan(p.t_max_s[i])) return false;
  return p.t_final_s > p.t0_s;
}

}  // namespace

core::SolveStatus SolveEnteringSpeeds(const TimingProblem& p, const Points& xi, Points& v) {
  const int n = p.num_signals;
  for (int i = 0; i <= n; ++i)
    if (!(xi[i] > 0.0)) return core::SolveStatus::kInvalidInput;
  const double l_end = SegmentLength(p, n);
  if (n == 0) {
    v[0] = p.fixed_final_speed ? p.final_speed_mps : 0.5 * (3.0 * l_end / xi[0] - p.v0_mps);
    return core::SolveStatus::kSolved;
  }
  // E8: A v* = y, A symmetric tridiagonal N x N (PLANNER.md), solved by the Thomas algorithm
  // (A is strictly diagonally dominant, so no pivoting is needed).
  std::array<double, kMaxPoints> inv_xi{};
  for (int i = 0; i <= n; ++i) inv_xi[i] = 1.0 / xi[i];
  std::array<double, kMaxSignals> diag{}, upper{}, rhs{};
  for (int i = 0; i < n; ++i) {
    const double l_i = SegmentLength(p, i), l_next = SegmentLength(p, i + 1);
    diag[i] = 4.0 * (inv_xi[i] + inv_xi[i + 1]);
    upper[i] = 2.0 * inv_xi[i + 1];  // A[i][i+1] = A[i+1][i]
    rhs[i] = 6.0 * l_i * inv_xi[i] * inv_xi[i] + 6.0 * l_next * inv_xi[i + 1] * inv_xi[i + 1];
  }
  rhs[0] -= 2.0 * p.v0_mps * inv_xi[0];
  if (p.fixed_final_speed) {
    rhs[n - 1] -= 2.0 * p.final_speed_mps * inv_xi[n];
  } else {  // natural condition u(t_f) = 0
    rhs[n - 1] -= 3.0 * l_end * inv_xi[n] * inv_xi[n];
    diag[n - 1] -= inv_xi[n];
  }
  // Forward elimination (lower[i] = upper[i-1] by symmetry); diag becomes the reciprocal pivots.
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      const double w = upper[i - 1] * diag[i - 1];
      diag[i] -= w * upper[i - 1];
      rhs[i] -= w * rhs[i - 1];
    }
    if (!(std::abs(diag[i]) > 1e-300)) return core::SolveStatus::kNumericalError;
    diag[i] = 1.0 / diag[i];
  }
  v[n - 1] = rhs[n - 1] * diag[n - 1];
  for (int i = n - 2; i >= 0; --i) v[i] = (rhs[i] - upper[i] * v[i + 1]) * diag[i];
  v[n] = p.fixed_final_speed ? p.final_speed_mps : 0.5 * (3.0 * l_end / xi[n] - v[n - 1]);
  for (int i = 0; i <= n; ++i)
    if (!Finite(v[i])) return core::SolveStatus::kNumericalError;
  return core::SolveStatus::kSolved;
}

double TotalCost(const TimingProblem& p, const Points& xi, const Points& v) {
  double cost = 0.0;
  for (int i = 0; i <= p.num_signals; ++i) {
    const double va = i == 0 ? p.v0_mps : v[i - 1];
    cost += SegmentCost(SegmentLength(p, i), xi[i], va, v[i]);  // E7
  }
  return cost;
}

TimingSolution SolveTiming(const TimingProblem& problem, const TimingOptions& options) {
  TimingSolution sol;
  sol.num_signals = problem.num_signals;
  if (!ValidProblem(problem)) {
    sol.status = core::SolveStatus::kInvalidInput;
    return sol;
  }
  const int n = problem.num_signals;
  OuterSolver solver(problem, options);
  Vec x{};
  const bool feasible = solver.Setup(x);
  auto fill = [&](const Vec& xs) {
    Points xi{};
    solver.Durations(xs, xi);
    for (int i = 0; i < n; ++i) sol.t_enter_s[i] = xs[i];
    sol.t_enter_s[n] = problem.t_final_s;
    double f = 0.0;
    if (!solver.EvalCost(xs, &f, nullptr, sol.v_enter_mps)) return false;
    sol.cost = f;
    sol.bounded = solver.bounded();
    for (int i = 0; i <= n; ++i) sol.v_cap_mps[i] = solver.bounded() ? solver.SegmentCap(i) : 0.0;
    sol.speed_violation_mps = solver.SpeedRanges(xs, sol.v_enter_mps, &sol.v_min_mps, &sol.v_peak_mps);
    sol.speed_violation_mps = std::max(0.0, sol.speed_violation_mps);
    return true;
  };
  if (!feasible) {
    sol.status = core::SolveStatus::kInfeasible;
    return sol;
  }
  core::SolveStatus st = solver.Minimise(x, sol.iterations, options.max_iterations);
  if (!fill(x)) {
    sol.status = core::SolveStatus::kNumericalError;
    return sol;
  }
  if (st == core::SolveStatus::kNumericalError) {
    sol.status = st;
    return sol;
  }
  if (options.enforce_speed_bounds && sol.speed_violation_mps > options.speed_tol_mps) {
    // The unconstrained optimum leaves [0, v_max]: solve the speed-bounded problem exactly (E20),
    // starting from it. If that fails, the unconstrained solution stays in the fields (best effort).
    sol.speed_guard_active = true;
    const TimingSolution unconstrained = sol;
    solver.EnableBounds(sol.v_enter_mps);
    Vec xb{};
    if (!solver.Setup(xb)) {  // the raised xi_min (l_i / v_max,i with speed-limit zones) do not fit
      sol.status = core::SolveStatus::kInfeasible;
      return sol;
    }
    xb = x;
    if (!solver.MakeBoundedStart(xb)) {  // also keeps the working set where the start did not move
      sol.status = core::SolveStatus::kInfeasible;
      return sol;
    }
    st = solver.Minimise(xb, sol.iterations, options.bounded_max_iterations);
    if (st == core::SolveStatus::kNumericalError || !fill(xb)) {
      sol = unconstrained;
      sol.status = core::SolveStatus::kNumericalError;
      return sol;
    }
    if (sol.speed_violation_mps > options.speed_tol_mps) {  // cannot happen unless E18 is mis-evaluated
      sol.status = core::SolveStatus::kNumericalError;
      return sol;
    }
  }
  sol.status = st;
  return sol;
}

SegmentPolynomial SolutionSegment(const TimingProblem& problem, const TimingSolution& solution, int i) {
  const int n = problem.num_signals;
  i = std::clamp(i, 0, n);
  const double t_start = i == 0 ? problem.t0_s : solution.t_enter_s[i - 1];
  const double s_start = i == 0 ? problem.s0_m : problem.position_m[i - 1];
  const double va = i == 0 ? problem.v0_mps : solution.v_enter_mps[i - 1];
  if (solution.bounded && solution.v_cap_mps[i] > 0.0)
    return MakeBoundedSegment(problem.position_m[i] - s_start, solution.t_enter_s[i] - t_start, va,
                              solution.v_enter_mps[i], 0.0, solution.v_cap_mps[i], t_start, s_start);
  return MakeSegment(problem.position_m[i] - s_start, solution.t_enter_s[i] - t_start, va,
                     solution.v_enter_mps[i], t_start, s_start);
}

}  // namespace ecovil::planner
