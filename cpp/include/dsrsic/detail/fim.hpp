// Building blocks of the Fisher information of the SPEC model shared by crb() (exact, cpp/src/crb.cpp) and
// the per-target uncertainty of the estimator (cpp/src/uncertainty.cpp). Formulas: dsrsic/crb.hpp.
#pragma once

#include <Eigen/Core>
#include <array>
#include <complex>
#include <vector>

#include "dsrsic/crb.hpp"
#include "dsrsic/geometry.hpp"

namespace dsrsic::detail {

constexpr int kFimParams = 6;  // theta0, omega_e, v_r, a_r, Re alpha, Im alpha
constexpr int kFimMaxI = 2;    // highest power of m in a FIM entry
constexpr int kFimMaxL = 4;    // highest power of t in a FIM entry

/// S[i][l] = sum_{m,k} m^i t_k^l conj(A_p[m,k]) A_q[m,k]   (i <= 2, l <= 4), full rate.
using FimMoments = std::array<std::array<std::complex<double>, kFimMaxL + 1>, kFimMaxI + 1>;

/// p == q: (sum_m m^i)(sum_k t_k^l) in closed form (Faulhaber power sums).
FimMoments self_moments(int n_sensors, int n_snapshots, double fs);

/// Exact p != q moments: one phasor pass over the K full-rate snapshots per sensor, O(M K).
FimMoments cross_moments_exact(const Ula& ula, const Sampling& sampling, const Target& tp, const Target& tq);

/// FIM (6P x 6P, order theta0 [rad], omega_e, v_r, a_r, Re alpha, Im alpha per target) for noise power
/// sigma^2, from the self moments and the cross moments cross[p][q] (q > p; the others are unused).
Eigen::MatrixXd assemble_fim(const Ula& ula, const std::vector<Target>& targets, double noise_power,
                             const FimMoments& self, const std::vector<std::vector<FimMoments>>& cross);

/// Covariance bound of dsrsic/crb.hpp ("Inversion and rank deficiency"): known[c] removes parameter c of
/// every target; known parameters get 0 rows/columns, unidentifiable ones +inf on the diagonal.
Eigen::MatrixXd fim_covariance(const Eigen::MatrixXd& fim, const std::array<bool, 4>& known);

}  // namespace dsrsic::detail
