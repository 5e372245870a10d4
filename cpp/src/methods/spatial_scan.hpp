// Private helpers of the spectral baselines (MUSIC, CBF): their shared option and grid checks, the ULA
// steering vector, the scan of a function over the theta grid, and the peak picking with successive
// parabolic interpolation described in music.hpp.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/methods/method_result.hpp"
#include "dsrsic/methods/snapshot_selection.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic::detail {

/// The option checks MUSIC and CBF share (MusicOptions / CbfOptions have the same fields).
template <class SpectralOptions>
void validate_spectral_options(const SpectralOptions& o) {
  DSRSIC_CHECK(o.sub_cpi >= 1, "sub_cpi: expected an integer >= 1 (1 = full CPI), got ", o.sub_cpi);
  DSRSIC_CHECK(o.decimation >= 1, "decimation: expected an integer >= 1, got ", o.decimation);
  DSRSIC_CHECK(o.peak_refinements >= 0 && o.peak_refinements <= 20,
               "peak_refinements: expected an integer in [0, 20], got ", o.peak_refinements);
  detail::check_threads(o.n_threads);
}

/// A spectral method's construction checks: its options, a theta grid within [-90, 90] deg, and a snapshot
/// selection (sub-CPI, decimation) that leaves snapshots.
template <class SpectralOptions>
void check_spectral_setup(const SpectralOptions& o, const Grid& theta, const Sampling& sampling) {
  o.validate();
  DSRSIC_CHECK(theta.lo >= -90.0 && theta.hi <= 90.0, "grid.theta0_deg: expected a range within [-90, 90] deg, got [",
               theta.lo, ", ", theta.hi, "]");
  selected_count(sampling.n_snapshots, {o.sub_cpi, o.decimation});
}

/// f(theta_i) at every point of the grid; parallel over the points when the work (N_theta M^2) is worth it.
/// Polls for an interrupt (dsrsic/detail/interrupt.hpp) at every point (one clock read against M^2 work).
template <class F>
std::vector<double> scan_grid(const Ula& ula, const Grid& grid, int n_threads, const F& f) {
  std::vector<double> out(grid.n);
  RegionInterrupt stop;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(resolve_threads(n_threads)) \
    if (static_cast<double>(grid.n) * ula.n_sensors * ula.n_sensors >= 2.0e5)
#else
  (void)n_threads;
  (void)ula;
#endif
  for (int i = 0; i < grid.n; ++i)
    if (!stop.poll()) out[i] = f(grid.point(i));
  stop.rethrow();
  return out;
}

/// The spectrum (grid, value(v_i)) of the scanned values v.
template <class Value>
Spectrum grid_spectrum(const Grid& grid, const std::vector<double>& v, const Value& value) {
  Spectrum s;
  s.theta_deg.resize(grid.n);
  s.values.resize(grid.n);
  for (int i = 0; i < grid.n; ++i) {
    s.theta_deg[i] = grid.point(i);
    s.values[i] = value(v[i]);
  }
  return s;
}

/// a_m = exp(-j k0 m d sin(theta)), m = 0 .. M-1, by the recurrence a_m = a_{m-1} exp(-j k0 d sin theta).
inline CVector ula_steering(const Ula& ula, double theta_deg) {
  const double u = std::sin(theta_deg * kDegToRad);
  const cdouble z = std::polar(1.0, -ula.wavenumber() * ula.spacing * u);
  CVector a(ula.n_sensors);
  cdouble p(1.0, 0.0);
  for (int m = 0; m < ula.n_sensors; ++m) {
    a[m] = p;
    p *= z;
  }
  return a;
}

struct GridPeak {
  int index;         ///< grid index of the local maximum
  double theta_deg;  ///< refined angle
};

/// The n largest local maxima of g_grid (g[i] > g[i-1] and g[i] >= g[i+1]; a missing neighbour counts as
/// -inf), ordered by value (ties: lower index), each refined by successive parabolic interpolation of the
/// smooth objective g(theta) (to be maximised): vertex through theta +- h with h = grid step, then
/// `refinements` more fits with h / 8 each; each step moves by at most h and stays inside the grid.
template <class Objective>
std::vector<GridPeak> refined_peaks(const std::vector<double>& g_grid, const Grid& grid, int n, int refinements,
                                    const Objective& g) {
  const int N = static_cast<int>(g_grid.size());
  const double ninf = -std::numeric_limits<double>::infinity();
  std::vector<int> maxima;
  for (int i = 0; i < N; ++i) {
    const double left = i > 0 ? g_grid[i - 1] : ninf;
    const double right = i + 1 < N ? g_grid[i + 1] : ninf;
    if (g_grid[i] > left && g_grid[i] >= right) maxima.push_back(i);
  }
  std::stable_sort(maxima.begin(), maxima.end(), [&](int a, int b) { return g_grid[a] > g_grid[b]; });
  if (static_cast<int>(maxima.size()) > n) maxima.resize(n);
  std::vector<GridPeak> out;
  for (int i : maxima) {
    double theta = grid.point(i);
    if (i > 0 && i + 1 < N) {
      double h = grid.step();
      double fm = g_grid[i - 1], f0 = g_grid[i], fp = g_grid[i + 1];
      for (int r = 0; r <= refinements; ++r) {
        if (r > 0) {
          h /= 8.0;
          fm = g(theta - h);
          f0 = g(theta);
          fp = g(theta + h);
        }
        const double curv = fm - 2.0 * f0 + fp;
        if (!(curv < 0.0)) break;  // not concave at this scale: keep the current point
        const double delta = std::clamp(0.5 * h * (fm - fp) / curv, -h, h);
        theta = std::clamp(theta + delta, grid.lo, grid.hi);
      }
    }
    out.push_back({i, theta});
  }
  return out;
}

/// The result of a spectral method: one target per peak, theta and its score peak(theta), the rest NaN.
template <class Score>
MethodResult spectral_result(const std::vector<GridPeak>& peaks, int n_snapshots_used, const Score& peak) {
  MethodResult r;
  r.n_snapshots_used = n_snapshots_used;
  for (const GridPeak& p : peaks) {
    MethodTarget t;
    t.theta0_deg = p.theta_deg;
    t.peak = peak(p.theta_deg);
    t.grid_index = {p.index, -1, -1, -1};
    r.targets.push_back(t);
  }
  return r;
}

}  // namespace dsrsic::detail
