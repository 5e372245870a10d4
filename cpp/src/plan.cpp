// Estimator plan: automatic decimation (docs/algorithm.md section 2), the thinned coarse-search subsets
// (section 3) and the composition of the plan parts (detail/plan.hpp).
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/stages.hpp"

#include <algorithm>
#include <cmath>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/estimator.hpp"

namespace dsrsic {

namespace {

// The automatic decimation keeps at least this many working samples (a time axis that can carry v_r and
// the a_r curvature; K' = 1 would make v_r unobservable whatever the gain loss).
constexpr int kMinWorkSamples = 4;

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

namespace {

const Options& validated(const Options& options) {
  options.validate();
  return options;
}

int resolve_decimation(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, const Options& options) {
  if (options.decimation == 0) return decimation_factor(ula, sampling, grid, options.max_decimation_loss_db);
  const int K = sampling.n_snapshots;
  DSRSIC_CHECK(options.decimation <= K && K % options.decimation == 0,
               "decimation: expected 0 (automatic), 1 (full rate) or a divisor of n_snapshots = ", K,
               ", got ", options.decimation);
  DSRSIC_CHECK(options.decimation == 1 || K / options.decimation >= kMinWorkSamples, "decimation: ",
               options.decimation, " leaves K / D = ", K / options.decimation, " working sample(s) of n_snapshots = ",
               K, "; the model needs at least ", kMinWorkSamples,
               " (a time axis that carries v_r and the a_r curvature; the automatic choice keeps as many): ",
               "expected 0 (automatic), 1 or a divisor of ", K, " that is <= ", K / kMinWorkSamples);
  return options.decimation;
}

std::vector<double> working_times(const TimeAxis& axis) {
  std::vector<double> t(axis.n_work);
  for (int j = 0; j < axis.n_work; ++j) t[j] = axis.time(j);
  return t;
}

// omega_e points of Step 2 and a_r points of Step 1 (docs/algorithm.md section 3).
std::vector<int> omega_search(const TimeAxis& axis, const Grid& omega_e, double budget_db) {
  const std::vector<double> t = working_times(axis);
  return thin(omega_e, budget_db,
              [&](double dw) { return thinning_loss_w(dw, axis.k0, axis.ula.spacing, axis.n_sensors, t); });
}

std::vector<int> accel_search(const TimeAxis& axis, const Grid& a_r, double budget_db) {
  const std::vector<double> t = working_times(axis);
  return thin(a_r, budget_db, [&](double da) { return thinning_loss_a(da, axis.k0, t); });
}

}  // namespace

Plan::Plan(const Ula& ula_, const Sampling& sampling_, const SearchGrid& grid_, const Options& options_)
    : TimeAxis(ula_, sampling_, resolve_decimation(ula_, sampling_, grid_, validated(options_)),
               resolve_threads(options_.n_threads)),
      BeamTables(ula_, grid_.theta0_deg, options_),
      SteeringTables(*this, grid_.theta0_deg, grid_.omega_e,
                     omega_search(*this, grid_.omega_e, options_.max_thinning_loss_db)),
      RadialTables(*this, grid_.v_r, grid_.a_r, options_, static_cast<int>(beam_deg.size()),
                   max_doppler(ula_, sampling_, grid_), max_abs(grid_.omega_e),
                   accel_search(*this, grid_.a_r, options_.max_thinning_loss_db)),
      grid(grid_),
      options(options_) {
  constexpr double kDeg = kDegToRad;
  lower = {std::sin(grid.theta0_deg.lo * kDeg), grid.omega_e.lo, grid.v_r.lo, grid.a_r.lo};
  upper = {std::sin(grid.theta0_deg.hi * kDeg), grid.omega_e.hi, grid.v_r.hi, grid.a_r.hi};
  compressed_block = compression_block(*this, options.refine_compression);
  if (compressed_block > 1)
    compressed_axis = std::make_shared<const TimeAxis>(ula, sampling, decimation * compressed_block, 1);
}

Params Plan::grid_params(const std::array<int, 4>& index) const {
  return {s_grid[index[0]], w_grid[index[1]], v_grid[index[2]], a_grid[index[3]]};
}

}  // namespace detail
}  // namespace dsrsic
