#include "dsrsic/geometry.hpp"

#include <cmath>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/constants.hpp"

namespace dsrsic {

Ula::Ula(int n_sensors_, double spacing_, double wavelength_)
    : n_sensors(n_sensors_), spacing(spacing_), wavelength(wavelength_) {
  DSRSIC_CHECK(n_sensors >= 1, "n_sensors: expected an integer >= 1, got ", n_sensors);
  DSRSIC_CHECK(std::isfinite(spacing) && spacing > 0, "spacing: expected a finite value > 0 [m], got ",
               spacing);
  DSRSIC_CHECK(std::isfinite(wavelength) && wavelength > 0,
               "wavelength: expected a finite value > 0 [m], got ", wavelength);
}

double Ula::wavenumber() const { return 2.0 * detail::kPi / wavelength; }

Sampling::Sampling(double fs_, int n_snapshots_) : fs(fs_), n_snapshots(n_snapshots_) {
  DSRSIC_CHECK(std::isfinite(fs) && fs > 0, "fs: expected a finite sampling rate > 0 [Hz], got ", fs);
  DSRSIC_CHECK(n_snapshots >= 1, "n_snapshots: expected an integer >= 1, got ", n_snapshots);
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
}

}  // namespace dsrsic
