// Joint space-time dictionary of the sparse baselines (Joint-OMP, Joint-SPICE), applied matrix-free.
//
// Atoms on the working time axis t_k = k D / fs, k = 0 .. K'-1 (K' = ceil(K / D), snapshot_selection.hpp):
//   a_j[m, k] = exp(-j k0 (m d (sin theta0 + omega_e t_k) + v_r t_k + a_r t_k^2 / 2))   (SPEC / Eq. 17)
// over the grid theta0 x omega_e x v_r x a_r (a one-point axis fixes that parameter, e.g. omega_e = a_r = 0).
// Atoms are unit-modulus, ||a_j||^2 = M K'. Flat index j = ((i_theta * N_omega + i_omega) * N_a + i_a) * N_v
// + i_v (v_r fastest). Nothing of size N_atoms x M K' is ever formed:
//   adjoint  c_j = a_j^H y : per (theta0, omega_e) the beam b[k] = sum_m y[m, k] r_k^m (Horner, r_k =
//            exp(j k0 d (u + omega_e t_k))), per a_r the de-chirp g[k] = b[k] exp(j k0 (v_0 t_k + a_r t_k^2 / 2)),
//            then c(i_v) = sum_k g[k] z_k^i_v with z_k = exp(j k0 dv t_k) by running powers
//            (O(N_theta N_omega (M + N_a (1 + 2 N_v)) K') operations, no FFT); parallel over (theta0, omega_e)
//            pairs, each writing its own slice of c: fixed summation order, thread-count invariant.
//   forward  y = sum_j c_j a_j : the exact adjoint (Horner over v_r, then over m), parallel over blocks of
//            time samples (each thread owns its columns of y): thread-count invariant.
// Aliasing: decimation keeps every D-th snapshot, so atoms whose Doppler differ by fs / D coincide; the
// constructor refuses a D for which the Doppler band of the grid, (v_hi - v_lo + |a_r|max T + M d
// |omega_e|max) / lambda, is not below fs / D (message with the numbers).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

class JointDictionary {
 public:
  /// decimation D in [1, K]. work_vectors: how many coefficient (N_atoms) and data (M K') vectors the
  /// caller will hold; their bytes are checked against kMethodMemoryBudgetBytes before allocation.
  JointDictionary(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, int decimation,
                  int work_vectors = 4);

  long long n_atoms() const { return n_atoms_; }
  int n_sensors() const { return ula_.n_sensors; }
  int n_samples() const { return n_samples_; }  ///< K'
  int decimation() const { return decimation_; }
  const SearchGrid& grid() const { return grid_; }
  /// Grid indices (i_theta0, i_omega_e, i_v_r, i_a_r) of atom j.
  std::array<int, 4> index(long long j) const;
  /// Parameters (theta0_deg, omega_e, v_r, a_r) of atom j.
  std::array<double, 4> parameters(long long j) const;

  /// Working data: y[:, k] = X[:, k D] (M x K'); X must be (M, K) and finite.
  CMatrix working_data(const Eigen::Ref<const CMatrix>& X) const;
  /// c = D^H y (c has N_atoms entries), y is (M x K').
  void adjoint(const CMatrix& y, CVector& c, int n_threads) const;
  /// y = D c (M x K').
  void forward(const CVector& c, CMatrix& y, int n_threads) const;
  /// Explicit atom j (M x K'), by the phasor recurrence.
  CMatrix atom(long long j) const;

 private:
  Ula ula_;
  Sampling sampling_;
  SearchGrid grid_;
  int decimation_;
  int n_samples_;
  long long n_atoms_;
  double dt_;                    // D / fs [s]
  CVector zc_;                   // exp(+j k0 dv t_k)
  std::vector<CVector> dechirp_;  // per a_r: exp(+j k0 (v_0 t_k + a_r t_k^2 / 2))
};

}  // namespace dsrsic
