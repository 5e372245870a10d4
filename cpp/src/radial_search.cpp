// Step 1 (paper Eqs. 20, 23, 25, 26): radial matched filter over (v_r, a_r) for every beam.
//   P1[b, ia, iv] = | sum_j exp(+i k0 (v t_j + a t_j^2/2)) y_b[j] |^2 / K',  y_b = w_b^H R
// The correlation is linear, so it is evaluated per sensor and a_r,
//   Z_a[m, iv] = sum_j (R[m, j] chirp_a[j]) exp(+i k0 v_iv t_j),
// and the beams follow from the small product beam_conj (N_b x M) * Z_a (M x N_v).
// Z_a is computed either
//   * by one FFT per sensor when the v_r grid maps onto DFT bins (Plan::fft_len > 0):
//     Z_a[m, i] = post[i] * sum_j (R[m, j] chirp_a[j] pre[j]) exp(+2 pi i i j / L), O(M L log L); or
//   * as a matrix product with the Doppler phasor table (or phasors generated on the fly), O(M K' N_v).
// Only the a_r points of Plan::a_search are evaluated (the others are unresolvable, section 3 of
// docs/algorithm.md). Work is split into fixed tasks, each summed in a fixed order by one thread, so the
// result does not depend on the thread count.
#include <algorithm>
#include <cmath>

#include <unsupported/Eigen/FFT>

#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

namespace {

constexpr int kVBlock = 32;       // v_r columns per matrix-product task
constexpr int kTimeChunk = 1024;  // time samples per on-the-fly Doppler block

// One FFT plan cache per thread (Eigen::FFT keeps mutable twiddle tables).
Eigen::FFT<double>& thread_fft() {
  thread_local Eigen::FFT<double> fft = [] {
    Eigen::FFT<double> f;
    f.SetFlag(Eigen::FFT<double>::Unscaled);
    return f;
  }();
  return fft;
}

// out[i] = sum_j seq[j] exp(+i k0 v_i t_j) for every v_i of the grid, by one L-point FFT.
template <class Seq, class Out>
void transform(const Plan& plan, const Seq& seq, Out&& out) {
  const int Kw = plan.n_work, L = plan.fft_len, Nv = static_cast<int>(plan.v_grid.size());
  thread_local std::vector<std::complex<double>> in, res;
  thread_local int zero_from = 0;  // in[zero_from ..) is known to be zero
  if (static_cast<int>(in.size()) != L) {
    in.assign(L, 0.0);
    res.resize(L);
    zero_from = 0;
  }
  for (int j = 0; j < Kw; ++j) in[j] = seq(j) * plan.fft_pre(j);
  if (zero_from > Kw) std::fill(in.begin() + Kw, in.begin() + zero_from, std::complex<double>(0.0));
  zero_from = Kw;
  thread_fft().inv(res, in);  // unscaled: res[i] = sum_j in[j] exp(+2 pi i i j / L)
  for (int i = 0; i < Nv; ++i) out(i) = res[i % L] * plan.fft_post(i);
}

void spectra_fft(const Plan& plan, const std::vector<const CMatrix*>& dechirped, std::vector<Eigen::MatrixXcd>& z) {
  const int M = static_cast<int>(dechirped.empty() ? 0 : dechirped[0]->rows());  // sensors or beams
  const int Na = static_cast<int>(dechirped.size());
#pragma omp parallel for schedule(static) num_threads(plan.n_threads)
  for (int task = 0; task < Na * M; ++task) {
    const int ka = task / M, m = task % M;
    transform(plan, [&](int j) { return (*dechirped[ka])(m, j); }, [&](int i) -> std::complex<double>& { return z[ka](m, i); });
  }
}

void spectra_direct(const Plan& plan, const std::vector<const CMatrix*>& dechirped, std::vector<Eigen::MatrixXcd>& z) {
  const int M = plan.n_sensors, Kw = plan.n_work;
  const int Na = static_cast<int>(dechirped.size()), Nv = static_cast<int>(plan.v_grid.size());
  const int nvb = (Nv + kVBlock - 1) / kVBlock;
  const bool table = plan.doppler.size() > 0;
#pragma omp parallel for schedule(static) num_threads(plan.n_threads)
  for (int task = 0; task < Na * nvb; ++task) {
    const int ka = task / nvb, v0 = (task % nvb) * kVBlock, nv = std::min(kVBlock, Nv - v0);
    if (table) {
      z[ka].middleCols(v0, nv).noalias() = *dechirped[ka] * plan.doppler.middleCols(v0, nv);
    } else {
      Eigen::MatrixXcd acc = Eigen::MatrixXcd::Zero(M, nv);
      Eigen::MatrixXcd e(kTimeChunk, nv);
      for (int j0 = 0; j0 < Kw; j0 += kTimeChunk) {
        const int len = std::min(kTimeChunk, Kw - j0);
        for (int c = 0; c < nv; ++c) {
          const double w = plan.k0 * plan.v_grid[v0 + c];
          quad_phasor(QuadPhase{w * plan.time(j0), w * plan.dt, 0.0}, len, e.col(c).data());
        }
        acc.noalias() += dechirped[ka]->middleCols(j0, len) * e.topRows(len);
      }
      z[ka].middleCols(v0, nv) = acc;
    }
  }
}

}  // namespace

