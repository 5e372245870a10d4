// simulate() with a jerk term (Target::j_r, paper Eq. 9 / Exp. 3) against the closed form
//   x_m[k] = alpha exp(-j k0 (m d (sin theta0 + omega_e t_k) + v_r t_k + a_r t_k^2 / 2 + j_r t_k^3 / 6)).
// Tolerance 5e-10 per unit-modulus entry: the phases reach ~1e5 rad, where the closed form itself rounds to
// ~1e-11 rad.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>

#include "dsrsic/simulate.hpp"

namespace {

TEST(Simulate, JerkTermMatchesClosedForm) {
  const dsrsic::Ula ula(4, 0.1, 0.2);
  const dsrsic::Sampling sampling(1.0e6, 2001);
  const dsrsic::Target t(-20.0, 0.3, 2500.0, 40.0, {0.6, -0.8}, 2.0e7);
  const dsrsic::CMatrix x = dsrsic::simulate(ula, sampling, {t}, 0.0, 1, 1);
  const double k0 = 2.0 * 3.14159265358979323846 / 0.2, s0 = std::sin(-20.0 * 3.14159265358979323846 / 180.0);
  double worst = 0.0;
  for (int m = 0; m < 4; ++m)
    for (int k = 0; k < 2001; ++k) {
      const double tk = k / 1.0e6;
      const double psi = k0 * (m * 0.1 * (s0 + 0.3 * tk) + 2500.0 * tk + 20.0 * tk * tk + 2.0e7 * tk * tk * tk / 6.0);
      worst = std::max(worst, std::abs(x(m, k) - t.amplitude * std::polar(1.0, -psi)));
    }
  EXPECT_LT(worst, 5e-10);
}

TEST(Simulate, JerkMustBeFinite) {
  EXPECT_THROW(dsrsic::Target(0.0, 0.0, 0.0, 0.0, {1.0, 0.0}, std::nan("")), std::invalid_argument);
  EXPECT_THROW(dsrsic::Target(0.0, 0.0, 0.0, 0.0, {1.0, 0.0}, HUGE_VAL), std::invalid_argument);
}

}  // namespace
