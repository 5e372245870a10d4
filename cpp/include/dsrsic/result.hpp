// Estimator output: estimates, diagnostics and a status (algorithmic outcomes never throw).
#pragma once

#include <array>
#include <complex>
#include <vector>

namespace dsrsic {

enum class RefineStatus {
  NotRefined,            ///< refinement disabled: the coarse grid point is reported
  Converged,             ///< scaled step below tolerance, or no step improves the cost
  MaxIterationsReached,  ///< stopped at Options::max_refine_iterations
};

struct TargetEstimate {
  double theta0_deg = 0.0;               ///< DOA at t = 0 [deg]
  double omega_e = 0.0;                  ///< drift of sin(theta) [1/s]
  double v_r = 0.0;                      ///< range rate [m/s]
  double a_r = 0.0;                      ///< range acceleration [m/s^2]
  std::complex<double> amplitude{};      ///< full-rate complex amplitude alpha
  double residual_energy = 0.0;          ///< ||residual||_F^2 / D after this target's SIC cancellation
  double peak = 0.0;                     ///< J(u) = |<A(u), R>|^2 / (M K') at the final parameters
  /// Step-1 peak of the residual when this target was detected, normalised by the map's noise estimate
  /// (unit mean for noise alone); compared with Result::threshold by the automatic target count.
  double detection_statistic = 0.0;
  double beam_theta_deg = 0.0;           ///< steering angle of the Step-1 beam that won
  std::array<int, 4> grid_index{};       ///< coarse indices (theta0, omega_e, v_r, a_r)
  RefineStatus refine_status = RefineStatus::NotRefined;
  int refine_iterations = 0;             ///< LM iterations spent
};

struct Result {
  std::vector<TargetEstimate> targets;  ///< extraction order, strongest first
  int decimation = 1;                   ///< block-sum factor D used
  double input_energy = 0.0;            ///< ||Y||_F^2 / D of the working data before cancellation
  double residual_energy = 0.0;         ///< ||R||_F^2 / D after all cancellations and backfitting
  /// Noise power per full-rate sample estimated from the final residual, ||R||^2 / (D (M K' - 6 P)).
  double noise_power = 0.0;
  /// Detection threshold ln(N_cells / false_alarm) of the automatic target count (also set for a fixed count).
  double threshold = 0.0;
  bool automatic_count = false;         ///< true if the number of targets was chosen by the stopping rule
  /// NotRefined if refinement was off, MaxIterationsReached if any target hit the limit, else Converged.
  RefineStatus status = RefineStatus::NotRefined;
};

}  // namespace dsrsic
