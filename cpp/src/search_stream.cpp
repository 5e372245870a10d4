// Search stream of Step 1: Kaiser-windowed sinc design, filter-and-decimate kernel, cell norms and
// matched-filter loss (docs/algorithm.md section 3). Equations in detail/search_stream.hpp.
#include "dsrsic/detail/search_stream.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/detail/simd4.hpp"

namespace dsrsic::detail {

namespace {

constexpr int kMinStreamSamples = 4;

// Kaiser's estimate of the length of a low-pass with attenuation A [dB] and transition width df*dt
// (cycles per input sample), rounded up to the parity of D2 so that the taps centre on tau_n.
int kaiser_length(double transition_cycles, int factor) {
  const double A = kSearchStopbandDb;
  int n = static_cast<int>(std::ceil((A - 7.95) / (2.285 * 2.0 * kPi * transition_cycles))) + 1;
  if ((n - factor) % 2 != 0) ++n;
  return n;
}

std::vector<double> kaiser_sinc(int n, int factor) {
  const double A = kSearchStopbandDb;
  const double beta = 0.1102 * (A - 8.7);
  const double c = 0.5 * (n - 1), i0b = std::cyl_bessel_i(0.0, beta);
  std::vector<double> h(n);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = (i - c) / factor;
    const double sinc = x == 0.0 ? 1.0 : std::sin(kPi * x) / (kPi * x);
    const double r = c > 0 ? (i - c) / c : 0.0;
    const double w = std::cyl_bessel_i(0.0, beta * std::sqrt(std::max(0.0, 1.0 - r * r))) / i0b;
    h[i] = sinc * w;
    sum += h[i];
  }
  for (double& v : h) v /= sum;
  return h;
}

// Polyphase form of the filter: the zero-extended input x[j] (j = offset + q D2 + p) is split into its D2
// phases ph_p[q] = x[offset + q D2 + p], q < Q, so that output n reads ph_{i mod D2}[n + i div D2] for tap i:
// consecutive outputs read consecutive phase samples (one vector load serves two outputs). at[i] is the
// start of tap i's phase run, (i mod D2) Q + i div D2, in complex samples. Every output sums
// h[i] (x[i] + x[N-1-i]) over i = 0, 1, ... in order (symmetric taps), eight outputs at a time (four
// independent add chains; then four, then one by one); ph and out interleaved (re, im).
DSRSIC_TARGET_CLONES void fir_polyphase(const double* ph, const int* at, const double* h, int n_taps, int n_out,
                                        double* out) {
  using simd::V4;
  const int half = n_taps / 2, odd = n_taps % 2;
  int n = 0;
  for (; n + 8 <= n_out; n += 8) {
    V4 a = simd::splat(0.0), b = a, c = a, d = a;  // outputs (n, n+1), (n+2, n+3), ...
    for (int i = 0; i < half; ++i) {
      const double* xi = ph + 2 * (static_cast<std::ptrdiff_t>(at[i]) + n);
      const double* xk = ph + 2 * (static_cast<std::ptrdiff_t>(at[n_taps - 1 - i]) + n);
      const V4 hv = simd::splat(h[i]);
      a += hv * (simd::load(xi) + simd::load(xk));
      b += hv * (simd::load(xi + 4) + simd::load(xk + 4));
      c += hv * (simd::load(xi + 8) + simd::load(xk + 8));
      d += hv * (simd::load(xi + 12) + simd::load(xk + 12));
    }
    if (odd) {
      const double* xm = ph + 2 * (static_cast<std::ptrdiff_t>(at[half]) + n);
      const V4 hv = simd::splat(h[half]);
      a += hv * simd::load(xm);
      b += hv * simd::load(xm + 4);
      c += hv * simd::load(xm + 8);
      d += hv * simd::load(xm + 12);
    }
    simd::store(out + 2 * n, a);
    simd::store(out + 2 * n + 4, b);
    simd::store(out + 2 * n + 8, c);
    simd::store(out + 2 * n + 12, d);
  }
  for (; n + 4 <= n_out; n += 4) {
    V4 a = simd::splat(0.0), b = a;  // outputs (n, n+1) and (n+2, n+3)
    for (int i = 0; i < half; ++i) {  // h[i] = h[N-1-i]
      const double* xi = ph + 2 * (static_cast<std::ptrdiff_t>(at[i]) + n);
      const double* xk = ph + 2 * (static_cast<std::ptrdiff_t>(at[n_taps - 1 - i]) + n);
      const V4 hv = simd::splat(h[i]);
      a += hv * (simd::load(xi) + simd::load(xk));
      b += hv * (simd::load(xi + 4) + simd::load(xk + 4));
    }
    if (odd) {
      const double* xm = ph + 2 * (static_cast<std::ptrdiff_t>(at[half]) + n);
      a += simd::splat(h[half]) * simd::load(xm);
      b += simd::splat(h[half]) * simd::load(xm + 4);
    }
    simd::store(out + 2 * n, a);
    simd::store(out + 2 * n + 4, b);
  }
  for (; n < n_out; ++n) {
    double re = 0.0, im = 0.0;
    for (int i = 0; i < half; ++i) {
      const double* xi = ph + 2 * (static_cast<std::ptrdiff_t>(at[i]) + n);
      const double* xk = ph + 2 * (static_cast<std::ptrdiff_t>(at[n_taps - 1 - i]) + n);
      re += h[i] * (xi[0] + xk[0]);
      im += h[i] * (xi[1] + xk[1]);
    }
    if (odd) {
      const double* xm = ph + 2 * (static_cast<std::ptrdiff_t>(at[half]) + n);
      re += h[half] * xm[0];
      im += h[half] * xm[1];
    }
    out[2 * n] = re;
    out[2 * n + 1] = im;
  }
}

}  // namespace

