#include "control/qp_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"

namespace ecovil::control {

bool QpOptions::IsValid(std::string* why) const {
  if (max_iterations < 1) return core::Invalid(why, "max_iterations", "must be >= 1");
  if (!std::isfinite(feasibility_tol) || feasibility_tol < 0.0)
    return core::Invalid(why, "feasibility_tol", "must be finite and >= 0");
  if (!std::isfinite(dependence_tol) || dependence_tol < 0.0)
    return core::Invalid(why, "dependence_tol", "must be finite and >= 0");
  return true;
}

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Givens rotation that maps (a, b) to (h, 0).
struct Givens {
  double c = 1.0, s = 0.0, h = 0.0;
};
Givens MakeGivens(double a, double b) {
  Givens g;
  g.h = std::hypot(a, b);
  if (g.h > 0.0) {
    g.c = a / g.h;
    g.s = b / g.h;
  }
  return g;
}
// Columns (i, k) of m <- (c m_i + s m_k, -s m_i + c m_k), rows 0..n-1.
void RotateColumns(Eigen::MatrixXd& m, int n, int i, int k, const Givens& g) {
  for (int r = 0; r < n; ++r) {
    const double a = m(r, i), b = m(r, k);
    m(r, i) = g.c * a + g.s * b;
    m(r, k) = -g.s * a + g.c * b;
  }
}
}  // namespace

double QpProblem::Objective(const Eigen::VectorXd& x) const {
  double f = 0.0;
  for (int i = 0; i < num_vars; ++i) {
    double hx = 0.0;
    for (int k = 0; k < num_vars; ++k) hx += hessian(std::max(i, k), std::min(i, k)) * x(k);
    f += x(i) * (0.5 * hx + gradient(i));
  }
  return f;
}

double QpProblem::MaxViolation(const Eigen::VectorXd& x) const {
  double v = 0.0;
  for (int i = 0; i < num_constraints; ++i) {
    double ax = 0.0;
    for (int k = 0; k < num_vars; ++k) ax += constraints(i, k) * x(k);
    v = std::max(v, ax - bounds(i));
  }
  return v;
}

QpSolver::QpSolver(int max_vars, int max_constraints)
    : max_vars_(std::max(max_vars, 1)), max_constraints_(std::max(max_constraints, 0)) {
  j_.setZero(max_vars_, max_vars_);
  r_.setZero(max_vars_, max_vars_);
  d_.setZero(max_vars_);
  z_.setZero(max_vars_);
  r_dir_.setZero(max_vars_ + 1);
  u_.setZero(max_vars_ + 1);
  np_.setZero(max_vars_);
  slack_.setZero(max_constraints_);
  active_.setZero(max_vars_ + 1);
  is_active_.setConstant(max_constraints_, false);
  solution_.x.setZero(max_vars_);
  solution_.multipliers.setZero(max_constraints_);
}

bool QpSolver::Factorize(const QpProblem& p) {
  const int n = p.num_vars;
  // Cholesky H = L L' into r_ (lower triangle). Fails on a non-positive pivot relative to the
  // diagonal scale: H must be positive definite for the dual method (no guard can fix that).
  double scale = 0.0;
  for (int i = 0; i < n; ++i) scale = std::max(scale, std::abs(p.hessian(i, i)));
  if (!(scale > 0.0)) return false;
  Eigen::MatrixXd& l = r_;
  for (int c = 0; c < n; ++c) {
    double diag = p.hessian(c, c);
    for (int k = 0; k < c; ++k) diag -= l(c, k) * l(c, k);
    if (!(diag > 1e-14 * scale)) return false;
    l(c, c) = std::sqrt(diag);
    for (int r = c + 1; r < n; ++r) {
      double v = p.hessian(r, c);
      for (int k = 0; k < c; ++k) v -= l(r, k) * l(c, k);
      l(r, c) = v / l(c, c);
    }
  }
  // J = L^-T: column c of M = L^-1 by forward substitution, stored transposed (J(c, i) = M(i, c)).
  j_.topLeftCorner(n, n).setZero();
  for (int c = 0; c < n; ++c) {
    j_(c, c) = 1.0 / l(c, c);
    for (int i = c + 1; i < n; ++i) {
      double v = 0.0;
      for (int k = c; k < i; ++k) v += l(i, k) * j_(c, k);
      j_(c, i) = -v / l(i, i);
    }
  }
  r_.topLeftCorner(n, n).setZero();
  return true;
}

