// Step 1 (paper Eqs. 20, 23, 25, 26): radial matched filter over (v_r, a_r) for every beam.
//   P1[b, ia, iv] = | sum_n exp(+i k0 v tau_n) y''_b,a[n] |^2 / ||g_v||^2,
//   y''_b,a = F (chirp_a .* w_b^H R)   (the search stream, detail/search_stream.hpp; F = I, tau = t and
//   ||g_v||^2 = K' when it is off, which is Eq. 26 itself).
// The correlation is linear, so it is evaluated per sensor and a_r,
//   Z_a[m, iv] = sum_n F(R[m, :] chirp_a)[n] exp(+i k0 v_iv tau_n),
// and the beams follow from the small product beam_conj (N_b x M) * Z_a (M x N_v).
// Z_a is computed either
//   * by one FFT per sensor when the v_r grid maps onto DFT bins of the stream (Plan::fft_len > 0):
//     Z_a[m, i] = post[i] * sum_n (z[n] pre[n]) exp(+2 pi i i n / L), O(M L log L), four rows side by side
//     (FftPlan::inverse_lanes); or
//   * as a matrix product with the Doppler phasor table (or phasors generated on the fly), O(M K'' N_v).
// Only the a_r points of Plan::a_search are evaluated (the others are unresolvable, section 3 of
// docs/algorithm.md). Work is split into fixed tasks, each summed in a fixed order by one thread, so the
// result does not depend on the thread count.
#include <algorithm>
#include <cmath>

#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/order_statistic.hpp"
#include "dsrsic/detail/simd4.hpp"
#include "dsrsic/detail/small_products.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

namespace {

constexpr int kVBlock = 32;       // v_r columns per matrix-product task
constexpr int kTimeChunk = 1024;  // time samples per on-the-fly Doppler block
constexpr double kParallelFirWork = 16384.0;  // search-stream multiply-adds from which to_stream makes tasks

// a b written out: std::complex's operator* adds a NaN-recovery branch (a library call) to every product
inline std::complex<double> cmul(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

// out(l, i) = sum_n z_l[n] exp(+i k0 v_i tau_n) for every v_i of the grid and the rows z_0 .. z_{rows-1}
// (rows <= kFftLanes stream rows), by one L-point FFT of the four rows side by side (FftPlan::inverse_lanes;
// the plan is immutable and shared, the lane buffer the calling thread's). Unused lanes are zero. Every row
// goes through this path, so a row's spectrum does not depend on the rows beside it (lanes never mix).
template <class Out>
void transform_rows(const RadialView& plan, const std::complex<double>* const* z, int rows, Out&& out) {
  constexpr int W = 2 * kFftLanes;  // doubles per element in lane layout
  const int Ks = plan.tables.stream.n_out, L = plan.tables.fft_len, Nv = static_cast<int>(plan.tables.v_grid.size());
  thread_local std::vector<double> in_buf, res_buf;
  thread_local int zero_from = 0;  // in_buf's elements [zero_from ..) are known to be zero
  if (static_cast<int>(in_buf.size()) != W * L) {
    in_buf.assign(static_cast<std::size_t>(W) * L, 0.0);
    res_buf.resize(static_cast<std::size_t>(W) * L);
    zero_from = 0;
  }
  double* const in = in_buf.data();
  double* const res = res_buf.data();
  const std::complex<double>* pre = plan.tables.fft_pre.data();
  const std::complex<double>* post = plan.tables.fft_post.data();
  if (zero_from > Ks)
    std::fill(in + W * static_cast<std::ptrdiff_t>(Ks), in + W * static_cast<std::ptrdiff_t>(zero_from), 0.0);
  for (int n = 0; n < Ks; ++n) {
    double* e = in + W * static_cast<std::ptrdiff_t>(n);
    for (int l = 0; l < kFftLanes; ++l) {
      const std::complex<double> v = l < rows ? cmul(z[l][n], pre[n]) : std::complex<double>(0.0);
      e[l] = v.real();
      e[kFftLanes + l] = v.imag();
    }
  }
  zero_from = Ks;
  plan.tables.fft_plan->inverse_lanes(in, res);  // unscaled: res[i] = sum_n in[n] exp(+2 pi i i n / L)
  for (int l = 0; l < rows; ++l)
    for (int i = 0, bin = 0; i < Nv; ++i, bin = bin + 1 == L ? 0 : bin + 1) {  // bin = i mod L, no division
      const double* e = res + W * static_cast<std::ptrdiff_t>(bin);
      out(l, i) = cmul(std::complex<double>(e[l], e[kFftLanes + l]), post[i]);
    }
}

// The search stream of every row of `rows` (K' columns -> K'' columns), one row per task (each row is a
// filter pass of its own, so the result does not depend on the thread count). Threads only when the filter
// work (rows x K'' x taps multiply-adds) outweighs the cost of a parallel region: the data rows of the
// first map, not the few term rows of a map update.
CMatrix to_stream(const RadialView& plan, const CMatrix& rows) {
  const int R = static_cast<int>(rows.rows());
  CMatrix out(R, plan.tables.stream.n_out);
  const double work = static_cast<double>(R) * plan.tables.stream.n_out * plan.tables.stream.taps.size();
  const int tw = (team_tasks() && work >= kParallelFirWork) ? team_pieces(R) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int r = piece_begin(pk, tw, R); r < piece_begin(pk + 1, tw, R); ++r) {
      plan.tables.stream.apply(rows.row(r).data(), out.row(r).data());
    }
  };
  DSRSIC_TEAM_PIECES(tw, piece);
  return out;
}

