// Estimator plan: automatic decimation (docs/algorithm.md section 2), beam set (Eq. 20) and the
// data-independent phasor tables of Steps 1 and 2 (Eqs. 25, 28).
#include "dsrsic/detail/plan.hpp"

#include <algorithm>
#include <cmath>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/beams.hpp"
#include "dsrsic/estimator.hpp"

namespace dsrsic {

namespace {

constexpr double kDeg = detail::kDegToRad;
// Doppler table budget: above this many entries of (K' x N_v) the phasors are generated on the fly.
constexpr long long kDopplerTableMax = 4LL << 20;
// The automatic decimation keeps at least this many working samples (a time axis that can carry v_r and
// the a_r curvature; K' = 1 would make v_r unobservable whatever the gain loss).
constexpr int kMinWorkSamples = 4;
// Truncation of the Step-1 map update series, relative to the cancelled atom's own map: 1e-4 is 80 dB
// below it, under the noise of any realistic CPI (the map only decides the next coarse peak; the estimates
// come from the refinement on the residual itself).
constexpr double kMapSeriesTol = 1e-4;

double max_abs(const Grid& g) { return std::max(std::abs(g.lo), std::abs(g.hi)); }

// Largest |Doppler| [Hz] of any atom in the search box: v_r, a_r over the CPI, and the omega_e drift of the
// farthest sensor.
double max_doppler(const Ula& ula, const Sampling& sampling, const SearchGrid& grid) {
  return (max_abs(grid.v_r) + max_abs(grid.a_r) * (sampling.n_snapshots - 1) / sampling.fs +
          (ula.n_sensors - 1) * ula.spacing * max_abs(grid.omega_e)) /
         ula.wavelength;
}

// Coherent loss [dB] of an atom evaluated with a_r off by `da`, once the v_r search has absorbed the
// linear part: the residual phase k0 da (t^2 - fit(t))/2 over the working samples.
double thinning_loss_a(double da, double k0, const std::vector<double>& t) {
  const int n = static_cast<int>(t.size());
  if (n < 3 || da == 0.0) return 0.0;
  double st = 0, st2 = 0, st3 = 0;
  for (double x : t) {
    st += x;
    st2 += x * x;
    st3 += x * x * x;
  }
  // least-squares line c0 + c1 t through t^2
  const double mt = st / n, mt2 = st2 / n, mt3 = st3 / n;
  const double var = mt2 - mt * mt;
  const double c1 = var > 0 ? (mt3 - mt * mt2) / var : 0.0, c0 = mt2 - c1 * mt;
  std::complex<double> acc = 0.0;
  for (double x : t) acc += std::polar(1.0, 0.5 * k0 * da * (x * x - c0 - c1 * x));
  return -20.0 * std::log10(std::abs(acc) / n);
}

// Coherent loss [dB] of an atom evaluated with omega_e off by `dw`, once s0 and v_r absorbed the separable
// parts: the residual phase k0 d dw (m - mbar)(t - tbar) over the array and the working samples.
double thinning_loss_w(double dw, double k0, double d, int M, const std::vector<double>& t) {
  const int n = static_cast<int>(t.size());
  if (M < 2 || n < 2 || dw == 0.0) return 0.0;
  double tbar = 0;
  for (double x : t) tbar += x;
  tbar /= n;
  std::complex<double> acc = 0.0;
  for (int m = 0; m < M; ++m)
    for (double x : t) acc += std::polar(1.0, k0 * d * dw * (m - 0.5 * (M - 1)) * (x - tbar));
  return -20.0 * std::log10(std::abs(acc) / (static_cast<double>(n) * M));
}

// Smallest evenly spread subset of grid indices whose worst-case distance to the nearest kept point costs
// at most budget_db (loss(delta) is monotone in |delta| over the ranges of interest).
template <class Loss>
std::vector<int> thin(const Grid& g, double budget_db, Loss&& loss) {
  std::vector<int> all(g.n);
  for (int i = 0; i < g.n; ++i) all[i] = i;
  if (budget_db <= 0.0 || g.n <= 1) return all;
  for (int nk = 1; nk < g.n; ++nk) {
    std::vector<int> kept(nk);
    for (int k = 0; k < nk; ++k)
      kept[k] = nk == 1 ? (g.n - 1) / 2
                        : static_cast<int>(std::lround(static_cast<double>(k) * (g.n - 1) / (nk - 1)));
    double worst = 0.0;
    for (int i = 0; i < g.n; ++i) {
      double best = 1e300;
      for (int k : kept) best = std::min(best, std::abs(g.point(i) - g.point(k)));
      worst = std::max(worst, best);
    }
    if (loss(worst) <= budget_db) return kept;
  }
  return all;
}

}  // namespace

int decimation_factor(const Ula& ula, const Sampling& sampling, const SearchGrid& grid,
                      double max_loss_db) {
  DSRSIC_CHECK(std::isfinite(max_loss_db) && max_loss_db > 0 && max_loss_db <= 3.0,
               "max_decimation_loss_db: expected a value in (0, 3] dB, got ", max_loss_db);
  const int K = sampling.n_snapshots;
  const double fs = sampling.fs;
  const double f_max = max_doppler(ula, sampling, grid);
  for (int D = K / kMinWorkSamples; D > 1; --D) {
    if (K % D != 0) continue;
    if (f_max * D / fs >= 0.5) continue;  // beyond half the first Dirichlet null: never acceptable
    const double g = detail::dirichlet_gain(f_max, D, fs);
    if (g > 0 && -20.0 * std::log10(g) <= max_loss_db) return D;
  }
  return 1;
}

namespace detail {

double dirichlet_gain(double f, int D, double fs) {
  if (D == 1) return 1.0;
  const double x = detail::kPi * f / fs;
  if (std::abs(std::sin(x)) < 1e-300) return 1.0;
  return std::sin(D * x) / (D * std::sin(x));
}

Plan::Plan(const Ula& ula_, const Sampling& sampling_, const SearchGrid& grid_, const Options& options_)
    : ula(ula_), sampling(sampling_), grid(grid_), options(options_) {
  options.validate();
  n_sensors = ula.n_sensors;
  n_snapshots = sampling.n_snapshots;
  const int K = n_snapshots;
  if (options.decimation == 0) {
    decimation = decimation_factor(ula, sampling, grid, options.max_decimation_loss_db);
  } else {
    DSRSIC_CHECK(options.decimation <= K && K % options.decimation == 0,
                 "decimation: expected 0 (automatic), 1 (full rate) or a divisor of n_snapshots = ", K,
                 ", got ", options.decimation);
    decimation = options.decimation;
  }
  n_work = K / decimation;
  k0 = ula.wavenumber();
  dt = decimation / sampling.fs;
  t0 = 0.5 * (decimation - 1) / sampling.fs;
  n_threads = resolve_threads(options.n_threads);

  for (double th : grid.theta0_deg.points()) s_grid.push_back(std::sin(th * kDeg));
  w_grid = grid.omega_e.points();
  v_grid = grid.v_r.points();
  a_grid = grid.a_r.points();
  lower = {std::sin(grid.theta0_deg.lo * kDeg), grid.omega_e.lo, grid.v_r.lo, grid.a_r.lo};
  upper = {std::sin(grid.theta0_deg.hi * kDeg), grid.omega_e.hi, grid.v_r.hi, grid.a_r.hi};

  // Beam set (Eq. 20): the broadside sum of Eq. 23 is the single beam at 0 deg; the automatic spacing is
  // the rule of Eqs. 21-22 (dsrsic/beams.hpp).
  if (options.auto_beam_spacing) {
    BeamSet set = auto_beams(ula, grid.theta0_deg, options.min_beam_gain);
    beam_deg = std::move(set.angles_deg);
    beam_gain = set.worst_gain;
  } else {
    beam_deg = options.beam_spacing_deg ? spaced_beams(grid.theta0_deg, *options.beam_spacing_deg)
                                        : std::vector<double>{0.0};
    beam_gain = worst_beam_gain(ula, grid.theta0_deg, beam_deg);
  }
  const int M = n_sensors;
  const double kd = k0 * ula.spacing;
  beam_conj.resize(static_cast<Eigen::Index>(beam_deg.size()), M);
  for (std::size_t b = 0; b < beam_deg.size(); ++b) {
    const double sb = std::sin(beam_deg[b] * kDeg);
    for (int m = 0; m < M; ++m) beam_conj(b, m) = std::polar(1.0 / M, kd * m * sb);
  }
  steer.resize(static_cast<Eigen::Index>(s_grid.size()), M);
  for (std::size_t i = 0; i < s_grid.size(); ++i)
    for (int m = 0; m < M; ++m) steer(i, m) = std::polar(1.0, kd * m * s_grid[i]);

  const int Kw = n_work;
  {
    std::vector<double> t(Kw);
    for (int j = 0; j < Kw; ++j) t[j] = time(j);
    const double budget = options.max_thinning_loss_db;
    a_search = thin(grid.a_r, budget, [&](double da) { return thinning_loss_a(da, k0, t); });
    w_search = thin(grid.omega_e, budget,
                    [&](double dw) { return thinning_loss_w(dw, k0, ula.spacing, M, t); });
  }
  // FFT mapping of the v_r grid (Step 1): L = lambda / (dv dt) must be an integer >= K' at the working
  // rate; the search stream then keeps it if D2 divides L (L'' = L / D2 >= K'').
  int fft_work = 0;
  if (options.use_fft && grid.v_r.n > 1) {
    const double L_real = ula.wavelength / (grid.v_r.step() * dt);
    const double L_round = std::round(L_real);
    if (std::abs(L_real - L_round) <= 1e-9 * L_real && L_round >= Kw && L_round <= (1 << 22))
      fft_work = static_cast<int>(L_round);
  }
  {
    SearchStreamSpec spec;
    spec.n_work = Kw;
    spec.t0 = t0;
    spec.dt = dt;
    spec.k0 = k0;
    spec.f_band = max_doppler(ula, sampling, grid);
    spec.v_grid = v_grid;
    spec.n_rows = std::min<int>(M, static_cast<int>(beam_deg.size()));
    spec.fft_len = fft_work;
    spec.forced = options.search_decimation;
    spec.budget_db = options.max_search_loss_db;
    stream = choose_search_stream(spec);
  }
  const int Ks = stream.n_out;
  if (fft_work > 0 && fft_work % stream.factor == 0) {
    fft_len = fft_work / stream.factor;
    fft_pre.resize(Ks);
    for (int n = 0; n < Ks; ++n) fft_pre(n) = std::polar(1.0, k0 * grid.v_r.lo * stream.dt * n);
    fft_post.resize(grid.v_r.n);
    for (int i = 0; i < grid.v_r.n; ++i) fft_post(i) = std::polar(1.0, k0 * v_grid[i] * stream.t0);
    // complex multiply-adds: an L-point FFT ~ (L/2) log2 L butterflies of ~1.25 each
    const double Nb = static_cast<double>(beam_deg.size()), Nv = grid.v_r.n, L = fft_len;
    const double fft = 0.625 * L * std::log2(std::max(2.0, L));
    beams_first = Nb * M * Ks + Nb * fft <= M * fft + Nb * M * Nv;
  }
  t_centre = 0.5 * (time(0) + time(Kw - 1));
  tau_pow.resize(kCentredPowers, Kw);
  for (int j = 0; j < Kw; ++j) {
    double p = 1.0;
    for (int q = 0; q < kCentredPowers; ++q, p *= time(j) - t_centre) tau_pow(q, j) = p;
  }
  // Series order of the Step-1 map update: x = k0 (M-1) d max|w| max|t - t_c| bounds the phase expanded.
  if (fft_len > 0 && options.map_series) {
    const double x = k0 * (M - 1) * ula.spacing * max_abs(grid.omega_e) * 0.5 * (time(Kw - 1) - time(0));
    double term = 1.0;
    int n = 1;
    for (; n <= 8; ++n) {
      term *= x / n;  // x^n / n!: the first omitted term when n terms are kept
      if (term <= kMapSeriesTol) break;
    }
    if (n <= 8) map_terms = n;
  }
  t_pow.resize(5, Kw);
  for (int j = 0; j < Kw; ++j) {
    double p = 1.0;
    for (int l = 0; l < 5; ++l, p *= time(j)) t_pow(l, j) = p;
  }
  chirp.resize(static_cast<Eigen::Index>(a_grid.size()), Kw);
  for (std::size_t ia = 0; ia < a_grid.size(); ++ia)
    for (int j = 0; j < Kw; ++j) {
      const double t = time(j);
      chirp(ia, j) = std::polar(1.0, 0.5 * k0 * a_grid[ia] * t * t);
    }
  if (fft_len == 0 &&
      static_cast<long long>(Ks) * static_cast<long long>(v_grid.size()) <= kDopplerTableMax) {
    doppler.resize(Ks, static_cast<Eigen::Index>(v_grid.size()));
    const int nv = static_cast<int>(v_grid.size());
#pragma omp parallel for schedule(static) num_threads(n_threads)
    for (int iv = 0; iv < nv; ++iv)
      for (int n = 0; n < Ks; ++n) doppler(n, iv) = std::polar(1.0, k0 * v_grid[iv] * (stream.t0 + stream.dt * n));
  }
}

QuadPhase Plan::phase(const Params& u, int m) const {
  // psi = k0 (m d (s0 + w t) + v t + a t^2 / 2), t = t0 + j dt
  const double md = m * ula.spacing;
  const double s0 = u[0], w = u[1], v = u[2], a = u[3];
  QuadPhase p;
  p.c0 = k0 * (md * (s0 + w * t0) + v * t0 + 0.5 * a * t0 * t0);
  p.c1 = k0 * dt * (md * w + v + a * t0);
  p.c2 = 0.5 * k0 * a * dt * dt;
  return p;
}

Params Plan::grid_params(const std::array<int, 4>& index) const {
  return {s_grid[index[0]], w_grid[index[1]], v_grid[index[2]], a_grid[index[3]]};
}

std::complex<double> Plan::full_rate_amplitude(std::complex<double> alpha_work, const Params& u) const {
  const double t_mid = 0.5 * (n_snapshots - 1) / sampling.fs;
  const double f_bar =
      (u[2] + u[3] * t_mid + 0.5 * (n_sensors - 1) * ula.spacing * u[1]) / ula.wavelength;
  return alpha_work / (decimation * dirichlet_gain(f_bar, decimation, sampling.fs));
}

}  // namespace detail
}  // namespace dsrsic
