// The stages of one SIC iteration on the working data R (M x K'), docs/algorithm.md section 4.
#pragma once

#include <array>
#include <complex>

#include "dsrsic/result.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/plan.hpp"

namespace dsrsic::detail {

/// Block-sum front end: Y[m, j] = sum_{r<D} X[m, j D + r] (docs/algorithm.md section 2).
template <class T>
CMatrix decimate(const Eigen::Ref<const RowMatrix<std::complex<T>>>& x, int decimation, int n_threads);

struct RadialPeak {
  int beam = 0, i_a = 0, i_v = 0;
  double value = 0.0;  // P1 = |d_TA^H y_b|^2 / K'   (Eq. 26)
};
/// Step 1 (Eqs. 20, 23, 25, 26) over every beam, a_r and v_r of the grid.
RadialPeak radial_search(const Plan& plan, const CMatrix& r);

struct SteeringPeak {
  int i_theta = 0, i_omega = 0;
  double value = 0.0;  // P2 = |<A_SA, X_c>_F|^2 / (M K')   (Eq. 29)
};
/// Step 2 (Eqs. 27-29) after compensating the common phase of (v_r, a_r).
SteeringPeak steering_search(const Plan& plan, const CMatrix& r, double v_r, double a_r);

/// Direct 4-D search (Sec. 3.3): argmax of |<A(u), R>|^2 over the full grid, atoms on the fly.
std::array<int, 4> search_4d(const Plan& plan, const CMatrix& r);

/// <A(u), R>_F = sum_{m,j} R[m,j] exp(+i psi_m(t_j; u)).
std::complex<double> correlate(const Plan& plan, const CMatrix& r, const Params& u);

struct CostDerivatives {
  std::complex<double> c;     // <A(u), R>_F
  double cost = 0.0;          // J = |c|^2 / (M K')
  Eigen::Vector4d grad;       // dJ/du
  Eigen::Matrix4d hess;       // d2J/du2
};
/// Exact value, gradient and Hessian of the single-target cost (from 15 moments, one data pass).
CostDerivatives cost_derivatives(const Plan& plan, const CMatrix& r, const Params& u);

struct Refinement {
  Params u{};
  std::complex<double> c{};
  double cost = 0.0;
  RefineStatus status = RefineStatus::NotRefined;
  int iterations = 0;
};
/// Bound-constrained Levenberg-Marquardt maximisation of J from u0 (docs/algorithm.md section 4).
Refinement refine(const Plan& plan, const CMatrix& r, const Params& u0);

/// Step 3 (Eqs. 30, 31): R <- R - alpha_work A(u); returns ||R||_F^2 after the update.
double cancel(const Plan& plan, CMatrix& r, const Params& u, std::complex<double> alpha_work);

/// ||R||_F^2, summed in a fixed order.
double energy(const CMatrix& r, int n_threads);

}  // namespace dsrsic::detail