void SearchStream::apply(const std::complex<double>* in, std::complex<double>* out) const {
  if (factor == 1) {
    std::copy(in, in + n_in, out);
    return;
  }
  const int N = static_cast<int>(taps.size()), F = factor;
  const int Q = n_out + (N - 1) / F + 1;  // phase samples reached by the last output's last tap, + 1
  // the calling thread's scratch (the stream is shared by every thread): the phases and the tap starts
  thread_local std::vector<std::complex<double>> ph;
  thread_local std::vector<int> at;
  ph.resize(static_cast<std::size_t>(F) * Q);
  at.resize(N);
  std::complex<double>* const buf = ph.data();  // plain pointers: no TLS lookup inside the loops
  for (int i = 0; i < N; ++i) at[i] = (i % F) * Q + i / F;
  // one sequential pass over the record: x[j] goes to phase p, sample q, with j - offset = q F + p; it starts
  // at j = max(0, offset) (offset < 0 for every designed filter: N_h > D2) and stops at the record's end
  int j = std::max(0, offset);
  const long long idx0 = static_cast<long long>(j) - offset;
  const int p0 = static_cast<int>(idx0 % F), q0 = static_cast<int>(std::min<long long>(idx0 / F, Q));
  int p = p0, q = q0;
  const auto one = [&] {  // x[j] to its phase, then the next (p, q)
    buf[static_cast<std::ptrdiff_t>(p) * Q + q] = in[j++];
    if (++p == F) {
      p = 0;
      ++q;
    }
  };
  while (p != 0 && j < n_in && q < Q) one();  // up to the first whole group of F samples
  for (; j + F <= n_in && q < Q; j += F, ++q)  // whole groups: sample r of the group to phase r, no branch
    for (int r = 0; r < F; ++r)  // one 16-byte copy per sample (a complex assignment took two 8-byte moves)
      std::memcpy(static_cast<void*>(buf + static_cast<std::ptrdiff_t>(r) * Q + q), in + j + r, sizeof *in);
  while (j < n_in && q < Q) one();  // the rest
  // zero extension: phase r holds record samples from q0 (r >= p0) or q0 + 1 (r < p0) to q inclusive
  // (r < p) or q - 1 (r >= p), (p, q) being where the pass stopped; the rest of each phase is zero
  for (int r = 0; r < F; ++r) {
    std::complex<double>* row = buf + static_cast<std::ptrdiff_t>(r) * Q;
    const int first = std::min(Q, r >= p0 ? q0 : q0 + 1);
    const int end = std::max(first, std::min(Q, r < p ? q + 1 : q));
    std::fill(row, row + first, std::complex<double>(0.0));
    std::fill(row + end, row + Q, std::complex<double>(0.0));
  }
  fir_polyphase(reinterpret_cast<const double*>(ph.data()), at.data(), taps.data(), N, n_out,
                reinterpret_cast<double*>(out));
}

