// Private helpers of the spectral baselines (MUSIC, CBF): the ULA steering vector and the peak picking
// with successive parabolic interpolation described in music.hpp.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic::detail {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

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

}  // namespace dsrsic::detail
