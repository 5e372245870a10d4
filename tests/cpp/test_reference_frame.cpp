// dsrsic/reference_frame.hpp: the conversion is an exact identity of the model phase, round-trips, its
// Jacobian matches central differences, crb() at a reference equals G C G^T and decouples a single target
// at the CPI / phase centre, invalid references throw naming the argument, and the estimator reports its
// estimates converted exactly.
//
// Tolerances: phase identity 1e-9 of |alpha| (phases ~1e3 rad); round trip 1e-12; Jacobian 1e-6 relative
// (central differences); decoupling 1e-7 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "dsrsic/atoms.hpp"
#include "dsrsic/crb.hpp"
#include "dsrsic/detail/constants.hpp"
#include "dsrsic/estimator.hpp"
#include "dsrsic/reference_frame.hpp"
#include "dsrsic/simulate.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using cd = std::complex<double>;
constexpr double kDegR = dsrsic::detail::kDegToRad;

Target random_target(std::mt19937_64& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Target(70.0 * u(gen), 0.5 * u(gen), 8000.0 * u(gen), 100.0 * u(gen), cd(u(gen), u(gen)));
}

TEST(ReferenceFrame, PhaseIdentityAndRoundTrip) {
  std::mt19937_64 gen(17);
  const Ula ula(16, 0.1, 0.2);
  const Sampling smp(25e6, 200);
  const double k0 = ula.wavenumber();
  const double refs[][2] = {{5e-4, 7.5}, {0.0, 3.0}, {1.2e-3, 0.0}, {-2e-3, 15.0}};
  for (int trial = 0; trial < 4; ++trial) {
    const Target t = random_target(gen);
    const CMatrix a = full_atom(ula, smp, t.theta0_deg, t.omega_e, t.v_r, t.a_r);
    for (const auto& r : refs) {
      const Target c = to_reference(ula, t, r[0], r[1]);
      EXPECT_EQ(c.omega_e, t.omega_e);
      EXPECT_EQ(c.a_r, t.a_r);
      const double sc = std::sin(c.theta0_deg * kDegR);
      for (int m = 0; m < 16; m += 5)
        for (int k = 0; k < 200; k += 37) {
          const double mu = m - r[1], tau = k / smp.fs - r[0];
          const cd want = t.amplitude * a(m, k);
          const cd got = c.amplitude * std::polar(1.0, -k0 * (mu * 0.1 * (sc + c.omega_e * tau) + c.v_r * tau +
                                                             0.5 * c.a_r * tau * tau));
          EXPECT_LT(std::abs(got - want), 1e-9 * std::abs(t.amplitude));
        }
      const Target b = from_reference(ula, c, r[0], r[1]);
      EXPECT_NEAR(b.theta0_deg, t.theta0_deg, 1e-10);
      EXPECT_NEAR(b.v_r, t.v_r, 1e-9);
      EXPECT_LT(std::abs(b.amplitude - t.amplitude), 1e-9 * std::abs(t.amplitude));
    }
  }
}

TEST(ReferenceFrame, JacobianMatchesCentralDifferences) {
  const Ula ula(16, 0.1, 0.2);
  const Target t(23.0, 0.3, 2500.0, 40.0, cd(0.7, -0.4));
  const double t_ref = 4e-4, m_ref = 5.5;
  const auto eta = [&](const Target& x) {
    Eigen::Matrix<double, 6, 1> e;
    e << x.theta0_deg * kDegR, x.omega_e, x.v_r, x.a_r, x.amplitude.real(), x.amplitude.imag();
    return e;
  };
  const auto target_of = [](const Eigen::Matrix<double, 6, 1>& e) {
    return Target(e(0) / kDegR, e(1), e(2), e(3), cd(e(4), e(5)));
  };
  const Eigen::Matrix<double, 6, 6> G = detail::reference_jacobian(ula, t, t_ref, m_ref);
  const double h[6] = {1e-6, 1e-6, 1e-3, 1e-3, 1e-7, 1e-7};
  for (int j = 0; j < 6; ++j) {
    Eigen::Matrix<double, 6, 1> ep = eta(t), em = eta(t);
    ep(j) += h[j];
    em(j) -= h[j];
    const Eigen::Matrix<double, 6, 1> col =
        (eta(to_reference(ula, target_of(ep), t_ref, m_ref)) - eta(to_reference(ula, target_of(em), t_ref, m_ref))) /
        (2 * h[j]);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(G(i, j), col(i), 1e-6 * (1.0 + std::abs(G(i, j)))) << i << "," << j;
  }
}

