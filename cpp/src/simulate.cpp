// Seeded simulator of the SPEC model; see dsrsic/simulate.hpp.
#include "dsrsic/simulate.hpp"

#include <cmath>
#include <random>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/phasor.hpp"

namespace dsrsic {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Uniform on (0, 1] from the top 53 bits.
double uniform01(std::mt19937_64& g) { return ((g() >> 11) + 1) * (1.0 / 9007199254740992.0); }

}  // namespace

CMatrix simulate(const Ula& ula, const Sampling& sampling, const std::vector<Target>& targets,
                 double noise_power, std::uint64_t seed, int n_threads) {
  DSRSIC_CHECK(std::isfinite(noise_power) && noise_power >= 0,
               "noise_power: expected a finite value >= 0, got ", noise_power);
  detail::check_threads(n_threads);
  for (const Target& t : targets) t.validate("targets[i]");
  const int M = ula.n_sensors, K = sampling.n_snapshots;
  const double k0 = ula.wavenumber(), dt = 1.0 / sampling.fs;
  CMatrix x = CMatrix::Zero(M, K);
  const double sigma = std::sqrt(noise_power);
  const int nt = detail::resolve_threads(n_threads);
  (void)nt;  // used by the pragma only (a serial build ignores it)
  detail::RegionInterrupt stop;  // polled per (sensor, target): K samples apart
#pragma omp parallel for schedule(static) num_threads(nt)
  for (int m = 0; m < M; ++m) {
    cdouble* row = x.row(m).data();
    const double md = m * ula.spacing;
    for (const Target& t : targets) {
      if (stop.poll()) break;
      const double s0 = std::sin(t.theta0_deg * detail::kPi / 180.0);
      const detail::QuadPhase p{k0 * md * s0, k0 * dt * (md * t.omega_e + t.v_r), 0.5 * k0 * t.a_r * dt * dt};
      if (t.j_r == 0.0) {
        detail::add_conj_phasor(row, K, p, t.amplitude);
      } else {  // third-order term k0 j_r t^3 / 6 (Exp. 3): evaluated directly, no recurrence for a cubic
        const double c3 = k0 * t.j_r * dt * dt * dt / 6.0;
        for (int k = 0; k < K; ++k) {
          const double kk = k;
          row[k] += t.amplitude * std::polar(1.0, -(p.c0 + kk * (p.c1 + kk * (p.c2 + kk * c3))));
        }
      }
    }
    if (sigma > 0 && !stop.poll()) {
      std::mt19937_64 gen(splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(m) + 1)));
      for (int k = 0; k < K; ++k) {
        const double rad = sigma * std::sqrt(-std::log(uniform01(gen)));
        const double ang = 2.0 * detail::kPi * uniform01(gen);
        row[k] += cdouble(rad * std::cos(ang), rad * std::sin(ang));
      }
    }
  }
  stop.rethrow();
  return x;
}

}  // namespace dsrsic
