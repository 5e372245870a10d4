// Search grids of the two 2-D searches (paper Eqs. 26 and 29) and of the direct 4-D search (Sec. 3.3).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "dsrsic/geometry.hpp"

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

/// The four grids. SearchGrid() covers theta0 in [-90, 90] deg (0.5 deg), omega_e in [-0.5, 0.5] 1/s
/// (0.25 1/s), v_r in [-8000, 8000] m/s (50 m/s) and a_r in [-100, 100] m/s^2 (100 m/s^2): the steps of
/// the reference scenario lambda = 0.2 m, T_CPI = 1 ms, M = 16, d = lambda/2. default_grid() derives the
/// steps of another array and CPI over the same box (docs/algorithm.md section 3).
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

/// Worst off-grid coherent loss [dB] of the default grid steps (docs/algorithm.md section 3).
inline constexpr double kDefaultGridLossDb = 0.25;

/// Largest number of points of one axis of default_grid() (beyond it, pass an explicit, narrower grid).
inline constexpr int kMaxDefaultAxisPoints = 1 << 20;

/// Largest N_v * N_a of default_grid() (the Step-1 map holds that many values per beam).
inline constexpr long long kMaxDefaultRadialPoints = 1LL << 24;

/// The default search grid of an array and a CPI (docs/algorithm.md section 3): the box of SearchGrid()
/// with steps derived from the array and the CPI T = K / fs, each rounded to the 1-2-5 series or to an
/// odd point count:
///   theta0_deg: the largest 1-2-5 step <= (lambda / (M d)) [rad] / 8 in degrees (the array cell at
///               broadside over 8);
///   v_r:        the largest 1-2-5 step <= (lambda / T) / 4 (the Doppler cell over 4);
///   omega_e, a_r: the largest step whose worst off-grid loss (half a step, the phase-reach models of
///               docs/algorithm.md section 3) is <= kDefaultGridLossDb, with at least 5 and 3 points.
/// Every axis then has n = max(n_min, ceil(span / step) + 1) points, rounded up to odd (the centre is a
/// point). For M = 16, d = 0.1 m, lambda = 0.2 m, T = 1 ms it is exactly SearchGrid(). Throws
/// std::invalid_argument (with the sizes) when an axis would exceed kMaxDefaultAxisPoints or N_v N_a
/// kMaxDefaultRadialPoints (e.g. a 10 s CPI): such a CPI needs an explicit, narrower grid.
SearchGrid default_grid(const Ula& ula, const Sampling& sampling);

/// Off-grid resolution of one axis of a grid for an array and a CPI.
struct AxisResolution {
  std::string axis;       ///< "theta0_deg", "omega_e", "v_r" or "a_r"
  double step;            ///< grid step (0 for a one-point axis: a fixed parameter)
  double worst_loss_db;   ///< coherent loss [dB] of an offset of half a step (0 for a one-point axis)
  double cell;            ///< resolution cell: twice the offset of 3 dB loss, in the axis' unit
};

/// The off-grid resolution of the four axes of `grid` (loss models of docs/algorithm.md section 3: theta
/// at broadside, the narrowest beam; v_r the time sinc; omega_e and a_r after theta0 and v_r absorbed
/// what they can). The Python Estimator warns when an axis' worst loss exceeds 3 dB.
std::array<AxisResolution, 4> grid_resolution(const Ula& ula, const Sampling& sampling, const SearchGrid& grid);

}  // namespace dsrsic
