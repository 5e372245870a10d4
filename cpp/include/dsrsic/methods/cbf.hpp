// Conventional (Bartlett) beamforming on the full CPI or a sub-CPI (paper Sec. 4.1: "conventional
// beamforming coherently averages the same sub-CPI snapshots"):
//   P_CBF(theta) = w^H R w = a(theta)^H R a(theta) / M,  w = a / sqrt(M),  a as in music.hpp,
// i.e. the mean power of the beam steered to theta over the selected snapshots. Peaks: the P largest
// local maxima on the grid, refined by successive parabolic interpolation of P_CBF (as MUSIC).
#pragma once

#include <Eigen/Core>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/methods/method_result.hpp"
#include "dsrsic/methods/snapshot_selection.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

struct CbfOptions {
  int sub_cpi = 1;           ///< 1 = full CPI, s = the first K/s snapshots (paper: 10), in [1, K]
  int decimation = 1;        ///< keep every D-th snapshot, in [1, K]
  int peak_refinements = 3;  ///< successive parabolic refinements after the grid fit, in [0, 20]
  int n_threads = 0;         ///< OpenMP threads over the grid (0: default); results independent of it
  void validate() const;
};

class Cbf {
 public:
  Cbf(const Ula& ula, const Sampling& sampling, const Grid& theta_deg, const CbfOptions& options = {});
  Spectrum spectrum(const Eigen::Ref<const CMatrix>& X) const;
  /// The n_targets (>= 1) largest refined peaks; fewer if the spectrum has fewer maxima.
  MethodResult estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const;
  const Ula& ula() const { return ula_; }
  const Sampling& sampling() const { return sampling_; }
  const Grid& theta_grid() const { return theta_; }
  const CbfOptions& options() const { return options_; }

 private:
  Ula ula_;
  Sampling sampling_;
  Grid theta_;
  CbfOptions options_;
};

}  // namespace dsrsic
