// Plan part 4: the tables of Step 1 (Eqs. 25-26): the (v_r, a_r) grid and the a_r points the coarse search
// evaluates, the search stream (detail/search_stream.hpp), the FFT mapping of the v_r grid, the chirps, the
// Doppler phasors and the order of the map-update series (docs/algorithm.md sections 3-4). Read by Step 1
// (and, grid points only, the Direct-4D search).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "dsrsic/grid.hpp"
#include "dsrsic/options.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/fft.hpp"
#include "dsrsic/detail/search_stream.hpp"
#include "dsrsic/detail/time_axis.hpp"

namespace dsrsic::detail {

struct RadialTables {
  std::vector<double> v_grid, a_grid;  // v_r and a_r points
  double v_step = 0.0;                 // v_r grid step (parabolic interpolation of the peak)
  std::vector<int> a_search;           // indices of the a_r points Step 1 evaluates (all, or thinned)
  // Step 1 runs on the search stream (K'' samples at tau_n = stream.t0 + n stream.dt; the working data
  // itself when stream.factor == 1).
  SearchStream stream;
  // Step 1 by FFT: v_i = v_0 + i dv maps onto bin i of an L-point DFT when k0 dv dtau L = 2 pi exactly.
  // Z(v_i) = post[i] * sum_n (z_n pre[n]) exp(+2 pi i i n / L);  fft_len = 0: direct correlation.
  int fft_len = 0;
  // The L-point plan of those transforms (detail/fft.hpp: Stockham radix 4/2/3/5, Bluestein otherwise),
  // immutable and shared by every thread; null when fft_len == 0.
  std::shared_ptr<const FftPlan<double>> fft_plan;
  // FFT path: beamform on the stream's time axis and transform the N_b beams (true), or transform the M
  // sensors and beamform the spectra (false), whichever the operation count favours (same sums).
  bool beams_first = false;
  CVector fft_pre;   // (K''): exp(+i k0 v_0 dtau n)
  CVector fft_post;  // (N_v): exp(+i k0 v_i tau_0)
  // Step-1 map update by series (RadialMap): number of terms n of exp(-i k0 m d w (t - t_c)) needed for a
  // truncation error <= 1e-4 over the whole box (<= 8 < kCentredPowers); 0 = recompute instead (also when
  // Options::map_series is false).
  int map_terms = 0;
  CMatrix chirp;             // (N_a, K'): exp(+i k0 a t_j^2 / 2)   (Eq. 25)
  Eigen::MatrixXcd doppler;  // (K'', N_v): exp(+i k0 v tau_n), empty if above the memory budget

  /// n_beams: N_b (cost model); f_band: largest |Doppler| of the search box [Hz]; max_abs_omega: max |omega_e|.
  RadialTables(const TimeAxis& axis, const Grid& v_r, const Grid& a_r, const Options& options, int n_beams,
               double f_band, double max_abs_omega, std::vector<int> a_search);
};

}  // namespace dsrsic::detail
