#pragma once
// Dense strictly convex QP solver (Goldfarb-Idnani dual active set, Math. Programming 27, 1983):
//
//   minimise 1/2 x' H x + g' x   subject to   A x <= b        (H symmetric positive definite)
//
// Fixed capacity: all workspace is allocated in the constructor; Solve() never allocates for
// problems within the capacity. Outcomes are status values; nothing throws.

#include <Eigen/Core>
#include <string>

#include "core/status.h"

namespace ecovil::control {

// The QP data. Sized once (Resize) and filled in place by the caller each step.
struct QpProblem {
  int num_vars = 0;
  int num_constraints = 0;
  Eigen::MatrixXd hessian;      // H, num_vars x num_vars (only used symmetric; lower triangle read)
  Eigen::VectorXd gradient;     // g
  Eigen::MatrixXd constraints;  // A, num_constraints x num_vars
  Eigen::VectorXd bounds;       // b

  void Resize(int n, int m) {
    num_vars = n;
    num_constraints = m;
    hessian.setZero(n, n);
    gradient.setZero(n);
    constraints.setZero(m, n);
    bounds.setZero(m);
  }
  // 1/2 x'Hx + g'x.
  [[nodiscard]] double Objective(const Eigen::VectorXd& x) const;
  // max_i (A x - b)_i, or 0 when all constraints hold.
  [[nodiscard]] double MaxViolation(const Eigen::VectorXd& x) const;
};

struct QpOptions {
  int max_iterations = 500;             // active-set changes (adds + drops)
  double feasibility_tol = 1e-11;       // a row counts as violated when (Ax - b)_i > tol * (1 + |b_i|)
  double dependence_tol = 1e-12;        // |J2' n| <= tol |J' n|: new normal in the span of the active ones

  // max_iterations >= 1, tolerances finite and >= 0 (core/check.h).
  [[nodiscard]] bool IsValid(std::string* why = nullptr) const;
};

struct QpSolution {
  core::SolveStatus status = core::SolveStatus::kInvalidInput;
  Eigen::VectorXd x;            // primal solution (capacity-sized; first num_vars entries valid)
  Eigen::VectorXd multipliers;  // lambda >= 0 per constraint row (capacity-sized)
  double objective = 0.0;       // 1/2 x'Hx + g'x at x
  double max_violation = 0.0;   // max_i (Ax - b)_i, clipped at 0
  int iterations = 0;
  int num_active = 0;
};

class QpSolver {
 public:
  QpSolver(int max_vars, int max_constraints);

  // Solves `problem`. The returned reference stays valid until the next call.
  // kInvalidInput: dimensions beyond capacity, non-finite data, or H not positive definite.
  // kInfeasible: the constraints have no common point (detected by the dual method when a
  // violated constraint can be neither satisfied nor traded against an active one); x is the
  // last iterate, do not apply it. kMaxIterations: x is the last iterate (dual feasible, may
  // violate constraints by max_violation).
  [[nodiscard]] const QpSolution& Solve(const QpProblem& problem, const QpOptions& options = {});

  [[nodiscard]] int max_vars() const { return max_vars_; }
  [[nodiscard]] int max_constraints() const { return max_constraints_; }

 private:
  bool Factorize(const QpProblem& p);          // J = L^-T with H = L L'
  bool AddConstraint(int n);                   // uses d_; updates J_, R_
  void DropConstraint(int n, int active_index);  // updates J_, R_, active_, u_

  int max_vars_;
  int max_constraints_;
  Eigen::MatrixXd j_;     // J = L^-T Q
  Eigen::MatrixXd r_;     // upper triangular R (first q columns)
  Eigen::VectorXd d_;     // J' n_p
  Eigen::VectorXd z_;     // primal step direction
  Eigen::VectorXd r_dir_;  // dual step direction
  Eigen::VectorXd u_;     // multipliers of the active set (q entries) + the one being added
  Eigen::VectorXd np_;    // normal of the constraint being added (>= form: -A_p')
  Eigen::VectorXd slack_;  // (b - A x) per row
  Eigen::VectorXi active_;     // row index of each active constraint
  Eigen::Matrix<bool, Eigen::Dynamic, 1> is_active_;
  int q_ = 0;
  QpSolution solution_;
};

}  // namespace ecovil::control
