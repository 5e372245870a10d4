// Plan part 1: the array and the working time axis t_j = t0 + j dt of the decimated data (docs/algorithm.md
// sections 1-2), the atom phase on it, and the time powers shared by the refinement, the Step-1 map series
// and the per-target CRB. Read by every stage.
#pragma once

#include <array>
#include <complex>

#include <Eigen/Core>

#include "dsrsic/geometry.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/phasor.hpp"

namespace dsrsic::detail {

/// Parameters in direction-cosine space: u = (s0 = sin theta0, omega_e, v_r, a_r).
using Params = std::array<double, 4>;

/// Rows of TimeAxis::tau_pow: the map series needs at most 8, the CRB cross moments 10.
constexpr int kCentredPowers = 10;

struct TimeAxis {
  Ula ula;
  Sampling sampling;
  int n_sensors = 0;     // M
  int n_snapshots = 0;   // K
  int decimation = 1;    // D
  int n_work = 0;        // K' = K / D
  double k0 = 0.0;       // 2 pi / lambda
  double t0 = 0.0;       // first working time stamp (D-1)/(2 fs)
  double dt = 0.0;       // working sample period D / fs
  int n_threads = 1;
  // Centre t_c of the working time axis (= the CPI centre) and the powers (t_j - t_c)^r, r < kCentredPowers,
  // shared by the Step-1 map series and the per-target CRB's cross moments.
  double t_centre = 0.0;
  Eigen::MatrixXd tau_pow;  // (kCentredPowers, K')
  // (5, 4 ceil(K'/4)): the powers t_j^l, l = 0..4, of the refinement moments (atom_moments), in lane order
  // (dsrsic/detail/simd4.hpp): column 4 i + k holds sample j = 4 i + kLaneSample[k], and 0 for j >= K', so
  // that the kernel loads a tile's four powers as one vector.
  RowMatrix<double> t_pow_lanes;

  /// decimation D divides K (checked by the Plan); n_threads >= 1.
  TimeAxis(const Ula& ula, const Sampling& sampling, int decimation, int n_threads);

  double time(int j) const { return t0 + dt * j; }
  /// Conjugate atom phase psi_m(t_j; u) of sensor m as a quadratic in j.
  QuadPhase phase(const Params& u, int m) const;
  /// Full-rate amplitude from the working-domain LS amplitude (Dirichlet gain of the block sums).
  std::complex<double> full_rate_amplitude(std::complex<double> alpha_work, const Params& u) const;
};

}  // namespace dsrsic::detail
