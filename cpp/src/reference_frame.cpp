// Exact conversion between the paper convention and a chosen reference epoch / element
// (dsrsic/reference_frame.hpp for the derivation).
#include "dsrsic/reference_frame.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"

namespace dsrsic {

namespace {

constexpr double kDeg = detail::kDegToRad;

// phi = m_ref d (s0 + omega_e t_ref) + v_r t_ref + a_r t_ref^2 / 2 (paper-convention parameters).
double constant_phase(const Ula& ula, double s0, const Target& t, double t_ref, double m_ref) {
  return m_ref * ula.spacing * (s0 + t.omega_e * t_ref) + t.v_r * t_ref + 0.5 * t.a_r * t_ref * t_ref;
}

}  // namespace

double cpi_centre(const Sampling& sampling) { return 0.5 * (sampling.n_snapshots - 1) / sampling.fs; }

double phase_centre(const Ula& ula) { return 0.5 * (ula.n_sensors - 1); }

void check_reference(const Ula& ula, double reference_epoch, double reference_element,
                     const char* epoch_name, const char* element_name) {
  DSRSIC_CHECK(std::isfinite(reference_epoch) && std::abs(reference_epoch) <= kMaxReferenceEpoch, epoch_name,
               ": expected a time [s] in [-", kMaxReferenceEpoch, ", ", kMaxReferenceEpoch,
               "] (0 = start of the CPI; the constant-rate motion model extrapolated that far is already ",
               "meaningless), got ", reference_epoch);
  DSRSIC_CHECK(std::isfinite(reference_element) && reference_element >= 0.0 &&
                   reference_element <= ula.n_sensors - 1.0,
               element_name, ": expected a sensor index in [0, M-1] = [0, ", ula.n_sensors - 1,
               "] (may be fractional; (M-1)/2 is the phase centre), got ", reference_element);
}

Target to_reference(const Ula& ula, const Target& paper, double reference_epoch, double reference_element) {
  check_reference(ula, reference_epoch, reference_element);
  paper.validate("target");
  const detail::ReferenceShift sh = detail::reference_shift(ula, std::sin(paper.theta0_deg * kDeg), paper.omega_e,
                                                            paper.v_r, paper.a_r, reference_epoch, reference_element);
  const double sc = sh.sin_theta;
  DSRSIC_CHECK(std::abs(sc) <= 1.0, "reference_epoch: sin(theta) at the reference epoch, sin(theta0) + ",
               "omega_e * reference_epoch = ", sc, ", leaves [-1, 1] (the drift passes endfire); choose an ",
               "epoch closer to the CPI");
  Target out = paper;
  out.theta0_deg = std::asin(sc) / kDeg;
  out.v_r = sh.v_r;
  out.amplitude = paper.amplitude * sh.phase;
  return out;
}

Target from_reference(const Ula& ula, const Target& at_reference, double reference_epoch,
                      double reference_element) {
  check_reference(ula, reference_epoch, reference_element);
  at_reference.validate("target");
  const double sc = std::sin(at_reference.theta0_deg * kDeg);
  const double s0 = sc - at_reference.omega_e * reference_epoch;
  DSRSIC_CHECK(std::abs(s0) <= 1.0, "reference_epoch: sin(theta0) at t = 0, sin(theta_c) - omega_e * ",
               "reference_epoch = ", s0, ", leaves [-1, 1] (the drift passes endfire)");
  Target out = at_reference;
  out.theta0_deg = std::asin(s0) / kDeg;
  out.v_r = at_reference.v_r - at_reference.a_r * reference_epoch -
            reference_element * ula.spacing * at_reference.omega_e;
  const double phi = constant_phase(ula, s0, out, reference_epoch, reference_element);
  out.amplitude = at_reference.amplitude * std::polar(1.0, ula.wavenumber() * phi);
  return out;
}

namespace detail {

ReferenceShift reference_shift(const Ula& ula, double s0, double omega_e, double v_r, double a_r, double t_ref,
                               double m_ref) {
  ReferenceShift sh;
  sh.sin_theta = s0 + omega_e * t_ref;
  sh.v_r = v_r + a_r * t_ref + m_ref * ula.spacing * omega_e;
  const double phi = m_ref * ula.spacing * sh.sin_theta + v_r * t_ref + 0.5 * a_r * t_ref * t_ref;
  sh.phase = std::polar(1.0, -ula.wavenumber() * phi);
  return sh;
}

Eigen::Matrix<double, 6, 6> reference_jacobian(const Ula& ula, const Target& paper, double t_ref,
                                               double m_ref) {
  using cd = std::complex<double>;
  const double th = paper.theta0_deg * kDeg, s0 = std::sin(th), c0 = std::cos(th);
  const double sc = s0 + paper.omega_e * t_ref;
  const double cc = std::sqrt(std::max(0.0, 1.0 - sc * sc));
  const double d = ula.spacing, k0 = ula.wavenumber();
  const double phi = constant_phase(ula, s0, paper, t_ref, m_ref);
  const cd rot = std::polar(1.0, -k0 * phi);
  const cd ac = paper.amplitude * rot;
  Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero();
  const double inf = std::numeric_limits<double>::infinity();
  G(0, 0) = cc > 0 ? c0 / cc : inf;
  G(0, 1) = cc > 0 ? t_ref / cc : (t_ref != 0 ? inf : 0.0);
  G(1, 1) = 1.0;
  G(2, 1) = m_ref * d;
  G(2, 2) = 1.0;
  G(2, 3) = t_ref;
  G(3, 3) = 1.0;
  const double dphi[4] = {m_ref * d * c0, m_ref * d * t_ref, t_ref, 0.5 * t_ref * t_ref};
  for (int c = 0; c < 4; ++c) {
    const cd g = cd(0.0, -k0 * dphi[c]) * ac;
    G(4, c) = g.real();
    G(5, c) = g.imag();
  }
  const cd gi = cd(0.0, 1.0) * rot;
  G(4, 4) = rot.real();
  G(5, 4) = rot.imag();
  G(4, 5) = gi.real();
  G(5, 5) = gi.imag();
  return G;
}

Eigen::MatrixXd transform_covariance(const Eigen::MatrixXd& cov,
                                     const std::vector<Eigen::Matrix<double, 6, 6>>& blocks) {
  const Eigen::Index n = cov.rows();
  const double inf = std::numeric_limits<double>::infinity();
  // G as a dense matrix with its inf entries noted; unidentifiable inputs (inf variance) removed.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t p = 0; p < blocks.size(); ++p) G.block<6, 6>(6 * p, 6 * p) = blocks[p];
  std::vector<char> bad_out(n, 0);
  Eigen::MatrixXd finite_cov = cov;
  for (Eigen::Index j = 0; j < n; ++j) {
    const bool bad_in = !std::isfinite(cov(j, j));
    if (bad_in) finite_cov.row(j).setZero(), finite_cov.col(j).setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double g = G(i, j);
      if (g == 0.0) continue;
      if (!std::isfinite(g) || bad_in) bad_out[i] = 1;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (bad_out[i]) G.row(i).setZero();
  Eigen::MatrixXd out = G * finite_cov * G.transpose();
  for (Eigen::Index i = 0; i < n; ++i)
    if (bad_out[i]) out.row(i).setZero(), out.col(i).setZero(), out(i, i) = inf;
  return out;
}

}  // namespace detail

}  // namespace dsrsic
