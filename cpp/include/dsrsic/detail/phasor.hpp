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

/// Seeds of a four-lane recurrence of psi at the samples n0 + lane_sample[k] (k < 4): r = exp(i psi_n),
/// q = exp(i (psi_{n+4} - psi_n)) = exp(i (4 c1 + c2 (8 n + 16))) and the step of q, s = exp(32 i c2). Five
/// sincos (r and q of the first sample, exp(2 i c2), s) instead of nine: the other lanes' r and q follow
/// by up to three exact-to-rounding products (a few ulp), s is evaluated directly (its error would grow
/// quadratically along the lanes' 64 steps).
struct LaneSeeds {
  double rr[4], ri[4], qr[4], qi[4];
  double sr, si;
};
LaneSeeds lane_seeds(const QuadPhase& p, double n0, const int lane_sample[4]);

/// out[j] = exp(i psi_j), j = 0 .. n-1: a four-lane recurrence (four independent chains of
/// r_{j+4} = r_j q_j, q_{j+4} = q_j s, re-seeded by lane_seeds every 256 samples: each lane takes 64
/// steps, the error bound of the scalar recurrence with kResync = 64), the last n % 4 samples by sincos.
void quad_phasor(const QuadPhase& p, int n, std::complex<double>* out);

/// sum_j x[j] exp(i psi_j).
std::complex<double> dot_phasor(const std::complex<double>* x, int n, const QuadPhase& p);

/// out[l] = sum_j (t0 + j dt)^l x[j] exp(i psi_j), l = 0 .. n_moments-1 (n_moments <= 8).
void moments_phasor(const std::complex<double>* x, int n, const QuadPhase& p, double t0, double dt,
                    int n_moments, std::complex<double>* out);

/// x[j] += alpha exp(-i psi_j)   (pass -alpha to cancel an atom).
void add_conj_phasor(std::complex<double>* x, int n, const QuadPhase& p, std::complex<double> alpha);

}  // namespace dsrsic::detail
