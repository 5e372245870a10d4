#include "dsrsic/grid.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"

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

// ---- Default grid and off-grid resolution (docs/algorithm.md section 3) --------------------------------

namespace {

// Samples of the CPI time axis the loss models average over (a continuous-time approximation).
constexpr int kLossTimes = 2048;

// Coherent loss [dB] of a residual phase: -20 log10 |mean exp(i phase)|.
template <class F>
double loss_db(int n, const F& phase) {
  std::complex<double> acc = 0.0;
  for (int i = 0; i < n; ++i) acc += std::polar(1.0, phase(i));
  const double g = std::abs(acc) / n;
  return g > 0 ? -20.0 * std::log10(g) : std::numeric_limits<double>::infinity();
}

// The four loss models at offset `delta` (axis 0: delta in sin(theta) at broadside; 1: omega_e [1/s];
// 2: v_r [m/s]; 3: a_r [m/s^2]).
struct LossModel {
  double k0, d;
  int M;
  std::vector<double> t, a_resid;  // time axis [s]; t^2 minus its LS line c0 + c1 t

  LossModel(const Ula& ula, const Sampling& sampling) : k0(ula.wavenumber()), d(ula.spacing), M(ula.n_sensors) {
    const int K = sampling.n_snapshots, n = std::min(K, kLossTimes);
    const double T = (K - 1) / sampling.fs;
    t.resize(n);
    for (int j = 0; j < n; ++j) t[j] = n > 1 ? T * j / (n - 1) : 0.0;
    // LS line through t^2 (v_r absorbs the linear part of an a_r offset)
    double st = 0, stt = 0, sq = 0, stq = 0;
    for (double x : t) st += x, stt += x * x, sq += x * x, stq += x * x * x;
    const double den = n * stt - st * st;
    const double c1 = den > 0 ? (n * stq - st * sq) / den : 0.0, c0 = (sq - c1 * st) / n;
    a_resid.resize(n);
    for (int j = 0; j < n; ++j) a_resid[j] = t[j] * t[j] - c0 - c1 * t[j];
  }

  double operator()(int axis, double delta) const {
    const int n = static_cast<int>(t.size());
    switch (axis) {
      case 0:
        return loss_db(M, [&](int m) { return k0 * d * m * delta; });
      case 1: {
        const double tc = 0.5 * (t.front() + t.back()), mc = 0.5 * (M - 1);
        return loss_db(M * n, [&](int i) { return k0 * d * delta * (i / n - mc) * (t[i % n] - tc); });
      }
      case 2:
        return loss_db(n, [&](int j) { return k0 * delta * t[j]; });
      default:
        return loss_db(n, [&](int j) { return 0.5 * k0 * delta * a_resid[j]; });
    }
  }

  // The offset in (0, hi] at which the loss of `axis` reaches `budget_db` (bisection from 0, where it is 0:
  // the losses rise monotonically up to their first null, and their side lobes stay above 3 dB); hi if the
  // loss at hi is within the budget.
  double offset_at(int axis, double budget_db, double hi) const {
    if ((*this)(axis, hi) <= budget_db) return hi;
    double lo = 0.0;
    for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((*this)(axis, mid) <= budget_db ? lo : hi) = mid;
    }
    return lo;
  }
};

// The largest value of the 1-2-5 series (1, 2, 5 times a power of ten) <= x (x > 0, with a relative
// tolerance of 1e-9 so that a rounding of x just below a series value keeps that value).
double nice_step(double x) {
  x *= 1.0 + 1e-9;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double m = x / p;
  return (m >= 5.0 ? 5.0 : m >= 2.0 ? 2.0 : 1.0) * p;
}