double parabolic_offset(double fm, double f0, double fp) {
  const double den = fm - 2.0 * f0 + fp;
  if (!(den < 0.0)) return 0.0;
  return std::min(0.5, std::max(-0.5, 0.5 * (fm - fp) / den));
}

namespace {

// B[ka] = beam_conj * Z[ka] of the residual r (all beams, kept a_r, v_r grid).
std::vector<Eigen::MatrixXcd> beam_map(const Plan& plan, const CMatrix& r) {
  const int M = plan.n_sensors, Kw = plan.n_work;
  const int Na = static_cast<int>(plan.a_search.size()), Nv = static_cast<int>(plan.v_grid.size());
  std::vector<CMatrix> storage(Na);
  std::vector<const CMatrix*> dechirped(Na, &r);  // a_r = 0: the chirp is 1, use R itself
  for (int ka = 0; ka < Na; ++ka) {
    if (plan.a_grid[plan.a_search[ka]] == 0.0) continue;
    storage[ka].resize(M, Kw);
    for (int m = 0; m < M; ++m) storage[ka].row(m) = r.row(m).cwiseProduct(plan.chirp.row(plan.a_search[ka]));
    dechirped[ka] = &storage[ka];
  }
  const int Nb = static_cast<int>(plan.beam_conj.rows());
  std::vector<Eigen::MatrixXcd> b(Na);
  if (plan.fft_len > 0 && Nb < M) {
    // fewer beams than sensors (e.g. the broadside sum): beamform first, one FFT per beam
    std::vector<CMatrix> beams(Na);
    std::vector<const CMatrix*> src(Na);
    for (int ka = 0; ka < Na; ++ka) {
      beams[ka].noalias() = plan.beam_conj * *dechirped[ka];
      src[ka] = &beams[ka];
      b[ka].resize(Nb, Nv);
    }
    spectra_fft(plan, src, b);
    return b;
  }
  std::vector<Eigen::MatrixXcd> z(Na, Eigen::MatrixXcd(M, Nv));
  if (plan.fft_len > 0)
    spectra_fft(plan, dechirped, z);
  else
    spectra_direct(plan, dechirped, z);
  for (int ka = 0; ka < Na; ++ka) b[ka].noalias() = plan.beam_conj * z[ka];
  return b;
}

// Global maximum of |B|^2 / K' (ties: smallest b, then a_r, then v_r) and the parabolic v_r offset.
RadialPeak map_peak(const Plan& plan, const std::vector<Eigen::MatrixXcd>& b) {
  const int Na = static_cast<int>(b.size()), Nv = static_cast<int>(plan.v_grid.size());
  const int Nb = static_cast<int>(plan.beam_conj.rows());
  const double Kw = plan.n_work;
  RadialPeak best;
  best.value = -1.0;
  int kbest = 0;
  std::vector<double> cells;
  cells.reserve(static_cast<std::size_t>(Nb) * Na * Nv);
  for (int ib = 0; ib < Nb; ++ib)
    for (int ka = 0; ka < Na; ++ka)
      for (int iv = 0; iv < Nv; ++iv) {
        const double p = std::norm(b[ka](ib, iv)) / Kw;
        cells.push_back(p);
        if (p > best.value) {
          best.beam = ib;
          best.i_v = iv;
          best.value = p;
          kbest = ka;
        }
      }
  double off = 0.0;
  if (best.i_v > 0 && best.i_v + 1 < Nv)
    off = parabolic_offset(std::abs(b[kbest](best.beam, best.i_v - 1)), std::abs(b[kbest](best.beam, best.i_v)),
                           std::abs(b[kbest](best.beam, best.i_v + 1)));
  best.v_interp = plan.v_grid[best.i_v] + off * plan.grid.v_r.step();
  best.i_a = plan.a_search[kbest];
  best.n_cells = static_cast<long long>(cells.size());
  auto mid = cells.begin() + static_cast<std::ptrdiff_t>(cells.size() / 2);
  std::nth_element(cells.begin(), mid, cells.end());
  best.noise_work = plan.n_sensors * *mid / std::log(2.0);
  return best;
}

}  // namespace

