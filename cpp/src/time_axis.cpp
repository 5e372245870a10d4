// Plan part: the working time axis, atom phase and time powers (detail/time_axis.hpp).
#include "dsrsic/detail/time_axis.hpp"

#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/simd4.hpp"

namespace dsrsic::detail {

TimeAxis::TimeAxis(const Ula& ula_, const Sampling& sampling_, int decimation_, int n_threads_)
    : ula(ula_), sampling(sampling_) {
  n_sensors = ula.n_sensors;
  n_snapshots = sampling.n_snapshots;
  decimation = decimation_;
  n_work = n_snapshots / decimation;
  k0 = ula.wavenumber();
  dt = decimation / sampling.fs;
  t0 = 0.5 * (decimation - 1) / sampling.fs;
  n_threads = n_threads_;
  const int Kw = n_work;
  t_centre = 0.5 * (time(0) + time(Kw - 1));
  tau_pow.resize(kCentredPowers, Kw);
  for (int j = 0; j < Kw; ++j) {
    double p = 1.0;
    for (int q = 0; q < kCentredPowers; ++q, p *= time(j) - t_centre) tau_pow(q, j) = p;
  }
  const int n_tiles = (Kw + simd::kLanes - 1) / simd::kLanes;
  t_pow_lanes.setZero(5, simd::kLanes * n_tiles);
  for (int i = 0; i < simd::kLanes * n_tiles; ++i) {
    const int j = (i / simd::kLanes) * simd::kLanes + simd::kLaneSample[i % simd::kLanes];
    if (j >= Kw) continue;  // past the axis's end: 0
    double p = 1.0;
    for (int l = 0; l < 5; ++l, p *= time(j)) t_pow_lanes(l, i) = p;
  }
}

QuadPhase TimeAxis::phase(const Params& u, int m) const {
  // psi = k0 (m d (s0 + w t) + v t + a t^2 / 2), t = t0 + j dt
  const double md = m * ula.spacing;
  const double s0 = u[0], w = u[1], v = u[2], a = u[3];
  QuadPhase p;
  p.c0 = k0 * (md * (s0 + w * t0) + v * t0 + 0.5 * a * t0 * t0);
  p.c1 = k0 * dt * (md * w + v + a * t0);
  p.c2 = 0.5 * k0 * a * dt * dt;
  return p;
}

std::complex<double> TimeAxis::full_rate_amplitude(std::complex<double> alpha_work, const Params& u) const {
  const double t_mid = 0.5 * (n_snapshots - 1) / sampling.fs;
  const double f_bar =
      (u[2] + u[3] * t_mid + 0.5 * (n_sensors - 1) * ula.spacing * u[1]) / ula.wavelength;
  return alpha_work / (decimation * dirichlet_gain(f_bar, decimation, sampling.fs));
}

}  // namespace dsrsic::detail
