// Coarse searches (docs/algorithm.md sections 4-5): Step 1 radial_search (Eq. 26), Step 2
// steering_search (Eq. 29), the direct 4-D search (Sec. 3.3), correlate, the beam set of Eq. 20 and the
// tie-breaking rules. Noise-free planted on-grid targets must be found exactly; values are checked
// against direct sums (tests/cpp/reference/direct.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <optional>
#include <random>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/stages.hpp"
#include "reference/direct.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using dsrsic_test::cd;
using dsrsic_test::kDeg;

// The small scenario of the brief: M = 8, d = 0.1 m, lambda = 0.2 m, fs = 1 MHz, K = 1000 (T = 1 ms).
const Ula& kUla = dsrsic_test::kSmallUla;
const Sampling& kSampling = dsrsic_test::kSmallSampling;
using dsrsic_test::small_grid;
// The paper's searches: every grid point evaluated (no thinning of unresolvable a_r / omega_e), full
// rate (Y = X exactly, so a planted grid atom is exactly a dictionary atom), Step 1 on the data itself
// (no search stream: Eq. 26 exactly).
Options full_rate(std::optional<double> beam_spacing = std::nullopt) {
  Options o;
  o.decimation = 1;
  o.max_thinning_loss_db = 0.0;
  o.search_decimation = 1;
  o.beam_spacing_deg = beam_spacing;
  return o;
}

// Noise-free data of one target at the grid point `idx`, decimated as the plan does.
CMatrix planted(const detail::Plan& plan, const std::array<int, 4>& idx, cd amplitude) {
  const Grid& gt = plan.grid.theta0_deg;
  const Target t(gt.point(idx[0]), plan.w_grid[idx[1]], plan.v_grid[idx[2]], plan.a_grid[idx[3]], amplitude);
  const CMatrix x = simulate(plan.ula, plan.sampling, {t}, 0.0, 0, 1);
  return detail::decimate<double>(x, plan.decimation, 1);
}

std::vector<double> plan_times(const detail::Plan& plan) {
  std::vector<double> t(static_cast<std::size_t>(plan.n_work));
  for (int j = 0; j < plan.n_work; ++j) t[j] = plan.time(j);
  return t;
}

// P1 of Eq. 26 by direct sums: beam output y_b[j] = sum_m exp(+i k0 m d sin theta_b) / M R[m, j].
double direct_p1(const detail::Plan& plan, const CMatrix& r, double beam_deg, double v, double a) {
  const std::vector<double> t = plan_times(plan);
  cd acc = 0.0;
  for (int j = 0; j < plan.n_work; ++j) {
    cd y = 0.0;
    for (int m = 0; m < plan.n_sensors; ++m)
      y += std::polar(1.0 / plan.n_sensors, plan.k0 * m * plan.ula.spacing * std::sin(beam_deg * kDeg)) * r(m, j);
    acc += std::polar(1.0, plan.k0 * (v * t[j] + 0.5 * a * t[j] * t[j])) * y;
  }
  return std::norm(acc) / plan.n_work;
}

// P2 of Eq. 29 by direct sums.
double direct_p2(const detail::Plan& plan, const CMatrix& r, double s, double w, double v, double a) {
  const std::vector<double> t = plan_times(plan);
  cd acc = 0.0;
  for (int m = 0; m < plan.n_sensors; ++m)
    for (int j = 0; j < plan.n_work; ++j) {
      const cd xc = r(m, j) * std::polar(1.0, plan.k0 * (v * t[j] + 0.5 * a * t[j] * t[j]));
      acc += std::polar(1.0, plan.k0 * m * plan.ula.spacing * (s + w * t[j])) * xc;
    }
  return std::norm(acc) / (static_cast<double>(plan.n_sensors) * plan.n_work);
}

