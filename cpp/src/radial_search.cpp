// Step 1 (paper Eqs. 20, 23, 25, 26): radial matched filter over (v_r, a_r) for every beam.
//   P1[b, ia, iv] = | sum_j exp(+i k0 (v t_j + a t_j^2/2)) y_b[j] |^2 / K',  y_b = w_b^H R
// Evaluated per sensor and a_r as a matrix product with the Doppler phasor table,
//   Z_a[m, iv] = sum_j (R[m, j] chirp_a[j]) doppler[j, iv],
// then beams by the small product beam_conj (N_b x M) * Z_a (M x N_v): the correlation is linear, so this
// equals correlating each beam output. Work is split into fixed (a_r, v_r-block) tasks, each summed in a
// fixed order by one thread: the result does not depend on the thread count.
#include <algorithm>

#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

namespace {
constexpr int kVBlock = 32;     // v_r columns per task
constexpr int kTimeChunk = 1024;  // time samples per on-the-fly Doppler block
}  // namespace

RadialPeak radial_search(const Plan& plan, const CMatrix& r) {
  const int M = plan.n_sensors, Kw = plan.n_work;
  const int Na = static_cast<int>(plan.a_grid.size()), Nv = static_cast<int>(plan.v_grid.size());
  const int nvb = (Nv + kVBlock - 1) / kVBlock;

  std::vector<CMatrix> dechirped(Na);
  for (int ia = 0; ia < Na; ++ia) dechirped[ia].resize(M, Kw);
#pragma omp parallel for collapse(2) schedule(static) num_threads(plan.n_threads)
  for (int ia = 0; ia < Na; ++ia)
    for (int m = 0; m < M; ++m)
      dechirped[ia].row(m) = r.row(m).cwiseProduct(plan.chirp.row(ia));

  std::vector<Eigen::MatrixXcd> z(Na, Eigen::MatrixXcd(M, Nv));
  const bool table = plan.doppler.size() > 0;
#pragma omp parallel for schedule(static) num_threads(plan.n_threads)
  for (int task = 0; task < Na * nvb; ++task) {
    const int ia = task / nvb, v0 = (task % nvb) * kVBlock, nv = std::min(kVBlock, Nv - v0);
    if (table) {
      z[ia].middleCols(v0, nv).noalias() = dechirped[ia] * plan.doppler.middleCols(v0, nv);
    } else {
      Eigen::MatrixXcd acc = Eigen::MatrixXcd::Zero(M, nv);
      Eigen::MatrixXcd e(kTimeChunk, nv);
      for (int j0 = 0; j0 < Kw; j0 += kTimeChunk) {
        const int len = std::min(kTimeChunk, Kw - j0);
        for (int c = 0; c < nv; ++c) {
          const double w = plan.k0 * plan.v_grid[v0 + c];
          quad_phasor(QuadPhase{w * plan.time(j0), w * plan.dt, 0.0}, len, e.col(c).data());
        }
        acc.noalias() += dechirped[ia].middleCols(j0, len) * e.topRows(len);
      }
      z[ia].middleCols(v0, nv) = acc;
    }
  }

  RadialPeak best;
  best.value = -1.0;
  const int Nb = static_cast<int>(plan.beam_conj.rows());
  std::vector<Eigen::MatrixXd> p1(Na);
  for (int ia = 0; ia < Na; ++ia) p1[ia] = (plan.beam_conj * z[ia]).cwiseAbs2() / Kw;
  for (int b = 0; b < Nb; ++b)
    for (int ia = 0; ia < Na; ++ia)
      for (int iv = 0; iv < Nv; ++iv)
        if (p1[ia](b, iv) > best.value) best = {b, ia, iv, p1[ia](b, iv)};
  return best;
}

}  // namespace dsrsic::detail
