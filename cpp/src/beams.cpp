// Beam sets of the multi-beam pre-screening (Eq. 20) and their worst-case gain (Eqs. 21-22);
// definitions in dsrsic/beams.hpp.
#include "dsrsic/beams.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <iomanip>
#include <sstream>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"

namespace dsrsic {

namespace {

using detail::kDegToRad;

// |sum_{m<M} exp(j m x)| / M; the closed form |sin(M x/2) / (M sin(x/2))| away from its removable
// singularities (x a multiple of 2 pi), the direct sum next to them.
double dirichlet(int M, double x) {
  const double h = std::sin(0.5 * x);
  if (std::abs(h) > 1e-6) return std::min(1.0, std::abs(std::sin(0.5 * M * x) / (M * h)));
  std::complex<double> acc = 0.0;
  for (int m = 0; m < M; ++m) acc += std::polar(1.0, m * x);
  return std::abs(acc) / M;
}

// The direction grid F of eta_min: ceil(span / step) + 1 points over [lo, hi] (one point if lo == hi).
std::vector<double> gain_grid_sines(const Grid& theta) {
  const double lo = theta.lo, hi = theta.hi, span = hi - lo;
  const int n = span > 0 ? static_cast<int>(std::ceil(span / kBeamGainStepDeg)) + 1 : 1;
  std::vector<double> s(n);
  for (int i = 0; i < n; ++i) {
    const double th = i == n - 1 ? hi : lo + i * (span / (n - 1));
    s[i] = std::sin(th * kDegToRad);
  }
  return s;
}

std::vector<double> sines(const std::vector<double>& deg) {
  std::vector<double> s(deg.size());
  for (std::size_t b = 0; b < deg.size(); ++b) s[b] = std::sin(deg[b] * kDegToRad);
  return s;
}

// min over F of max_b gain, exactly (every beam, every direction).
double worst_gain(int M, double kd, const std::vector<double>& f, const std::vector<double>& sb) {
  double worst = 1.0;
  for (double s : f) {
    double best = 0.0;
    for (double b : sb) best = std::max(best, dirichlet(M, kd * (s - b)));
    worst = std::min(worst, best);
  }
  return worst;
}

// Whether max_b gain >= eta0 at every direction of F. sb ascending: the two beams adjacent to s (in sine,
// monotone in theta) are tried first, the others only if both fall short. Same predicate as
// worst_gain(...) >= eta0, at a fraction of its cost.
bool reaches(int M, double kd, const std::vector<double>& f, const std::vector<double>& sb, double eta0) {
  for (double s : f) {
    const auto it = std::lower_bound(sb.begin(), sb.end(), s);
    const std::size_t hi = static_cast<std::size_t>(it - sb.begin());
    bool ok = false;
    if (hi < sb.size() && dirichlet(M, kd * (s - sb[hi])) >= eta0) ok = true;
    if (!ok && hi > 0 && dirichlet(M, kd * (s - sb[hi - 1])) >= eta0) ok = true;
    for (std::size_t b = 0; !ok && b < sb.size(); ++b) ok = dirichlet(M, kd * (s - sb[b])) >= eta0;
    if (!ok) return false;
  }
  return true;
}

}  // namespace

std::vector<double> uniform_beams(const Grid& theta, int n_beams) {
  DSRSIC_CHECK(n_beams >= 1, "n_beams: expected an integer >= 1, got ", n_beams);
  const double lo = theta.lo, hi = theta.hi;
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(n_beams));
  for (int b = 0; b < n_beams; ++b) out.push_back(n_beams == 1 ? lo : lo + b * (hi - lo) / (n_beams - 1));
  return out;
}

std::vector<double> spaced_beams(const Grid& theta, double spacing_deg) {
  DSRSIC_CHECK(std::isfinite(spacing_deg) && spacing_deg > 0,
               "beam_spacing_deg: expected a finite spacing > 0 [deg], got ", spacing_deg);
  const double lo = theta.lo, hi = theta.hi;
  const double n = hi > lo ? std::ceil((hi - lo) / spacing_deg - 1e-9) + 1 : 1;
  DSRSIC_CHECK(n <= kMaxAutoBeams, "beam_spacing_deg: ", spacing_deg, " deg over [", lo, ", ", hi,
               "] needs ", n, " beams, more than ", kMaxAutoBeams);
  return uniform_beams(theta, static_cast<int>(n));
}

double beam_gain(const Ula& ula, double beam_deg, double theta_deg) {
  return dirichlet(ula.n_sensors,
                   ula.wavenumber() * ula.spacing * (std::sin(theta_deg * kDegToRad) - std::sin(beam_deg * kDegToRad)));
}

double worst_beam_gain(const Ula& ula, const Grid& theta, const std::vector<double>& beams_deg) {
  DSRSIC_CHECK(!beams_deg.empty(), "beams_deg: expected at least one beam");
  return worst_gain(ula.n_sensors, ula.wavenumber() * ula.spacing, gain_grid_sines(theta), sines(beams_deg));
}

BeamSet auto_beams(const Ula& ula, const Grid& theta, double min_beam_gain) {
  DSRSIC_CHECK(std::isfinite(min_beam_gain) && min_beam_gain > 0 && min_beam_gain < 1,
               "min_beam_gain: expected a worst-case normalised beam gain in (0, 1), got ", min_beam_gain);
  const int M = ula.n_sensors;
  const double kd = ula.wavenumber() * ula.spacing;
  if (!(theta.hi > theta.lo)) return {uniform_beams(theta, 1), 1.0};
  const std::vector<double> f = gain_grid_sines(theta);
  for (int nb = 2; nb <= kMaxAutoBeams; ++nb) {
    std::vector<double> beams = uniform_beams(theta, nb);
    const std::vector<double> sb = sines(beams);
    if (reaches(M, kd, f, sb, min_beam_gain)) return {std::move(beams), worst_gain(M, kd, f, sb)};
  }
  std::ostringstream eta0;
  eta0 << std::setprecision(12) << min_beam_gain;
  DSRSIC_CHECK(false, "min_beam_gain: no set of at most ", kMaxAutoBeams, " beams over theta in [", theta.lo,
               ", ", theta.hi, "] deg reaches a worst-case gain of ", eta0.str());
  return {};
}

}  // namespace dsrsic
