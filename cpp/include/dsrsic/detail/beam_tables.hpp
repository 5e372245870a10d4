// Plan part 2: the Step-1 beam set (Eq. 20; automatic spacing of Eqs. 21-22, dsrsic/beams.hpp) and its
// conjugate weights. Read by Step 1 only.
#pragma once

#include <vector>

#include "dsrsic/geometry.hpp"
#include "dsrsic/grid.hpp"
#include "dsrsic/options.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic::detail {

struct BeamTables {
  std::vector<double> beam_deg;  // Step-1 beam angles (one at 0 deg: the broadside sum of Eq. 23)
  double beam_gain = 0.0;        // their eta_min over the theta range (Eq. 22)
  CMatrix beam_conj;             // (N_b, M): conj(w_b[m]) = exp(+i k0 m d sin theta_b) / M   (Eq. 20)

  /// Beams over theta's range from Options::beam_spacing_deg / auto_beam_spacing / min_beam_gain.
  BeamTables(const Ula& ula, const Grid& theta, const Options& options);
};

}  // namespace dsrsic::detail
