// Exact power-of-two normalisation of the working data; see dsrsic/detail/scaling.hpp.
#include "dsrsic/detail/scaling.hpp"

#include <algorithm>
#include <cmath>

#include "dsrsic/detail/check.hpp"

namespace dsrsic::detail {

int normalise_scale(CMatrix& y, int decimation) {
  double peak = 0.0;
  const Eigen::Index n = y.size();
  const cdouble* p = y.data();
  for (Eigen::Index i = 0; i < n; ++i) peak = std::max({peak, std::abs(p[i].real()), std::abs(p[i].imag())});
  if (peak == 0.0) return 0;
  int e = 0;
  (void)std::frexp(peak, &e);  // peak = f 2^e, f in [0.5, 1)
  // two factors: 2^-e alone overflows for subnormal data (e < -1022)
  const int half = -e / 2;
  y *= std::ldexp(1.0, half);
  y *= std::ldexp(1.0, -e - half);
  // ||y||^2 / D in the caller's units is energy_scaled 4^e: refuse it when it leaves the double range
  const double energy = y.squaredNorm() / decimation;
  DSRSIC_CHECK(std::log2(energy) + 2.0 * e < 1023.0, "X: the energy of the data, about 2^",
               std::log2(energy) + 2.0 * e, ", overflows double precision (largest block sum about 2^", e,
               "); expected values whose energy is below 1.8e308: scale X down (the estimates do not depend ",
               "on the scale)");
  return e;
}

void unscale(Result& result, int e) {
  if (e == 0) return;
  const auto energy = [e](double& v) { v = std::ldexp(v, 2 * e); };
  energy(result.input_energy);
  energy(result.residual_energy);
  energy(result.noise_power);
  for (TargetEstimate& t : result.targets) {
    t.amplitude *= std::ldexp(1.0, e);
    energy(t.residual_energy);
    energy(t.peak);
  }
}

}  // namespace dsrsic::detail
