// Array geometry, sampling and target description (SPEC section 1, paper Eqs. 12, 14, 17).
#pragma once

#include <complex>

namespace dsrsic {

/// Uniform linear array. Element m = 0 is the phase reference; m grows along the array axis.
struct Ula {
  int n_sensors;      ///< M, number of elements, >= 1
  double spacing;     ///< d, element spacing [m], finite > 0
  double wavelength;  ///< lambda, carrier wavelength [m], finite > 0
  /// Validates: throws std::invalid_argument naming the bad field; also refuses values whose derived
  /// quantities overflow (wavenumber 2 pi / lambda, aperture (M-1) d, phase k0 (M-1) d).
  Ula(int n_sensors, double spacing, double wavelength);
  double wavenumber() const;  ///< k0 = 2 pi / lambda [rad/m]
};

/// Uniform sampling of one CPI: t_k = k / fs, k = 0 .. K-1 (t = 0 is the start of the CPI).
struct Sampling {
  double fs;        ///< sampling rate [Hz], finite > 0
  int n_snapshots;  ///< K, snapshots per CPI, >= 1
  /// Validates (std::invalid_argument naming the field), including finite 1 / fs and K / fs.
  Sampling(double fs, int n_snapshots);
  double duration() const;  ///< T_CPI = K / fs [s]
};

/// One target of the SPEC signal model.
struct Target {
  double theta0_deg = 0.0;   ///< DOA at t = 0 from broadside [deg], in [-90, 90]
  double omega_e = 0.0;      ///< drift rate of sin(theta) [1/s], finite
  double v_r = 0.0;          ///< bistatic range rate [m/s], finite (positive: range grows)
  double a_r = 0.0;          ///< bistatic range acceleration [m/s^2], finite
  std::complex<double> amplitude{1.0, 0.0};  ///< complex amplitude alpha, finite
  /// Bistatic range jerk [m/s^3], finite: a third-order common-phase term k0 j_r t^3 / 6 that only the
  /// simulator models (paper Eq. 9, Exp. 3); the estimator and the CRB use the second-order model.
  double j_r = 0.0;
  Target() = default;
  Target(double theta0_deg, double omega_e = 0.0, double v_r = 0.0, double a_r = 0.0,
         std::complex<double> amplitude = {1.0, 0.0}, double j_r = 0.0);
  void validate(const char* name = "target") const;  ///< throws std::invalid_argument
};

/// Throws std::invalid_argument (message prefixed by `name`, naming the parameter) when the phase of the
/// target's atom (Eq. 17) over the array and the CPI, bounded by
/// k0 ((M-1) d (1 + |omega_e| T) + |v_r| T + |a_r| T^2 / 2) with T = K / fs, is not a finite double.
void check_phase_finite(const Ula& ula, const Sampling& sampling, const Target& target, const char* name);

}  // namespace dsrsic
