// Seeded simulator of the SPEC model (paper Eqs. 12, 14):
//   x_m[k] = sum_p alpha_p exp(-j k0 (m d (sin theta0_p + omega_e_p t_k) + v_r_p t_k + a_r_p t_k^2 / 2))
//            + n_m[k],   n circular complex Gaussian, E|n|^2 = noise_power.
// The noise of sensor m comes from its own mt19937_64 stream derived from (seed, m), so the output is
// identical for any thread count and across platforms (Box-Muller, no std::normal_distribution).
#pragma once

#include <cstdint>
#include <vector>

#include "dsrsic/geometry.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

/// noise_power >= 0 (0: noise-free). Returns (M, K).
CMatrix simulate(const Ula& ula, const Sampling& sampling, const std::vector<Target>& targets,
                 double noise_power, std::uint64_t seed, int n_threads = 0);

}  // namespace dsrsic
