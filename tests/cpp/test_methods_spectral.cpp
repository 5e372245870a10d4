// MUSIC, CBF, ESPRIT and the sample covariance (cpp/include/dsrsic/methods/) against the direct references
// of tests/cpp/reference/baselines.hpp. Tolerances: covariance 1e-13 relative (same sums, other order);
// spectra 1e-9 relative on noisy data (different subspace form: error ~ eps cond / Q); noise-free static
// sources: MUSIC (0.5 deg grid, 3 parabolic refinements) within 1e-3 deg, ESPRIT within 1e-6 deg.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dsrsic/methods/cbf.hpp"
#include "dsrsic/methods/covariance.hpp"
#include "dsrsic/methods/esprit.hpp"
#include "dsrsic/methods/music.hpp"
#include "dsrsic/simulate.hpp"
#include "reference/baselines.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using dsrsic_test::kSmallSampling;
using dsrsic_test::kSmallUla;

// Four static (omega_e = 0) sources with distinct range rates (non-coherent over the CPI).
CMatrix four_sources(double noise, std::uint64_t seed) {
  const std::vector<Target> t{Target(-40.0, 0.0, 1200.0, 0.0, {1.0, 0.3}), Target(-7.3, 0.0, -800.0),
                              Target(18.2, 0.0, 300.0, 0.0, {0.0, 0.8}), Target(51.7, 0.0, 2300.0)};
  return simulate(kSmallUla, kSmallSampling, t, noise, seed, 1);
}

double rel(const RVector& a, const RVector& b) { return (a - b).norm() / b.norm(); }

TEST(MethodsCovariance, MatchesDirectLoop) {
  const CMatrix X = four_sources(1.0, 11);
  for (auto [s, D] : {std::pair{1, 1}, std::pair{10, 1}, std::pair{1, 3}, std::pair{7, 4}}) {
    const Eigen::MatrixXcd R = sample_covariance(X, {s, D});
    const Eigen::MatrixXcd Rd = dsrsic_test::covariance(X, s, D);
    EXPECT_LT((R - Rd).norm() / Rd.norm(), 1e-13) << "sub_cpi " << s << " D " << D;
  }
  EXPECT_EQ(selected_count(1000, {10, 3}), 34);  // ceil(100 / 3)
  EXPECT_INVALID(sample_covariance(X, {0, 1}), "sub_cpi");
  EXPECT_INVALID(sample_covariance(X, {1001, 1}), "sub_cpi");
  EXPECT_INVALID(sample_covariance(X, {10, 101}), "decimation");
}

TEST(MethodsMusic, SpectrumMatchesProjectorForm) {
  const CMatrix X = four_sources(0.5, 12);
  const Grid g(-90.0, 90.0, 361);
  for (int s : {1, 10}) {
    const Music mu(kSmallUla, kSmallSampling, g, {s, 1, 3, 1});
    const Spectrum sp = mu.spectrum(X, 4);
    const Eigen::MatrixXcd R = dsrsic_test::covariance(X, s, 1);
    RVector ref(g.n);
    for (int i = 0; i < g.n; ++i)
      ref[i] = dsrsic_test::music_direct(R, 4, kSmallUla.wavenumber(), kSmallUla.spacing, g.point(i));
    EXPECT_LT(rel(sp.values, ref), 1e-9) << "sub_cpi " << s;
  }
}

TEST(MethodsMusic, NoiseFreeStaticSourcesWithin1e3Deg) {
  const CMatrix X = four_sources(0.0, 0);
  const Music mu(kSmallUla, kSmallSampling, SearchGrid().theta0_deg);
  const MethodResult r = mu.estimate(X, 4);
  ASSERT_EQ(r.targets.size(), 4u);
  std::vector<double> th;
  for (const auto& t : r.targets) th.push_back(t.theta0_deg);
  std::sort(th.begin(), th.end());
  const double truth[4] = {-40.0, -7.3, 18.2, 51.7};
  for (int p = 0; p < 4; ++p) EXPECT_NEAR(th[p], truth[p], 1e-3);
  EXPECT_TRUE(std::isnan(r.targets[0].v_r));
  EXPECT_TRUE(std::isnan(r.targets[0].amplitude.real()));
}