TEST(Search, RadialSearchFindsPlantedRangeRateAndAcceleration) {
  // omega_e = 0 (index 1): the broadside beam output is then exactly g(theta) alpha d_TA(v, a), so the
  // planted (v, a) is the strict maximum of P1 (Cauchy-Schwarz). a_r is barely observable over 1 ms
  // (neighbouring a-cells lose only ~2e-7 of P1), which this noise-free check still resolves.
  const detail::Plan plan(kUla, kSampling, small_grid(), full_rate());
  const std::array<int, 4> cases[] = {{6, 1, 7, 2}, {3, 1, 2, 0}, {4, 1, 4, 1}, {8, 1, 0, 2}, {1, 1, 8, 0}};
  for (const auto& idx : cases) {
    const CMatrix r = planted(plan, idx, cd(0.7, -1.1));
    const detail::RadialPeak rp = detail::radial_search(plan, r);
    EXPECT_EQ(rp.beam, 0);
    EXPECT_EQ(rp.i_v, idx[2]) << "theta index " << idx[0];
    EXPECT_EQ(rp.i_a, idx[3]) << "theta index " << idx[0];
    // Value: P1 by direct sums at the winner, relative 1e-10.
    const double ref = direct_p1(plan, r, 0.0, plan.v_grid[rp.i_v], plan.a_grid[rp.i_a]);
    EXPECT_NEAR(rp.value, ref, 1e-10 * ref);
  }
}

