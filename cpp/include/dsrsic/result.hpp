// Estimator output: estimates, diagnostics and a status (algorithmic outcomes never throw).
#pragma once

#include <array>
#include <complex>
#include <vector>

#include "dsrsic/crb.hpp"
#include "dsrsic/options.hpp"

namespace dsrsic {

enum class RefineStatus {
  NotRefined,            ///< refinement disabled: the coarse grid point is reported
  Converged,             ///< scaled step below tolerance, or no step improves the cost
  MaxIterationsReached,  ///< stopped at Options::max_refine_iterations
};

/// Every estimate is reported at Result::reference_epoch / reference_element (Options; 0 / 0 is the paper
/// convention, t = 0 and sensor 0). dsrsic/reference_frame.hpp gives the exact conversion.
struct TargetEstimate {
  double theta0_deg = 0.0;               ///< DOA at the reference epoch [deg]
  double omega_e = 0.0;                  ///< drift of sin(theta) [1/s]
  double v_r = 0.0;                      ///< range rate at the reference epoch, seen from the reference element [m/s]
  double a_r = 0.0;                      ///< range acceleration [m/s^2]
  std::complex<double> amplitude{};      ///< full-rate complex amplitude alpha at the reference
  double residual_energy = 0.0;          ///< ||residual||_F^2 / D after this target's SIC cancellation
  double peak = 0.0;                     ///< J(u) = |<A(u), R>|^2 / (M K') at the final parameters
  /// Step-1 peak of the residual when this target was detected, normalised by the map's noise estimate
  /// (unit mean for noise alone); compared with Result::threshold by the automatic target count. 0 for the
  /// Direct-4D search with a fixed count, which computes no Step-1 map.
  double detection_statistic = 0.0;
  double beam_theta_deg = 0.0;           ///< steering angle of the Step-1 beam that won
  std::array<int, 4> grid_index{};       ///< coarse indices (theta0, omega_e, v_r, a_r)
  RefineStatus refine_status = RefineStatus::NotRefined;
  int refine_iterations = 0;             ///< LM iterations spent
  /// CRB standard deviations (same units and reference as the estimates) evaluated at the final estimates
  /// of all detected targets jointly, with Result::noise_power (docs/algorithm.md section 8). 0 for a
  /// parameter pinned by a one-point grid; +inf if unidentifiable; all 0 with Options::uncertainty = false.
  TargetBound crb{};
  /// Per parameter (theta0_deg, omega_e, v_r, a_r): not observable in this CPI, i.e. the grid range of the
  /// parameter (hi - lo) is > 0 and the CRB standard deviation is not below it.
  std::array<bool, 4> unobservable{};
};

struct Result {
  std::vector<TargetEstimate> targets;  ///< extraction order, strongest first
  // --- Stage record: which stages ran (docs/algorithm.md, "Profiles") ---
  Profile profile = Profile::Engineered;  ///< Options::profile of the estimator
  int decimation = 1;                   ///< block-sum factor D used
  /// Search-stream factor D2 of the Step-1 maps (1: Step 1 on the working data); 0 if no Step-1 map was
  /// computed (the Direct-4D search with a fixed count, or n_targets = 0).
  int search_decimation = 0;
  /// Grid sizes (theta0, omega_e, v_r, a_r) the coarse search evaluated: Steps 1-2 search N_theta, the
  /// omega_e points left by the thinning, N_v and the a_r points left by the thinning; the Direct-4D search
  /// the full grid. All 0 if no target was searched.
  std::array<int, 4> searched_grid{};
  /// Step-1 maps obtained by the series update of the previous map (Options::map_series) instead of
  /// being recomputed from the residual by Eq. 26.
  int map_updates = 0;
  /// RELAX backfitting cycles run, summed over the refit passes (the automatic count refits after every
  /// extraction from the second on); 0 without refinement or with fewer than two targets.
  int backfit_cycles = 0;
  double input_energy = 0.0;            ///< ||Y||_F^2 / D of the working data before cancellation
  double residual_energy = 0.0;         ///< ||R||_F^2 / D after all cancellations and backfitting
  /// Noise power per full-rate sample estimated from the final residual, ||R||^2 / (D (M K' - 6 P)).
  double noise_power = 0.0;
  /// Detection threshold ln(N_cells / false_alarm) of the automatic target count (also set for a fixed count).
  double threshold = 0.0;
  bool automatic_count = false;         ///< true if the number of targets was chosen by the stopping rule
  /// Joint refinement (Options::joint_refine): NotRefined if no cluster was refined jointly (policy Off,
  /// no cluster, or every result rejected), MaxIterationsReached if a cluster hit max_joint_iterations,
  /// else Converged.
  RefineStatus joint_status = RefineStatus::NotRefined;
  int joint_iterations = 0;             ///< joint Levenberg-Marquardt iterations, summed over clusters
  int joint_targets = 0;                ///< targets whose final estimates come from a joint refinement
  int joint_clusters = 0;               ///< clusters of those targets (see the stage record above)
  /// NotRefined if refinement was off, MaxIterationsReached if any target hit the limit, else Converged.
  RefineStatus status = RefineStatus::NotRefined;
  double reference_epoch = 0.0;    ///< t_ref [s] of the reported estimates (Options::reference_epoch)
  double reference_element = 0.0;  ///< m_ref of the reported estimates (Options::reference_element)
};

}  // namespace dsrsic
