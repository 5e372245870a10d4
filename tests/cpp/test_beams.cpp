// Beam sets and the worst-case normalised beam gain of Eqs. 20-22 (dsrsic/beams.hpp): eta_min against a
// direct evaluation written here, the paper's values, minimality of the automatic N_b, refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/plan.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Direct eta_min: |sum_m conj(w_b[m]) a_m(theta)| with w_b = a(theta_b) / M, over the 0.01-deg grid.
double direct_eta(const Ula& ula, double lo, double hi, const std::vector<double>& beams) {
  const int n = hi > lo ? static_cast<int>(std::ceil((hi - lo) / 0.01)) + 1 : 1;
  double worst = 1.0;
  for (int i = 0; i < n; ++i) {
    const double th = i == n - 1 ? hi : lo + i * ((hi - lo) / (n - 1));
    double best = 0.0;
    for (double b : beams) {
      std::complex<double> acc = 0.0;
      for (int m = 0; m < ula.n_sensors; ++m) {
        const std::complex<double> a = std::polar(1.0, -ula.wavenumber() * m * ula.spacing * std::sin(th * kDeg));
        const std::complex<double> w = std::polar(1.0 / ula.n_sensors, -ula.wavenumber() * m * ula.spacing * std::sin(b * kDeg));
        acc += std::conj(w) * a;
      }
      best = std::max(best, std::abs(acc));
    }
    worst = std::min(worst, best);
  }
  return worst;
}

const Ula kRef(16, 0.1, 0.2);

TEST(Beams, WorstGainMatchesDirectEvaluation) {
  const Ula grating(5, 0.14, 0.2);  // d = 0.7 lambda: grating lobes inside [-90, 90]
  const Ula small(8, 0.08, 0.2);
  for (const Ula* u : {&kRef, &grating, &small}) {
    for (const auto& beams : {std::vector<double>{0.0}, std::vector<double>{-60.0, -30.0, 0.0, 30.0, 60.0},
                              std::vector<double>{-45.0, 12.5, 70.0}}) {
      const Grid theta(-60.0, 60.0, 5);
      EXPECT_NEAR(worst_beam_gain(*u, theta, beams), direct_eta(*u, -60.0, 60.0, beams), 1e-12);
    }
  }
  EXPECT_NEAR(worst_beam_gain(grating, Grid(-90.0, 90.0, 3), {-20.0, 40.0}),
              direct_eta(grating, -90.0, 90.0, {-20.0, 40.0}), 1e-12);
}

TEST(Beams, PaperValuesAndBroadsideNulls) {
  // Paper Sec. 4 (Exp. 7): 10-deg beams over [-60, 60] with M = 16 -> ~0.38, 20-deg -> ~0.10.
  const Grid fov(-60.0, 60.0, 241);
  EXPECT_EQ(spaced_beams(fov, 10.0).size(), 13u);
  EXPECT_EQ(spaced_beams(fov, 20.0).size(), 7u);
  EXPECT_NEAR(worst_beam_gain(kRef, fov, spaced_beams(fov, 10.0)), 0.377, 0.005);
  EXPECT_NEAR(worst_beam_gain(kRef, fov, spaced_beams(fov, 20.0)), 0.094, 0.01);
  // Broadside sum: nulls at sin(theta) = q lambda / (M d) = q / 8 (7.18, 14.48, ... deg).
  for (int q = 1; q <= 4; ++q) EXPECT_NEAR(beam_gain(kRef, 0.0, std::asin(q / 8.0) / kDeg), 0.0, 1e-12);
  EXPECT_LT(worst_beam_gain(kRef, fov, {0.0}), 1e-3);
  EXPECT_DOUBLE_EQ(beam_gain(kRef, 25.0, 25.0), 1.0);
}

TEST(Beams, AutoPicksTheFewestBeamsReachingTheGain) {
  for (const Grid& theta : {Grid(-60.0, 60.0, 3), Grid(-90.0, 90.0, 3), Grid(-10.0, 35.0, 3)}) {
    for (double eta0 : {0.2, 0.377, 0.5, 0.7}) {
      const BeamSet set = auto_beams(kRef, theta, eta0);
      const int nb = static_cast<int>(set.angles_deg.size());
      ASSERT_GE(nb, 2);
      EXPECT_GE(set.worst_gain, eta0);
      EXPECT_EQ(set.angles_deg, uniform_beams(theta, nb));
      if (eta0 == 0.5) {
        EXPECT_NEAR(set.worst_gain, direct_eta(kRef, theta.lo, theta.hi, set.angles_deg), 1e-12);
      }
      // minimal: every smaller set (eta_min is not monotone in N_b) falls short
      for (int k = 2; k < nb; ++k) EXPECT_LT(worst_beam_gain(kRef, theta, uniform_beams(theta, k)), eta0) << k;
    }
  }
}

TEST(Beams, SinglePointRangeAndRefusals) {
  const BeamSet one = auto_beams(kRef, Grid(12.0, 12.0, 1), 0.9);
  ASSERT_EQ(one.angles_deg.size(), 1u);
  EXPECT_EQ(one.angles_deg[0], 12.0);
  EXPECT_EQ(one.worst_gain, 1.0);
  EXPECT_INVALID(auto_beams(kRef, Grid(-60.0, 60.0, 3), 0.0), "min_beam_gain");
  EXPECT_INVALID(auto_beams(kRef, Grid(-60.0, 60.0, 3), 1.0), "min_beam_gain");
  EXPECT_INVALID(auto_beams(kRef, Grid(-60.0, 60.0, 3), std::nan("")), "min_beam_gain");
  EXPECT_INVALID(auto_beams(kRef, Grid(-90.0, 90.0, 3), 1.0 - 1e-9), "4096");
  EXPECT_INVALID(spaced_beams(Grid(-60.0, 60.0, 3), 1e-6), "4096");
  EXPECT_INVALID(worst_beam_gain(kRef, Grid(-60.0, 60.0, 3), {}), "beams_deg");
}

TEST(Beams, EstimatorReportsTheAutomaticBeams) {
  const SearchGrid g(Grid(-60.0, 60.0, 241), Grid(-0.5, 0.5, 5), Grid(-8000.0, 8000.0, 321), Grid(-100.0, 100.0, 3));
  Options o;
  o.auto_beam_spacing = true;
  o.min_beam_gain = 0.5;
  const Estimator est(kRef, Sampling(25e6, 25000), g, o);
  const BeamSet set = auto_beams(kRef, g.theta0_deg, 0.5);
  EXPECT_EQ(est.beam_angles_deg(), set.angles_deg);
  EXPECT_EQ(est.beam_gain(), set.worst_gain);
  EXPECT_EQ(set.angles_deg.size(), 15u);  // 8.57-deg spacing: 14 beams give 0.446
  Options bad = o;
  bad.beam_spacing_deg = 10.0;
  EXPECT_INVALID(bad.validate(), "auto_beam_spacing");
}

}  // namespace
