// Phasor recurrences, see dsrsic/detail/phasor.hpp. Complex products are written out in real
// arithmetic: std::complex<double>::operator* goes through __muldc3 (NaN/Inf handling) otherwise.
#include "dsrsic/detail/phasor.hpp"

#include <algorithm>
#include <cmath>

#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/simd4.hpp"

namespace dsrsic::detail {

namespace {

struct Rot {
  double re, im;
};

inline Rot expi(double phase) { return {std::cos(phase), std::sin(phase)}; }

inline Rot mul(Rot a, Rot b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }

// Calls f(j, r) with r = exp(i psi_j) for j in [0, n), re-seeding exactly every kResync samples.
template <class F>
inline void for_each_phasor(const QuadPhase& p, int n, F&& f) {
  const Rot step2 = expi(2.0 * p.c2);
  for (int j0 = 0; j0 < n; j0 += kResync) {
    const int j1 = std::min(n, j0 + kResync);
    Rot r = expi(p.at(j0));
    Rot q = expi(p.c1 + p.c2 * (2.0 * j0 + 1.0));
    for (int j = j0; j < j1; ++j) {
      f(j, r);
      r = mul(r, q);
      q = mul(q, step2);
    }
  }
}

}  // namespace

LaneSeeds lane_seeds(const QuadPhase& p, double n0, const int lane_sample[4]) {
  // natural order first: r_n and q_n = exp(i (psi_{n+4} - psi_n)) for n = n0 .. n0 + 3
  Rot r[4], q[4];
  r[0] = expi(p.at(n0));
  Rot d = expi(p.c1 + p.c2 * (2.0 * n0 + 1.0));  // exp(i (psi_{n+1} - psi_n)) at n = n0
  const Rot e2 = expi(2.0 * p.c2);
  const Rot e4 = mul(e2, e2), e8 = mul(e4, e4);  // exp(8 i c2): q_{n+1} = q_n e8
  q[0] = expi(4.0 * p.c1 + p.c2 * (8.0 * n0 + 16.0));
  for (int k = 1; k < 4; ++k) {
    r[k] = mul(r[k - 1], d);
    d = mul(d, e2);
    q[k] = mul(q[k - 1], e8);
  }
  LaneSeeds s;
  for (int k = 0; k < 4; ++k) {
    const int j = lane_sample[k];
    s.rr[k] = r[j].re;
    s.ri[k] = r[j].im;
    s.qr[k] = q[j].re;
    s.qi[k] = q[j].im;
  }
  const Rot step = expi(32.0 * p.c2);
  s.sr = step.re;
  s.si = step.im;
  return s;
}

DSRSIC_TARGET_CLONES
void quad_phasor(const QuadPhase& p, int n, std::complex<double>* out) {
  using simd::V4;
  constexpr int kTilesPerSeed = kResync;  // 4 kResync samples: every lane takes kResync steps
  double* o = reinterpret_cast<double*>(out);
  const int n_tiles = n / 4;
  for (int t0 = 0; t0 < n_tiles; t0 += kTilesPerSeed) {
    const int t1 = std::min(n_tiles, t0 + kTilesPerSeed);
    const LaneSeeds seed = lane_seeds(p, 4.0 * t0, simd::kLaneSample);
    V4 rr = simd::load(seed.rr), ri = simd::load(seed.ri), qr = simd::load(seed.qr), qi = simd::load(seed.qi);
    const V4 sr = simd::splat(seed.sr), si = simd::splat(seed.si);
    for (int t = t0; t < t1; ++t) {
      // lanes hold samples 4t + (0, 2, 1, 3): lo / hi interleave them into (re, im) pairs in natural order
      simd::store(o + 8 * t, simd::lo(rr, ri));
      simd::store(o + 8 * t + 4, simd::hi(rr, ri));
      simd::phasor_step(rr, ri, qr, qi, sr, si);
    }
  }
  for (int j = 4 * n_tiles; j < n; ++j) {
    const Rot r = expi(p.at(j));
    out[j] = {r.re, r.im};
  }
}

std::complex<double> dot_phasor(const std::complex<double>* x, int n, const QuadPhase& p) {
  double acc_re = 0.0, acc_im = 0.0;
  const double* xd = reinterpret_cast<const double*>(x);
  for_each_phasor(p, n, [&](int j, Rot r) {
    const double a = xd[2 * j], b = xd[2 * j + 1];
    acc_re += a * r.re - b * r.im;
    acc_im += a * r.im + b * r.re;
  });
  return {acc_re, acc_im};
}

void moments_phasor(const std::complex<double>* x, int n, const QuadPhase& p, double t0, double dt,
                    int n_moments, std::complex<double>* out) {
  double re[8] = {0}, im[8] = {0};
  const double* xd = reinterpret_cast<const double*>(x);
  for_each_phasor(p, n, [&](int j, Rot r) {
    const double a = xd[2 * j], b = xd[2 * j + 1];
    double zr = a * r.re - b * r.im;
    double zi = a * r.im + b * r.re;
    const double t = t0 + dt * j;
    for (int l = 0; l < n_moments; ++l) {
      re[l] += zr;
      im[l] += zi;
      zr *= t;
      zi *= t;
    }
  });
  for (int l = 0; l < n_moments; ++l) out[l] = {re[l], im[l]};
}

void add_conj_phasor(std::complex<double>* x, int n, const QuadPhase& p, std::complex<double> alpha) {
  double* xd = reinterpret_cast<double*>(x);
  const double ar = alpha.real(), ai = alpha.imag();
  for_each_phasor(p, n, [&](int j, Rot r) {
    // alpha * conj(r)
    xd[2 * j] += ar * r.re + ai * r.im;
    xd[2 * j + 1] += ai * r.re - ar * r.im;
  });
}

}  // namespace dsrsic::detail