SearchStream make_search_stream(const SearchStreamSpec& spec, int factor) {
  const int Kw = spec.n_work;
  DSRSIC_CHECK(factor >= 1 && Kw % factor == 0 && Kw / factor >= 1,
               "search_decimation: expected 0 (automatic), 1 (off) or a divisor of the working length K' = ",
               Kw, ", got ", factor);
  SearchStream s;
  s.factor = factor;
  s.n_in = Kw;
  s.n_out = Kw / factor;
  s.dt = spec.dt * factor;
  s.t0 = spec.t0 + spec.dt * 0.5 * (factor - 1);
  const int Nv = static_cast<int>(spec.v_grid.size());
  s.cell_norm = Eigen::VectorXd::Constant(Nv, static_cast<double>(Kw));
  if (factor == 1) return s;
  const double fs2 = 1.0 / s.dt, transition = fs2 - 2.0 * spec.f_band;
  DSRSIC_CHECK(transition > 0.0, "search_decimation: ", factor, " leaves no transition band (stream rate ",
               fs2, " Hz <= twice the largest Doppler ", spec.f_band, " Hz of the search box)");
  const int N = kaiser_length(transition * spec.dt, factor);
  s.taps = kaiser_sinc(N, factor);
  s.offset = (factor - N) / 2;
  // g_v = F^T e_v, its norm and its efficiency against the working-rate tone, per v_r cell
  std::vector<std::complex<double>> e(s.n_out), tone(Kw), g(Kw);
  double worst = 1.0;
  for (int iv = 0; iv < Nv; ++iv) {
    poll_interrupt();  // Ctrl-C (detail/interrupt.hpp): N_v x K' work for a fine v_r grid
    const double w = spec.k0 * spec.v_grid[iv];
    quad_phasor(QuadPhase{w * s.t0, w * s.dt, 0.0}, s.n_out, e.data());
    quad_phasor(QuadPhase{w * spec.t0, w * spec.dt, 0.0}, Kw, tone.data());
    std::fill(g.begin(), g.end(), std::complex<double>(0.0));
    for (int n = 0; n < s.n_out; ++n) {
      const int j0 = n * factor + s.offset;
      for (int i = std::max(0, -j0); i < N && j0 + i < Kw; ++i) g[j0 + i] += s.taps[i] * e[n];
    }
    double nrm = 0.0;
    std::complex<double> dot = 0.0;
    for (int j = 0; j < Kw; ++j) {
      nrm += std::norm(g[j]);
      dot += g[j] * std::conj(tone[j]);
    }
    s.cell_norm(iv) = nrm;
    worst = std::min(worst, nrm > 0 ? std::norm(dot) / (Kw * nrm) : 0.0);
  }
  s.loss_db = worst > 0 ? -10.0 * std::log10(worst) : HUGE_VAL;
  return s;
}

SearchStream choose_search_stream(const SearchStreamSpec& spec) {
  const int Kw = spec.n_work;
  if (spec.forced > 0) return make_search_stream(spec, spec.forced);
  struct Candidate {
    int factor;
    double cost;
  };
  const double M = spec.n_rows, Nv = static_cast<double>(spec.v_grid.size());
  auto map_cost = [&](int factor, int n_taps) {
    const double Kpp = static_cast<double>(Kw) / factor;
    double c = factor > 1 ? M * Kpp * n_taps : 0.0;
    if (spec.fft_len > 0) {
      const double L = static_cast<double>(spec.fft_len) / factor;
      c += 2.0 * M * L * std::log2(std::max(2.0, L));
    } else {
      c += M * Kpp * Nv;
    }
    return c;
  };
  std::vector<Candidate> cand{{1, map_cost(1, 0)}};
  for (int f = 2; f <= Kw / kMinStreamSamples; ++f) {
    if (Kw % f != 0 || (spec.fft_len > 0 && spec.fft_len % f != 0)) continue;
    const double transition = 1.0 / (spec.dt * f) - 2.0 * spec.f_band;
    if (!(transition > 0.0)) continue;
    const int n_taps = kaiser_length(transition * spec.dt, f);
    if (n_taps > Kw) continue;
    cand.push_back({f, map_cost(f, n_taps)});
  }
  std::stable_sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) {
    return a.cost < b.cost || (a.cost == b.cost && a.factor > b.factor);
  });
  for (const Candidate& c : cand) {
    SearchStream s = make_search_stream(spec, c.factor);
    if (s.loss_db <= spec.budget_db) return s;
  }
  return make_search_stream(spec, 1);
}

}  // namespace dsrsic::detail
