// Multi-beam pre-screening (paper Eq. 20) and the beam-spacing rule of Eqs. 21-22: the beam set over the
// theta range of the search grid and its worst-case normalised beam gain
//   eta_min = min_{theta in F} max_b |w_b^H a(theta)|,   w_b = a(theta_b) / M,
//   |w_b^H a(theta)| = |sum_m exp(j k0 m d (sin theta - sin theta_b))| / M   (a Dirichlet kernel, <= 1),
// with F the uniform grid of step kBeamGainStepDeg over [lo, hi], both ends included. The broadside sum of
// Eq. 23 is the single beam at 0 deg; its gain vanishes at sin theta = q lambda / (M d), q != 0 (7.18 and
// 14.48 deg for M = 16, d = lambda/2), so it has eta_min = 0 over any range containing such a null.
#pragma once

#include <vector>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"

namespace dsrsic {

/// Step of the angle grid F of eta_min [deg].
inline constexpr double kBeamGainStepDeg = 0.01;
/// The automatic spacing tries at most this many beams (then refuses).
inline constexpr int kMaxAutoBeams = 4096;

/// N_b = ceil(span / spacing_deg) + 1 beams equally spaced over [theta.lo, theta.hi] (span = hi - lo),
/// both ends included; one beam at lo when lo == hi. spacing_deg > 0 [deg].
std::vector<double> spaced_beams(const Grid& theta, double spacing_deg);

/// N_b >= 1 beams lo + b (hi - lo) / (N_b - 1), b = 0 .. N_b - 1 (one beam at lo for N_b = 1).
std::vector<double> uniform_beams(const Grid& theta, int n_beams);

/// |w_b^H a(theta)| for the beam at beam_deg and the direction theta_deg [deg], in [0, 1].
double beam_gain(const Ula& ula, double beam_deg, double theta_deg);

/// eta_min of the beams over F on [theta.lo, theta.hi] (Eq. 22); beams_deg non-empty.
double worst_beam_gain(const Ula& ula, const Grid& theta, const std::vector<double>& beams_deg);

struct BeamSet {
  std::vector<double> angles_deg;  ///< steering angles theta_b [deg], ascending
  double worst_gain = 0.0;         ///< eta_min of this set over the theta range (Eq. 22)
};

/// Automatic spacing (Eq. 21): the smallest N_b = 2, 3, ... (spacing span / (N_b - 1), the largest spacing
/// first) whose eta_min >= min_beam_gain; one beam (gain 1) when lo == hi. min_beam_gain in (0, 1).
/// Throws std::invalid_argument with the numbers if no N_b <= kMaxAutoBeams reaches it.
BeamSet auto_beams(const Ula& ula, const Grid& theta, double min_beam_gain);

}  // namespace dsrsic