TEST(ReferenceFrame, CrbIsTheJacobianTransform) {
  const Ula ula(8, 0.1, 0.2);
  const Sampling smp(4e5, 400);
  const std::vector<Target> tg = {Target(12.0, 0.2, 1500.0, 30.0, cd(1.0, 0.5)),
                                  Target(14.0, -0.3, 1900.0, -50.0, cd(0.0, 0.8))};
  CrbOptions paper;
  CrbOptions ref = paper;
  ref.reference_epoch = 5e-4;
  ref.reference_element = 3.5;
  const CrbResult a = crb(ula, smp, tg, paper), b = crb(ula, smp, tg, ref);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(12, 12);
  for (int p = 0; p < 2; ++p) G.block<6, 6>(6 * p, 6 * p) = detail::reference_jacobian(ula, tg[p], 5e-4, 3.5);
  const Eigen::MatrixXd want = G * a.covariance * G.transpose();
  EXPECT_LT((b.covariance - want).norm(), 1e-10 * want.norm());
  EXPECT_EQ(b.reference_epoch, 5e-4);
  EXPECT_EQ(b.reference_element, 3.5);
  EXPECT_NEAR(b.targets[1].theta0_deg, std::sqrt(want(6, 6)) / kDegR, 1e-9 * b.targets[1].theta0_deg);
}

TEST(ReferenceFrame, CentreDecouplesSingleTarget) {
  const Ula ula(16, 0.1, 0.2);
  const Sampling smp(25e6, 25000);
  const std::vector<Target> tg = {Target(10.0, 0.1, 1500.0, 0.0, cd(0.1, 0.0))};
  CrbOptions all;
  all.reference_epoch = cpi_centre(smp);
  all.reference_element = phase_centre(ula);
  CrbOptions known = all;
  known.known = {Param::OmegaE, Param::AR};
  const TargetBound a = crb(ula, smp, tg, all).targets[0], k = crb(ula, smp, tg, known).targets[0];
  EXPECT_NEAR(a.theta0_deg, k.theta0_deg, 1e-7 * k.theta0_deg);
  EXPECT_NEAR(a.v_r, k.v_r, 1e-7 * k.v_r);
  const TargetBound p = crb(ula, smp, tg, CrbOptions{}).targets[0];
  EXPECT_GT(p.theta0_deg, 1.9 * a.theta0_deg);
}

TEST(ReferenceFrame, InvalidReferencesThrowNamingTheArgument) {
  const Ula ula(16, 0.1, 0.2);
  EXPECT_INVALID(to_reference(ula, Target(89.0, 0.5), 1.0, 0.0), "reference_epoch");
  EXPECT_INVALID(from_reference(ula, Target(-89.0, 0.5), 1.0, 0.0), "reference_epoch");
  EXPECT_INVALID(to_reference(ula, Target(0.0), std::nan(""), 0.0), "reference_epoch");
  EXPECT_INVALID(to_reference(ula, Target(0.0), 0.0, 15.5), "reference_element");
  EXPECT_INVALID(to_reference(ula, Target(0.0), 0.0, -1e-9), "reference_element");
  CrbOptions o;
  o.reference_epoch = 1.0;
  EXPECT_INVALID(crb(ula, Sampling(1e6, 10), {Target(80.0, 0.5)}, o), "targets[0]");
  Options eo;
  eo.reference_element = 16.0;
  EXPECT_INVALID(Estimator(ula, Sampling(25e6, 25000), SearchGrid{}, eo), "reference_element");
  eo.reference_element = 0.0;
  eo.reference_epoch = HUGE_VAL;
  EXPECT_INVALID(eo.validate(), "reference_epoch");
}

TEST(ReferenceFrame, EstimatorReportsConvertedEstimates) {
  const Ula& ula = dsrsic_test::kSmallUla;
  const Sampling& smp = dsrsic_test::kSmallSampling;
  const std::vector<Target> truth = {Target(5.0, 0.1, 700.0, 20.0, cd(2.0, 1.0)), Target(-8.0, 0.0, -1200.0, 0.0, cd(0.0, 1.5))};
  const CMatrix x = simulate(ula, smp, truth, 1.0, 9);
  Options centre;
  centre.reference_epoch = cpi_centre(smp);
  centre.reference_element = phase_centre(ula);
  const Result a = Estimator(ula, smp, dsrsic_test::small_grid(), Options{}).estimate(x, 2);
  const Result b = Estimator(ula, smp, dsrsic_test::small_grid(), centre).estimate(x, 2);
  EXPECT_EQ(b.reference_epoch, centre.reference_epoch);
  EXPECT_EQ(b.reference_element, centre.reference_element);
  ASSERT_EQ(a.targets.size(), b.targets.size());
  for (std::size_t p = 0; p < a.targets.size(); ++p) {
    const TargetEstimate &ea = a.targets[p], &eb = b.targets[p];
    const Target want = to_reference(ula, Target(ea.theta0_deg, ea.omega_e, ea.v_r, ea.a_r, ea.amplitude),
                                     centre.reference_epoch, centre.reference_element);
    EXPECT_NEAR(eb.theta0_deg, want.theta0_deg, 1e-10);
    EXPECT_NEAR(eb.v_r, want.v_r, 1e-9);
    EXPECT_LT(std::abs(eb.amplitude - want.amplitude), 1e-12 * std::abs(want.amplitude));
  }
}

}  // namespace
