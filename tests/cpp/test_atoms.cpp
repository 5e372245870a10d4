// Public atoms (dsrsic/atoms.hpp) against the closed forms of SPEC section 1 at t_k = k / fs:
//   d_TA[k]    = exp(-j k0 (v_r t_k + a_r t_k^2 / 2))
//   A_SA[m, k] = exp(-j k0 m d (sin theta0 + omega_e t_k))
//   A[m, k]    = A_SA[m, k] d_TA[k],  k0 = 2 pi / lambda.
// Tolerances: 1e-12 absolute per entry (unit-modulus entries; phases here stay below ~1e3 rad, where
// the closed form itself rounds to ~2e-13 rad); |A| == 1 within 5e-13 (the recurrence's modulus drift
// grows like j^2 eps/2 inside a 64-sample re-seed block, <= 2.3e-13; measured 1.1e-13).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <vector>

#include "dsrsic/atoms.hpp"
#include "reference/direct.hpp"

namespace {

using dsrsic::CMatrix;
using dsrsic::CVector;
using dsrsic::Sampling;
using dsrsic::Ula;
using dsrsic_test::cd;
using dsrsic_test::kDeg;

constexpr double kTol = 1e-12;
constexpr double kModTol = 5e-13;

struct Params {
  double theta0_deg, omega_e, v_r, a_r;
};

const Params kParams[] = {
    {25.0, 0.2, 4500.0, 85.0},  {-10.0, -0.1, 2000.0, -40.0}, {90.0, 0.5, -8000.0, 100.0},
    {-90.0, -0.5, 0.0, -100.0}, {0.0, 0.0, 0.0, 0.0},          {37.3, 0.0, -1234.5, 0.0},
};

// M = 1 (no steering), M = 2, M = 16 (reference array); odd K throughout, plus one K crossing the
// 64-sample re-seed of the recurrence several times.
const Ula kArrays[] = {Ula(1, 0.1, 0.2), Ula(2, 0.1, 0.2), Ula(16, 0.1, 0.2), Ula(5, 0.07, 0.3)};
const Sampling kSamplings[] = {Sampling(1.0e6, 999), Sampling(1.0e3, 7), Sampling(25.0e6, 4097)};

TEST(Atoms, TimeAtomMatchesClosedForm) {
  for (const Ula& ula : kArrays)
    for (const Sampling& s : kSamplings)
      for (const Params& p : kParams) {
        const CVector d = dsrsic::time_atom(ula, s, p.v_r, p.a_r);
        ASSERT_EQ(d.size(), s.n_snapshots);
        const double k0 = 2.0 * dsrsic_test::kPi / ula.wavelength;
        double err = 0.0;
        for (int k = 0; k < s.n_snapshots; ++k) {
          const double t = k / s.fs;
          err = std::max(err, std::abs(d(k) - std::exp(cd(0.0, -k0 * (p.v_r * t + 0.5 * p.a_r * t * t)))));
        }
        EXPECT_LE(err, kTol) << "K=" << s.n_snapshots << " v=" << p.v_r << " a=" << p.a_r;
      }
}

TEST(Atoms, SteeringAtomMatchesClosedForm) {
  for (const Ula& ula : kArrays)
    for (const Sampling& s : kSamplings)
      for (const Params& p : kParams) {
        const CMatrix A = dsrsic::steering_atom(ula, s, p.theta0_deg, p.omega_e);
        ASSERT_EQ(A.rows(), ula.n_sensors);
        ASSERT_EQ(A.cols(), s.n_snapshots);
        const double k0 = 2.0 * dsrsic_test::kPi / ula.wavelength;
        const double s0 = std::sin(p.theta0_deg * kDeg);
        double err = 0.0;
        for (int m = 0; m < ula.n_sensors; ++m)
          for (int k = 0; k < s.n_snapshots; ++k) {
            const double t = k / s.fs;
            err = std::max(err, std::abs(A(m, k) - std::exp(cd(0.0, -k0 * m * ula.spacing * (s0 + p.omega_e * t)))));
          }
        EXPECT_LE(err, kTol) << "M=" << ula.n_sensors << " K=" << s.n_snapshots << " theta=" << p.theta0_deg;
      }
}

TEST(Atoms, FullAtomMatchesClosedFormAndFactorisation) {
  for (const Ula& ula : kArrays)
    for (const Sampling& s : kSamplings)
      for (const Params& p : kParams) {
        const CMatrix A = dsrsic::full_atom(ula, s, p.theta0_deg, p.omega_e, p.v_r, p.a_r);
        const CMatrix Asa = dsrsic::steering_atom(ula, s, p.theta0_deg, p.omega_e);
        const CVector dta = dsrsic::time_atom(ula, s, p.v_r, p.a_r);
        ASSERT_EQ(A.rows(), ula.n_sensors);
        ASSERT_EQ(A.cols(), s.n_snapshots);
        const CMatrix ref = dsrsic_test::atom(ula.n_sensors, ula.wavenumber(), ula.spacing,
                                              dsrsic_test::full_times(s.fs, s.n_snapshots),
                                              std::sin(p.theta0_deg * kDeg), p.omega_e, p.v_r, p.a_r);
        double err = 0.0, err_fact = 0.0, err_mod = 0.0, frob2 = 0.0;
        for (int m = 0; m < ula.n_sensors; ++m)
          for (int k = 0; k < s.n_snapshots; ++k) {
            err = std::max(err, std::abs(A(m, k) - ref(m, k)));
            err_fact = std::max(err_fact, std::abs(A(m, k) - Asa(m, k) * dta(k)));
            err_mod = std::max(err_mod, std::abs(std::abs(A(m, k)) - 1.0));
            frob2 += std::norm(A(m, k));
          }
        EXPECT_LE(err, kTol) << "M=" << ula.n_sensors << " K=" << s.n_snapshots << " theta=" << p.theta0_deg;
        EXPECT_LE(err_fact, kTol) << "A != A_SA .* d_TA";
        EXPECT_LE(err_mod, kModTol) << "|A| != 1";
        // ||A||_F^2 = M K (docs/algorithm.md section 1), relative 1e-12.
        EXPECT_NEAR(frob2, static_cast<double>(ula.n_sensors) * s.n_snapshots,
                    1e-12 * ula.n_sensors * s.n_snapshots);
      }
}

TEST(Atoms, SignConventionsOnHandPickedValues) {
  // lambda = 0.2 m, d = 0.1 m: k0 d sin(30 deg) = pi/2, so A_SA[1, 0] = exp(-j pi/2) = -j:
  // positive theta0 delays the phase along +m (SPEC section 1).
  const Ula ula(2, 0.1, 0.2);
  const Sampling s(1000.0, 3);
  const CMatrix Asa = dsrsic::steering_atom(ula, s, 30.0, 0.0);
  EXPECT_NEAR(std::abs(Asa(0, 0) - cd(1.0, 0.0)), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(Asa(1, 0) - cd(0.0, -1.0)), 0.0, 1e-15);
  // v_r = 50 m/s at fs = 1 kHz: k0 v_r / fs = pi/2, so d_TA[1] = -j, d_TA[2] = -1 (range grows).
  const CVector d = dsrsic::time_atom(ula, s, 50.0, 0.0);
  EXPECT_NEAR(std::abs(d(0) - cd(1.0, 0.0)), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(d(1) - cd(0.0, -1.0)), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(d(2) - cd(-1.0, 0.0)), 0.0, 1e-15);
  // a_r = 100 m/s^2: phase -k0 a t^2 / 2 = -pi/2 at t = 1/sqrt(1000) s; at t_2 = 2 ms it is
  // -k0 * 50 * 4e-6 = -2 pi * 1e-3 rad.
  const CVector da = dsrsic::time_atom(ula, s, 0.0, 100.0);
  EXPECT_NEAR(std::arg(da(2)), -2.0 * dsrsic_test::kPi * 1e-3, 1e-15);
  // omega_e drifts sin(theta): at t_1 = 1 ms, omega_e = 500 /s adds 0.5 to sin(theta) -> -j at m = 1.
  const CMatrix Aw = dsrsic::steering_atom(ula, s, 0.0, 500.0);
  EXPECT_NEAR(std::abs(Aw(1, 1) - cd(0.0, -1.0)), 0.0, 1e-14);
}

TEST(Atoms, BadArgumentsThrow) {
  const Ula ula(4, 0.1, 0.2);
  const Sampling s(1.0e6, 16);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(dsrsic::steering_atom(ula, s, 90.5, 0.0), std::invalid_argument);
  EXPECT_THROW(dsrsic::steering_atom(ula, s, -91.0, 0.0), std::invalid_argument);
  EXPECT_THROW(dsrsic::full_atom(ula, s, 120.0, 0.0, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(dsrsic::full_atom(ula, s, nan, 0.0, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(dsrsic::time_atom(ula, s, nan, 0.0), std::invalid_argument);
  EXPECT_THROW(dsrsic::full_atom(ula, s, 0.0, 0.0, nan, 0.0), std::invalid_argument);
  EXPECT_THROW(dsrsic::time_atom(ula, s, 0.0, inf), std::invalid_argument);
  EXPECT_THROW(dsrsic::steering_atom(ula, s, 0.0, nan), std::invalid_argument);
  // The closed interval [-90, 90] is valid.
  EXPECT_NO_THROW(dsrsic::steering_atom(ula, s, 90.0, 0.0));
  EXPECT_NO_THROW(dsrsic::steering_atom(ula, s, -90.0, 0.0));
}

}  // namespace
