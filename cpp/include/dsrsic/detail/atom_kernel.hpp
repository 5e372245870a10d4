// Fast full-atom kernels on the working data, exploiting the sensor-separable phase
//   psi_m(t_j; u) = psi_0(j) + m phi(j),  psi_0(j) = k0 (v_r t_j + a_r t_j^2/2),  phi(j) = k0 d (s0 + omega_e t_j)
// (docs/algorithm.md section 1): exp(i psi_m) = E_j P_j^m with E_j, P_j from phasor recurrences (four-lane,
// re-seeded exactly every 256 samples). A pass runs over tiles of four time samples (lane order,
// dsrsic/detail/simd4.hpp); per tile, all M sensors in turn with w = E P^m stepped as two interleaved chains
// (even and odd sensors, by P^2), the data and the sensor sums held in registers, so every working sample is
// read once (and written once by the updates) and no per-sensor arrays are stored. Time is split into fixed
// chunks of 256 samples whose partial sums are added in chunk order, so results do not depend on the thread
// count. The kernels read only the time axis (a Plan is one; the compressed refinement passes the axis of
// its block centres, docs/algorithm.md section 4). Per-pass times: benchmarks/bench_kernels.cpp.
#pragma once

#include <complex>

#include "dsrsic/detail/time_axis.hpp"

namespace dsrsic::detail {

/// The phase is linear in u = (s0, omega_e, v_r, a_r): psi_m(t; u) = sum_p u_p g_p with
/// g_p = k0 d^dexp m^i t^l f, i.e. g = k0 (m d, m d t, t, t^2/2); derivatives of atoms are moments.
struct PhaseBasis {
  int i, l, dexp;
  double f;
};
inline constexpr PhaseBasis kPhaseBasis[4] = {{1, 0, 1, 1.0}, {1, 1, 1, 1.0}, {0, 1, 0, 1.0}, {0, 2, 0, 0.5}};

/// mu[i][l] = sum_{m,j} m^i t_j^l R[m, j] exp(+i psi_m(t_j; u)) for i <= 2, l <= 4 - i (the moments the
/// cost's gradient and Hessian use); the others are set to 0.
void atom_moments(const TimeAxis& axis, const CMatrix& r, const Params& u, std::complex<double> mu[3][5]);

/// <A(u), R>_F = sum_{m,j} R[m, j] exp(+i psi_m(t_j; u))  (mu[0][0] alone).
std::complex<double> atom_correlate(const TimeAxis& axis, const CMatrix& r, const Params& u);

/// R[m, j] += alpha exp(-i psi_m(t_j; u)); returns ||R||_F^2 after the update. Its sensor chains carry alpha
/// (y_m = alpha conj(E) conj(P)^m): one complex product per working sample, the chain step.
double atom_add(const TimeAxis& axis, CMatrix& r, const Params& u, std::complex<double> alpha);

/// Block compression of the de-rotated data (docs/algorithm.md section 4, "Compressed refinement"):
///   z[m, b] = sum_{j in block b} R[m, j] exp(+i psi_m(t_j; u0)),  blocks of `block` working samples,
///   out[m, b] = (z[m, b] + beta0 block) exp(-i psi_m(tau_b; u0)),
/// tau_b = compressed.time(b) the block centres (the axis with decimation D * block): the compression of
/// R + beta0 A(u0) (A(u0) e^{i psi(u0)} = 1). With beta0 != 0 the same pass writes the add-back,
/// R <- R + beta0 A(u0) (the backfitting's target added back for free). block >= 1 divides K'; out is
/// resized to (M, B). Returns sum_{m,b} (z[m, b] + beta0 block) = <A(u0), R + beta0 A(u0)>_F, the cost's c
/// at the start. sensor_sums (M values, optional): sum_b (z[m, b] + beta0 block) per sensor, e.g. Step 2's
/// Q[m] = sum_j R[m, j] E_j F_j^m when u0 has s0 = 0 (docs/algorithm.md section 4).
std::complex<double> atom_compress(const TimeAxis& axis, CMatrix& r, const Params& u0, std::complex<double> beta0,
                                   int block, const TimeAxis& compressed, CMatrix& out,
                                   std::complex<double>* sensor_sums = nullptr);

}  // namespace dsrsic::detail
