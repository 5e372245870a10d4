// Result of a baseline method (MUSIC, CBF, ESPRIT, Joint-OMP, Joint-SPICE): the same per-target fields as
// the estimator's TargetEstimate where a method estimates them, NaN where it does not (never 0).
#pragma once

#include <array>
#include <limits>
#include <vector>

#include "dsrsic/types.hpp"

namespace dsrsic {

/// Outcome of a baseline. Algorithmic outcomes never throw.
enum class MethodStatus {
  NotIterative,          ///< closed-form method (MUSIC, CBF, ESPRIT, Joint-OMP)
  Converged,             ///< iterative method met its tolerance (Joint-SPICE)
  MaxIterationsReached,  ///< iterative method stopped at its iteration cap
};

/// One reported source, strongest (largest peak) first for the spectral/covariance methods, in
/// selection order for Joint-OMP.
struct MethodTarget {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double theta0_deg = kNaN;  ///< DOA at t = 0 from broadside [deg]
  double omega_e = kNaN;     ///< direction-cosine drift [1/s]; NaN unless the method's grid has an omega_e axis
  double v_r = kNaN;         ///< range rate [m/s]; NaN for the covariance methods
  double a_r = kNaN;         ///< range acceleration [m/s^2]; NaN unless the grid has an a_r axis
  cdouble amplitude{kNaN, kNaN};  ///< complex amplitude (joint methods: LS re-fit on the support), else NaN
  double peak = kNaN;        ///< the method's score at the estimate: spectrum value (MUSIC/CBF), source
                             ///< power per sensor (ESPRIT), |a_j^H r|^2 / (M K') at selection (OMP), p_j (SPICE)
  double residual_energy = kNaN;  ///< joint methods: ||y - A_S s||^2 D after this target (full-rate units)
  std::array<int, 4> grid_index{-1, -1, -1, -1};  ///< (i_theta0, i_omega_e, i_v_r, i_a_r); -1 = off-grid / n.a.
};

struct MethodResult {
  std::vector<MethodTarget> targets;
  MethodStatus status = MethodStatus::NotIterative;
  int iterations = 0;              ///< Joint-SPICE iterations (0 otherwise)
  long long inner_iterations = 0;  ///< Joint-SPICE: conjugate-gradient iterations summed (0 otherwise)
  std::vector<double> objective;   ///< Joint-SPICE: y^H R^{-1} y / ||y||^2 before each update (Eq. of the header)
  int n_snapshots_used = 0;        ///< snapshots the method read (after decimation and sub-CPI selection)
};

/// A spatial spectrum on a theta grid (Fig. 3/8-style plots).
struct Spectrum {
  RVector theta_deg;  ///< grid [deg]
  RVector values;     ///< spectrum values (linear, >= 0)
};

}  // namespace dsrsic