TEST(Search, RadialSearchIsTheLargestCellForEveryBeamCount) {
  // N_b = 1 .. 9 beams (the map's cells go 4 beams at a time, the last N_b % 4 of a row separately), a
  // target in the direction of the last beam plus Gaussian noise: the reported peak is the largest P1 over
  // every beam, kept a_r and v_r by direct sums (relative 1e-10), at the same cell, in the last beam.
  std::mt19937_64 gen(2026);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<int> counts;
  const std::vector<std::optional<double>> spacings = {std::nullopt, 40.0, 20.0, 14.0, 10.0, 8.0, 7.0, 6.0, 5.0};
  for (const std::optional<double>& spacing : spacings) {
    const detail::Plan plan(kUla, kSampling, small_grid(), full_rate(spacing));
    const int n_beams = static_cast<int>(plan.beam_deg.size());
    counts.push_back(n_beams);
    const Target t(plan.beam_deg.back(), 0.0, plan.v_grid[3], plan.a_grid[1], cd(0.3, 0.2));
    CMatrix r = simulate(plan.ula, plan.sampling, {t}, 0.0, 0, 1);
    for (int m = 0; m < r.rows(); ++m)
      for (int j = 0; j < r.cols(); ++j) r(m, j) += cd(g(gen), g(gen));
    double best = -1.0;
    int best_b = -1, best_v = -1, best_a = -1;
    for (int b = 0; b < n_beams; ++b)
      for (int ia : plan.a_search)
        for (int iv = 0; iv < static_cast<int>(plan.v_grid.size()); ++iv) {
          const double p1 = direct_p1(plan, r, plan.beam_deg[b], plan.v_grid[iv], plan.a_grid[ia]);
          if (p1 > best) {
            best = p1;
            best_b = b;
            best_v = iv;
            best_a = ia;
          }
        }
    EXPECT_EQ(best_b, n_beams - 1) << n_beams << " beams";
    const detail::RadialPeak rp = detail::radial_search(plan, r);
    EXPECT_NEAR(rp.value, best, 1e-10 * best) << n_beams << " beams";
    EXPECT_EQ(rp.beam, best_b) << n_beams << " beams";
    EXPECT_EQ(rp.i_v, best_v) << n_beams << " beams";
    EXPECT_EQ(rp.i_a, best_a) << n_beams << " beams";
  }
  EXPECT_EQ(counts, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
}

TEST(Search, RadialSearchFindsPlantedRangeRateWithDrift) {
  // With omega_e != 0 the broadside beam output has a linear phase drift k0 d (M-1)/2 omega_e t, which
  // the near-unobservable a_r may absorb: only the v_r index is required here.
  const detail::Plan plan(kUla, kSampling, small_grid(), full_rate());
  for (const auto& idx : {std::array<int, 4>{6, 0, 7, 2}, std::array<int, 4>{2, 2, 3, 0}}) {
    const detail::RadialPeak rp = detail::radial_search(plan, planted(plan, idx, cd(1.0, 0.0)));
    EXPECT_EQ(rp.i_v, idx[2]);
  }
}

TEST(Search, SteeringSearchFindsPlantedDirectionAndDrift) {
  // With the true (v_r, a_r) compensated, the planted (theta0, omega_e) is the strict maximum of P2.
  const detail::Plan plan(kUla, kSampling, small_grid(), full_rate());
  const std::array<int, 4> cases[] = {{6, 2, 7, 2}, {0, 0, 2, 0}, {4, 1, 4, 1}, {8, 2, 0, 0}, {2, 0, 8, 2}};
  for (const auto& idx : cases) {
    const CMatrix r = planted(plan, idx, cd(-0.4, 0.9));
    const detail::SteeringPeak sp = detail::steering_search(plan, plan, r, plan.v_grid[idx[2]], plan.a_grid[idx[3]]);
    EXPECT_EQ(sp.i_theta, idx[0]);
    EXPECT_EQ(sp.i_omega, idx[1]);
    const double ref = direct_p2(plan, r, plan.s_grid[sp.i_theta], plan.w_grid[sp.i_omega], plan.v_grid[idx[2]],
                                 plan.a_grid[idx[3]]);
    EXPECT_NEAR(sp.value, ref, 1e-10 * ref);  // relative 1e-10
    // Exact match: P2 = |alpha|^2 M K' (unit-modulus atom), relative 1e-12.
    EXPECT_NEAR(sp.value, std::norm(cd(-0.4, 0.9)) * 8 * 1000, 1e-12 * std::norm(cd(-0.4, 0.9)) * 8 * 1000);
  }
}

TEST(Search, Search4dFindsPlantedTargetAndAgreesWithDecomposed) {
  const detail::Plan plan(kUla, kSampling, small_grid(), full_rate());
  // omega_e = 0 targets: decomposed and 4-D must agree exactly; omega_e != 0: 4-D still exact.
  const std::array<int, 4> zero_drift[] = {{6, 1, 7, 2}, {3, 1, 2, 0}, {0, 1, 5, 1}};
  for (const auto& idx : zero_drift) {
    const CMatrix r = planted(plan, idx, cd(0.5, 0.5));
    const std::array<int, 4> got = detail::search_4d(plan, plan, plan, r);
    const detail::RadialPeak rp = detail::radial_search(plan, r);
    const detail::SteeringPeak sp = detail::steering_search(plan, plan, r, plan.v_grid[rp.i_v], plan.a_grid[rp.i_a]);
    EXPECT_EQ(got, idx);
    EXPECT_EQ(got, (std::array<int, 4>{sp.i_theta, sp.i_omega, rp.i_v, rp.i_a}));
  }
  for (const auto& idx : {std::array<int, 4>{6, 2, 7, 2}, std::array<int, 4>{1, 0, 3, 0}})
    EXPECT_EQ(detail::search_4d(plan, plan, plan, planted(plan, idx, cd(1.0, 0.0))), idx);
}

TEST(Search, Search4dIsArgmaxOfDirectMatchedFilter) {
  // Noisy data (one target at SNR 0 dB per sample, off-grid): the 4-D winner must be the argmax of
  // |<A(u), R>|^2 over the whole grid computed by direct sums. The comparison is only meaningful if the
  // reference maximum is separated from the runner-up by more than the numerical noise (1e-9 relative).
  for (int threads : {1, 2}) {
    Options o = full_rate();
    o.n_threads = threads;
    const detail::Plan plan(kUla, kSampling, small_grid(), o);
    const CMatrix r = simulate(kUla, kSampling, {Target(7.3, 0.1, 1040.0, 30.0, {1.0, 0.0})}, 1.0, 77, 1);
    const std::vector<double> t = plan_times(plan);
    double best = -1.0, second = -1.0;
    std::array<int, 4> best_idx{};
    for (int ith = 0; ith < 9; ++ith)
      for (int iw = 0; iw < 3; ++iw)
        for (int iv = 0; iv < 9; ++iv)
          for (int ia = 0; ia < 3; ++ia) {
            const double p = std::norm(dsrsic_test::correlate(r, plan.k0, 0.1, t, plan.s_grid[ith], plan.w_grid[iw],
                                                              plan.v_grid[iv], plan.a_grid[ia]));
            if (p > best) {
              second = best;
              best = p;
              best_idx = {ith, iw, iv, ia};
            } else if (p > second) {
              second = p;
            }
          }
    ASSERT_GT(best - second, 1e-9 * best) << "reference maximum not separated; choose another seed";
    EXPECT_EQ(detail::search_4d(plan, plan, plan, r), best_idx) << "threads=" << threads;
  }
}

TEST(Search, CorrelateMatchesDirectSumOnDecimatedAxis) {
  // correlate() uses Plan::phase on t_j = (D-1)/(2 fs) + j D / fs: check it against a direct sum for
  // D = 5 at arbitrary parameters, relative 1e-12 of sum |R|.
  Options o;
  o.decimation = 5;
  const detail::Plan plan(kUla, kSampling, small_grid(), o);
  ASSERT_EQ(plan.n_work, 200);
  EXPECT_DOUBLE_EQ(plan.t0, 2.0e-6);
  EXPECT_DOUBLE_EQ(plan.dt, 5.0e-6);
  const CMatrix r = dsrsic_test::gaussian(8, 200, 1.0, 5);
  const std::vector<double> t = dsrsic_test::work_times(kSampling.fs, 1000, 5);
  double scale = 0.0;
  for (int m = 0; m < 8; ++m)
    for (int j = 0; j < 200; ++j) scale += std::abs(r(m, j));
  for (const detail::Params& u : {detail::Params{0.3, 0.4, -1500.0, 70.0}, detail::Params{-0.9, -0.5, 2000.0, -100.0},
                                  detail::Params{0.0, 0.0, 0.0, 0.0}}) {
    const cd got = detail::correlate(plan, r, u);
    const cd ref = dsrsic_test::correlate(r, plan.k0, 0.1, t, u[0], u[1], u[2], u[3]);
    EXPECT_LE(std::abs(got - ref), 1e-12 * scale);
  }
}

TEST(Search, MultiBeamFindsTargetAt60Degrees) {
  // Beams every 10 deg over [-90, 90] (19 beams, one exactly at 60 deg). A noise-free target at 60 deg:
  // the 60-deg beam has unit gain, so it wins Step 1 with P1 = |alpha|^2 K' exactly (relative 1e-12).
  const SearchGrid g(Grid(-90.0, 90.0, 181), Grid(-0.5, 0.5, 3), Grid(-2000.0, 2000.0, 9), Grid(-100.0, 100.0, 3));
  const detail::Plan plan(kUla, kSampling, g, full_rate(10.0));
  ASSERT_EQ(plan.beam_deg.size(), 19u);
  for (std::size_t b = 0; b < 19; ++b) EXPECT_NEAR(plan.beam_deg[b], -90.0 + 10.0 * b, 1e-12);
  const CMatrix r = planted(plan, {150, 1, 6, 1}, cd(0.0, 2.0));  // theta index 150 = 60 deg
  const detail::RadialPeak rp = detail::radial_search(plan, r);
  EXPECT_EQ(rp.beam, 15);
  EXPECT_NEAR(plan.beam_deg[rp.beam], 60.0, 1e-12);
  EXPECT_EQ(rp.i_v, 6);
  EXPECT_NEAR(rp.value, 4.0 * 1000, 1e-12 * 4.0 * 1000);
  // The broadside sum sees the same target through a sidelobe only.
  const detail::Plan broadside(kUla, kSampling, g, full_rate());
  const detail::RadialPeak rb = detail::radial_search(broadside, r);
  EXPECT_LT(rb.value, 0.1 * rp.value);

  // End to end: Estimator with beam spacing 10 deg, noisy data (SNR 0 dB per sample, seed 60).
  Options o;
  o.beam_spacing_deg = 10.0;
  const Estimator est(kUla, kSampling, g, o);
  const CMatrix x = simulate(kUla, kSampling, {Target(60.0, 0.0, 500.0, 0.0, {1.0, 0.0})}, 1.0, 60, 1);
  const Result res = est.estimate(x, 1);
  ASSERT_EQ(res.targets.size(), 1u);
  EXPECT_NEAR(res.targets[0].beam_theta_deg, 60.0, 1e-9);
  EXPECT_NEAR(res.targets[0].theta0_deg, 60.0, 0.5);  // 0.5 deg: ~10 CRB at this SNR, M = 8
  EXPECT_NEAR(res.targets[0].v_r, 500.0, 10.0);
}

TEST(Search, BeamSetFollowsEq20) {
  // N_b = ceil((hi - lo) / spacing) + 1 beams evenly over [lo, hi]; one beam at lo for a point range;
  // the broadside sum is the single beam at 0 deg.
  const Grid w(0.0, 0.0, 1), v(-100.0, 100.0, 3), a(0.0, 0.0, 1);
  auto beams = [&](Grid th, std::optional<double> spacing) {
    Options o;
    o.beam_spacing_deg = spacing;
    o.decimation = 1;
    return Estimator(kUla, Sampling(1.0e6, 10), SearchGrid(th, w, v, a), o).beam_angles_deg();
  };
  const std::vector<double> b15 = beams(Grid(-20.0, 20.0, 9), 15.0);
  ASSERT_EQ(b15.size(), 4u);
  for (int b = 0; b < 4; ++b) EXPECT_NEAR(b15[b], -20.0 + b * 40.0 / 3.0, 1e-12);
  EXPECT_EQ(beams(Grid(-20.0, 20.0, 9), 40.0), (std::vector<double>{-20.0, 20.0}));  // exact multiple
  EXPECT_EQ(beams(Grid(-20.0, 20.0, 9), 100.0), (std::vector<double>{-20.0, 20.0}));
  EXPECT_EQ(beams(Grid(-20.0, 20.0, 9), 10.0).size(), 5u);
  EXPECT_EQ(beams(Grid(5.0, 5.0, 1), 10.0), (std::vector<double>{5.0}));
  EXPECT_EQ(beams(Grid(-20.0, 20.0, 9), std::nullopt), (std::vector<double>{0.0}));
}

TEST(Search, TiesGoToSmallestIndices) {
  // Zero data: every P1, P2, P4 is 0, so each winner is the first evaluated index in the documented
  // order, for any thread count. With thinning the first evaluated a_r / omega_e point is the first of
  // Plan::a_search / w_search.
  for (int threads : {1, 2, 3})
    for (double thinning : {0.0, 0.01}) {
      Options o = full_rate(10.0);
      o.n_threads = threads;
      o.max_thinning_loss_db = thinning;
      const detail::Plan plan(kUla, kSampling, small_grid(), o);
      ASSERT_FALSE(plan.a_search.empty());
      ASSERT_FALSE(plan.w_search.empty());
      const CMatrix zero = CMatrix::Zero(8, 1000);
      const detail::RadialPeak rp = detail::radial_search(plan, zero);
      EXPECT_EQ(rp.beam, 0);
      EXPECT_EQ(rp.i_a, plan.a_search.front());
      EXPECT_EQ(rp.i_v, 0);
      EXPECT_EQ(rp.value, 0.0);
      const detail::SteeringPeak sp = detail::steering_search(plan, plan, zero, 0.0, 0.0);
      EXPECT_EQ(sp.i_theta, 0);
      EXPECT_EQ(sp.i_omega, plan.w_search.front());
      EXPECT_EQ(detail::search_4d(plan, plan, plan, zero), (std::array<int, 4>{0, 0, 0, 0}));
      if (thinning == 0.0) {
        EXPECT_EQ(plan.a_search, (std::vector<int>{0, 1, 2}));
        EXPECT_EQ(plan.w_search, (std::vector<int>{0, 1, 2}));
      }
    }
}

TEST(Search, ThinnedSearchStillFindsResolvableParameters) {
  // Default thinning (0.01 dB): over T = 1 ms neither the 100 m/s^2 a_r step nor the 0.5 /s omega_e
  // step is resolvable, so Steps 1-2 may evaluate a subset of those grids. The resolvable parameters
  // (v_r, theta0) must still be found exactly for noise-free planted targets, the reported a_r / omega_e
  // indices must be evaluated points, and the thinning must lose at most the budget: P1 and P2 at the
  // winner >= 10^(-0.01/10) of the planted target's exact-match value |alpha|^2 K' (|alpha|^2 M K').
  Options o = full_rate();
  o.max_thinning_loss_db = 0.01;
  const detail::Plan plan(kUla, kSampling, small_grid(), o);
  const double keep = std::pow(10.0, -0.01 / 10.0);
  for (const auto& idx : {std::array<int, 4>{6, 2, 7, 2}, std::array<int, 4>{2, 0, 1, 0}, std::array<int, 4>{4, 1, 4, 1}}) {
    const cd alpha(0.6, 0.8);
    const CMatrix r = planted(plan, idx, alpha);
    const detail::RadialPeak rp = detail::radial_search(plan, r);
    EXPECT_EQ(rp.i_v, idx[2]);
    EXPECT_NE(std::find(plan.a_search.begin(), plan.a_search.end(), rp.i_a), plan.a_search.end());
    const detail::SteeringPeak sp = detail::steering_search(plan, plan, r, plan.v_grid[rp.i_v], plan.a_grid[rp.i_a]);
    EXPECT_EQ(sp.i_theta, idx[0]);
    EXPECT_NE(std::find(plan.w_search.begin(), plan.w_search.end(), sp.i_omega), plan.w_search.end());
    EXPECT_GE(sp.value, keep * std::norm(alpha) * 8 * 1000 * (1.0 - 1e-3));  // 1e-3: Step-1 a_r mismatch
  }
}

TEST(Search, OnTheFlyDopplerPathMatchesTablePath) {
  // Above 4 Mi entries of K' x N_v the Doppler phasors are generated on the fly. Two v grids with the
  // same 20 m/s points, one just above (K' N_v = 20000 * 211) and one just below (20000 * 209) the
  // budget: same winner (planted v = 500 m/s) and same P1 within 1e-11 relative.
  const Ula ula(2, 0.1, 0.2);
  const Sampling s(2.0e7, 20000);
  auto grid = [](double vmax, int n) {
    return SearchGrid(Grid(0.0, 0.0, 1), Grid(0.0, 0.0, 1), Grid(-vmax, vmax, n), Grid(0.0, 0.0, 1));
  };
  Options o = full_rate();
  o.use_fft = false;  // this grid maps onto FFT bins; force the matrix-product paths
  const detail::Plan fly(ula, s, grid(2100.0, 211), o);
  const detail::Plan table(ula, s, grid(2080.0, 209), o);
  ASSERT_EQ(fly.doppler.size(), 0);
  ASSERT_GT(table.doppler.size(), 0);
  const CMatrix x = simulate(ula, s, {Target(12.0, 0.0, 500.0, 0.0, {1.0, -0.5})}, 0.1, 3, 1);
  const detail::RadialPeak a = detail::radial_search(fly, x);
  const detail::RadialPeak b = detail::radial_search(table, x);
  EXPECT_DOUBLE_EQ(fly.v_grid[a.i_v], 500.0);
  EXPECT_DOUBLE_EQ(table.v_grid[b.i_v], 500.0);
  EXPECT_NEAR(a.value, b.value, 1e-11 * b.value);
  const double ref = direct_p1(fly, x, 0.0, 500.0, 0.0);
  EXPECT_NEAR(a.value, ref, 1e-10 * ref);
}

}  // namespace

