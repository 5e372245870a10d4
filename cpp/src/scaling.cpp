// Exact power-of-two normalisation of the working data; see dsrsic/detail/scaling.hpp.
#include "dsrsic/detail/scaling.hpp"

#include <algorithm>
#include <cmath>

#include "dsrsic/detail/check.hpp"

namespace dsrsic::detail {

Normalised normalise_scale(CMatrix& y, int decimation) {
  Normalised out;
  const Eigen::Index n = y.size();
  const double* p = reinterpret_cast<const double*>(y.data());
  // largest |re|, |im| in four lanes; poison = sum of v * 0, NaN exactly when some v is NaN or Inf
  double peak4[4] = {0, 0, 0, 0}, poison4[4] = {0, 0, 0, 0};
  Eigen::Index i = 0;
  for (; i + 4 <= 2 * n; i += 4)
    for (int k = 0; k < 4; ++k) {
      const double v = p[i + k];
      peak4[k] = std::max(peak4[k], std::abs(v));
      poison4[k] += v * 0.0;
    }
  for (; i < 2 * n; ++i) {
    peak4[0] = std::max(peak4[0], std::abs(p[i]));
    poison4[0] += p[i] * 0.0;
  }
  const double poison = (poison4[0] + poison4[1]) + (poison4[2] + poison4[3]);
  if (poison != 0.0) {  // NaN (0 * Inf or NaN): the caller reports where
    out.finite = false;
    return out;
  }
  const double peak = std::max({peak4[0], peak4[1], peak4[2], peak4[3]});
  if (peak == 0.0) return out;
  (void)std::frexp(peak, &out.e);  // peak = f 2^e, f in [0.5, 1)
  const int e = out.e;
  double* q = reinterpret_cast<double*>(y.data());
  const Eigen::Index row = 2 * y.cols();
  double energy = 0.0;
  const auto scale_rows = [&](double f, bool sum) {
    energy = 0.0;
    for (Eigen::Index m = 0; m < y.rows(); ++m) {
      double* r = q + m * row;
      double e4[4] = {0, 0, 0, 0};
      Eigen::Index j = 0;
      for (; j + 4 <= row; j += 4)
        for (int k = 0; k < 4; ++k) {
          r[j + k] *= f;
          e4[k] += r[j + k] * r[j + k];
        }
      for (; j < row; ++j) {
        r[j] *= f;
        e4[0] += r[j] * r[j];
      }
      if (sum) energy += (e4[0] + e4[1]) + (e4[2] + e4[3]);
    }
  };
  if (e > -1022 && e < 1023) {
    scale_rows(std::ldexp(1.0, -e), true);  // 2^-e is a normal double: one exact pass
  } else {
    // two factors: 2^-e alone overflows for subnormal data (e < -1022)
    const int half = -e / 2;
    scale_rows(std::ldexp(1.0, half), false);
    scale_rows(std::ldexp(1.0, -e - half), true);
  }
  out.energy = energy;
  // ||y||^2 / D in the caller's units is energy_scaled 4^e: refuse it when it leaves the double range
  const double scaled = energy / decimation;
  DSRSIC_CHECK(std::log2(scaled) + 2.0 * e < 1023.0, "X: the energy of the data, about 2^",
               std::log2(scaled) + 2.0 * e, ", overflows double precision (largest block sum about 2^", e,
               "); expected values whose energy is below 1.8e308: scale X down (the estimates do not depend ",
               "on the scale)");
  return out;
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