bool QpSolver::AddConstraint(int n) {
  // Rotate d = J' n_p so that d(q+1..n-1) = 0; the same rotations on J keep J' N = [R; 0].
  for (int j = n - 1; j > q_; --j) {
    if (d_(j) == 0.0) continue;
    const Givens g = MakeGivens(d_(j - 1), d_(j));
    d_(j - 1) = g.h;
    d_(j) = 0.0;
    RotateColumns(j_, n, j - 1, j, g);
  }
  if (!(std::abs(d_(q_)) > 0.0)) return false;
  for (int i = 0; i <= q_; ++i) r_(i, q_) = d_(i);
  ++q_;
  return true;
}

void QpSolver::DropConstraint(int n, int l) {
  is_active_(active_(l)) = false;
  // Remove column l of R and entry l of the active set; R becomes upper Hessenberg from l on.
  for (int c = l; c < q_ - 1; ++c) {
    for (int i = 0; i < q_; ++i) r_(i, c) = r_(i, c + 1);
    active_(c) = active_(c + 1);
    u_(c) = u_(c + 1);
  }
  u_(q_ - 1) = u_(q_);  // the multiplier of the constraint being added moves down with the set
  // Restore triangularity with row rotations (applied to J's columns).
  for (int c = l; c < q_ - 1; ++c) {
    const Givens g = MakeGivens(r_(c, c), r_(c + 1, c));
    for (int k = c; k < q_ - 1; ++k) {
      const double a = r_(c, k), b = r_(c + 1, k);
      r_(c, k) = g.c * a + g.s * b;
      r_(c + 1, k) = -g.s * a + g.c * b;
    }
    r_(c + 1, c) = 0.0;
    RotateColumns(j_, n, c, c + 1, g);
  }
  for (int i = 0; i < q_; ++i) r_(i, q_ - 1) = 0.0;
  --q_;
}