namespace {

TEST(Search, FftStep1MatchesDirectCorrelation) {
  // Step 1 by FFT (when the v_r grid maps onto DFT bins, L = lambda / (dv dt) integer >= K') against
  // the direct matrix product: same winner, P1 within 1e-10 relative. Reference scenario: D = 25,
  // dt = 1 us, dv = 50 m/s -> L = 4000. Noisy Table-1-like data, broadside and multi-beam.
  const Ula ula(16, 0.1, 0.2);
  const Sampling s(25.0e6, 25000);
  const CMatrix x = simulate(ula, s, {Target(25.0, 0.2, 4500.0, 85.0, {0.56, 0.0}), Target(-10.0, -0.1, 2000.0, -40.0, {0.3, 0.1})},
                             1.0, 21, 2);
  for (std::optional<double> spacing : {std::optional<double>{}, std::optional<double>{10.0}}) {
    Options a;
    a.beam_spacing_deg = spacing;
    a.search_decimation = 1;  // Eq. 26 on the working data (the search stream has its own tests)
    Options b = a;
    b.use_fft = false;
    const detail::Plan pa(ula, s, SearchGrid{}, a), pb(ula, s, SearchGrid{}, b);
    ASSERT_EQ(pa.decimation, 25);
    EXPECT_EQ(pa.fft_len, 4000);
    EXPECT_EQ(pb.fft_len, 0);
    const CMatrix y = detail::decimate<double>(x, 25, 2);
    const detail::RadialPeak ra = detail::radial_search(pa, y), rb = detail::radial_search(pb, y);
    EXPECT_EQ(ra.beam, rb.beam);
    EXPECT_EQ(ra.i_a, rb.i_a);
    EXPECT_EQ(ra.i_v, rb.i_v);
    EXPECT_NEAR(ra.value, rb.value, 1e-10 * rb.value);
    const double ref = direct_p1(pa, y, pa.beam_deg[ra.beam], pa.v_grid[ra.i_v], pa.a_grid[ra.i_a]);
    EXPECT_NEAR(ra.value, ref, 1e-10 * ref);
  }
}

}  // namespace

