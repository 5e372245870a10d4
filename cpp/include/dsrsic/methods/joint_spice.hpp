// Joint-SPICE over the joint dictionary (paper Sec. 4.1, Exp. 6): the hyperparameter-free sparse
// covariance-fitting method of Stoica, Babu and Li (IEEE TSP 59(1), 2011) in its single-snapshot form
// (Stoica and Babu, Signal Processing 92(7), 2012), on y = vec(working data), length N = M K'.
//
// Model R(p) = A diag(p_1..p_L) A^H + diag(sigma_1..sigma_N): L unit-modulus atoms a_k (||a_k||^2 = N,
// joint_dictionary.hpp) and one noise power per sample (the identity columns e_n). SPICE minimises
//   f(p) = y^H R(p)^{-1} y   subject to   sum_k w_k p_k + sum_n w'_n sigma_n = 1,
//   w_k = ||a_k||^2 / ||y||^2 = N / ||y||^2,   w'_n = 1 / ||y||^2,
// by the multiplicative updates (alternating minimisation, so f is non-increasing):
//   x = R(p^i)^{-1} y,   beta_k = a_k^H x,   beta'_n = x_n,
//   rho = sum_k w_k^{1/2} p_k |beta_k| + sum_n w'_n^{1/2} sigma_n |beta'_n|,
//   p_k <- p_k |beta_k| / (w_k^{1/2} rho),   sigma_n <- sigma_n |beta'_n| / (w'_n^{1/2} rho).
// Start: p_k = |a_k^H y|^2 / ||a_k||^4, sigma_n = |y_n|^2, scaled onto the constraint.
// x = R^{-1} y by Jacobi-preconditioned conjugate gradients (R applied as A (p .* (A^H v)) + sigma .* v,
// matrix-free; warm start from the previous x), to ||y - R x|| <= cg_tol ||y||.
// Stop when ||p^{i+1} - p^i|| <= tol ||p^i|| (atom powers only) or after max_iterations updates.
// Reported: the P largest local maxima of p over the grid (neighbours +-1 along every axis; ties: lower
// index), with complex amplitudes by the least-squares fit of y on those P atoms. MethodResult::objective
// holds f / ||y||^2 at each iterate (p^0 after scaling, p^1, ...): non-increasing up to the CG tolerance.
#pragma once

#include <Eigen/Core>

#include "dsrsic/methods/joint_dictionary.hpp"
#include "dsrsic/methods/method_result.hpp"

namespace dsrsic {

struct JointSpiceOptions {
  int decimation = 1;            ///< keep every D-th snapshot, in [1, K]; see joint_dictionary.hpp
  int max_iterations = 50;       ///< SPICE update cap, in [1, 100000]
  double tol = 1e-3;             ///< stop when the relative change of p is <= tol, in (0, 1)
  double cg_tol = 1e-9;          ///< conjugate-gradient relative residual, in (0, 0.1]
  int max_cg_iterations = 1000;  ///< CG iteration cap per SPICE update, in [1, 1000000]
  int n_threads = 0;             ///< OpenMP threads (0: default); results independent of it
  void validate() const;
};

class JointSpice {
 public:
  JointSpice(const Ula& ula, const Sampling& sampling, const SearchGrid& grid,
             const JointSpiceOptions& options = {});
  /// n_targets in [1, min(N_atoms, M K')].
  MethodResult estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const;
  /// The atom powers p after the iterations (same stop rule), for diagnostics and the cross-validation.
  RVector powers(const Eigen::Ref<const CMatrix>& X, MethodResult* info = nullptr) const;
  const JointDictionary& dictionary() const { return dict_; }
  const JointSpiceOptions& options() const { return options_; }

 private:
  JointSpiceOptions options_;
  JointDictionary dict_;
};

}  // namespace dsrsic