RadialPeak radial_search(const Plan& plan, const CMatrix& r) { return map_peak(plan, beam_map(plan, r)); }

RadialMap::RadialMap(const Plan& plan, const CMatrix& r) : plan_(plan), b_(beam_map(plan, r)) {}

RadialPeak RadialMap::peak() const { return map_peak(plan_, b_); }

void RadialMap::add_atom(const Params& u, std::complex<double> alpha) {
  const Plan& plan = plan_;
  const int M = plan.n_sensors, Kw = plan.n_work, nt = plan.map_terms;
  const int Na = static_cast<int>(plan.a_search.size()), Nv = static_cast<int>(plan.v_grid.size());
  const int Nb = static_cast<int>(plan.beam_conj.rows());
  const double kd = plan.k0 * plan.ula.spacing, s0 = u[0], w = u[1], v = u[2], a = u[3];
  // G_n(b) = sum_m conj(w_b[m]) e^{-i k0 m d (s0 + w t_c)} (-i k0 m d w)^n / n!
  Eigen::MatrixXcd g(Nb, nt);
  for (int n = 0; n < nt; ++n) {
    Eigen::VectorXcd coef(M);
    double fact = 1.0;
    for (int q = 2; q <= n; ++q) fact *= q;
    for (int m = 0; m < M; ++m)
      coef(m) = std::polar(1.0, -kd * m * (s0 + w * plan.map_tc)) *
                std::pow(std::complex<double>(0.0, -kd * m * w), n) / fact;
    g.col(n) = plan.beam_conj * coef;
  }
  // F_n(v) per kept a_r, one FFT each; psi_0 = k0 (v t + a t^2/2)
  std::vector<Eigen::MatrixXcd> f(Na, Eigen::MatrixXcd(nt, Nv));
  CVector common(Kw);
  for (int j = 0; j < Kw; ++j) {
    const double t = plan.time(j);
    common(j) = std::polar(1.0, -plan.k0 * (v * t + 0.5 * a * t * t));
  }
#pragma omp parallel for schedule(static) num_threads(plan.n_threads)
  for (int task = 0; task < Na * nt; ++task) {
    const int ka = task / nt, n = task % nt, ia = plan.a_search[ka];
    transform(plan, [&](int j) { return plan.tau_pow(n, j) * common(j) * plan.chirp(ia, j); },
              [&](int i) -> std::complex<double>& { return f[ka](n, i); });
  }
  for (int ka = 0; ka < Na; ++ka) b_[ka].noalias() += alpha * (g * f[ka]);
}

}  // namespace dsrsic::detail
