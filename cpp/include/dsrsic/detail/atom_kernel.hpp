// Fast kernels over one full atom on the working data, exploiting the sensor-separable phase
//   psi_m(t_j; u) = psi_0(j) + m phi(j),  psi_0(j) = k0 (v_r t_j + a_r t_j^2/2),  phi(j) = k0 d (s0 + omega_e t_j)
// (docs/algorithm.md section 1): per time sample, exp(i psi_m) = E_j P_j^m with E_j, P_j from phasor
// recurrences, and the sensor loop is a chain of element-wise products over a time chunk -- no latency
// chain, vectorisable. Time is split into fixed chunks whose partial sums are added in chunk order, so
// results do not depend on the thread count. The kernels read only the time axis (a Plan is one; the
// compressed refinement passes the axis of its block centres, docs/algorithm.md section 4).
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

/// An atom beta A(u) that a kernel adds to the data it reads, without writing it (the backfitting add-back
/// of the target being refined, docs/algorithm.md section 4).
struct AddedAtom {
  Params u{};                       ///< parameters of the added atom (direction-cosine space)
  std::complex<double> beta{0.0};   ///< its working-domain amplitude
};

/// mu[i][l] = sum_{m,j} m^i t_j^l Y[m, j] exp(+i psi_m(t_j; u)) for i <= 2, l <= 4 - i (the moments the
/// cost's gradient and Hessian use), with Y = R, or Y = R + beta A(u_a) when `add` is given (then
/// Y e^{i psi(u)} = R e^{i psi(u)} + beta e^{i psi(u - u_a)}: the phase is linear in u); the others are 0.
void atom_moments(const TimeAxis& axis, const CMatrix& r, const Params& u, std::complex<double> mu[3][5],
                  const AddedAtom* add = nullptr);

/// <A(u), R>_F = sum_{m,j} R[m, j] exp(+i psi_m(t_j; u))  (mu[0][0] alone).
std::complex<double> atom_correlate(const TimeAxis& axis, const CMatrix& r, const Params& u);

/// R[m, j] += alpha exp(-i psi_m(t_j; u)); returns ||R||_F^2 after the update.
double atom_add(const TimeAxis& axis, CMatrix& r, const Params& u, std::complex<double> alpha);

/// R[m, j] += alpha1 exp(-i psi_m(t_j; u1)) + alpha2 exp(-i psi_m(t_j; u2)) in one pass (the backfitting's
/// add-back of the old estimate and cancellation of the new one); returns ||R||_F^2 after the update.
double atom_add_pair(const TimeAxis& axis, CMatrix& r, const Params& u1, std::complex<double> alpha1,
                     const Params& u2, std::complex<double> alpha2);

/// Block compression of the de-rotated data (docs/algorithm.md section 4, "Compressed refinement"):
///   z[m, b] = sum_{j in block b} R[m, j] exp(+i psi_m(t_j; u0)),  blocks of `block` working samples,
///   out[m, b] = (z[m, b] + beta0 block) exp(-i psi_m(tau_b; u0)),
/// tau_b = compressed.time(b) the block centres (the axis with decimation D * block). The beta0 term adds
/// beta0 A(u0) to R exactly (A(u0) e^{i psi(u0)} = 1). block >= 1 divides K'; out is resized to (M, B).
void atom_compress(const TimeAxis& axis, const CMatrix& r, const Params& u0, std::complex<double> beta0,
                   int block, const TimeAxis& compressed, CMatrix& out);

}  // namespace dsrsic::detail
