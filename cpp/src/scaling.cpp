// Exact power-of-two normalisation of the working data; see dsrsic/detail/scaling.hpp.
#include "dsrsic/detail/scaling.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/simd4.hpp"

namespace dsrsic::detail {

namespace {

// Largest |v| and the poison sum (sum of v * 0: NaN exactly when some v is NaN or Inf) of p[0 .. n), in
// four lanes (element i goes to lane i mod 4). Four accumulators of each (16 values per step), so that the
// additions' latency does not bound the pass; the maximum does not depend on the order, and the poison sum
// is 0 or NaN whatever its order.
DSRSIC_TARGET_CLONES void peak_poison(const double* p, std::ptrdiff_t n, double peak_out[4], double poison_out[4]) {
  using simd::V4;
  const V4 zero = simd::splat(0.0);
  V4 peak[4] = {zero, zero, zero, zero}, poison[4] = {zero, zero, zero, zero};
  std::ptrdiff_t i = 0;
  for (; i + 16 <= n; i += 16)
    for (int k = 0; k < 4; ++k) {
      const V4 v = simd::load(p + i + 4 * k);
      peak[k] = simd::max(peak[k], simd::max(v, zero - v));  // |v| (NaN leaves peak as it is; poison catches it)
      poison[k] += v * zero;
    }
  for (; i + 4 <= n; i += 4) {
    const V4 v = simd::load(p + i);
    peak[0] = simd::max(peak[0], simd::max(v, zero - v));
    poison[0] += v * zero;
  }
  simd::store(peak_out, simd::max(simd::max(peak[0], peak[1]), simd::max(peak[2], peak[3])));
  simd::store(poison_out, (poison[0] + poison[1]) + (poison[2] + poison[3]));
  for (; i < n; ++i) {
    peak_out[0] = std::max(peak_out[0], std::abs(p[i]));
    poison_out[0] += p[i] * 0.0;
  }
}

// r[j] *= f for j < n; returns sum_j r[j]^2 of the scaled values, in four accumulators of four lanes
// (16 values per step: the multiply-adds' latency does not bound the pass) added in a fixed order.
DSRSIC_TARGET_CLONES double scale_energy(double* r, std::ptrdiff_t n, double f) {
  using simd::V4;
  const V4 vf = simd::splat(f), zero = simd::splat(0.0);
  V4 e4[4] = {zero, zero, zero, zero};
  std::ptrdiff_t j = 0;
  for (; j + 16 <= n; j += 16)
    for (int k = 0; k < 4; ++k) {
      const V4 v = simd::load(r + j + 4 * k) * vf;
      simd::store(r + j + 4 * k, v);
      e4[k] += v * v;
    }
  for (; j + 4 <= n; j += 4) {
    const V4 v = simd::load(r + j) * vf;
    simd::store(r + j, v);
    e4[0] += v * v;
  }
  double e = simd::sum((e4[0] + e4[1]) + (e4[2] + e4[3]));
  double tail = 0.0;
  for (; j < n; ++j) {
    r[j] *= f;
    tail += r[j] * r[j];
  }
  return e + tail;
}

}  // namespace

Normalised normalise_scale(CMatrix& y, int decimation) {
  Normalised out;
  // The data in y.rows() contiguous segments of 2 y.cols() doubles, in pieces of segments inside a CPI's
  // team (per-segment results combined in segment order: the same for any thread count).
  const int segments = static_cast<int>(y.rows());
  const Eigen::Index seg = 2 * y.cols();
  const bool tasks = team_tasks() && y.size() >= 4096;
  double* q = reinterpret_cast<double*>(y.data());
  std::vector<std::array<double, 8>> pp(static_cast<std::size_t>(segments));  // peak lanes, poison lanes
  const int tw = (tasks) ? team_pieces(segments) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int m = piece_begin(pk, tw, segments); m < piece_begin(pk + 1, tw, segments); ++m) {
      peak_poison(q + m * seg, seg, pp[m].data(), pp[m].data() + 4);
    }
  };
  DSRSIC_TEAM_PIECES(tw, piece);
  double peak = 0.0, poison = 0.0;
  for (const std::array<double, 8>& a : pp) {
    peak = std::max({peak, a[0], a[1], a[2], a[3]});
    poison += (a[4] + a[5]) + (a[6] + a[7]);
  }
  if (poison != 0.0) {  // NaN (0 * Inf or NaN): the caller reports where
    out.finite = false;
    return out;
  }
  if (peak == 0.0) return out;
  (void)std::frexp(peak, &out.e);  // peak = f 2^e, f in [0.5, 1)
  const int e = out.e;
  std::vector<double> seg_energy(static_cast<std::size_t>(segments));
  double energy = 0.0;
  const auto scale_rows = [&](double f, bool sum) {
    const auto scale = [&](int pk) DSRSIC_INLINE_LAMBDA {
      for (int m = piece_begin(pk, tw, segments); m < piece_begin(pk + 1, tw, segments); ++m)
        seg_energy[m] = scale_energy(q + m * seg, seg, f);
    };
    DSRSIC_TEAM_PIECES(tw, scale);
    energy = 0.0;
    if (sum)
      for (double em : seg_energy) energy += em;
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
