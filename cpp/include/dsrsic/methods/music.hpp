// MUSIC on the full CPI or a sub-CPI (paper Sec. 4.1: "MUSIC uses the corresponding sub-CPI sample
// covariance"; Exp. 1 uses the full CPI).
//
//   R = E diag(lambda) E^H  (covariance.hpp; eigenvalues ascending),  E_n = the M - P smallest eigenvectors,
//   a(theta)_m = exp(-j k0 m d sin theta)             (SPEC steering sign, m = 0 .. M-1),
//   Q(theta)   = ||E_n^H a(theta)||^2 / M  in [0, 1]   (null spectrum),
//   P_MU(theta) = 1 / max(Q(theta), DBL_MIN)           (pseudo-spectrum on the theta grid).
// Peaks: the P largest local maxima of P_MU on the grid (ties: lower index first), each refined by
// successive parabolic interpolation of Q (spectral_peaks: vertex of the parabola through theta +- h,
// then again with h / 8, peak_refinements times); the reported peak value is P_MU at the refined angle.
#pragma once

#include <Eigen/Core>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/methods/method_result.hpp"
#include "dsrsic/methods/snapshot_selection.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

struct MusicOptions {
  int sub_cpi = 1;           ///< 1 = full CPI, s = the first K/s snapshots (paper Exps. 2/4: 10), in [1, K]
  int decimation = 1;        ///< keep every D-th snapshot, in [1, K]
  int peak_refinements = 3;  ///< successive parabolic refinements after the grid fit (0: one fit), in [0, 20]
  int n_threads = 0;         ///< OpenMP threads over the grid (0: default); results independent of it
  void validate() const;     ///< throws std::invalid_argument naming the field
};

class Music {
 public:
  /// theta_deg: the spectrum grid (SearchGrid's theta0 axis) [deg], within [-90, 90].
  Music(const Ula& ula, const Sampling& sampling, const Grid& theta_deg, const MusicOptions& options = {});
  /// Pseudo-spectrum P_MU on the grid with an n_sources-dimensional signal subspace, 1 <= n_sources < M.
  Spectrum spectrum(const Eigen::Ref<const CMatrix>& X, int n_sources) const;
  /// The n_targets (1 <= n_targets < M) largest refined peaks; fewer if the spectrum has fewer maxima.
  MethodResult estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const;
  const Ula& ula() const { return ula_; }
  const Sampling& sampling() const { return sampling_; }
  const Grid& theta_grid() const { return theta_; }
  const MusicOptions& options() const { return options_; }

 private:
  Ula ula_;
  Sampling sampling_;
  Grid theta_;
  MusicOptions options_;
};

}  // namespace dsrsic
