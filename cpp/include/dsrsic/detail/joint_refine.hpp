// Joint refinement of a cluster of targets by variable projection (docs/algorithm.md section 4, "Joint
// refinement"), after the SIC pass and the RELAX backfitting.
//
// With Y = R + sum_{p in cluster} alpha_p A(u_p) (the residual with the cluster added back), atoms
// a_p = vec A(u_p) (unit modulus, ||a_p||^2 = M K') and the n x n Gram matrix G = A^H A, the amplitudes
// are concentrated out,
//   alpha(U) = G^{-1} c,  c_p = <A(u_p), Y>_F,   ||Y - A alpha(U)||^2 = ||Y||^2 - J(U),  J(U) = Re(c^H G^{-1} c),
// and J is maximised over U = (u_1 .. u_n), every u_p in the refinement box, by the bounded Levenberg-Marquardt
// driver of the single-target refinement (dsrsic/detail/lm_driver.hpp) on the Gauss-Newton normal matrix of
// the projected residual (Kaufman's variable projection):
//   J_U = d(A alpha)/dU,  column (p, k) = -i alpha_p g_k a_p   (g of kPhaseBasis),
//   N = 2 Re(J_U^H J_U - (A^H J_U)^H G^{-1} (A^H J_U)),   grad J = 2 Re(J_U^H r),  r = Y - A alpha.
// Every inner product is a moment of the atom kernel: with nu_pq[f] = sum f exp(+i psi(u_p - u_q))
// (atom_moments of a matrix of ones at the parameter difference -- the phase is linear in u) and
// mu_p[f] = sum f exp(+i psi(u_p)) Y,
//   G_pq = nu_pq[1],  (A^H J_U)_{q,(p,k)} = -i alpha_p nu_qp[g_k],
//   (J_U^H J_U)_{(p,k),(q,l)} = conj(alpha_p) alpha_q nu_pq[g_k g_l],
//   (J_U^H r)_{(p,k)} = i conj(alpha_p) (mu_p[g_k] - sum_q alpha_q nu_pq[g_k]),
// so one evaluation costs n data passes and n (n - 1) / 2 passes over the ones (no residual is formed).
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Core>

#include "dsrsic/result.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/plan.hpp"

namespace dsrsic::detail {

/// The clusters of targets that Options::joint_refine refines jointly (each sorted, at least two targets,
/// clusters in order of their first member): Off none, On all targets (n >= 2), Auto the connected
/// components of the graph joining p and q when
///   |sbar_p - sbar_q| M d / lambda < joint_cluster_cells  and  |vbar_p - vbar_q| T / lambda < joint_cluster_cells,
/// with sbar = s0 + omega_e tbar, vbar = v_r + a_r tbar the values at the working time centre tbar and
/// T = K / fs (the spatial condition is dropped for M = 1, which has no angular resolution).
///   params: current estimates u_p = (s0, omega_e, v_r, a_r), in extraction order.
std::vector<std::vector<int>> joint_clusters(const Plan& plan, const std::vector<Params>& params);

/// J(U) = Re(c^H G^{-1} c) = ||Y||^2 - min_alpha ||Y - A(U) alpha||^2 of the data y (M, K') at the
/// parameters u (n >= 1 targets); with grad given, also its gradient 2 Re(J_U^H r) (size 4n, coordinates
/// (s0, omega_e, v_r, a_r) per target: the exact gradient, since r is orthogonal to every atom), and with
/// normal given the Gauss-Newton matrix N of the header. Returns NaN if G is singular.
double joint_cost(const Plan& plan, const CMatrix& y, const std::vector<Params>& u, Eigen::VectorXd* grad = nullptr,
                  Eigen::MatrixXd* normal = nullptr);

struct JointRefinement {
  RefineStatus status = RefineStatus::NotRefined;  ///< NotRefined: nothing changed (see joint_refine)
  int iterations = 0;                              ///< Levenberg-Marquardt iterations spent
  double residual = 0.0;                           ///< ||R||_F^2 on return
};

/// Refines the targets `members` (indices into params / alphas, at least two, distinct) jointly.
///   r      : (M, K') residual with every target cancelled; on return the residual of the new estimates
///   params : estimates in direction-cosine space; members are updated, kept inside [plan.lower, plan.upper]
///   alphas : working-domain amplitudes; members are replaced by the joint LS amplitudes alpha(U)
/// The residual energy never increases: if the final ||r||^2 exceeds the one on entry (or the Gram matrix
/// of the starting atoms is singular), r, params and alphas are left unchanged and the status is
/// NotRefined. Stops (Converged) when an accepted step is below Options::joint_step_tol curvature widths
/// or 12 successive tries improve nothing, and after Options::max_joint_iterations (MaxIterationsReached).
JointRefinement joint_refine(const Plan& plan, CMatrix& r, std::vector<Params>& params,
                             std::vector<std::complex<double>>& alphas, const std::vector<int>& members);

}  // namespace dsrsic::detail
