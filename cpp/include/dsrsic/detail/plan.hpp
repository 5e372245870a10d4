// Data-independent tables of an Estimator (built once by its constructor) and the phase of an atom on the
// working time axis t_j = t0 + j dt (docs/algorithm.md sections 1-2).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/options.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/detail/search_stream.hpp"

namespace dsrsic::detail {

/// Parameters in direction-cosine space: u = (s0 = sin theta0, omega_e, v_r, a_r).
using Params = std::array<double, 4>;

/// Real Dirichlet gain G_D(f) = sin(pi f D / fs) / (D sin(pi f / fs)) of a D-sample block sum for a tone of
/// frequency f [Hz] (docs/algorithm.md section 2); 1 for D = 1 and at multiples of fs.
double dirichlet_gain(double f, int D, double fs);

/// Rows of Plan::tau_pow: the map series needs at most 8, the CRB cross moments 10.
constexpr int kCentredPowers = 10;

struct Plan {
  Ula ula;
  Sampling sampling;
  SearchGrid grid;
  Options options;

  int n_sensors = 0;     // M
  int n_snapshots = 0;   // K
  int decimation = 1;    // D
  int n_work = 0;        // K' = K / D
  double k0 = 0.0;       // 2 pi / lambda
  double t0 = 0.0;       // first working time stamp (D-1)/(2 fs)
  double dt = 0.0;       // working sample period D / fs
  int n_threads = 1;

  std::vector<double> s_grid, w_grid, v_grid, a_grid;  // sin(theta0), omega_e, v_r, a_r points
  std::vector<double> beam_deg;                         // Step-1 beam angles
  double beam_gain = 0.0;                               // their eta_min over the theta range (Eq. 22)
  Params lower{}, upper{};                              // refinement box

  // Coarse-search subsets (docs/algorithm.md section 3): indices of the a_r and omega_e grid points that
  // Steps 1 and 2 evaluate (all of them unless the dimension is unresolvable within the thinning budget).
  std::vector<int> a_search, w_search;
  // Step 1 runs on the search stream (K'' samples at tau_n = stream.t0 + n stream.dt; the working data
  // itself when stream.factor == 1).
  SearchStream stream;
  // Step 1 by FFT: v_i = v_0 + i dv maps onto bin i of an L-point DFT when k0 dv dtau L = 2 pi exactly.
  // Z(v_i) = post[i] * sum_n (z_n pre[n]) exp(+2 pi i i n / L);  fft_len = 0: direct correlation.
  int fft_len = 0;
  // FFT path: beamform on the stream's time axis and transform the N_b beams (true), or transform the M
  // sensors and beamform the spectra (false), whichever the operation count favours (same sums).
  bool beams_first = false;
  CVector fft_pre;   // (K''): exp(+i k0 v_0 dtau n)
  CVector fft_post;  // (N_v): exp(+i k0 v_i tau_0)

  // Centre t_c of the working time axis (= the CPI centre) and the powers (t_j - t_c)^r, r < kCentredPowers,
  // shared by the Step-1 map series and the per-target CRB's cross moments.
  double t_centre = 0.0;
  Eigen::MatrixXd tau_pow;  // (kCentredPowers, K')
  // Step-1 map update by series (RadialMap): number of terms n of exp(-i k0 m d w (t - t_c)) needed for a
  // truncation error <= 1e-4 over the whole box (<= 8 < kCentredPowers); 0 = recompute instead (also when
  // Options::map_series is false).
  int map_terms = 0;
  RowMatrix<double> t_pow;  // (5, K'): t_j^l, l = 0..4 (refinement moments)

  CMatrix beam_conj;          // (N_b, M): conj(w_b[m]) = exp(+i k0 m d sin theta_b) / M   (Eq. 20)
  CMatrix steer;              // (N_theta, M): exp(+i k0 m d s_i)                          (Eq. 28)
  CMatrix chirp;              // (N_a, K'): exp(+i k0 a t_j^2 / 2)                         (Eq. 25)
  Eigen::MatrixXcd doppler;   // (K'', N_v): exp(+i k0 v tau_n), empty if above the memory budget

  Plan(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, const Options& options);

  double time(int j) const { return t0 + dt * j; }
  /// Conjugate atom phase psi_m(t_j; u) of sensor m as a quadratic in j.
  QuadPhase phase(const Params& u, int m) const;
  /// Params of the coarse grid point (i_theta, i_omega, i_v, i_a).
  Params grid_params(const std::array<int, 4>& index) const;
  /// Full-rate amplitude from the working-domain LS amplitude (Dirichlet gain of the block sums).
  std::complex<double> full_rate_amplitude(std::complex<double> alpha_work, const Params& u) const;
};

}  // namespace dsrsic::detail