namespace {

TEST(Search, ParabolicOffsetIsTheVertexOfThreeSamples) {
  // f(x) = c - b (x - x0)^2 sampled at -1, 0, 1 has its vertex at x0 (exact up to rounding, 1e-14);
  // the offset is 0 when the samples are not strictly concave.
  for (double x0 : {-0.5, -0.31, 0.0, 0.07, 0.49})
    for (double b : {0.1, 3.0}) {
      auto f = [&](double x) { return 10.0 - b * (x - x0) * (x - x0); };
      EXPECT_NEAR(detail::parabolic_offset(f(-1.0), f(0.0), f(1.0)), x0, 1e-14) << "x0=" << x0 << " b=" << b;
    }
  EXPECT_EQ(detail::parabolic_offset(1.0, 2.0, 9.0), 0.0);   // convex: not a peak
  EXPECT_EQ(detail::parabolic_offset(1.0, 1.0, 1.0), 0.0);   // flat: no information
  EXPECT_EQ(detail::parabolic_offset(0.0, 0.0, 0.0), 0.0);
}

TEST(Search, InterpolatedPeakImprovesOnTheGridPoint) {
  // Reference scenario, one noise-free off-grid target (13.37 deg, 3210.5 m/s; grid 0.5 deg / 50 m/s):
  // the interpolated Step-1 v_r and Step-2 sin(theta0) lie within the grid cell of the winner and closer
  // to the truth than the grid point.
  const Ula ula(16, 0.1, 0.2);
  const Sampling s(25.0e6, 25000);
  const detail::Plan plan(ula, s, SearchGrid{}, Options{});
  const Target t(13.37, 0.0, 3210.5, 0.0, {0.6, -0.8});
  const CMatrix y = detail::decimate<double>(simulate(ula, s, {t}, 0.0, 0, 2), plan.decimation, 2);
  const detail::RadialPeak rp = detail::radial_search(plan, y);
  EXPECT_EQ(plan.v_grid[rp.i_v], 3200.0);
  EXPECT_LE(std::abs(rp.v_interp - plan.v_grid[rp.i_v]), 25.0 + 1e-9);
  EXPECT_LT(std::abs(rp.v_interp - t.v_r), std::abs(plan.v_grid[rp.i_v] - t.v_r));
  const detail::SteeringPeak sp = detail::steering_search(plan, plan, y, plan.v_grid[rp.i_v], plan.a_grid[rp.i_a]);
  EXPECT_EQ(sp.i_theta, 207);  // 13.5 deg
  const double s_true = std::sin(t.theta0_deg * kDeg);
  EXPECT_LT(std::abs(sp.s_interp - s_true), std::abs(plan.s_grid[sp.i_theta] - s_true));
}

}  // namespace

