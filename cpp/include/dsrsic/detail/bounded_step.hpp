// The damped, box-constrained Newton step of the Levenberg-Marquardt driver (lm_driver.hpp) that the
// single-target and the joint refinement share
// (docs/algorithm.md section 4).
#pragma once

#include <Eigen/Core>

namespace dsrsic::detail {

/// Solves the damped system in scaled coordinates,
///   (N_s + mu I) delta_s = g_s,   N_s = S N S,  g_s = S g,  S = diag(scale),
/// for the free coordinates x (unscaled step delta = S delta_s). A coordinate whose step would leave
/// [lo, hi] is pinned at that bound and the others are re-solved given its displacement (at most n rounds;
/// a plain clip would break the Newton coupling between, e.g., v_r and a pinned a_r).
///   ns    : (n, n) scaled normal matrix (symmetric)
///   gs    : (n) scaled gradient of the cost to maximise
///   mu    : damping, >= 0
///   x     : (n) current values of the free coordinates; lo, hi: their bounds (lo <= x <= hi)
///   scale : (n) per-coordinate scale 1/sqrt(|N_pp|), > 0
///   delta_s (out): (n) scaled step; x + delta_s * scale lies in [lo, hi] up to rounding
/// Returns false if a damped system is not positive definite (Cholesky fails).
bool bounded_damped_step(const Eigen::MatrixXd& ns, const Eigen::VectorXd& gs, double mu,
                         const Eigen::VectorXd& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                         const Eigen::VectorXd& scale, Eigen::VectorXd& delta_s);

}  // namespace dsrsic::detail