TEST(MethodsMusic, ThreadCountInvariant) {
  const CMatrix X = four_sources(1.0, 13);
  const Grid g(-90.0, 90.0, 721);
  const Music m1(kSmallUla, kSmallSampling, g, {1, 1, 3, 1}), m2(kSmallUla, kSmallSampling, g, {1, 1, 3, 2});
  EXPECT_EQ(m1.spectrum(X, 4).values, m2.spectrum(X, 4).values);
  const auto r1 = m1.estimate(X, 4), r2 = m2.estimate(X, 4);
  for (int p = 0; p < 4; ++p) EXPECT_EQ(r1.targets[p].theta0_deg, r2.targets[p].theta0_deg);
}

TEST(MethodsMusic, BadInputsNamed) {
  const Music mu(kSmallUla, kSmallSampling, Grid(-90.0, 90.0, 181));
  const CMatrix X = four_sources(1.0, 14);
  EXPECT_INVALID(mu.estimate(X, 8), "n_targets");
  EXPECT_INVALID(mu.estimate(X, 0), "n_targets");
  EXPECT_INVALID(mu.estimate(X.leftCols(999), 2), "X: expected shape (8, 1000)");
  CMatrix Xn = X;
  Xn(3, 17) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID(mu.estimate(Xn, 2), "(3, 17)");
  EXPECT_INVALID(Music(kSmallUla, kSmallSampling, Grid(-90.0, 90.0, 181), {1, 1, 21, 0}), "peak_refinements");
  EXPECT_INVALID(Music(kSmallUla, kSmallSampling, Grid(-90.0, 90.0, 181), {2000, 1, 3, 0}), "sub_cpi");
  EXPECT_INVALID(Music(Ula(1, 0.1, 0.2), kSmallSampling, Grid(-90.0, 90.0, 181)), "n_sensors");
}

TEST(MethodsCbf, SpectrumMatchesSnapshotAverage) {
  const CMatrix X = four_sources(0.5, 15);
  const Grid g(-60.0, 60.0, 121);
  const Cbf cb(kSmallUla, kSmallSampling, g, {10, 2, 3, 2});
  const Spectrum sp = cb.spectrum(X);
  RVector ref(g.n);
  for (int i = 0; i < g.n; ++i)
    ref[i] = dsrsic_test::cbf_direct(X, 10, 2, kSmallUla.wavenumber(), kSmallUla.spacing, g.point(i));
  EXPECT_LT(rel(sp.values, ref), 1e-12);
  // One strong source: the refined peak is within a small fraction of the 1-deg grid step.
  const CMatrix X1 = simulate(kSmallUla, kSmallSampling, {Target(12.34, 0.0, 500.0)}, 0.0, 0, 1);
  const auto r = Cbf(kSmallUla, kSmallSampling, g).estimate(X1, 1);
  ASSERT_EQ(r.targets.size(), 1u);
  EXPECT_NEAR(r.targets[0].theta0_deg, 12.34, 1e-4);
}

TEST(MethodsEsprit, NoiseFreeStaticSourcesWithin1e6Deg) {
  const CMatrix X = four_sources(0.0, 0);
  const MethodResult r = Esprit(kSmallUla, kSmallSampling).estimate(X, 4);
  ASSERT_EQ(r.targets.size(), 4u);
  std::vector<double> th;
  for (const auto& t : r.targets) th.push_back(t.theta0_deg);
  std::sort(th.begin(), th.end());
  const double truth[4] = {-40.0, -7.3, 18.2, 51.7};
  for (int p = 0; p < 4; ++p) EXPECT_NEAR(th[p], truth[p], 1e-6);
  // Ordered by power: the |alpha|^2 = 1.09 source first, the 0.64 one last.
  EXPECT_NEAR(r.targets[0].theta0_deg, -40.0, 1e-6);
  EXPECT_NEAR(r.targets[3].theta0_deg, 18.2, 1e-6);
  EXPECT_NEAR(r.targets[0].peak, 1.09, 0.1);  // finite-CPI cross terms of the sources
  EXPECT_INVALID(Esprit(kSmallUla, kSmallSampling).estimate(X, 8), "n_targets");
}

}  // namespace
