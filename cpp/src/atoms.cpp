// Atoms of Eqs. 17, 25 and 28 at full rate (t_k = k / fs), via the estimator's phasor recurrence.
#include "dsrsic/atoms.hpp"

#include <cmath>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/detail/phasor.hpp"

namespace dsrsic {

namespace {

// Conjugate phase psi_m(t_k) = k0 (m d (s0 + w t) + v t + a t^2/2) with t = k / fs, as a quadratic in k.
detail::QuadPhase full_rate_phase(const Ula& ula, const Sampling& s, double s0, double w, double v,
                                  double a, int m) {
  const double k0 = ula.wavenumber(), dt = 1.0 / s.fs, md = m * ula.spacing;
  return {k0 * md * s0, k0 * dt * (md * w + v), 0.5 * k0 * a * dt * dt};
}

void fill_conj_row(cdouble* out, int n, const detail::QuadPhase& p) {
  detail::quad_phasor(p, n, out);
  for (int k = 0; k < n; ++k) out[k] = std::conj(out[k]);
}

void check_params(double theta0_deg, double omega_e, double v_r, double a_r) {
  Target(theta0_deg, omega_e, v_r, a_r).validate("atom");
}

}  // namespace

CVector time_atom(const Ula& ula, const Sampling& sampling, double v_r, double a_r) {
  check_params(0.0, 0.0, v_r, a_r);
  CVector out(sampling.n_snapshots);
  fill_conj_row(out.data(), sampling.n_snapshots, full_rate_phase(ula, sampling, 0, 0, v_r, a_r, 0));
  return out;
}

CMatrix steering_atom(const Ula& ula, const Sampling& sampling, double theta0_deg, double omega_e) {
  check_params(theta0_deg, omega_e, 0.0, 0.0);
  const double s0 = std::sin(theta0_deg * detail::kPi / 180.0);
  CMatrix out(ula.n_sensors, sampling.n_snapshots);
  for (int m = 0; m < ula.n_sensors; ++m)
    fill_conj_row(out.row(m).data(), sampling.n_snapshots,
                  full_rate_phase(ula, sampling, s0, omega_e, 0, 0, m));
  return out;
}

CMatrix full_atom(const Ula& ula, const Sampling& sampling, double theta0_deg, double omega_e, double v_r,
                  double a_r) {
  check_params(theta0_deg, omega_e, v_r, a_r);
  const double s0 = std::sin(theta0_deg * detail::kPi / 180.0);
  CMatrix out(ula.n_sensors, sampling.n_snapshots);
  for (int m = 0; m < ula.n_sensors; ++m)
    fill_conj_row(out.row(m).data(), sampling.n_snapshots,
                  full_rate_phase(ula, sampling, s0, omega_e, v_r, a_r, m));
  return out;
}

}  // namespace dsrsic
