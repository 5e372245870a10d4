// Exact deterministic Cramer-Rao bound of the SPEC signal model (paper Sec. 4: "the CRB is numerically
// evaluated based on the exact Fisher Information Matrix of the parameterized space-time signal model in
// Equation (14)").
//
// Model (SPEC section 1, paper Eqs. 14 and 17), t_k = k / fs, k0 = 2 pi / lambda:
//
//     x_m[k] = mu_m[k] + n_m[k],   mu_m[k] = sum_p alpha_p A_p[m, k],
//     A_p[m, k] = exp(-j k0 (m d (sin theta0_p + omega_e_p t_k) + v_r_p t_k + a_r_p t_k^2 / 2)),
//
// with n circular complex Gaussian, white over (m, k), variance sigma^2 = noise_power per sample.
// The amplitudes are deterministic unknowns (no prior), so the bound is the deterministic CRB.
//
// Parameterisation: per target p the real vector
//
//     eta_p = (theta0 [rad], omega_e [1/s], v_r [m/s], a_r [m/s^2], Re alpha_p, Im alpha_p),
//
// stacked as eta = (eta_0, ..., eta_{P-1}) (index 6 p + c). Slepian-Bangs formula for a Gaussian model whose
// mean only depends on eta:
//
//     FIM = (2 / sigma^2) Re{ J^H J },   J = d mu / d eta^T   (M K x 6 P, complex),
//
// with the closed-form columns (beta_{p,c} g_c[m, k] A_p[m, k]):
//
//     d mu / d theta0_p  = -j k0 d cos(theta0_p) alpha_p * m       * A_p
//     d mu / d omega_e_p = -j k0 d alpha_p                 * m t_k   * A_p
//     d mu / d v_r_p     = -j k0 alpha_p                   * t_k     * A_p
//     d mu / d a_r_p     = -j k0 alpha_p / 2               * t_k^2   * A_p
//     d mu / d Re alpha_p =                                  1       * A_p
//     d mu / d Im alpha_p =  j                               1       * A_p
//
// so that every entry is conj(beta_{p,c}) beta_{q,c'} S_pq[i][l] with the moments
// S_pq[i][l] = sum_{m,k} m^i t_k^l conj(A_p[m,k]) A_q[m,k] (i <= 2, l <= 4). For p == q these are products
// of power sums; for p != q the product phasor is a quadratic phase in k for every m and is summed with the
// phasor recurrence of detail/phasor.hpp (phase error < 1e-13 rad). Cost O(P^2 M K) time, O(P^2) memory.
//
// Known parameters. The parameters listed in CrbOptions::known are known for every target: their rows and
// columns are removed from the FIM before it is inverted (the amplitudes are always unknown nuisance
// parameters). The covariance bound is the inverse of the reduced FIM.
//
// Inversion and rank deficiency. The reduced FIM F is scaled to unit diagonal, C = S F S with
// S = diag(1/sqrt(F_ii)), and C is eigendecomposed. If its smallest eigenvalue exceeds
// kCrbRankTol * (largest eigenvalue), C^-1 is formed by LDLT and Cov = S C^-1 S. Otherwise the FIM is
// rank deficient (e.g. M = 1, where theta0 and omega_e do not enter the model; cos(theta0) = 0; K = 1; two
// identical targets): a parameter whose unit vector has more than kCrbNullTol of its squared norm in the
// numerical null space of C is unidentifiable and gets a +inf standard deviation (a parameter with
// F_ii = 0 is unidentifiable outright); the other parameters get the exact bound e_i^T S C^+ S e_i (the
// same for every generalised inverse of F, since e_i lies in the range of F). Results never contain NaN.
//
// Reference epoch and element (CrbOptions::reference_epoch t_ref, reference_element m_ref; dsrsic/
// reference_frame.hpp). The targets are given in the paper convention (as for simulate()); the bound is
// that of the converted parameters eta_c = (theta_c [rad], omega_e, v_c, a_r, Re alpha_c, Im alpha_c),
// computed exactly by the Jacobian transform Cov_c = G Cov G^T with G = d eta_c / d eta
// (detail::reference_jacobian, block diagonal over targets). `known` names parameters known in the paper
// convention (omega_e and a_r are the same in both frames; a known theta0 still leaves theta_c uncertain
// through omega_e). An unidentifiable input makes every output that depends on it unidentifiable.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dsrsic/geometry.hpp"
#include "dsrsic/reference_frame.hpp"

namespace dsrsic {

/// Motion/geometry parameters of one target that can be declared known (the amplitude never can).
enum class Param { Theta0, OmegaE, VR, AR };

/// Relative eigenvalue threshold (unit-diagonal FIM) below which the FIM is treated as rank deficient.
constexpr double kCrbRankTol = 1e-11;
/// Squared null-space component above which a parameter is reported unidentifiable (+inf).
constexpr double kCrbNullTol = 1e-6;

/// Options of crb().
struct CrbOptions {
  double noise_power = 1.0;  ///< sigma^2, noise variance per complex sample (same units as |alpha|^2), finite > 0
  std::vector<Param> known;  ///< parameters known for every target (not estimated), unique entries, may be empty
  /// Epoch t_ref [s] at which the bounds are reported (0 = paper convention, start of the CPI), finite;
  /// cpi_centre(sampling) decorrelates theta from omega_e and v_r from a_r.
  double reference_epoch = 0.0;
  /// Reference element m_ref (sensor index, may be fractional), in [0, M-1] (0 = sensor 0);
  /// phase_centre(ula) = (M-1)/2 decorrelates v_r from omega_e.
  double reference_element = 0.0;
  void validate() const;     ///< throws std::invalid_argument naming the bad field
};

/// Standard deviations (square roots of the CRB diagonal) of one target, in the API units, at the reference
/// of the computation (CrbResult / Result::reference_epoch, reference_element).
/// A known parameter is reported as 0; an unidentifiable one as +inf.
struct TargetBound {
  double theta0_deg = 0.0;  ///< std of theta0 [deg]
  double omega_e = 0.0;     ///< std of omega_e [1/s]
  double v_r = 0.0;         ///< std of v_r [m/s]
  double a_r = 0.0;         ///< std of a_r [m/s^2]
};

/// Result of crb().
struct CrbResult {
  std::vector<TargetBound> targets;  ///< one per input target, same order, at the reference below
  double reference_epoch = 0.0;      ///< t_ref [s] of `targets` and `covariance`
  double reference_element = 0.0;    ///< m_ref of `targets` and `covariance`
  /// Full 6P x 6P Fisher information in the paper convention, order (theta0 [rad], omega_e, v_r, a_r,
  /// Re alpha, Im alpha) per target (index 6 p + c), before removing known parameters.
  Eigen::MatrixXd fim;
  /// Covariance bound at the reference (theta_c [rad], omega_e, v_c, a_r, Re alpha_c, Im alpha_c per
  /// target): G (reduced FIM)^-1 G^T embedded in 6P x 6P; with the paper reference the inverse itself.
  /// Rows/columns of known parameters are 0; an unidentifiable parameter has +inf on the diagonal and 0
  /// elsewhere in its row and column.
  Eigen::MatrixXd covariance;
};

/// Exact deterministic CRB of `targets` (P >= 1, each valid) observed by `ula` with `sampling`.
/// Throws std::invalid_argument for invalid options or targets (the message names the field).
CrbResult crb(const Ula& ula, const Sampling& sampling, const std::vector<Target>& targets,
              const CrbOptions& options);

}  // namespace dsrsic
