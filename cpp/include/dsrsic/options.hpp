// Estimator options: the single source of defaults (Python reads them from here).
#pragma once

#include <optional>

namespace dsrsic {

/// How the coarse peak of each target is found.
enum class Search {
  Decomposed,  ///< Step 1 over (v_r, a_r), then Step 2 over (theta0, omega_e) (paper Sec. 3.2)
  Direct4D,    ///< exhaustive 4-D matched filter over the full grid (paper Sec. 3.3, timing baseline)
};

/// Which method an Options set describes (docs/algorithm.md, "Profiles").
enum class Profile {
  Engineered,  ///< the default: lossless decimation, grid thinning, search stream, map series, RELAX, joint LM
  Paper,       ///< Algorithm 1 as written: full-rate data, full grids, Eq. 26 recomputed on every residual,
               ///< no backfitting, no joint refinement (paper_options())
};

/// Which targets the joint (variable-projection) refinement refits together after backfitting
/// (docs/algorithm.md section 4, "Joint refinement").
enum class JointRefine {
  Off,   ///< none: the SIC + backfitting estimates are reported
  Auto,  ///< clusters of targets whose ambiguity main lobes overlap (joint_cluster_cells)
  On,    ///< all targets of the CPI together (when there are at least two)
};

struct Options {
  /// Which method these options describe. Paper requires the stage fields that paper_options() sets
  /// (validate() refuses a contradiction); every other field stays free.
  Profile profile = Profile::Engineered;
  /// Multi-beam pre-screening (Eq. 20): beams spaced at most this far apart [deg] over the grid's theta
  /// range, > 0. Empty: the broadside sensor sum of Eq. 23 (or the automatic spacing, auto_beam_spacing).
  std::optional<double> beam_spacing_deg{};
  /// Automatic beam spacing (Eqs. 21-22, dsrsic/beams.hpp): the fewest equally spaced beams over the grid's
  /// theta range whose worst-case normalised gain eta_min is >= min_beam_gain. Needs beam_spacing_deg empty.
  bool auto_beam_spacing = false;
  /// eta_0 of the automatic spacing, in (0, 1): the worst-case amplitude gain of the best beam for any
  /// direction of the theta range (0.5: at most 6 dB of Step-1 SNR lost; docs/algorithm.md, "Beams").
  double min_beam_gain = 0.5;
  /// Continuous bound-constrained refinement of all four parameters on the exact single-target cost.
  bool refine = true;
  /// Block-sum decimation factor D: 0 = automatic (largest divisor of K within max_decimation_loss_db),
  /// 1 = exact full-rate path, D > 1 must divide K.
  int decimation = 0;
  /// Worst-case coherent-gain loss [dB] allowed by the automatic decimation over the search box, (0, 3].
  double max_decimation_loss_db = 0.05;
  /// RELAX-style backfitting cycles after the SIC pass, >= 0: each target is added back to the residual,
  /// re-refined with all other targets cancelled, and cancelled again. Needs refine = true to act.
  /// Removes the bias that a still-present neighbour leaves on a target refined before it was cancelled.
  int backfit_cycles = 1;
  /// Joint refinement after the backfitting: all parameters of a cluster of targets by bounded
  /// Levenberg-Marquardt on the residual with the amplitudes concentrated out (variable projection).
  /// Needs refine = true to act. Auto: only targets whose main lobes overlap (see joint_cluster_cells).
  JointRefine joint_refine = JointRefine::Auto;
  /// Auto policy: two targets belong to one cluster when their mean direction cosines differ by less than
  /// this many array resolution cells lambda / (M d) AND their mean range rates by less than this many
  /// Doppler cells lambda / T (T = K / fs), > 0. 2 = the main lobes of their ambiguity functions overlap.
  double joint_cluster_cells = 2.0;
  /// Joint refinement: Levenberg-Marquardt iteration limit per cluster, >= 1.
  int max_joint_iterations = 30;
  /// Joint refinement stops when the scaled step max |delta| sqrt(N_kk / (|alpha_p|^2 M K')) (the step in
  /// units of each target's curvature width, dimensionless) drops below this, > 0.
  double joint_step_tol = 1e-3;
  /// Coherent loss [dB] allowed when the coarse searches thin a grid dimension that the CPI cannot
  /// resolve (a_r in Step 1, omega_e in Step 2; docs/algorithm.md section 3), >= 0. 0 evaluates every grid
  /// point as the paper does. The refinement always works over the full box.
  double max_thinning_loss_db = 0.01;
  /// Step 1 of SIC iteration p >= 2 updates the previous iteration's map by the truncated series of the
  /// cancelled atom (true; only on the FFT path, docs/algorithm.md section 4) instead of recomputing Eq. 26
  /// on the residual (false, as Algorithm 1 does).
  bool map_series = true;
  /// Step 1 evaluates the v_r grid with one FFT per sensor when the grid maps onto FFT bins of the working
  /// sampling (exact up to rounding); false forces the direct correlation (matrix product).
  bool use_fft = true;
  /// Step 1 runs on a search stream: the working data low-pass filtered (Kaiser-windowed sinc, 60 dB) and
  /// decimated once more by D2 (docs/algorithm.md section 3). 0 = automatic (the cheapest D2 within
  /// max_search_loss_db), 1 = off (Step 1 on the working data), D2 > 1 must divide the working length K'
  /// and keep the stream rate above twice the largest Doppler of the search box. Only Step 1 reads it.
  int search_decimation = 0;
  /// Worst-case matched-filter loss [dB] of the search stream over the v_r grid allowed by the automatic
  /// choice of D2, (0, 3].
  double max_search_loss_db = 0.01;
  /// Levenberg-Marquardt iteration limit per target, >= 1.
  int max_refine_iterations = 30;
  /// Refinement stops when the scaled step max_p |delta_p| sqrt(|N_pp| / J) (the step in units of the
  /// cost's curvature width, dimensionless) drops below this, > 0.
  double refine_step_tol = 1e-3;
  /// Compressed refinement (docs/algorithm.md section 4): the Levenberg-Marquardt iterations of each
  /// refinement run on block sums of D_c working samples of the residual de-rotated at the start, then one
  /// polishing pass on the working data makes the estimate the exact-cost optimum again. 0 = automatic
  /// (the largest D_c dividing K' that leaves >= 32 blocks, if D_c >= 8; else off), 1 = off (the exact LM
  /// on the working data throughout, as the paper), D_c > 1 forces that block length: it must divide the
  /// working length K' and leave K' / D_c >= 4 blocks.
  int refine_compression = 0;
  /// Coarse search kind.
  Search search = Search::Decomposed;
  /// Automatic target count (estimate() without n_targets): per-CPI false-alarm probability of the stopping
  /// rule, in (0, 0.5]. Extraction stops when the Step-1 peak of the residual, normalised by the noise
  /// power estimated from the map, falls below ln(N_cells / false_alarm) (docs/algorithm.md section 5).
  double false_alarm = 1e-3;
  /// Automatic target count: at most this many targets, >= 1.
  int max_targets = 8;
  /// OpenMP threads, in [0, 4 x processors] (0 = the OpenMP default; detail::check_threads). Results do not
  /// depend on it. Estimator::estimate runs one CPI on a team of this many threads: it first measures the
  /// cache-line round trip to a member and cuts every loop into pieces only when the members are near,
  /// and runs the next calls on one thread when no member answers (docs/algorithm.md section 7);
  /// estimate_batch runs one CPI per thread. On a machine shared with other processes, use 1.
  int n_threads = 0;
  /// Epoch t_ref [s] at which the estimates are reported, any finite value (0 = paper convention, the start
  /// of the CPI; cpi_centre(sampling) = (K-1)/(2 fs) is the CPI centre). The estimator works in the paper
  /// convention and converts the final estimates exactly (dsrsic/reference_frame.hpp).
  double reference_epoch = 0.0;
  /// Reference element m_ref of the reported estimates (sensor index, may be fractional), in [0, M-1]
  /// (0 = sensor 0, paper convention; phase_centre(ula) = (M-1)/2). The upper bound is checked by the
  /// Estimator, which knows M.
  double reference_element = 0.0;
  /// Per-target CRB standard deviations and "not observable" flags in every TargetEstimate
  /// (docs/algorithm.md section 8; about 0.06 ms for the Table-1 CPI). false leaves them at 0 / false.
  bool uncertainty = true;

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

/// `base` with the Paper profile (Algorithm 1 exactly): profile = Paper, decimation = 1 (full rate),
/// max_thinning_loss_db = 0 (full grids), search_decimation = 1 (Step 1 on the data), map_series = false
/// (Eq. 26 recomputed on every residual), backfit_cycles = 0, joint_refine = Off, refine_compression = 1
/// (the exact LM on the working data). All other fields
/// (refine, the beams, the tolerances, the count, the reference, ...) are kept.
Options paper_options(Options base = Options{});

}  // namespace dsrsic
