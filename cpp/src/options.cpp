#include "dsrsic/options.hpp"

#include <cmath>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/openmp.hpp"

namespace dsrsic {

Options paper_options(Options base) {
  base.profile = Profile::Paper;
  base.decimation = 1;
  base.max_thinning_loss_db = 0.0;
  base.search_decimation = 1;
  base.map_series = false;
  base.backfit_cycles = 0;
  base.joint_refine = JointRefine::Off;
  base.refine_compression = 1;
  return base;
}

void Options::validate() const {
  DSRSIC_CHECK(profile == Profile::Engineered || profile == Profile::Paper,
               "profile: expected Engineered or Paper, got ", static_cast<int>(profile));
  if (profile == Profile::Paper) {
    DSRSIC_CHECK(decimation == 1, "decimation: the Paper profile runs at full rate (decimation = 1), got ",
                 decimation);
    DSRSIC_CHECK(max_thinning_loss_db == 0.0,
                 "max_thinning_loss_db: the Paper profile searches the full grids (0), got ", max_thinning_loss_db);
    DSRSIC_CHECK(search_decimation == 1,
                 "search_decimation: the Paper profile runs Step 1 on the data (1), got ", search_decimation);
    DSRSIC_CHECK(!map_series, "map_series: the Paper profile recomputes Eq. 26 on every residual (false)");
    DSRSIC_CHECK(backfit_cycles == 0, "backfit_cycles: the Paper profile has no backfitting (0), got ",
                 backfit_cycles);
    DSRSIC_CHECK(joint_refine == JointRefine::Off,
                 "joint_refine: the Paper profile has no joint refinement (Off), got ", static_cast<int>(joint_refine));
    DSRSIC_CHECK(refine_compression == 1,
                 "refine_compression: the Paper profile refines on the working data only (1), got ",
                 refine_compression);
  }
  DSRSIC_CHECK(!(auto_beam_spacing && beam_spacing_deg),
               "beam_spacing_deg: expected no spacing when auto_beam_spacing is set, got ",
               beam_spacing_deg.value_or(0.0));
  DSRSIC_CHECK(std::isfinite(min_beam_gain) && min_beam_gain > 0 && min_beam_gain < 1,
               "min_beam_gain: expected a worst-case normalised beam gain in (0, 1), got ", min_beam_gain);
  if (beam_spacing_deg) {
    DSRSIC_CHECK(std::isfinite(*beam_spacing_deg) && *beam_spacing_deg > 0,
                 "beam_spacing_deg: expected None (broadside sum) or a finite spacing > 0 [deg], got ",
                 *beam_spacing_deg);
  }
  DSRSIC_CHECK(decimation >= 0, "decimation: expected 0 (automatic), 1 (full rate) or a divisor of ",
               "n_snapshots, got ", decimation);
  DSRSIC_CHECK(std::isfinite(max_decimation_loss_db) && max_decimation_loss_db > 0 &&
                   max_decimation_loss_db <= 3.0,
               "max_decimation_loss_db: expected a value in (0, 3] dB, got ", max_decimation_loss_db);
  DSRSIC_CHECK(std::isfinite(max_thinning_loss_db) && max_thinning_loss_db >= 0 &&
                   max_thinning_loss_db <= 3.0,
               "max_thinning_loss_db: expected a value in [0, 3] dB (0 = no thinning), got ",
               max_thinning_loss_db);
  DSRSIC_CHECK(search_decimation >= 0,
               "search_decimation: expected 0 (automatic), 1 (off) or a divisor of the working length, got ",
               search_decimation);
  DSRSIC_CHECK(std::isfinite(max_search_loss_db) && max_search_loss_db > 0 && max_search_loss_db <= 3.0,
               "max_search_loss_db: expected a value in (0, 3] dB, got ", max_search_loss_db);
  DSRSIC_CHECK(max_refine_iterations >= 1, "max_refine_iterations: expected an integer >= 1, got ",
               max_refine_iterations);
  DSRSIC_CHECK(refine_compression >= 0,
               "refine_compression: expected 0 (automatic), 1 (off) or a block length dividing the working ",
               "length, got ", refine_compression);
  DSRSIC_CHECK(std::isfinite(refine_step_tol) && refine_step_tol > 0,
               "refine_step_tol: expected a finite value > 0, got ", refine_step_tol);
  DSRSIC_CHECK(joint_refine == JointRefine::Off || joint_refine == JointRefine::Auto ||
                   joint_refine == JointRefine::On,
               "joint_refine: expected Off, Auto or On, got ", static_cast<int>(joint_refine));
  DSRSIC_CHECK(std::isfinite(joint_cluster_cells) && joint_cluster_cells > 0,
               "joint_cluster_cells: expected a finite number of resolution cells > 0, got ",
               joint_cluster_cells);
  DSRSIC_CHECK(max_joint_iterations >= 1, "max_joint_iterations: expected an integer >= 1, got ",
               max_joint_iterations);
  DSRSIC_CHECK(std::isfinite(joint_step_tol) && joint_step_tol > 0,
               "joint_step_tol: expected a finite value > 0, got ", joint_step_tol);
  DSRSIC_CHECK(backfit_cycles >= 0, "backfit_cycles: expected an integer >= 0, got ", backfit_cycles);
  DSRSIC_CHECK(std::isfinite(false_alarm) && false_alarm > 0 && false_alarm <= 0.5,
               "false_alarm: expected a probability in (0, 0.5], got ", false_alarm);
  DSRSIC_CHECK(max_targets >= 1, "max_targets: expected an integer >= 1, got ", max_targets);
  detail::check_threads(n_threads);
  DSRSIC_CHECK(std::isfinite(reference_epoch),
               "reference_epoch: expected a finite time [s] (0 = start of the CPI), got ", reference_epoch);
  DSRSIC_CHECK(std::isfinite(reference_element) && reference_element >= 0,
               "reference_element: expected a sensor index in [0, M-1] (may be fractional), got ",
               reference_element);
}

}  // namespace dsrsic