// Grid over [lo, hi] with step at most `step` and at least `n_min` points, rounded up to an odd count.
Grid axis_grid(const char* name, double lo, double hi, double step, int n_min) {
  const double span = hi - lo;
  double n = std::isfinite(step) && step > 0 ? std::ceil(span / step - 1e-9) + 1.0 : n_min;
  n = std::max<double>(n, n_min);
  if (std::fmod(n, 2.0) == 0.0) n += 1.0;
  DSRSIC_CHECK(n <= kMaxDefaultAxisPoints, "default_grid: the ", name, " axis over [", lo, ", ", hi,
               "] would need ", n, " points (step ", span / (n - 1), "), more than ", kMaxDefaultAxisPoints,
               " for this array and CPI; pass an explicit grid (SearchGrid) with a narrower box");
  return Grid(lo, hi, static_cast<int>(n));
}

}  // namespace

SearchGrid default_grid(const Ula& ula, const Sampling& sampling) {
  const SearchGrid box;  // the box (and the reference steps)
  const LossModel model(ula, sampling);
  const double T = sampling.n_snapshots / sampling.fs;
  const double theta_step = nice_step(ula.wavelength / (ula.n_sensors * ula.spacing) * detail::kRadToDeg / 8.0);
  const double v_step = nice_step(ula.wavelength / T / 4.0);
  const double w_span = box.omega_e.hi - box.omega_e.lo, a_span = box.a_r.hi - box.a_r.lo;
  const double w_step = 2.0 * model.offset_at(1, kDefaultGridLossDb, w_span);
  const double a_step = 2.0 * model.offset_at(3, kDefaultGridLossDb, a_span);
  SearchGrid g(axis_grid("theta0_deg", box.theta0_deg.lo, box.theta0_deg.hi, theta_step, 3),
               axis_grid("omega_e", box.omega_e.lo, box.omega_e.hi, w_step, box.omega_e.n),
               axis_grid("v_r", box.v_r.lo, box.v_r.hi, v_step, 3),
               axis_grid("a_r", box.a_r.lo, box.a_r.hi, a_step, box.a_r.n));
  DSRSIC_CHECK(static_cast<long long>(g.v_r.n) * g.a_r.n <= kMaxDefaultRadialPoints, "default_grid: N_v * N_a = ",
               g.v_r.n, " * ", g.a_r.n, " radial grid points for this CPI (T = ", T, " s), more than ",
               kMaxDefaultRadialPoints, "; pass an explicit grid (SearchGrid) with a narrower v_r or a_r box");
  return g;
}

std::array<AxisResolution, 4> grid_resolution(const Ula& ula, const Sampling& sampling, const SearchGrid& grid) {
  const LossModel model(ula, sampling);
  const double T = std::max(sampling.n_snapshots - 1, 1) / sampling.fs;
  const double reach_w = ula.wavenumber() * ula.spacing * std::max(ula.n_sensors - 1, 1) * T;
  // offsets far beyond the first null of each loss (the cell search is bracketed by them)
  const double hi[4] = {1.0, 64.0 * detail::kPi / reach_w, 16.0 * ula.wavelength / T,
                        256.0 * detail::kPi / (ula.wavenumber() * T * T)};
  const Grid* axes[4] = {&grid.theta0_deg, &grid.omega_e, &grid.v_r, &grid.a_r};
  const char* names[4] = {"theta0_deg", "omega_e", "v_r", "a_r"};
  std::array<AxisResolution, 4> out;
  for (int a = 0; a < 4; ++a) {
    const Grid& g = *axes[a];
    AxisResolution& r = out[a];
    r.axis = names[a];
    r.step = g.step();
    double half = 0.5 * r.step;
    if (a == 0) half = std::sin(std::min(half, 90.0) * detail::kDegToRad);
    r.worst_loss_db = g.n > 1 ? model(a, half) : 0.0;
    const bool resolvable = model(a, hi[a]) > 3.0;
    const double d3 = resolvable ? model.offset_at(a, 3.0, hi[a]) : std::numeric_limits<double>::infinity();
    r.cell = a == 0 ? (std::isfinite(d3) ? 2.0 * std::asin(std::min(d3, 1.0)) * detail::kRadToDeg : 180.0)
                    : 2.0 * d3;
  }
  return out;
}

}  // namespace dsrsic
