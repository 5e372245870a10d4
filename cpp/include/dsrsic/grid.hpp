// Search grids of the two 2-D searches (paper Eqs. 26 and 29) and of the direct 4-D search (Sec. 3.3).
#pragma once

#include <vector>

namespace dsrsic {

/// Largest number of points of one Grid axis (2^24: points() then holds 128 MiB).
inline constexpr int kMaxGridPoints = 1 << 24;

/// n uniformly spaced points lo + i (hi - lo)/(n - 1), both ends included; n = 1 requires lo == hi.
struct Grid {
  double lo;
  double hi;
  int n;
  /// Validates (std::invalid_argument): finite lo <= hi, 1 <= n <= kMaxGridPoints, n == 1 <=> lo == hi, finite
  /// span hi - lo, and n distinct points in double precision.
  Grid(double lo, double hi, int n);
  double point(int i) const;          ///< i-th point, 0 <= i < n
  double step() const;                ///< (hi - lo)/(n - 1), 0 for n = 1
  std::vector<double> points() const;
};

/// The four grids. Defaults cover theta0 in [-90, 90] deg (0.5 deg), omega_e in [-0.5, 0.5] 1/s
/// (0.25 1/s), v_r in [-8000, 8000] m/s (50 m/s) and a_r in [-100, 100] m/s^2 (100 m/s^2): steps chosen
/// for lambda = 0.2 m, T_CPI = 1 ms, M = 16 (docs/algorithm.md section 3 gives the off-grid losses).
struct SearchGrid {
  Grid theta0_deg{-90.0, 90.0, 361};  ///< DOA at t = 0 [deg], within [-90, 90]
  Grid omega_e{-0.5, 0.5, 5};         ///< direction-cosine drift [1/s]
  Grid v_r{-8000.0, 8000.0, 321};     ///< range rate [m/s]
  Grid a_r{-100.0, 100.0, 3};         ///< range acceleration [m/s^2]
  SearchGrid() = default;
  /// Validates the theta range (within [-90, 90] deg) and that size() fits a 64-bit integer.
  SearchGrid(Grid theta0_deg, Grid omega_e, Grid v_r, Grid a_r);
  /// N_theta * N_omega * N_v * N_a; throws std::invalid_argument if the product overflows 64 bits.
  long long size() const;
};

}  // namespace dsrsic
