// Reporting frame of the target parameters: a reference epoch t_ref and a reference element m_ref.
//
// The SPEC model (paper convention: t = 0 at the start of the CPI, sensor 0 as phase reference) is
//
//     alpha exp(-j k0 [ m d (s0 + omega_e t) + v_r t + a_r t^2 / 2 ]),   s0 = sin(theta0), k0 = 2 pi / lambda.
//
// With tau = t - t_ref and mu = m - m_ref the same phase is, identically in (m, t),
//
//     m d (s0 + omega_e t) + v_r t + a_r t^2/2
//       = mu d (s_c + omega_e tau) + v_c tau + a_r tau^2/2 + phi,
//
//     s_c   = sin(theta_c) = s0 + omega_e t_ref                      (direction cosine at t_ref)
//     v_c   = v_r + a_r t_ref + m_ref d omega_e                      (range rate at t_ref, seen from m_ref)
//     omega_e, a_r                                                   unchanged
//     phi   = m_ref d (s0 + omega_e t_ref) + v_r t_ref + a_r t_ref^2/2 = m_ref d s_c + v_c t_ref - a_r t_ref^2/2
//                                                                       - m_ref d omega_e t_ref
//     alpha_c = alpha exp(-j k0 phi)                                 (complex amplitude at the reference)
//
// (expand (mu + m_ref) d (s0 + omega_e (tau + t_ref)) + v_r (tau + t_ref) + a_r (tau + t_ref)^2/2 and collect
// powers of mu and tau: the mu tau term is mu d omega_e tau, the pure tau terms give v_c and a_r, the
// constant is phi.) The map is exact and invertible; its inverse is s0 = s_c - omega_e t_ref,
// v_r = v_c - a_r t_ref - m_ref d omega_e, alpha = alpha_c exp(+j k0 phi).
//
// Why: at the paper reference the estimates of theta0 and omega_e (and of v_r and a_r) are strongly
// correlated, which doubles the DOA bound for a 1 ms CPI. At t_ref = cpi_centre(sampling) (the mean sample
// time, so sum_k tau_k = 0) and m_ref = phase_centre(ula) ((M-1)/2, so sum_m mu = 0) the single-target Fisher
// information is block diagonal except for (a_r, alpha), and theta_c, v_c reach the bound they would have
// with omega_e and a_r known.
//
// Parameters (every function):
//   reference_epoch   t_ref [s], any finite value (0 = paper convention; values outside [0, T] extrapolate the
//                     model, which is exact within it)
//   reference_element m_ref, sensor index (may be fractional), in [0, M-1] (0 = paper convention)
#pragma once

#include <complex>

#include <Eigen/Core>

#include "dsrsic/geometry.hpp"

namespace dsrsic {

/// Mean sample time (K-1) / (2 fs) [s] of the CPI: the epoch that makes sum_k (t_k - t_ref) = 0.
double cpi_centre(const Sampling& sampling);
/// Phase centre (M-1)/2 of the array (a sensor index, fractional for even M).
double phase_centre(const Ula& ula);

/// Largest |reference_epoch| [s] accepted (about 11.6 days): beyond it the phases a_r t_ref^2 / 2 of the
/// conversion lose every significant digit (and for 1e308 overflow).
inline constexpr double kMaxReferenceEpoch = 1e6;

/// Throws std::invalid_argument unless |reference_epoch| <= kMaxReferenceEpoch and reference_element lies in [0, M-1];
/// the message names `epoch_name` / `element_name`.
void check_reference(const Ula& ula, double reference_epoch, double reference_element,
                     const char* epoch_name = "reference_epoch",
                     const char* element_name = "reference_element");

/// Paper-convention target -> the same target described at (reference_epoch, reference_element).
/// Throws std::invalid_argument if |sin(theta0) + omega_e t_ref| > 1 (no real theta at t_ref) or if an
/// argument is invalid.
Target to_reference(const Ula& ula, const Target& paper, double reference_epoch, double reference_element);

/// Inverse of to_reference: a target described at (reference_epoch, reference_element) -> paper convention.
/// Throws std::invalid_argument if |sin(theta_c) - omega_e t_ref| > 1 or if an argument is invalid.
Target from_reference(const Ula& ula, const Target& at_reference, double reference_epoch,
                      double reference_element);

namespace detail {

/// The conversion itself, without checks, for s0 = sin(theta0) and the other paper-convention parameters:
/// sin(theta) at the reference (may leave [-1, 1]), v_r at the reference, and the factor exp(-i k0 phi) that
/// multiplies the amplitude. Shared by to_reference (which checks) and the estimator (which clamps).
struct ReferenceShift {
  double sin_theta = 0.0;
  double v_r = 0.0;
  std::complex<double> phase{1.0, 0.0};
};
ReferenceShift reference_shift(const Ula& ula, double s0, double omega_e, double v_r, double a_r,
                               double reference_epoch, double reference_element);

/// Jacobian G = d eta_c / d eta (6 x 6) of to_reference at `paper`, parameter order
/// (theta [rad], omega_e, v_r, a_r, Re alpha, Im alpha) in both frames (the order of crb()):
///   d theta_c/d theta0 = cos theta0 / cos theta_c,   d theta_c/d omega_e = t_ref / cos theta_c,
///   d v_c/d omega_e = m_ref d,  d v_c/d v_r = 1,  d v_c/d a_r = t_ref,
///   d alpha_c/d x = -j k0 alpha_c d phi/d x (x = theta0, omega_e, v_r, a_r; d phi/d x = m_ref d cos theta0,
///   m_ref d t_ref, t_ref, t_ref^2/2),  d alpha_c/d Re alpha = e^{-j k0 phi}, d alpha_c/d Im alpha = j e^{-j k0 phi}.
/// The theta row is +inf where cos theta_c = 0 (endfire at t_ref, theta_c not differentiable).
Eigen::Matrix<double, 6, 6> reference_jacobian(const Ula& ula, const Target& paper, double reference_epoch,
                                               double reference_element);

/// C_c = G C G^T for a covariance C whose unidentifiable parameters carry +inf on the diagonal (and 0 off
/// it): an output variance is +inf if it depends (G != 0) on an unidentifiable input or if its G row is
/// infinite, else the finite sum over the identifiable inputs. `blocks[p]` is the 6 x 6 G of target p
/// (G is block diagonal). Off-diagonal entries of +inf rows/columns are 0.
Eigen::MatrixXd transform_covariance(const Eigen::MatrixXd& cov,
                                     const std::vector<Eigen::Matrix<double, 6, 6>>& blocks);

}  // namespace detail

}  // namespace dsrsic