const QpSolution& QpSolver::Solve(const QpProblem& p, const QpOptions& opt) {
  QpSolution& sol = solution_;
  sol.iterations = 0;
  sol.num_active = 0;
  sol.objective = 0.0;
  sol.max_violation = 0.0;
  sol.x.setZero();
  sol.multipliers.setZero();
  q_ = 0;
  const int n = p.num_vars;
  const int m = p.num_constraints;

  // Input validation: capacity, shapes, finiteness.
  if (n <= 0 || n > max_vars_ || m < 0 || m > max_constraints_ || p.hessian.rows() < n ||
      p.hessian.cols() < n || p.gradient.size() < n || p.constraints.rows() < m ||
      p.constraints.cols() < n || p.bounds.size() < m) {
    sol.status = core::SolveStatus::kInvalidInput;
    return sol;
  }
  bool finite = true;
  for (int i = 0; i < n && finite; ++i) {
    finite = std::isfinite(p.gradient(i));
    for (int k = 0; k <= i && finite; ++k) finite = std::isfinite(p.hessian(i, k));
  }
  for (int i = 0; i < m && finite; ++i) {
    finite = std::isfinite(p.bounds(i));
    for (int k = 0; k < n && finite; ++k) finite = std::isfinite(p.constraints(i, k));
  }
  if (!finite || !Factorize(p)) {
    sol.status = core::SolveStatus::kInvalidInput;
    return sol;
  }
  for (int i = 0; i < m; ++i) is_active_(i) = false;

  // Unconstrained minimum x = -H^-1 g = -J J' g.
  for (int i = 0; i < n; ++i) {
    double v = 0.0;
    for (int k = 0; k <= i; ++k) v += j_(k, i) * p.gradient(k);  // J upper triangular here
    d_(i) = v;
  }
  for (int i = 0; i < n; ++i) {
    double v = 0.0;
    for (int k = i; k < n; ++k) v += j_(i, k) * d_(k);
    sol.x(i) = -v;
  }

  Eigen::VectorXd& x = sol.x;
  // Internally rows are in >= form: n_i' x >= c_i with n_i = -A_i', c_i = -b_i; slack = b - A x.
  auto row_slack = [&](int i) {
    double ax = 0.0;
    for (int k = 0; k < n; ++k) ax += p.constraints(i, k) * x(k);
    return p.bounds(i) - ax;
  };

  while (true) {
    // Step 1: most violated constraint (scaled by 1 + |b_i|).
    int violated = -1;
    double worst = 0.0;
    for (int i = 0; i < m; ++i) {
      if (is_active_(i)) continue;
      slack_(i) = row_slack(i);
      const double scaled = slack_(i) / (1.0 + std::abs(p.bounds(i)));
      if (scaled < -opt.feasibility_tol && scaled < worst) {
        worst = scaled;
        violated = i;
      }
    }
    if (violated < 0) {
      sol.status = core::SolveStatus::kSolved;
      break;
    }
    const int pidx = violated;
    for (int k = 0; k < n; ++k) np_(k) = -p.constraints(pidx, k);
    double sp = slack_(pidx);  // n_p' x - c_p < 0
    u_(q_) = 0.0;

    bool done_adding = false;
    bool stop = false;
    while (!done_adding) {
      if (sol.iterations >= opt.max_iterations) {
        sol.status = core::SolveStatus::kMaxIterations;
        stop = true;
        break;
      }
      // Step 2a: d = J' n_p, primal direction z = J2 d2, dual direction r = R^-1 d1.
      double d_norm2 = 0.0;
      for (int c = 0; c < n; ++c) {
        double v = 0.0;
        for (int k = 0; k < n; ++k) v += j_(k, c) * np_(k);
        d_(c) = v;
        d_norm2 += v * v;
      }
      double d2_norm2 = 0.0;
      for (int c = q_; c < n; ++c) d2_norm2 += d_(c) * d_(c);
      for (int k = 0; k < n; ++k) {
        double v = 0.0;
        for (int c = q_; c < n; ++c) v += j_(k, c) * d_(c);
        z_(k) = v;
      }
      for (int i = q_ - 1; i >= 0; --i) {
        double v = d_(i);
        for (int k = i + 1; k < q_; ++k) v -= r_(i, k) * r_dir_(k);
        r_dir_(i) = v / r_(i, i);
      }
      // Step 2b: partial (dual) step length t1 and full (primal) step length t2.
      double t1 = kInf;
      int drop_index = -1;
      for (int i = 0; i < q_; ++i) {
        if (r_dir_(i) > 0.0) {
          const double ratio = u_(i) / r_dir_(i);
          if (ratio < t1) {
            t1 = ratio;
            drop_index = i;
          }
        }
      }
      const bool primal_step =
          d2_norm2 > opt.dependence_tol * opt.dependence_tol * d_norm2 && d2_norm2 > 0.0;
      const double t2 = primal_step ? -sp / d2_norm2 : kInf;  // z' n_p = |d2|^2
      // Step 2c.
      if (!primal_step && drop_index < 0) {
        sol.status = core::SolveStatus::kInfeasible;  // n_p in the span of active normals, no relief
        stop = true;
        break;
      }
      const double t = std::min(t1, t2);
      for (int i = 0; i < q_; ++i) u_(i) -= t * r_dir_(i);
      u_(q_) += t;
      ++sol.iterations;
      if (primal_step) {
        for (int k = 0; k < n; ++k) x(k) += t * z_(k);
      }
      if (primal_step && t2 <= t1) {
        // Full step: constraint p becomes active.
        const double u_new = u_(q_);
        if (!AddConstraint(n)) {
          sol.status = core::SolveStatus::kNumericalError;
          stop = true;
          break;
        }
        active_(q_ - 1) = pidx;
        u_(q_ - 1) = u_new;
        is_active_(pidx) = true;
        done_adding = true;
      } else {
        // Partial step: drop the blocking active constraint, keep working on p.
        u_(drop_index) = 0.0;
        DropConstraint(n, drop_index);
        sp = row_slack(pidx);  // still <= 0: the partial step stops short of satisfying p
      }
    }
    if (stop) break;
  }

  sol.num_active = q_;
  for (int i = 0; i < q_; ++i) sol.multipliers(active_(i)) = u_(i);
  sol.objective = p.Objective(x);
  sol.max_violation = p.MaxViolation(x);
  return sol;
}

}  // namespace ecovil::control
