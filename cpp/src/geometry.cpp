#include "dsrsic/geometry.hpp"

#include <cmath>
#include <string>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"

namespace dsrsic {

// Besides the fields themselves, every derived quantity the library forms from them must be a finite
// double: k0 = 2 pi / lambda, the aperture (M - 1) d and the largest spatial phase k0 (M - 1) d (ULA);
// the sample period 1 / fs and the CPI length K / fs (Sampling). A denormal wavelength or rate would
// otherwise pass as "> 0" and turn every atom into inf/NaN.
Ula::Ula(int n_sensors_, double spacing_, double wavelength_)
    : n_sensors(n_sensors_), spacing(spacing_), wavelength(wavelength_) {
  DSRSIC_CHECK(n_sensors >= 1, "n_sensors: expected an integer >= 1, got ", n_sensors);
  DSRSIC_CHECK(std::isfinite(spacing) && spacing > 0, "spacing: expected a finite value > 0 [m], got ",
               spacing);
  DSRSIC_CHECK(std::isfinite(wavelength) && wavelength > 0,
               "wavelength: expected a finite value > 0 [m], got ", wavelength);
  const double k0 = wavenumber();
  DSRSIC_CHECK(std::isfinite(k0), "wavelength: the wavenumber 2 pi / wavelength overflows for wavelength = ",
               wavelength, " [m]; expected wavelength >= ", 2.0 * detail::kPi / 1.0e308, " [m]");
  const double aperture = (n_sensors - 1.0) * spacing;
  DSRSIC_CHECK(std::isfinite(aperture), "spacing: the aperture (n_sensors - 1) * spacing overflows (n_sensors = ",
               n_sensors, ", spacing = ", spacing, " [m])");
  DSRSIC_CHECK(std::isfinite(k0 * aperture),
               "spacing: the largest element phase 2 pi (n_sensors - 1) spacing / wavelength overflows (n_sensors = ",
               n_sensors, ", spacing = ", spacing, " [m], wavelength = ", wavelength, " [m])");
}

double Ula::wavenumber() const { return 2.0 * detail::kPi / wavelength; }

Sampling::Sampling(double fs_, int n_snapshots_) : fs(fs_), n_snapshots(n_snapshots_) {
  DSRSIC_CHECK(std::isfinite(fs) && fs > 0, "fs: expected a finite sampling rate > 0 [Hz], got ", fs);
  DSRSIC_CHECK(n_snapshots >= 1, "n_snapshots: expected an integer >= 1, got ", n_snapshots);
  DSRSIC_CHECK(std::isfinite(1.0 / fs), "fs: the sample period 1 / fs overflows for fs = ", fs,
               " [Hz]; expected fs >= 1e-308 [Hz]");
  DSRSIC_CHECK(std::isfinite(duration()), "fs: the CPI length n_snapshots / fs overflows (fs = ", fs,
               " [Hz], n_snapshots = ", n_snapshots, ")");
}

double Sampling::duration() const { return n_snapshots / fs; }

Target::Target(double theta0_deg_, double omega_e_, double v_r_, double a_r_,
               std::complex<double> amplitude_, double j_r_)
    : theta0_deg(theta0_deg_), omega_e(omega_e_), v_r(v_r_), a_r(a_r_), amplitude(amplitude_), j_r(j_r_) {
  validate();
}

void Target::validate(const char* name) const {
  DSRSIC_CHECK(std::isfinite(theta0_deg) && theta0_deg >= -90.0 && theta0_deg <= 90.0, name,
               ".theta0_deg: expected a value in [-90, 90] deg, got ", theta0_deg);
  DSRSIC_CHECK(std::isfinite(omega_e), name, ".omega_e: expected a finite value [1/s], got ", omega_e);
  DSRSIC_CHECK(std::isfinite(v_r), name, ".v_r: expected a finite value [m/s], got ", v_r);
  DSRSIC_CHECK(std::isfinite(a_r), name, ".a_r: expected a finite value [m/s^2], got ", a_r);
  DSRSIC_CHECK(std::isfinite(amplitude.real()) && std::isfinite(amplitude.imag()), name,
               ".amplitude: expected a finite complex value");
  DSRSIC_CHECK(std::isfinite(j_r), name, ".j_r: expected a finite value [m/s^3], got ", j_r);
  DSRSIC_CHECK(std::isfinite(std::norm(amplitude)), name,
               ".amplitude: |amplitude|^2 overflows, expected |amplitude| < 1e154, got |amplitude| = ",
               std::abs(amplitude));
}

void check_phase_finite(const Ula& ula, const Sampling& sampling, const Target& t, const char* name) {
  const double k0 = ula.wavenumber(), T = sampling.duration(), D = (ula.n_sensors - 1.0) * ula.spacing;
  const std::string p = (name != nullptr && *name != '\0') ? std::string(name) + "." : std::string();
  // |phase| <= k0 ((M-1) d (1 + |omega_e| T) + |v_r| T + |a_r| T^2 / 2), each term checked separately so that
  // the message names the parameter whose term overflows.
  DSRSIC_CHECK(std::isfinite(k0 * D * std::abs(t.omega_e) * T), p,
               "omega_e: the phase k0 (M-1) d omega_e T_CPI overflows (omega_e = ", t.omega_e, " [1/s])");
  DSRSIC_CHECK(std::isfinite(k0 * std::abs(t.v_r) * T), p, "v_r: the phase k0 v_r T_CPI overflows (v_r = ", t.v_r,
               " [m/s])");
  DSRSIC_CHECK(std::isfinite(0.5 * k0 * std::abs(t.a_r) * T * T), p,
               "a_r: the phase k0 a_r T_CPI^2 / 2 overflows (a_r = ", t.a_r, " [m/s^2])");
  DSRSIC_CHECK(std::isfinite(k0 * std::abs(t.j_r) * T * T * T / 6.0), p,
               "j_r: the phase k0 j_r T_CPI^3 / 6 overflows (j_r = ", t.j_r, " [m/s^3])");
  DSRSIC_CHECK(std::isfinite(k0 * (D * (1.0 + std::abs(t.omega_e) * T) + std::abs(t.v_r) * T +
                                   0.5 * std::abs(t.a_r) * T * T + std::abs(t.j_r) * T * T * T / 6.0)),
               p, "v_r: the total phase over the CPI overflows (omega_e = ", t.omega_e, ", v_r = ", t.v_r,
               ", a_r = ", t.a_r, ", j_r = ", t.j_r, ")");
}

}  // namespace dsrsic
