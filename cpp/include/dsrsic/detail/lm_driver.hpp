// The bounded, damped Levenberg-Marquardt driver shared by the single-target refinement (refine.cpp, paper
// Sec. 3.2 "Refinement", Algorithm 1 line 8) and the joint variable-projection refinement (joint_refine.cpp),
// docs/algorithm.md section 4.
//
// It maximises a cost J(x) over a box lo <= x <= hi. Each iteration takes the gradient g and the normal
// matrix N (the negative Hessian, or its Gauss-Newton approximation) at the current point, freezes the
// coordinates at a bound whose gradient points outwards, the fixed ones (lo == hi) and the unobservable ones,
// and solves the damped system in curvature-scaled coordinates,
//   (N_s + mu I) delta_s = g_s,  N_s = S N_FF S,  g_s = S g_F,  S = diag(1 / sqrt(|N_xx|)),
// with the coordinates whose step would leave the box pinned at the bound (bounded_step.hpp). A try is
// accepted unless J decreases by more than rounding (1e-12 relative), then mu /= 10 (>= 1e-12); otherwise, or
// if the damped system is not positive definite, mu *= 10 and it is retried (12 tries). mu starts at 1e-3.
// Steps are measured in curvature widths, max_x |delta_x| / (S_xx sqrt(w_x)), with the width weight w_x of
// the problem (J for the single-target cost, |alpha_p|^2 M K' for coordinate x of target p jointly).
#pragma once

#include <Eigen/Core>

#include "dsrsic/result.hpp"

namespace dsrsic::detail {

/// A cost to maximise, seen by the driver through its current point (the last accepted one) and one pending
/// trial point. Coordinates are flat: x (n).
class LmProblem {
 public:
  virtual ~LmProblem() = default;
  /// Evaluates J at the trial point x (n, inside the box) and keeps that evaluation pending; returns false
  /// if J is not defined there (e.g. a singular Gram matrix), which rejects the try.
  virtual bool evaluate(const Eigen::VectorXd& x, double& cost) = 0;
  /// Makes the pending trial evaluation the current point.
  virtual void accept() = 0;
  /// At the current point: the gradient g (n) of J, the normal matrix N (n, n, symmetric) and the width
  /// weights w (n, > 0) of the step measure.
  virtual void linearize(Eigen::VectorXd& grad, Eigen::MatrixXd& normal, Eigen::VectorXd& weight) = 0;
  /// Takes x (n) as the final point without evaluating the derivatives there (LmSettings::
  /// unevaluated_final_step); the problem updates whatever it reports at the final point.
  virtual void accept_unevaluated(const Eigen::VectorXd& x) { (void)x; }
};

/// Set by the caller from its Options (no defaults of their own: Options is the single source).
struct LmSettings {
  int max_iterations = 0;  ///< iteration limit, >= 0 (Options::max_refine_iterations / max_joint_iterations)
  double step_tol = 0.0;   ///< stop when an accepted step is below this many curvature widths, >= 0
  /// N is a Gauss-Newton matrix (positive semidefinite in exact arithmetic): a coordinate with N_xx <= 0 is
  /// unobservable and frozen. Otherwise N is an exact negative Hessian, indefinite away from the maximum,
  /// and only N_xx == 0 (J does not depend on x) freezes.
  bool gauss_newton = false;
  /// A proposed step already below step_tol while mu <= 1e-2 is taken without being evaluated (its error
  /// is of the order of its square) and the iteration stops.
  bool unevaluated_final_step = false;
  /// Stricter rules for a start that may be far from the maximum (the compressed refinement): an accepted
  /// step below step_tol stops the iteration only if it was taken with mu <= 1e-2 (a heavily damped step is
  /// small because of the damping, not because the maximum is near), and a coordinate pinned by the bounded
  /// step lands exactly on its bound (so that the next iteration sees it there and freezes it). Off for the
  /// other refinements, whose results stay as they were.
  bool strict = false;
};

struct LmResult {
  Eigen::VectorXd x;  ///< final point (n), inside the box; the problem reports J and the rest there
  /// Converged: step below tolerance, nothing free, J <= 0, or 12 tries without improvement;
  /// MaxIterationsReached after max_iterations; NotRefined if J is not defined at the start.
  RefineStatus status = RefineStatus::NotRefined;
  int iterations = 0;  ///< iterations spent
};

/// Maximises the problem's cost from x0 (n; clamped into [lo, hi] first), lo <= hi (n each).
LmResult lm_maximise(LmProblem& problem, const Eigen::VectorXd& x0, const Eigen::VectorXd& lo,
                     const Eigen::VectorXd& hi, const LmSettings& settings);

}  // namespace dsrsic::detail
