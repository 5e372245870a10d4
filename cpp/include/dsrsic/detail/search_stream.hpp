// Step-1 search stream (docs/algorithm.md section 3, "Search stream"): the working data of every sensor
// (or beam) low-pass filtered and decimated once more by D2 before the radial search of Eq. 26,
//   y''[n] = sum_i h[i] y[n D2 + offset + i],   n = 0 .. K''-1,  K'' = K' / D2,
// with zero extension at the record ends and stream time stamps tau_n = t_0 + dt ((D2-1)/2 + n D2).
// h is a Kaiser-windowed sinc (cutoff fs''/2, stop-band kStopbandDb, transition from the largest Doppler
// f_band of the search box to fs'' - f_band), symmetric, so a tone keeps its phase at tau_n.
// The Step-1 statistic of cell v becomes |sum_n exp(+i k0 v tau_n) y''[n]|^2 / ||g_v||^2 with
// g_v = F^T e_v (F the K'' x K' filter matrix, e_v[n] = exp(+i k0 v tau_n)): for white working noise of
// variance sigma_w^2 its noise mean is sigma_w^2 in every cell, as for the plain map (F = I,
// ||g_v||^2 = K'). The matched-filter efficiency of cell v relative to the working-rate map is
//   eta(v) = |<g_v, e^{+i k0 v t}>|^2 / (K' ||g_v||^2) <= 1   (Cauchy-Schwarz),
// and the automatic choice of D2 keeps max_v -10 log10 eta(v) over the v_r grid within
// Options::max_search_loss_db. Only Step 1 reads the stream; Step 2, the refinement and the cancellation
// work on the working data.
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace dsrsic::detail {

/// Stop-band attenuation of the search-stream low-pass [dB]: aliased noise and signal are 60 dB down.
constexpr double kSearchStopbandDb = 60.0;

struct SearchStream {
  int factor = 1;             ///< D2 (1: the stream is the working data itself)
  int n_in = 0;               ///< K'
  int n_out = 0;              ///< K'' = K' / D2
  double t0 = 0.0, dt = 0.0;  ///< stream time axis tau_n = t0 + n dt [s]
  std::vector<double> taps;   ///< h (sum 1), empty when factor == 1
  int offset = 0;             ///< input index of tap 0 for output 0 ((D2 - N_taps) / 2, <= 0)
  double loss_db = 0.0;       ///< worst -10 log10 eta(v) over the v_r grid [dB]
  Eigen::VectorXd cell_norm;  ///< (N_v): ||g_v||^2 (K' for factor 1)

  /// out[n] = sum_i h[i] in[n D2 + offset + i] (zero outside [0, K')), n < K''; factor 1 copies.
  void apply(const std::complex<double>* in, std::complex<double>* out) const;
};

struct SearchStreamSpec {
  int n_work = 0;                // K'
  double t0 = 0.0, dt = 0.0;     // working time axis [s]
  double k0 = 0.0;               // 2 pi / lambda [rad/m]
  double f_band = 0.0;           // largest |Doppler| of any atom in the search box [Hz]
  std::vector<double> v_grid;    // Step-1 v_r cells [m/s]
  int n_rows = 1;                // sensors or beams transformed per map (cost model)
  int fft_len = 0;               // working-rate FFT length of the v_r grid, 0 = direct correlation
  int forced = 0;                // Options::search_decimation (0 automatic)
  double budget_db = 0.01;       // Options::max_search_loss_db
};

/// Builds the stream for the given D2 (taps, cell norms, loss). Throws std::invalid_argument if D2 does not
/// divide K' or leaves no transition band (fs'' <= 2 f_band).
SearchStream make_search_stream(const SearchStreamSpec& spec, int factor);

/// Automatic or forced choice (docs/algorithm.md section 3): among D2 dividing K' (and the FFT length when
/// Step 1 uses the FFT) with K'' >= 4, a transition band and N_taps <= K', the D2 of least modelled cost
///   M K'' N_taps + (FFT: 2 M L'' log2 L''  |  direct: M K'' N_v)
/// whose loss is within the budget (D2 = 1, loss 0, is always a candidate).
SearchStream choose_search_stream(const SearchStreamSpec& spec);

}  // namespace dsrsic::detail
