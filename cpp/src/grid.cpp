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
  DSRSIC_CHECK(n <= kMaxGridPoints, "Grid.n: expected an integer in [1, ", kMaxGridPoints, "], got ", n);
  // Derived quantities: the span hi - lo and the step must be finite, and consecutive points distinct.
  DSRSIC_CHECK(std::isfinite(hi - lo), "Grid: the span hi - lo overflows (lo=", lo, " hi=", hi,
               "); expected hi - lo <= 1.7976931348623157e308");
  if (n > 1) {
    const double s = step();
    DSRSIC_CHECK(lo + s > lo && hi - s < hi, "Grid: the ", n, " points between lo=", lo, " and hi=", hi,
                 " are not distinct in double precision (step ", s, "); use fewer points or a wider range");
  }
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
  (void)size();  // refuses a point count that overflows 64 bits
}

long long SearchGrid::size() const {
  long long total = 1;
  const Grid* axes[4] = {&theta0_deg, &omega_e, &v_r, &a_r};
  for (const Grid* g : axes)
    DSRSIC_CHECK(!__builtin_mul_overflow(total, static_cast<long long>(g->n), &total),
                 "SearchGrid: the number of grid points N_theta * N_omega * N_v * N_a = ", theta0_deg.n, " * ",
                 omega_e.n, " * ", v_r.n, " * ", a_r.n, " overflows a 64-bit integer");
  return total;
}

}  // namespace dsrsic
