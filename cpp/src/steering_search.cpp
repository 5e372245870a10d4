// Step 2 (paper Eqs. 27-29): after compensating the common phase of (v_r, a_r), search (theta0, omega_e):
//   P2[ith, iw] = | sum_{m,j} exp(+i k0 m d (s_ith + w_iw t_j)) Xc[m, j] |^2 / (M K').
// Factorised exactly as sum_m steer[ith, m] Q[m, iw] with Q[m, iw] = sum_j Xc[m, j] exp(+i k0 m d w t_j):
// O(N_omega M K' + N_theta N_omega M) instead of O(N_theta N_omega M K').
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

SteeringPeak steering_search(const Plan& plan, const CMatrix& r, double v_r, double a_r) {
  const int M = plan.n_sensors, Kw = plan.n_work;
  const int Nw = static_cast<int>(plan.w_grid.size());
  Eigen::MatrixXcd q(M, Nw);
#pragma omp parallel for collapse(2) schedule(static) num_threads(plan.n_threads)
  for (int m = 0; m < M; ++m)
    for (int iw = 0; iw < Nw; ++iw)
      q(m, iw) = dot_phasor(r.row(m).data(), Kw, plan.phase({0.0, plan.w_grid[iw], v_r, a_r}, m));
  const Eigen::MatrixXd p2 = (plan.steer * q).cwiseAbs2() / (static_cast<double>(M) * Kw);
  SteeringPeak best;
  best.value = -1.0;
  for (int ith = 0; ith < p2.rows(); ++ith)
    for (int iw = 0; iw < Nw; ++iw)
      if (p2(ith, iw) > best.value) best = {ith, iw, p2(ith, iw)};
  return best;
}

std::complex<double> correlate(const Plan& plan, const CMatrix& r, const Params& u) {
  std::complex<double> c = 0.0;
  for (int m = 0; m < plan.n_sensors; ++m) c += dot_phasor(r.row(m).data(), plan.n_work, plan.phase(u, m));
  return c;
}

}  // namespace dsrsic::detail
