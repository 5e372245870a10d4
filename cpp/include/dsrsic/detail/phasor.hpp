// Phasor recurrences for quadratic phases psi_j = c0 + c1 j + c2 j^2 (every atom of the SPEC model is one
// on a uniform time axis). exp(i psi_{j+1}) = exp(i psi_j) q_j and q_{j+1} = q_j exp(2 i c2), with an
// exact sincos re-seed every kResync samples, so a sample costs two complex multiplications instead of
// a sincos (~20 ns). The error is that of evaluating the phase itself in double (~1e-16 |psi|, e.g.
// 5e-13 rad at |psi| = 3e3) plus < 2e-13 of modulus drift between re-seeds.
#pragma once

#include <complex>

namespace dsrsic::detail {

constexpr int kResync = 64;

struct QuadPhase {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
  double at(double j) const { return c0 + (c1 + c2 * j) * j; }
};

/// out[j] = exp(i psi_j), j = 0 .. n-1.
void quad_phasor(const QuadPhase& p, int n, std::complex<double>* out);

/// sum_j x[j] exp(i psi_j).
std::complex<double> dot_phasor(const std::complex<double>* x, int n, const QuadPhase& p);

/// out[l] = sum_j (t0 + j dt)^l x[j] exp(i psi_j), l = 0 .. n_moments-1 (n_moments <= 8).
void moments_phasor(const std::complex<double>* x, int n, const QuadPhase& p, double t0, double dt,
                    int n_moments, std::complex<double>* out);

/// x[j] += alpha exp(-i psi_j)   (pass -alpha to cancel an atom).
void add_conj_phasor(std::complex<double>* x, int n, const QuadPhase& p, std::complex<double> alpha);

}  // namespace dsrsic::detail