namespace {

TEST(Search, RadialMapUpdateMatchesRecomputation) {
  // RadialMap keeps the Step-1 map B across SIC iterations by a truncated series per cancelled atom,
  // the first omitted term being <= kSeries = 1e-4 of the atom (stages.hpp). An atom alpha A(u)
  // contributes at most |alpha| K' to any entry of B, so after atoms alpha_1..n the map entries are off
  // by at most dB = 3 kSeries K' sum|alpha_i| (factor 3 >= e^x bounds the whole remainder, x <= 1), and
  // P1 = |B|^2 / K' by at most (2 sqrt(P1 K') dB + dB^2) / K'.
  // Sequence: the four Table-1 targets with their LS amplitudes, then an atom at the box extremes
  // (omega_e = 0.5, a_r = 100, 80 deg). After each, map.peak() must equal radial_search on the updated
  // residual: same (beam, a_r, v_r), P1 within the bound above. Reference scenario (FFT path), noise.
  constexpr double kSeries = 1e-4;
  const Ula ula(16, 0.1, 0.2);
  const Sampling s(25.0e6, 25000);
  Options o;
  o.beam_spacing_deg = 10.0;
  const detail::Plan plan(ula, s, SearchGrid{}, o);
  ASSERT_GT(plan.fft_len, 0);
  ASSERT_GT(plan.map_terms, 0);
  const std::vector<Target> truth = {Target(25.0, 0.2, 4500.0, 85.0, {0.56, 0.0}), Target(-10.0, -0.1, 2000.0, -40.0, {0.32, 0.0}),
                                     Target(-12.0, 0.15, 2500.0, 10.0, {0.32, 0.0}), Target(50.0, 0.05, 1500.0, 5.0, {0.18, 0.0})};
  CMatrix r = detail::decimate<double>(simulate(ula, s, truth, 1.0, 41, 2), plan.decimation, 2);
  detail::RadialMap map(plan, r);
  const double Kw = plan.n_work;
  double sum_alpha = 0.0;
  auto expect_same = [&](const char* what) {
    const detail::RadialPeak a = map.peak(), b = detail::radial_search(plan, r);
    const double dB = 3.0 * kSeries * Kw * sum_alpha;
    EXPECT_EQ(a.beam, b.beam) << what;
    EXPECT_EQ(a.i_a, b.i_a) << what;
    EXPECT_EQ(a.i_v, b.i_v) << what;
    EXPECT_NEAR(a.value, b.value, (2.0 * std::sqrt(b.value * Kw) * dB + dB * dB) / Kw + 1e-12 * b.value) << what;
  };
  expect_same("initial map");
  const double norm = 16.0 * Kw;
  for (const Target& t : truth) {
    const detail::Params u = {std::sin(t.theta0_deg * kDeg), t.omega_e, t.v_r, t.a_r};
    const cd alpha = detail::correlate(plan, r, u) / norm;
    detail::cancel(plan, r, u, alpha);
    map.add_atom(u, -alpha);
    sum_alpha += std::abs(alpha);
    expect_same("after cancelling a Table-1 target");
  }
  const detail::Params extreme = {std::sin(80.0 * kDeg), 0.5, -7000.0, 100.0};
  detail::cancel(plan, r, extreme, cd(-0.3, 0.4));
  map.add_atom(extreme, -cd(-0.3, 0.4));
  sum_alpha += 0.5;
  expect_same("after an atom at the box extremes");
}

}  // namespace
