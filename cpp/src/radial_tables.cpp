// Plan part: the Step-1 tables -- search stream, FFT mapping of the v_r grid, chirps, Doppler phasors and
// the order of the map-update series (Eqs. 25-26; detail/radial_tables.hpp).
#include "dsrsic/detail/radial_tables.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

namespace dsrsic::detail {

namespace {

// Doppler table budget: above this many entries of (K' x N_v) the phasors are generated on the fly.
constexpr long long kDopplerTableMax = 4LL << 20;
// Truncation of the Step-1 map update series, relative to the cancelled atom's own map: 1e-4 is 80 dB
// below it, under the noise of any realistic CPI (the map only decides the next coarse peak; the estimates
// come from the refinement on the residual itself).
constexpr double kMapSeriesTol = 1e-4;

}  // namespace

RadialTables::RadialTables(const TimeAxis& axis, const Grid& v_r, const Grid& a_r, const Options& options,
                           int n_beams, double f_band, double max_abs_omega, std::vector<int> a_search_)
    : v_grid(v_r.points()), a_grid(a_r.points()), v_step(v_r.step()), a_search(std::move(a_search_)) {
  const int M = axis.n_sensors, Kw = axis.n_work;
  const double k0 = axis.k0;
  // FFT mapping of the v_r grid (Step 1): L = lambda / (dv dt) must be an integer >= K' at the working
  // rate; the search stream then keeps it if D2 divides L (L'' = L / D2 >= K'').
  int fft_work = 0;
  if (options.use_fft && v_r.n > 1) {
    const double L_real = axis.ula.wavelength / (v_r.step() * axis.dt);
    const double L_round = std::round(L_real);
    if (std::abs(L_real - L_round) <= 1e-9 * L_real && L_round >= Kw && L_round <= (1 << 22))
      fft_work = static_cast<int>(L_round);
  }
  {
    SearchStreamSpec spec;
    spec.n_work = Kw;
    spec.t0 = axis.t0;
    spec.dt = axis.dt;
    spec.k0 = k0;
    spec.f_band = f_band;
    spec.v_grid = v_grid;
    spec.n_rows = std::min<int>(M, n_beams);
    spec.fft_len = fft_work;
    spec.forced = options.search_decimation;
    spec.budget_db = options.max_search_loss_db;
    stream = choose_search_stream(spec);
  }
  const int Ks = stream.n_out;
  if (fft_work > 0 && fft_work % stream.factor == 0) {
    fft_len = fft_work / stream.factor;
    fft_plan = std::make_shared<const FftPlan<double>>(fft_len);
    fft_pre.resize(Ks);
    for (int n = 0; n < Ks; ++n) fft_pre(n) = std::polar(1.0, k0 * v_r.lo * stream.dt * n);
    fft_post.resize(v_r.n);
    for (int i = 0; i < v_r.n; ++i) fft_post(i) = std::polar(1.0, k0 * v_grid[i] * stream.t0);
    // complex multiply-adds: an L-point FFT ~ (L/2) log2 L butterflies of ~1.25 each
    const double Nb = n_beams, Nv = v_r.n, L = fft_len;
    const double fft = 0.625 * L * std::log2(std::max(2.0, L));
    beams_first = Nb * M * Ks + Nb * fft <= M * fft + Nb * M * Nv;
  }
  // Series order of the Step-1 map update: x = k0 (M-1) d max|w| max|t - t_c| bounds the phase expanded.
  if (fft_len > 0 && options.map_series) {
    const double x = k0 * (M - 1) * axis.ula.spacing * max_abs_omega * 0.5 * (axis.time(Kw - 1) - axis.time(0));
    double term = 1.0;
    int n = 1;
    for (; n <= 8; ++n) {
      term *= x / n;  // x^n / n!: the first omitted term when n terms are kept
      if (term <= kMapSeriesTol) break;
    }
    if (n <= 8) map_terms = n;
  }
  chirp.resize(static_cast<Eigen::Index>(a_grid.size()), Kw);
  for (std::size_t ia = 0; ia < a_grid.size(); ++ia)
    for (int j = 0; j < Kw; ++j) {
      const double t = axis.time(j);
      chirp(ia, j) = std::polar(1.0, 0.5 * k0 * a_grid[ia] * t * t);
    }
  if (fft_len == 0 && static_cast<long long>(Ks) * static_cast<long long>(v_grid.size()) <= kDopplerTableMax) {
    doppler.resize(Ks, static_cast<Eigen::Index>(v_grid.size()));
    const int nv = static_cast<int>(v_grid.size());
#pragma omp parallel for schedule(static) num_threads(axis.n_threads)
    for (int iv = 0; iv < nv; ++iv)
      for (int n = 0; n < Ks; ++n) doppler(n, iv) = std::polar(1.0, k0 * v_grid[iv] * (stream.t0 + stream.dt * n));
  }
}

}  // namespace dsrsic::detail
