// Plan part: the Step-2 grid and steering phasors (Eq. 28; detail/steering_tables.hpp).
#include "dsrsic/detail/steering_tables.hpp"

#include <cmath>
#include <complex>

#include "dsrsic/detail/constants.hpp"

namespace dsrsic::detail {

SteeringTables::SteeringTables(const TimeAxis& axis, const Grid& theta0_deg, const Grid& omega_e,
                               std::vector<int> w_search_)
    : theta_grid(theta0_deg), w_search(std::move(w_search_)) {
  for (double th : theta0_deg.points()) s_grid.push_back(std::sin(th * kDegToRad));
  w_grid = omega_e.points();
  const int M = axis.n_sensors;
  const double kd = axis.k0 * axis.ula.spacing;
  steer.resize(static_cast<Eigen::Index>(s_grid.size()), M);
  for (std::size_t i = 0; i < s_grid.size(); ++i)
    for (int m = 0; m < M; ++m) steer(i, m) = std::polar(1.0, kd * m * s_grid[i]);
}

}  // namespace dsrsic::detail
