// Phasor recurrences, see dsrsic/detail/phasor.hpp. Complex products are written out in real
// arithmetic: std::complex<double>::operator* goes through __muldc3 (NaN/Inf handling) otherwise.
#include "dsrsic/detail/phasor.hpp"

#include <algorithm>
#include <cmath>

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

void quad_phasor(const QuadPhase& p, int n, std::complex<double>* out) {
  for_each_phasor(p, n, [out](int j, Rot r) { out[j] = {r.re, r.im}; });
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
