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
constexpr int kMaxConstraints = 3 * kMaxSignals;
constexpr int kMaxResiduals = 2 * kMaxPoints;

bool Finite(double x) { return std::isfinite(x); }

double SegmentLength(const TimingProblem& p, int i) {
  return p.position_m[i] - (i == 0 ? p.s0_m : p.position_m[i - 1]);
}

// In-place Cholesky factor (lower triangle) of the leading n x n block; false unless positive definite.
bool Cholesky(Mat& a, int n) {
  for (int j = 0; j < n; ++j) {
    double d = a[j][j];
    for (int k = 0; k < j; ++k) d -= a[j][k] * a[j][k];
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    a[j][j] = d;
    for (int i = j + 1; i < n; ++i) {
      double s = a[i][j];
      for (int k = 0; k < j; ++k) s -= a[i][k] * a[j][k];
      a[i][j] = s / d;
    }
  }
  return true;
}

// Solves L L' x = b in place with the factor from Cholesky().
void CholeskySolve(const Mat& l, int n, Vec& b) {
  for (int i = 0; i < n; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l[i][k] * b[k];
    b[i] = s / l[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= l[k][i] * b[k];
    b[i] = s / l[i][i];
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

void SetRow(const Constraint& c, int n, Vec& a) {
  for (int k = 0; k < n; ++k) a[k] = 0.0;
  switch (c.kind) {
    case Kind::kLower: a[c.i] = 1.0; break;
    case Kind::kUpper: a[c.i] = -1.0; break;
    case Kind::kOrder: a[c.i] = 1.0; a[c.i - 1] = -1.0; break;
  }
}

// Bi-level solver state; everything fixed-capacity (no heap).
class OuterSolver {
 public:
  OuterSolver(const TimingProblem& p, const TimingOptions& o) : p_(p), o_(o), n_(p.num_signals) {
    for (int i = 0; i <= n_; ++i) length_m_[i] = SegmentLength(p, i);
  }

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
    if (SolveEnteringSpeeds(p_, xi, v) != core::SolveStatus::kSolved) return false;
    if (f) {
      *f = TotalCost(p_, xi, v);
      if (!Finite(*f)) return false;
    }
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

  // Speed-bound residuals r (2 per segment) against the penalty targets, and the true violation.
  int Residuals(const Vec& x, const Points& v, std::array<double, kMaxResiduals>& r, double& violation,
                Points* v_lo, Points* v_hi) const {
    Points xi{};
    Durations(x, xi);
    violation = 0.0;
    for (int i = 0; i <= n_; ++i) {
      const double v_max = p_.segment_v_max_mps[i] > 0.0 ? p_.segment_v_max_mps[i] : p_.v_max_mps;
      const double target_hi = v_max - o_.speed_margin_mps;
      const double va = i == 0 ? p_.v0_mps : v[i - 1];
      const SpeedRange range = SegmentSpeedRange(length_m_[i], xi[i], va, v[i]);
      // The initial speed is given: only the excess the plan adds is penalised on segment 1.
      const double hi_ref = i == 0 ? std::max(target_hi, p_.v0_mps) : target_hi;
      r[2 * i] = std::max(0.0, range.max_mps - hi_ref);
      r[2 * i + 1] = std::max(0.0, -range.min_mps);
      const double hi_true = i == 0 ? std::max(v_max, p_.v0_mps) : v_max;
      violation = std::max({violation, range.max_mps - hi_true, -range.min_mps});
      if (v_lo) (*v_lo)[i] = range.min_mps;
      if (v_hi) (*v_hi)[i] = range.max_mps;
    }
    return 2 * (n_ + 1);
  }

  // Penalised objective only (line search).
  bool Value(const Vec& x, double mu, double& f) const {
    Points v{};
    if (!EvalCost(x, &f, nullptr, v)) return false;
    if (mu > 0.0) {
      std::array<double, kMaxResiduals> r{};
      double viol = 0.0;
      const int m = Residuals(x, v, r, viol, nullptr, nullptr);
      for (int k = 0; k < m; ++k) f += 0.5 * mu * r[k] * r[k];
    }
    return Finite(f);
  }

  // Penalised objective, gradient and Hessian: Hessian of F by forward differences of the envelope
  // gradient; penalty by Gauss-Newton with a forward-difference Jacobian of the residuals.
  bool Derivatives(const Vec& x, double mu, double& f, Vec& grad, Mat& hess) const {
    Points v{};
    if (!EvalCost(x, &f, &grad, v)) return false;
    std::array<double, kMaxResiduals> r{};
    double viol = 0.0;
    const int m = mu > 0.0 ? Residuals(x, v, r, viol, nullptr, nullptr) : 0;
    for (int k = 0; k < m; ++k) f += 0.5 * mu * r[k] * r[k];
    std::array<std::array<double, kMaxSignals>, kMaxResiduals> jac{};
    for (int k = 0; k < n_; ++k) {
      Vec xk = x;
      const double h = o_.hessian_step_s * std::max(1.0, std::abs(x[k] - p_.t0_s));
      xk[k] += h;
      Points vk{};
      Vec gk{};
      if (!EvalCost(xk, nullptr, &gk, vk)) return false;
      for (int j = 0; j < n_; ++j) hess[j][k] = (gk[j] - grad[j]) / h;
      if (m > 0) {
        std::array<double, kMaxResiduals> rk{};
        double vk_viol = 0.0;
        Residuals(xk, vk, rk, vk_viol, nullptr, nullptr);
        for (int j = 0; j < m; ++j) jac[j][k] = (rk[j] - r[j]) / h;
      }
    }
    for (int a = 0; a < n_; ++a)
      for (int b = a + 1; b < n_; ++b) hess[a][b] = hess[b][a] = 0.5 * (hess[a][b] + hess[b][a]);
    if (m > 0) {
      for (int a = 0; a < n_; ++a) {
        for (int b = 0; b < n_; ++b) {
          double hab = 0.0;
          for (int j = 0; j < m; ++j) hab += jac[j][a] * jac[j][b];
          hess[a][b] += mu * hab;
        }
        double ga = 0.0;
        for (int j = 0; j < m; ++j) ga += jac[j][a] * r[j];
        grad[a] += mu * ga;
      }
    }
    return Finite(f);
  }

  // Builds the constraint list and the feasible start; false when the bounds cannot be met.
  bool Setup(Vec& x) {
    num_constraints_ = 0;
    Points lo{}, hi{};
    for (int i = 0; i < n_; ++i) {
      lo[i] = p_.t_min_s[i];
      hi[i] = p_.t_max_s[i];
    }
    if (n_ > 0) {
      lo[0] = std::max(lo[0], p_.t0_s + p_.xi_min_s[0]);
      hi[n_ - 1] = std::min(hi[n_ - 1], p_.t_final_s - p_.xi_min_s[n_]);
    }
    // Smallest (forward) and largest (backward) feasible entering times.
    Points lower{}, upper{};
    for (int i = 0; i < n_; ++i) lower[i] = i == 0 ? lo[0] : std::max(lo[i], lower[i - 1] + p_.xi_min_s[i]);
    for (int i = n_ - 1; i >= 0; --i)
      upper[i] = i == n_ - 1 ? hi[i] : std::min(hi[i], upper[i + 1] - p_.xi_min_s[i + 1]);
    const double eps = 1e-9;
    if (n_ == 0) return p_.t_final_s - p_.t0_s >= p_.xi_min_s[0] - eps;
    for (int i = 0; i < n_; ++i) {
      if (!(lower[i] <= upper[i] + eps)) return false;
      x[i] = 0.5 * (lower[i] + std::max(lower[i], upper[i]));
    }
    for (int i = 0; i < n_; ++i) {
      constraints_[num_constraints_++] = {Kind::kLower, i, lo[i]};
      constraints_[num_constraints_++] = {Kind::kUpper, i, -hi[i]};
      if (i > 0) constraints_[num_constraints_++] = {Kind::kOrder, i, p_.xi_min_s[i]};
    }
    return true;
  }

  // Active-set Newton for one penalty weight. Returns kSolved / kMaxIterations / kNumericalError.
  core::SolveStatus Minimise(Vec& x, double mu, int& iterations, int max_iterations) {
    if (n_ == 0) return core::SolveStatus::kSolved;
    const int n = n_;
    double f = 0.0, f_prev = kInf;
    Vec g{};
    Mat h{}, l{};
    bool fresh = false;  // f, g, h valid at x (a constraint was added or dropped without moving)
    int stalls = 0;
    for (int it = 0; it < max_iterations; ++it) {
      ++iterations;
      if (!fresh) {
        if (!Derivatives(x, mu, f, g, h)) return core::SolveStatus::kNumericalError;
        fresh = true;
      }
      if (!Factor(h, l)) return core::SolveStatus::kNumericalError;
      Vec d{}, lambda{};
      double d_max = WorkingSetStep(g, l, d, lambda);
      if (!Finite(d_max)) return core::SolveStatus::kNumericalError;
      int worst = -1;
      double worst_lambda = -o_.multiplier_tol;
      for (int j = 0; j < num_working_; ++j) {
        if (lambda[j] < worst_lambda) {
          worst_lambda = lambda[j];
          worst = j;
        }
      }
      if (d_max <= o_.step_tol_s) {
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
        Mat l2{};
        const double d2_max = Factor(h, l2) ? WorkingSetStep(g, l2, d2, lambda2) : kInf;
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
      if (alpha > 0.0) {
        // Armijo backtracking on the penalised objective.
        double slope = 0.0;
        for (int i = 0; i < n; ++i) slope += g[i] * d[i];
        bool accepted = false;
        for (int ls = 0; ls < 60; ++ls) {
          Vec xt = x;
          for (int i = 0; i < n; ++i) xt[i] += alpha * d[i];
          double ft = 0.0;
          if (Value(xt, mu, ft) && ft <= f + 1e-4 * alpha * slope + 1e-14 * std::abs(f)) {
            accepted = true;
            break;
          }
          alpha *= 0.5;
        }
        if (!accepted) return core::SolveStatus::kMaxIterations;  // no descent: best iterate, flagged
        for (int i = 0; i < n; ++i) x[i] += alpha * d[i];
        fresh = false;
      }
      if (blocking >= 0 && alpha >= alpha_max) {
        working_[num_working_++] = blocking;
        SnapToConstraint(x, constraints_[blocking]);
        fresh = false;
      }
      // Penalty stages only: a run of iterations without relative progress ends the stage.
      if (mu > 0.0 && !fresh) {
        stalls = f_prev - f <= 1e-9 * (1.0 + std::abs(f)) ? stalls + 1 : 0;
        if (stalls >= 3) return core::SolveStatus::kSolved;
        f_prev = f;
      }
    }
    return core::SolveStatus::kMaxIterations;
  }

  // Factor K = H + rho A_W' A_W (+ shift I) = L L'. On A_W d = 0 the rho term changes nothing, so
  // the working-set step is the exact Newton step whenever the reduced Hessian Z' H Z is positive
  // definite (F is not convex everywhere, so the full H may be indefinite); only if it is not is
  // a diagonal (Levenberg) shift added.
  bool Factor(const Mat& h, Mat& l) const {
    const int n = n_, m = num_working_;
    double scale = 0.0;
    for (int i = 0; i < n; ++i) scale = std::max(scale, std::abs(h[i][i]));
    scale = std::max(scale, 1e-9);
    double rho = m > 0 ? 10.0 * scale : 0.0, shift = 0.0;
    for (int tries = 0; tries < 40; ++tries) {
      l = h;
      for (int j = 0; j < m; ++j) {
        Vec a{};
        SetRow(constraints_[working_[j]], n, a);
        for (int r = 0; r < n; ++r)
          if (a[r] != 0.0)
            for (int c = 0; c < n; ++c) l[r][c] += rho * a[r] * a[c];
      }
      for (int i = 0; i < n; ++i) l[i][i] += shift;
      if (Cholesky(l, n)) return true;
      if (m > 0 && tries < 2) {
        rho *= 100.0;
      } else {
        shift = shift == 0.0 ? 1e-10 * scale : shift * 10.0;
      }
    }
    return false;
  }

  // Working-set Newton step: min g'd + d'Hd/2 s.t. A_W d = 0 with H = L L':
  //   lambda = (A H^-1 A')^-1 A H^-1 g,  d = -(H^-1 g - W lambda), W = H^-1 A'.
  // Returns max |d_i| (infinite if the working set is degenerate).
  double WorkingSetStep(const Vec& g, const Mat& l, Vec& d, Vec& lambda) const {
    const int n = n_, m = num_working_;
    Vec hinv_g = g;
    CholeskySolve(l, n, hinv_g);
    std::array<Vec, kMaxSignals> w{};
    Mat s{};
    for (int j = 0; j < m; ++j) {
      SetRow(constraints_[working_[j]], n, w[j]);
      CholeskySolve(l, n, w[j]);
    }
    for (int j = 0; j < m; ++j) {
      for (int k = 0; k < m; ++k) s[j][k] = Dot(constraints_[working_[j]], w[k]);
      lambda[j] = Dot(constraints_[working_[j]], hinv_g);
    }
    if (m > 0) {
      if (!Cholesky(s, m)) return kInf;
      CholeskySolve(s, m, lambda);
    }
    double d_max = 0.0;
    for (int i = 0; i < n; ++i) {
      double di = -hinv_g[i];
      for (int j = 0; j < m; ++j) di += w[j][i] * lambda[j];
      d[i] = di;
      d_max = std::max(d_max, std::abs(di));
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

  const TimingProblem& p_;
  const TimingOptions& o_;
  int n_;
  Points length_m_{};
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
  std::array<double, kMaxSignals> diag{}, upper{}, rhs{};
  for (int i = 0; i < n; ++i) {
    const double l_i = SegmentLength(p, i), l_next = SegmentLength(p, i + 1);
    diag[i] = 4.0 * (1.0 / xi[i] + 1.0 / xi[i + 1]);
    upper[i] = 2.0 / xi[i + 1];  // A[i][i+1] = A[i+1][i]
    rhs[i] = 6.0 * l_i / (xi[i] * xi[i]) + 6.0 * l_next / (xi[i + 1] * xi[i + 1]);
  }
  rhs[0] -= 2.0 * p.v0_mps / xi[0];
  if (p.fixed_final_speed) {
    rhs[n - 1] -= 2.0 * p.final_speed_mps / xi[n];
  } else {  // natural condition u(t_f) = 0
    rhs[n - 1] -= 3.0 * l_end / (xi[n] * xi[n]);
    diag[n - 1] -= 1.0 / xi[n];
  }
  // Forward elimination (lower[i] = upper[i-1] by symmetry).
  for (int i = 1; i < n; ++i) {
    if (!(std::abs(diag[i - 1]) > 1e-300)) return core::SolveStatus::kNumericalError;
    const double w = upper[i - 1] / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  if (!(std::abs(diag[n - 1]) > 1e-300)) return core::SolveStatus::kNumericalError;
  v[n - 1] = rhs[n - 1] / diag[n - 1];
  for (int i = n - 2; i >= 0; --i) v[i] = (rhs[i] - upper[i] * v[i + 1]) / diag[i];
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
    std::array<double, kMaxResiduals> r{};
    solver.Residuals(xs, sol.v_enter_mps, r, sol.speed_violation_mps, &sol.v_min_mps, &sol.v_peak_mps);
    sol.speed_violation_mps = std::max(0.0, sol.speed_violation_mps);
    return true;
  };
  if (!feasible) {
    sol.status = core::SolveStatus::kInfeasible;
    return sol;
  }
  core::SolveStatus st = solver.Minimise(x, 0.0, sol.iterations, options.max_iterations);
  if (!fill(x)) {
    sol.status = core::SolveStatus::kNumericalError;
    return sol;
  }
  if (st == core::SolveStatus::kNumericalError) {
    sol.status = st;
    return sol;
  }
  if (options.enforce_speed_bounds && sol.speed_violation_mps > options.speed_tol_mps) {
    sol.speed_guard_active = true;
    double mu = options.penalty_mu0;
    bool ok = false;
    double previous_violation = sol.speed_violation_mps;
    for (int stage = 0; stage < options.penalty_stages; ++stage, mu *= options.penalty_growth) {
      st = solver.Minimise(x, mu, sol.iterations, options.penalty_max_iterations);
      if (st == core::SolveStatus::kNumericalError || !fill(x)) {
        sol.status = core::SolveStatus::kNumericalError;
        return sol;
      }
      if (sol.speed_violation_mps <= options.speed_tol_mps) {
        ok = true;
        break;
      }
      // A heavier weight that no longer reduces the violation: the bounds cannot be met.
      if (stage > 0 && sol.speed_violation_mps > 0.9 * previous_violation) break;
      previous_violation = sol.speed_violation_mps;
    }
    if (!ok) {
      sol.status = core::SolveStatus::kInfeasible;  // speed bounds cannot be met in these windows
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
  return MakeSegment(problem.position_m[i] - s_start, solution.t_enter_s[i] - t_start, va,
                     solution.v_enter_mps[i], t_start, s_start);
}

}  // namespace ecovil::planner
