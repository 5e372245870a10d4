// Per-target uncertainty (dsrsic/detail/uncertainty.hpp): the working-axis cross moments against the exact
// full-rate moments, the attached bounds against crb() at the estimates, the unobservable rule, and
// determinism across thread counts.
//
// Tolerances: cross moments 5e-6 of the self-moment scale (block-sum rule, D = 25: measured <= 1.7e-6 for
// the t^3, t^4 moments of the close -10/-12 deg pair); bounds 1e-5 relative (measured < 1e-6).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "dsrsic/crb.hpp"
#include "dsrsic/detail/uncertainty.hpp"
#include "dsrsic/estimator.hpp"
#include "dsrsic/reference_frame.hpp"
#include "dsrsic/simulate.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using cd = std::complex<double>;

const std::vector<Target> kTable1 = {Target(25, 0.2, 4500, 85, 0.562), Target(-10, -0.1, 2000, -40, 0.316),
                                     Target(-12, 0.15, 2500, 10, 0.316), Target(50, 0.05, 1500, 5, 0.178)};

TEST(Uncertainty, WorkingAxisCrossMomentsMatchExact) {
  const Ula ula(16, 0.1, 0.2);
  const Sampling smp(25e6, 25000);
  Options o;
  const detail::Plan plan(ula, smp, SearchGrid{}, o);
  ASSERT_EQ(plan.decimation, 25);
  const detail::FimMoments self = detail::self_moments(16, 25000, 25e6);
  // includes a fast drift difference (dw = 3 1/s) that takes the direct per-sensor branch
  std::vector<Target> tg = kTable1;
  tg.push_back(Target(-11.0, -2.8, 2100.0, -90.0));
  for (std::size_t p = 0; p < tg.size(); ++p)
    for (std::size_t q = p + 1; q < tg.size(); ++q) {
      const detail::FimMoments a = detail::cross_moments_working(plan, tg[p], tg[q]);
      const detail::FimMoments b = detail::cross_moments_exact(ula, smp, tg[p], tg[q]);
      for (int i = 0; i <= detail::kFimMaxI; ++i)
        for (int l = 0; l <= detail::kFimMaxL; ++l)
          EXPECT_LT(std::abs(a[i][l] - b[i][l]), 5e-6 * std::abs(self[i][l])) << p << q << " " << i << l;
    }
}

void expect_bounds_match(const Estimator& est, const Ula& ula, const Sampling& smp, const CMatrix& x, int n) {
  const Result r = est.estimate(x, n);
  std::vector<Target> paper;
  for (const TargetEstimate& e : r.targets)
    paper.push_back(from_reference(ula, Target(e.theta0_deg, e.omega_e, e.v_r, e.a_r, e.amplitude),
                                   r.reference_epoch, r.reference_element));
  CrbOptions co;
  co.noise_power = r.noise_power;
  co.reference_epoch = r.reference_epoch;
  co.reference_element = r.reference_element;
  const CrbResult exact = crb(ula, smp, paper, co);
  const SearchGrid& g = est.grid();
  const double width[4] = {g.theta0_deg.hi - g.theta0_deg.lo, g.omega_e.hi - g.omega_e.lo, g.v_r.hi - g.v_r.lo,
                           g.a_r.hi - g.a_r.lo};
  for (std::size_t p = 0; p < paper.size(); ++p) {
    const TargetBound &a = r.targets[p].crb, &b = exact.targets[p];
    const double ga[4] = {a.theta0_deg, a.omega_e, a.v_r, a.a_r}, gb[4] = {b.theta0_deg, b.omega_e, b.v_r, b.a_r};
    for (int c = 0; c < 4; ++c) {
      EXPECT_NEAR(ga[c], gb[c], 1e-5 * gb[c]) << p << " " << c;
      EXPECT_EQ(r.targets[p].unobservable[c], !(ga[c] < width[c]));
    }
  }
}

TEST(Uncertainty, BoundsMatchExactCrbAtEstimatesTable1) {
  const Ula ula(16, 0.1, 0.2);
  const Sampling smp(25e6, 25000);
  const CMatrix x = simulate(ula, smp, kTable1, 1.0, 12);
  Options o;
  o.beam_spacing_deg = 10.0;
  expect_bounds_match(Estimator(ula, smp, SearchGrid{}, o), ula, smp, x, 4);
  o.reference_epoch = cpi_centre(smp);
  o.reference_element = phase_centre(ula);
  expect_bounds_match(Estimator(ula, smp, SearchGrid{}, o), ula, smp, x, 4);
}

TEST(Uncertainty, ThreadInvariantAndOptional) {
  const Ula ula(16, 0.1, 0.2);
  const Sampling smp(25e6, 25000);
  const CMatrix x = simulate(ula, smp, kTable1, 1.0, 13);
  Options o;
  o.beam_spacing_deg = 10.0;
  o.n_threads = 1;
  const Result a = Estimator(ula, smp, SearchGrid{}, o).estimate(x, 4);
  o.n_threads = 2;
  const Result b = Estimator(ula, smp, SearchGrid{}, o).estimate(x, 4);
  o.uncertainty = false;
  const Result c = Estimator(ula, smp, SearchGrid{}, o).estimate(x, 4);
  for (std::size_t p = 0; p < a.targets.size(); ++p) {
    EXPECT_EQ(a.targets[p].crb.theta0_deg, b.targets[p].crb.theta0_deg);
    EXPECT_EQ(a.targets[p].crb.v_r, b.targets[p].crb.v_r);
    EXPECT_EQ(a.targets[p].unobservable, b.targets[p].unobservable);
    EXPECT_GT(a.targets[p].crb.theta0_deg, 0.0);
    EXPECT_EQ(c.targets[p].crb.theta0_deg, 0.0);
    EXPECT_EQ(c.targets[p].theta0_deg, a.targets[p].theta0_deg);
  }
}

}  // namespace