void spectra_fft(const RadialView& plan, const std::vector<const CMatrix*>& dechirped, std::vector<Eigen::MatrixXcd>& z) {
  const int M = static_cast<int>(dechirped.empty() ? 0 : dechirped[0]->rows());  // sensors or beams
  const int Na = static_cast<int>(dechirped.size());
  const int groups = (M + kFftLanes - 1) / kFftLanes;  // rows side by side in one lane transform
  const int tw = (team_tasks()) ? team_pieces(Na * groups) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int task = piece_begin(pk, tw, Na * groups); task < piece_begin(pk + 1, tw, Na * groups); ++task) {
      const int ka = task / groups, r0 = (task % groups) * kFftLanes, rows = std::min(kFftLanes, M - r0);
      const std::complex<double>* src[kFftLanes] = {};
      for (int l = 0; l < rows; ++l) src[l] = dechirped[ka]->row(r0 + l).data();
      transform_rows(plan, src, rows, [&](int l, int i) -> std::complex<double>& { return z[ka](r0 + l, i); });
    }
  };
  DSRSIC_TEAM_PIECES(tw, piece);
}

void spectra_direct(const RadialView& plan, const std::vector<const CMatrix*>& dechirped, std::vector<Eigen::MatrixXcd>& z) {
  const int M = plan.axis.n_sensors, Ks = plan.tables.stream.n_out;
  const int Na = static_cast<int>(dechirped.size()), Nv = static_cast<int>(plan.tables.v_grid.size());
  const int nvb = (Nv + kVBlock - 1) / kVBlock;
  const bool table = plan.tables.doppler.size() > 0;
  const int tw = (team_tasks()) ? team_pieces(Na * nvb) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int task = piece_begin(pk, tw, Na * nvb); task < piece_begin(pk + 1, tw, Na * nvb); ++task) {
      const int ka = task / nvb, v0 = (task % nvb) * kVBlock, nv = std::min(kVBlock, Nv - v0);
      if (table) {
        z[ka].middleCols(v0, nv).noalias() = *dechirped[ka] * plan.tables.doppler.middleCols(v0, nv);
      } else {
        Eigen::MatrixXcd acc = Eigen::MatrixXcd::Zero(M, nv);
        Eigen::MatrixXcd e(kTimeChunk, nv);
        for (int j0 = 0; j0 < Ks; j0 += kTimeChunk) {
          const int len = std::min(kTimeChunk, Ks - j0);
          for (int c = 0; c < nv; ++c) {
            const double w = plan.axis.k0 * plan.tables.v_grid[v0 + c];
            quad_phasor(QuadPhase{w * (plan.tables.stream.t0 + plan.tables.stream.dt * j0), w * plan.tables.stream.dt, 0.0}, len,
                        e.col(c).data());
          }
          acc.noalias() += dechirped[ka]->middleCols(j0, len) * e.topRows(len);
        }
        z[ka].middleCols(v0, nv) = acc;
      }
    }
  };
  DSRSIC_TEAM_PIECES(tw, piece);
}

}  // namespace

