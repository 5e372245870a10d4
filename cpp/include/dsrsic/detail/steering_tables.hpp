// Plan part 3: the tables of Step 2 (Eqs. 27-29): the theta0 grid as direction cosines, the omega_e points
// the coarse search evaluates (docs/algorithm.md section 3) and the steering phasors. Read by Step 2 and
// (grid points only) the Direct-4D search.
#pragma once

#include <vector>

#include "dsrsic/grid.hpp"
#include "dsrsic/types.hpp"
#include "dsrsic/detail/time_axis.hpp"

namespace dsrsic::detail {

struct SteeringTables {
  Grid theta_grid;                     // theta0 grid [deg] (parabolic interpolation of the peak)
  std::vector<double> s_grid, w_grid;  // sin(theta0) and omega_e points
  std::vector<int> w_search;           // indices of the omega_e points Step 2 evaluates (all, or thinned)
  CMatrix steer;                       // (N_theta, M): exp(+i k0 m d s_i)   (Eq. 28)

  SteeringTables(const TimeAxis& axis, const Grid& theta0_deg, const Grid& omega_e, std::vector<int> w_search);
};

}  // namespace dsrsic::detail
