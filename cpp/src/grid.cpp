#include "dsrsic/grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "dsrsic/detail/check.hpp"

namespace dsrsic {

Grid::Grid(double lo_, double hi_, int n_) : lo(lo_), hi(hi_), n(n_) {
  DSRSIC_CHECK(std::isfinite(lo) && std::isfinite(hi), "Grid: expected finite bounds, got lo=", lo,
               " hi=", hi);
  DSRSIC_CHECK(n >= 1, "Grid.n: expected an integer >= 1, got ", n);
  DSRSIC_CHECK(lo <= hi, "Grid: expected lo <= hi (an inverted grid), got lo=", lo, " hi=", hi);
  DSRSIC_CHECK(n > 1 || lo == hi, "Grid: n = 1 needs lo == hi, got lo=", lo, " hi=", hi);
  DSRSIC_CHECK(n == 1 || lo < hi, "Grid: n = ", n, " points need lo < hi, got lo = hi = ", lo);
}

double Grid::step() const { return n > 1 ? (hi - lo) / (n - 1) : 0.0; }

double Grid::point(int i) const {
  if (i < 0 || i >= n)
    throw std::out_of_range("Grid.point: index " + std::to_string(i) + " outside [0, " + std::to_string(n) + ")");
  if (i == n - 1) return hi;  // exact end point
  return lo + i * step();
}

std::vector<double> Grid::points() const {
  std::vector<double> p(n);
  for (int i = 0; i < n; ++i) p[i] = point(i);
  return p;
}

SearchGrid::SearchGrid(Grid theta0_deg_, Grid omega_e_, Grid v_r_, Grid a_r_)
    : theta0_deg(theta0_deg_), omega_e(omega_e_), v_r(v_r_), a_r(a_r_) {
  DSRSIC_CHECK(theta0_deg.lo >= -90.0 && theta0_deg.hi <= 90.0,
               "SearchGrid.theta0_deg: expected a range within [-90, 90] deg, got [", theta0_deg.lo,
               ", ", theta0_deg.hi, "]");
}

long long SearchGrid::size() const {
  return static_cast<long long>(theta0_deg.n) * omega_e.n * v_r.n * a_r.n;
}

}  // namespace dsrsic