double parabolic_offset(double fm, double f0, double fp) {
  const double den = fm - 2.0 * f0 + fp;
  if (!(den < 0.0)) return 0.0;
  return std::min(0.5, std::max(-0.5, 0.5 * (fm - fp) / den));
}

namespace {

// B[ka] = beam_conj * Z[ka] of the residual r (all beams, kept a_r, v_r grid).
std::vector<Eigen::MatrixXcd> beam_map(const RadialView& plan, const CMatrix& r) {
  const int M = plan.axis.n_sensors, Kw = plan.axis.n_work;
  const int Na = static_cast<int>(plan.tables.a_search.size()), Nv = static_cast<int>(plan.tables.v_grid.size());
  const bool filtered = plan.tables.stream.factor > 1;
  std::vector<CMatrix> storage(Na);
  std::vector<const CMatrix*> dechirped(Na, &r);  // a_r = 0: the chirp is 1, use R itself
  for (int ka = 0; ka < Na; ++ka) {
    if (plan.tables.a_grid[plan.tables.a_search[ka]] == 0.0) continue;
    storage[ka].resize(M, Kw);
    for (int m = 0; m < M; ++m) storage[ka].row(m) = r.row(m).cwiseProduct(plan.tables.chirp.row(plan.tables.a_search[ka]));
    dechirped[ka] = &storage[ka];
  }
  const int Nb = static_cast<int>(plan.beams.beam_conj.rows());
  std::vector<Eigen::MatrixXcd> b(Na);
  if (plan.tables.fft_len > 0 && plan.tables.beams_first) {
    // one FFT per beam of the (stream) time axis; the stream is taken where it has fewer rows: of the
    // beams when N_b < M, else of the sensors before beamforming (same sums: both steps are linear)
    std::vector<CMatrix> beams(Na);
    std::vector<const CMatrix*> src(Na);
    for (int ka = 0; ka < Na; ++ka) {
      if (filtered && Nb >= M) {
        combine_rows(plan.beams.beam_conj, to_stream(plan, *dechirped[ka]), beams[ka]);
      } else {
        combine_rows(plan.beams.beam_conj, *dechirped[ka], beams[ka]);
        if (filtered) beams[ka] = to_stream(plan, beams[ka]);
      }
      src[ka] = &beams[ka];
      b[ka].resize(Nb, Nv);
    }
    spectra_fft(plan, src, b);
    return b;
  }
  if (filtered) {
    for (int ka = 0; ka < Na; ++ka) {
      storage[ka] = to_stream(plan, *dechirped[ka]);
      dechirped[ka] = &storage[ka];
    }
  }
  std::vector<Eigen::MatrixXcd> z(Na, Eigen::MatrixXcd(M, Nv));
  if (plan.tables.fft_len > 0)
    spectra_fft(plan, dechirped, z);
  else
    spectra_direct(plan, dechirped, z);
  for (int ka = 0; ka < Na; ++ka) b[ka].noalias() = plan.beams.beam_conj * z[ka];
  return b;
}

// Global maximum of |B|^2 / ||g_v||^2 (ties: smallest b, then a_r, then v_r) and the parabolic v_r offset.
// One pass in the storage order of B (column-major N_b x N_v per kept a_r) forms the cells and the maximum
// of every row of N_b cells; a second pass over the rows whose maximum is the global one finds the smallest
// (b, a_r, v_r) index holding it, which is the cell a scan in (b, a_r, v_r) order with a strict '>' would
// keep. The median of the cells (the
// noise estimate) does not depend on their order.
DSRSIC_TARGET_CLONES
RadialPeak map_peak(const RadialView& plan, const std::vector<Eigen::MatrixXcd>& b, std::vector<double>& cells,
                    bool with_noise) {
  const int Na = static_cast<int>(b.size()), Nv = static_cast<int>(plan.tables.v_grid.size());
  const int Nb = static_cast<int>(plan.beams.beam_conj.rows());
  const double* cell_norm = plan.tables.stream.cell_norm.data();
  const std::size_t per_a = static_cast<std::size_t>(Nb) * Nv;
  thread_local std::vector<double> inv_norm;
  cells.resize(per_a * Na);
  inv_norm.resize(Nv);
  for (int iv = 0; iv < Nv; ++iv) inv_norm[iv] = 1.0 / cell_norm[iv];  // N_v divisions, not one per cell
  // cell = (re re + im im) g, 4 beams at a time; the last Nb % 4 beams of a row as the row's last four
  // (recomputing up to three cells, which get the same value), or from a zero-padded copy when Nb < 4, so
  // that every cell comes from the same operations (the x86-64-v3 clone may fuse products and sum into
  // FMAs: a last-bit difference to the default clone, as in the other kernels). NaN cells never win.
  using simd::V4;
  const auto cells4 = [](const double* zk, V4 g4) DSRSIC_INLINE_LAMBDA {
    const V4 a = simd::load(zk), q = simd::load(zk + 4);  // cells k, k+1 | k+2, k+3 (interleaved)
    const V4 aa = a * a, qq = q * q;
    const V4 sum = simd::lo(aa, qq) + simd::hi(aa, qq);  // cells k, k+2, k+1, k+3
    return simd::shuffle<0, 2, 1, 3>(sum, sum) * g4;
  };
  thread_local std::vector<double> row_top;  // the maximum of each (a_r, v_r) row of N_b cells
  row_top.resize(static_cast<std::size_t>(Na) * Nv);
  double top = -1.0;
  for (int ka = 0; ka < Na; ++ka) {
    const double* z = reinterpret_cast<const double*>(b[ka].data());  // interleaved (re, im)
    double* c = cells.data() + ka * per_a;
    for (int iv = 0; iv < Nv; ++iv) {
      const V4 g4 = simd::splat(inv_norm[iv]);
      const std::size_t k0 = static_cast<std::size_t>(iv) * Nb;
      V4 top4 = simd::splat(-1.0);
      int ib = 0;
      for (; ib + 4 <= Nb; ib += 4) {  // = std::norm(B(ib, iv)) / ||g_v||^2 (within 1 ulp)
        const V4 x = cells4(z + 2 * (k0 + ib), g4);
        simd::store(c + k0 + ib, x);
        top4 = simd::max(top4, x);
      }
      double t = -1.0;
      if (ib < Nb && Nb >= 4) {  // the last Nb % 4 cells: the last four of the row again (same operations)
        const V4 x = cells4(z + 2 * (k0 + Nb - 4), g4);
        simd::store(c + k0 + Nb - 4, x);
        top4 = simd::max(top4, x);
      } else if (ib < Nb) {
        const int rest = Nb - ib;
        alignas(32) double zp[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, xp[4];
        std::copy(z + 2 * (k0 + ib), z + 2 * (k0 + Nb), zp);
        simd::store(xp, cells4(zp, g4));
        for (int l = 0; l < rest; ++l) {
          c[k0 + ib + l] = xp[l];
          t = t < xp[l] ? xp[l] : t;
        }
      }
      for (int l = 0; l < 4; ++l) t = t < simd::lane(top4, l) ? simd::lane(top4, l) : t;
      row_top[static_cast<std::size_t>(ka) * Nv + iv] = t;
      top = top < t ? t : top;
    }
  }
  RadialPeak best;
  best.value = top;
  int kbest = 0;
  bool found = false;
  // only the rows whose maximum is the global one hold a cell equal to it
  for (int ka = 0; ka < Na; ++ka) {
    const double* c = cells.data() + ka * per_a;
    for (int iv = 0; iv < Nv; ++iv) {
      if (row_top[static_cast<std::size_t>(ka) * Nv + iv] != top) continue;
      for (int ib = 0; ib < Nb; ++ib)
        if (c[static_cast<std::size_t>(iv) * Nb + ib] == top &&
            (!found || ib < best.beam || (ib == best.beam && (ka < kbest || (ka == kbest && iv < best.i_v))))) {
          best.beam = ib;
          best.i_v = iv;
          kbest = ka;
          found = true;
        }
    }
  }
  if (!found) {  // no cell compares >= -1 (NaN map): the first cell, as the ordered scan reports it
    best.beam = best.i_v = kbest = 0;
    best.value = -1.0;
  }
  double off = 0.0;
  if (best.i_v > 0 && best.i_v + 1 < Nv) {
    auto amp = [&](int iv) { return std::sqrt(std::norm(b[kbest](best.beam, iv)) / cell_norm[iv]); };
    off = parabolic_offset(amp(best.i_v - 1), amp(best.i_v), amp(best.i_v + 1));
  }
  best.v_interp = plan.tables.v_grid[best.i_v] + off * plan.tables.v_step;
  best.i_a = plan.tables.a_search[kbest];
  if (with_noise) best.noise_work = map_noise(plan.axis, cells);
  return best;
}

}  // namespace

double map_noise(const TimeAxis& axis, std::vector<double>& cells) {
  return axis.n_sensors * kth_smallest(cells, cells.size() / 2) / std::log(2.0);
}

RadialPeak radial_search(const RadialView& view, const CMatrix& r) {
  thread_local std::vector<double> cells;
  return map_peak(view, beam_map(view, r), cells, true);
}

RadialPeak radial_search(const Plan& plan, const CMatrix& r) { return radial_search(RadialView{plan, plan, plan}, r); }

RadialMap::RadialMap(const RadialView& view, const CMatrix& r) : plan_(view), b_(beam_map(view, r)) {}

RadialMap::RadialMap(const Plan& plan, const CMatrix& r) : RadialMap(RadialView{plan, plan, plan}, r) {}

RadialPeak RadialMap::peak(bool with_noise) const { return map_peak(plan_, b_, cells_, with_noise); }

double RadialMap::noise() const { return map_noise(plan_.axis, cells_); }

void RadialMap::add_atom(const Params& u, std::complex<double> alpha) {
  const RadialView& plan = plan_;
  const int M = plan.axis.n_sensors, Kw = plan.axis.n_work, nt = plan.tables.map_terms;
  const int Na = static_cast<int>(plan.tables.a_search.size()), Nv = static_cast<int>(plan.tables.v_grid.size());
  const int Nb = static_cast<int>(plan.beams.beam_conj.rows());
  const double kd = plan.axis.k0 * plan.axis.ula.spacing, s0 = u[0], w = u[1], v = u[2], a = u[3];
  // G_n(b) = sum_m conj(w_b[m]) e^{-i k0 m d (s0 + w t_c)} (-i k0 m d w)^n / n!
  Eigen::MatrixXcd g(Nb, nt);
  for (int n = 0; n < nt; ++n) {
    Eigen::VectorXcd coef(M);
    double fact = 1.0;
    for (int q = 2; q <= n; ++q) fact *= q;
    for (int m = 0; m < M; ++m)
      coef(m) = std::polar(1.0, -kd * m * (s0 + w * plan.axis.t_centre)) *
                std::pow(std::complex<double>(0.0, -kd * m * w), n) / fact;
    g.col(n) = plan.beams.beam_conj * coef;
  }
  // F_n(v) per kept a_r, one FFT each of the term's search stream; psi_0 = k0 (v t + a t^2/2)
  std::vector<Eigen::MatrixXcd> f(Na, Eigen::MatrixXcd(nt, Nv));
  CVector common(Kw);  // exp(-i psi_0(t_j)), a quadratic phase in j
  quad_phasor(QuadPhase{-plan.axis.k0 * (v * plan.axis.t0 + 0.5 * a * plan.axis.t0 * plan.axis.t0), -plan.axis.k0 * plan.axis.dt * (v + a * plan.axis.t0),
                        -0.5 * plan.axis.k0 * a * plan.axis.dt * plan.axis.dt},
              Kw, common.data());
  std::vector<CMatrix> terms(Na);
  for (int ka = 0; ka < Na; ++ka) {
    const int ia = plan.tables.a_search[ka];
    CMatrix seq(nt, Kw);
    const bool chirped = plan.tables.a_grid[ia] != 0.0;  // a_r = 0: the chirp is 1
    for (int j = 0; j < Kw; ++j) {
      // (tau_j - t_c)^n e^{-i psi_0(j)} chirp_a[j]
      const std::complex<double> e = chirped ? cmul(common(j), plan.tables.chirp(ia, j)) : common(j);
      for (int n = 0; n < nt; ++n) {
        const double p = plan.axis.tau_pow(n, j);
        seq(n, j) = std::complex<double>(p * e.real(), p * e.imag());
      }
    }
    terms[ka] = plan.tables.stream.factor > 1 ? to_stream(plan, seq) : std::move(seq);
  }
  std::vector<const CMatrix*> term_rows(Na);
  for (int ka = 0; ka < Na; ++ka) term_rows[ka] = &terms[ka];
  spectra_fft(plan, term_rows, f);  // the terms' rows, four per lane transform, as the map's own rows
  for (int ka = 0; ka < Na; ++ka) rank_update(g, f[ka], alpha, b_[ka]);  // B[ka] += alpha G F[ka]
}

}  // namespace dsrsic::detail
