// Local refinement (paper Sec. 3.2 "Refinement", Algorithm 1 line 8), docs/algorithm.md section 4.
// Maximises the exact single-target cost with the amplitude concentrated out,
//   J(u) = |c(u)|^2 / (M K'),  c(u) = sum_{m,j} R[m, j] exp(+i psi_m(t_j; u)),
// over the search box by a bound-constrained Levenberg-Marquardt iteration. The phase is linear in
// u = (s0, omega_e, v_r, a_r) with basis g = k0 (m d, m d t, t, t^2/2), so
//   dc/du_p = i sum g_p z,   d2c/du_p du_q = - sum g_p g_q z,   z = R exp(i psi),
// and everything follows from the 15 moments mu(i, l) = sum m^i t^l z (i <= 2, l <= 4).
#include <cmath>
#include <vector>

#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/bounded_step.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

CostDerivatives cost_derivatives(const Plan& plan, const CMatrix& r, const Params& u) {
  const int M = plan.n_sensors, Kw = plan.n_work;
  std::complex<double> mu[3][5];
  atom_moments(plan, r, u, mu);
  const double k0 = plan.k0, d = plan.ula.spacing, norm = static_cast<double>(M) * Kw;
  const std::complex<double> I(0.0, 1.0);
  CostDerivatives out;
  out.c = mu[0][0];
  out.cost = std::norm(out.c) / norm;
  std::complex<double> dc[4];
  for (int p = 0; p < 4; ++p) {
    const PhaseBasis& b = kPhaseBasis[p];
    dc[p] = I * (k0 * std::pow(d, b.dexp) * b.f) * mu[b.i][b.l];
  }
  for (int p = 0; p < 4; ++p) {
    out.grad(p) = 2.0 * std::real(std::conj(out.c) * dc[p]) / norm;
    for (int q = 0; q < 4; ++q) {
      const PhaseBasis &bp = kPhaseBasis[p], &bq = kPhaseBasis[q];
      const std::complex<double> d2c = -(k0 * k0 * std::pow(d, bp.dexp + bq.dexp) * bp.f * bq.f) *
                                       mu[bp.i + bq.i][bp.l + bq.l];
      out.hess(p, q) = 2.0 * std::real(std::conj(dc[p]) * dc[q] + std::conj(out.c) * d2c) / norm;
    }
  }
  return out;
}

Refinement refine(const Plan& plan, const CMatrix& r, const Params& u0, double step_tol) {
  const double tol = step_tol > 0 ? step_tol : plan.options.refine_step_tol;
  constexpr int kMaxTries = 12;
  // J is a sum of ~M K' terms: relative changes below this are rounding, not progress (accepted).
  constexpr double kRoundoff = 1e-12;
  Refinement res;
  res.u = u0;
  for (int p = 0; p < 4; ++p) res.u[p] = std::min(std::max(res.u[p], plan.lower[p]), plan.upper[p]);
  CostDerivatives cd = cost_derivatives(plan, r, res.u);
  double mu = 1e-3;
  res.status = RefineStatus::MaxIterationsReached;
  for (int it = 0; it < plan.options.max_refine_iterations; ++it) {
    res.iterations = it + 1;
    if (!(cd.cost > 0.0)) {  // nothing to refine (all-zero residual)
      res.status = RefineStatus::Converged;
      break;
    }
    const Eigen::Matrix4d nmat = -cd.hess;
    // Free set: inside the box or pushed inwards, and observable (non-zero curvature).
    int free_idx[4], nf = 0;
    for (int p = 0; p < 4; ++p) {
      const bool at_lo = res.u[p] <= plan.lower[p] && cd.grad(p) <= 0;
      const bool at_hi = res.u[p] >= plan.upper[p] && cd.grad(p) >= 0;
      const bool fixed = plan.lower[p] == plan.upper[p];
      if (!at_lo && !at_hi && !fixed && nmat(p, p) != 0.0) free_idx[nf++] = p;
    }
    if (nf == 0) {
      res.status = RefineStatus::Converged;
      break;
    }
    Eigen::MatrixXd ns(nf, nf);
    Eigen::VectorXd gs(nf), scale(nf);
    for (int a = 0; a < nf; ++a) scale(a) = 1.0 / std::sqrt(std::abs(nmat(free_idx[a], free_idx[a])));
    Eigen::VectorXd xf(nf), lof(nf), hif(nf);
    for (int a = 0; a < nf; ++a) {
      xf(a) = res.u[free_idx[a]];
      lof(a) = plan.lower[free_idx[a]];
      hif(a) = plan.upper[free_idx[a]];
    }
    for (int a = 0; a < nf; ++a) {
      gs(a) = cd.grad(free_idx[a]) * scale(a);
      for (int b = 0; b < nf; ++b) ns(a, b) = nmat(free_idx[a], free_idx[b]) * scale(a) * scale(b);
    }
    bool accepted = false;
    double step_scaled = 0.0;
    for (int tries = 0; tries < kMaxTries && !accepted; ++tries) {
      // Damped Newton step of the free coordinates, pinned at the box (dsrsic/detail/bounded_step.hpp).
      Eigen::VectorXd delta_s;
      const bool pd = bounded_damped_step(ns, gs, mu, xf, lof, hif, scale, delta_s);
      if (!pd) {
        mu *= 10.0;
        continue;
      }
      Params trial = res.u;
      double predicted = 0.0;  // scaled size of the proposed step
      for (int a = 0; a < nf; ++a) {
        const int p = free_idx[a];
        trial[p] = std::min(std::max(trial[p] + delta_s(a) * scale(a), plan.lower[p]), plan.upper[p]);
        predicted = std::max(predicted, std::abs(trial[p] - res.u[p]) / (scale(a) * std::sqrt(cd.cost)));
      }
      if (predicted < tol && mu <= 1e-2) {
        // the (nearly undamped) Newton step is already below the tolerance: take it without evaluating the
        // derivatives there (the error left is of the order of its square); c is recomputed at the final
        // point so that the LS amplitude and the cancellation stay exact (Eqs. 30, 31)
        res.u = trial;
        cd.c = correlate(plan, r, trial);
        cd.cost = std::norm(cd.c) / (static_cast<double>(plan.n_sensors) * plan.n_work);
        accepted = true;
        step_scaled = predicted;
        break;
      }
      const CostDerivatives cd_trial = cost_derivatives(plan, r, trial);
      if (cd_trial.cost < cd.cost * (1.0 - kRoundoff)) {  // worse beyond rounding: damp more
        mu *= 10.0;
        continue;
      }
      for (int a = 0; a < nf; ++a) {
        // |delta_p| sqrt(|N_pp| / J): the step in units of the cost's curvature width (dimensionless)
        const int p = free_idx[a];
        step_scaled = std::max(step_scaled, std::abs(trial[p] - res.u[p]) / (scale(a) * std::sqrt(cd.cost)));
      }
      res.u = trial;
      cd = cd_trial;
      accepted = true;
      mu = std::max(mu / 10.0, 1e-12);
    }
    if (!accepted || step_scaled < tol) {
      res.status = RefineStatus::Converged;
      break;
    }
  }
  res.c = cd.c;
  res.cost = cd.cost;
  return res;
}

}  // namespace dsrsic::detail
