// End-to-end behaviour of the estimator and the simulator: LS cancellation (Eqs. 30, 31), monotone SIC
// residuals, thread-count invariance (bit-identical), simulator statistics and reproducibility,
// complex64 input, and the paper's Table-1 scenario (SPEC section 3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <thread>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/stages.hpp"
#include "reference/direct.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using detail::Params;
using dsrsic_test::cd;
using dsrsic_test::kDeg;

// Reference array and sampling (SPEC section 3): lambda = 0.2 m, M = 16, d = lambda/2, fs = 25 MHz, K = 25000.
const Ula kRefUla(16, 0.1, 0.2);
const Sampling kRefSampling(25.0e6, 25000);

double amp(double snr_db) { return std::pow(10.0, snr_db / 20.0); }

// Table 1: (theta0 deg, omega_e 1/s, v_r m/s, a_r m/s^2, SNR dB), unit noise power.
std::vector<Target> table1() {
  return {Target(25.0, 0.2, 4500.0, 85.0, amp(-5.0)), Target(-10.0, -0.1, 2000.0, -40.0, amp(-10.0)),
          Target(-12.0, 0.15, 2500.0, 10.0, amp(-10.0)), Target(50.0, 0.05, 1500.0, 5.0, amp(-15.0))};
}

// Small scenario for the expensive paths (direct 4-D search).
using dsrsic_test::kSmallSampling;
using dsrsic_test::kSmallUla;
using dsrsic_test::small_grid;

// ---------------------------------------------------------------------------------------------------
// Step 3: LS projection and cancellation
// ---------------------------------------------------------------------------------------------------

TEST(Estimator, CancelIsAnOrthogonalProjection) {
  // After R <- R - alpha A(u) with alpha = <A, R>/(M K'): <A(u), R> ~ 0 (relative 1e-12 of the value
  // before), and ||R||^2 drops by exactly |<A, R>|^2 / (M K') (relative 1e-9 of the drop). Decimated
  // working axis (D = 5) and an off-target u (the projection property holds for any u).
  Options o;
  o.decimation = 5;
  const detail::Plan plan(kSmallUla, kSmallSampling, small_grid(), o);
  CMatrix r = detail::decimate<double>(
      simulate(kSmallUla, kSmallSampling, {Target(7.3, 0.2, 1234.5, 37.0, {2.0, -1.0})}, 1.0, 17, 1), 5, 1);
  const double norm = 8.0 * 200.0;
  for (const Params& u : {Params{std::sin(7.3 * kDeg), 0.2, 1234.5, 37.0}, Params{std::sin(5.0 * kDeg), 0.0, 1000.0, 0.0}}) {
    const double e0 = detail::energy(r, 2);
    EXPECT_NEAR(e0, dsrsic_test::energy(r), 1e-12 * e0);
    const cd c = detail::correlate(plan, r, u);
    const double e1 = detail::cancel(plan, r, u, c / norm);
    EXPECT_LE(std::abs(detail::correlate(plan, r, u)), 1e-12 * std::abs(c));
    EXPECT_NEAR(e0 - e1, std::norm(c) / norm, 1e-9 * std::norm(c) / norm);
    EXPECT_NEAR(e1, dsrsic_test::energy(r), 1e-12 * e1);  // returned energy is ||R||^2 after the update
  }
}

TEST(Estimator, SicResidualEnergyIsNonIncreasing) {
  // Five noisy targets (reference array, default grid): the per-target SIC residual energies never
  // increase, start below the input energy, and backfitting does not increase the final residual.
  // Slack: 1e-12 relative (rounding of the energy sums). Without backfitting, each drop equals the
  // target's peak J / D (relative 1e-9).
  const std::vector<Target> targets = {Target(30.0, 0.1, 3000.0, 20.0, amp(0.0)), Target(-40.0, 0.0, -2500.0, 0.0, amp(-5.0)),
                                       Target(5.0, -0.2, 600.0, -50.0, amp(-8.0)), Target(-70.0, 0.3, 7000.0, 90.0, amp(-3.0)),
                                       Target(65.0, 0.0, -6000.0, 0.0, amp(-10.0))};
  const CMatrix x = simulate(kRefUla, kRefSampling, targets, 1.0, 5, 2);
  std::vector<Result> results;
  for (int cycles : {0, 2}) {
    Options o;
    o.beam_spacing_deg = 10.0;
    o.backfit_cycles = cycles;
    results.push_back(Estimator(kRefUla, kRefSampling, SearchGrid{}, o).estimate(x, 5));
    const Result& res = results.back();
    ASSERT_EQ(res.targets.size(), 5u);
    double prev = res.input_energy;
    for (const TargetEstimate& t : res.targets) {
      EXPECT_LE(t.residual_energy, prev * (1.0 + 1e-12));
      if (cycles == 0) {
        EXPECT_NEAR(prev - t.residual_energy, t.peak / res.decimation, 1e-9 * t.peak / res.decimation);
      }
      prev = t.residual_energy;
    }
    EXPECT_LE(res.residual_energy, res.targets.back().residual_energy * (1.0 + 1e-12));
    if (cycles == 0) {
      EXPECT_EQ(res.residual_energy, res.targets.back().residual_energy);
    }
  }
  // docs/algorithm.md section 4: a target's residual_energy is the one of the SIC pass (whose refinement
  // stops at the looser 1e-2 tolerance when backfitting follows: nearly the same energy, 1e-6 relative),
  // the coarse peaks are the same, and the final residual after backfitting is not larger.
  for (std::size_t p = 0; p < 5; ++p) {
    EXPECT_NEAR(results[1].targets[p].residual_energy, results[0].targets[p].residual_energy,
                1e-6 * results[0].targets[p].residual_energy) << "target " << p;
    EXPECT_EQ(results[1].targets[p].grid_index, results[0].targets[p].grid_index) << "target " << p;
    EXPECT_GE(results[1].targets[p].refine_iterations, results[0].targets[p].refine_iterations) << "target " << p;
  }
  EXPECT_LE(results[1].residual_energy, results[0].residual_energy * (1.0 + 1e-12));
}

using dsrsic_test::expect_identical;

TEST(Estimator, ConcurrentEstimateCallsAreSafeAndIdentical) {
  // estimate() is const and thread-safe (estimator.hpp): two std::threads sharing one Estimator give
  // the same bits as a serial call; with n_threads = 2 each call runs its own team (docs/algorithm.md
  // section 7).
  const CMatrix x1 = simulate(kRefUla, kRefSampling, table1(), 1.0, 31, 2);
  const CMatrix x2 = simulate(kRefUla, kRefSampling, table1(), 1.0, 32, 2);
  for (int threads : {1, 2}) {
    Options o;
    o.beam_spacing_deg = 10.0;
    o.n_threads = threads;
    const Estimator est(kRefUla, kRefSampling, SearchGrid{}, o);
    const Result s1 = est.estimate(x1, 4), s2 = est.estimate(x2, 4);
    Result c1, c2;
    std::thread t1([&] { c1 = est.estimate(x1, 4); });
    std::thread t2([&] { c2 = est.estimate(x2, 4); });
    t1.join();
    t2.join();
    expect_identical(c1, s1);
    expect_identical(c2, s2);
  }
}

TEST(Estimator, WorkingDataKeptBetweenCallsOfDifferentShapes) {
  // Each thread keeps its working data (M x K') for its next CPI (estimator.cpp, estimate_one): calls that
  // alternate between two estimators of different shapes, and a time-major call in between, give the bits
  // of the first calls again.
  const CMatrix big = simulate(kRefUla, kRefSampling, table1(), 1.0, 41, 1);
  const CMatrix small = simulate(kSmallUla, kSmallSampling, {Target(10.0, 0.05, 1500.0, 3.0, cd(2.0, 1.0))}, 0.5, 42, 1);
  Options o;
  o.beam_spacing_deg = 10.0;
  const Estimator a(kRefUla, kRefSampling, SearchGrid{}, o);
  const Estimator b(kSmallUla, kSmallSampling, small_grid(), Options{});
  const Result a1 = a.estimate(big, 4), b1 = b.estimate(small, 1);
  const Result a2 = a.estimate(big, 4);
  const Eigen::MatrixXcd small_tm = small;  // column-major: the time-major storage of the same CPI
  const Result b2 = b.estimate_time_major(TimeMajor<cdouble>(small_tm), 1);
  const Result b3 = b.estimate(small, 1);
  expect_identical(a2, a1);
  expect_identical(b2, b1);
  expect_identical(b3, b1);
}

// ---------------------------------------------------------------------------------------------------
// Thread-count invariance: bit-identical results (dsrsic_test::expect_identical, EXPECT_EQ on doubles)
// ---------------------------------------------------------------------------------------------------

// With threads > 1 the team's members are taken as near (whatever this machine measures), so that every
// working-data loop is cut into pieces.
Result run_threads(const Ula& ula, const Sampling& s, const SearchGrid& g, Options o, const CMatrix& x, int n,
                   int threads) {
  o.n_threads = threads;
  const dsrsic::detail::ScopedTeamLocality near(dsrsic::detail::TeamLocality::Near);
  return Estimator(ula, s, g, o).estimate(x, n);
}

TEST(Estimator, TeamLocalityDoesNotChangeResults) {
  // near members cut every loop into pieces, far ones only the front end and the CRB pairs, and the
  // default measures it per CPI: the same bits in every case, and as on one thread
  const CMatrix x = simulate(kRefUla, kRefSampling, table1(), 1.0, 11, 2);
  Options o;
  o.n_threads = 2;
  const Estimator est(kRefUla, kRefSampling, SearchGrid{}, o);
  const Result measured = est.estimate(x, 4);
  Result near, far;
  {
    const dsrsic::detail::ScopedTeamLocality scope(dsrsic::detail::TeamLocality::Near);
    near = est.estimate(x, 4);
  }
  {
    const dsrsic::detail::ScopedTeamLocality scope(dsrsic::detail::TeamLocality::Far);
    far = est.estimate(x, 4);
  }
  expect_identical(near, far);
  expect_identical(near, measured);
  expect_identical(near, run_threads(kRefUla, kRefSampling, SearchGrid{}, Options{}, x, 4, 1));
}

TEST(Estimator, ThreadCountInvarianceDecomposedBroadside) {
  const CMatrix x = simulate(kRefUla, kRefSampling, table1(), 1.0, 7, 2);
  Options o;
  expect_identical(run_threads(kRefUla, kRefSampling, SearchGrid{}, o, x, 4, 1),
                   run_threads(kRefUla, kRefSampling, SearchGrid{}, o, x, 4, 2));
  // Step 1 by the Doppler table (FFT off) and with every a_r / omega_e point searched.
  o.use_fft = false;
  o.max_thinning_loss_db = 0.0;
  expect_identical(run_threads(kRefUla, kRefSampling, SearchGrid{}, o, x, 4, 1),
                   run_threads(kRefUla, kRefSampling, SearchGrid{}, o, x, 4, 3));
}

TEST(Estimator, ThreadCountInvarianceDecomposedMultiBeam) {
  const CMatrix x = simulate(kRefUla, kRefSampling, table1(), 1.0, 8, 2);
  Options o;
  o.beam_spacing_deg = 10.0;
  expect_identical(run_threads(kRefUla, kRefSampling, SearchGrid{}, o, x, 4, 1),
                   run_threads(kRefUla, kRefSampling, SearchGrid{}, o, x, 4, 2));
  // The default above runs Step 1 by FFT (L = 4000). Full-rate path too, with the FFT off: on-the-fly
  // Doppler phasors since K N_v = 25000 * 201 > 4 Mi; a smaller grid keeps it cheap.
  Options f = o;
  f.decimation = 1;
  f.use_fft = false;
  f.search_decimation = 1;  // Step 1 on the 25000 full-rate samples themselves
  const SearchGrid g(Grid(-90.0, 90.0, 181), Grid(-0.5, 0.5, 3), Grid(1000.0, 5000.0, 201), Grid(0.0, 0.0, 1));
  ASSERT_EQ(detail::Plan(kRefUla, kRefSampling, g, f).doppler.size(), 0);
  expect_identical(run_threads(kRefUla, kRefSampling, g, f, x, 2, 1), run_threads(kRefUla, kRefSampling, g, f, x, 2, 2));
}

TEST(Estimator, ThreadCountInvarianceDirect4D) {
  const std::vector<Target> t = {Target(7.3, 0.1, 1040.0, 30.0, {1.0, 0.0}), Target(-11.0, 0.0, -600.0, 0.0, {0.5, 0.5})};
  const CMatrix x = simulate(kSmallUla, kSmallSampling, t, 1.0, 9, 1);
  Options o;
  o.search = Search::Direct4D;
  expect_identical(run_threads(kSmallUla, kSmallSampling, small_grid(), o, x, 2, 1),
                   run_threads(kSmallUla, kSmallSampling, small_grid(), o, x, 2, 2));
  // Refinement off as well (reported parameters are the grid points).
  o.refine = false;
  const Result a = run_threads(kSmallUla, kSmallSampling, small_grid(), o, x, 2, 1);
  expect_identical(a, run_threads(kSmallUla, kSmallSampling, small_grid(), o, x, 2, 2));
  EXPECT_EQ(a.status, RefineStatus::NotRefined);
}

TEST(Estimator, BatchEqualsOneByOneCalls) {
  // estimate_batch over a C-contiguous (B, M, K) batch viewed as (B*M, K): results bit-identical to B
  // calls of estimate(), for n_threads 1 and 2, complex128 and complex64; a bad CPI is named.
  const int B = 3;
  CMatrix xb(B * 16, 25000);
  for (int b = 0; b < B; ++b) xb.middleRows(b * 16, 16) = simulate(kRefUla, kRefSampling, table1(), 1.0, 50 + b, 2);
  const CMatrixF xf = xb.cast<cfloat>();
  for (int threads : {1, 2}) {
    Options o;
    o.beam_spacing_deg = 10.0;
    o.n_threads = threads;
    const Estimator est(kRefUla, kRefSampling, SearchGrid{}, o);
    const std::vector<Result> rb = est.estimate_batch(xb, 4);
    const std::vector<Result> rf = est.estimate_batch(xf, 4);
    ASSERT_EQ(rb.size(), static_cast<std::size_t>(B));
    ASSERT_EQ(rf.size(), static_cast<std::size_t>(B));
    for (int b = 0; b < B; ++b) {
      expect_identical(rb[b], est.estimate(CMatrix(xb.middleRows(b * 16, 16)), 4));
      expect_identical(rf[b], est.estimate(CMatrixF(xf.middleRows(b * 16, 16)), 4));
    }
  }
  const Estimator est(kRefUla, kRefSampling);
  EXPECT_TRUE(est.estimate_batch(CMatrix(0, 25000), 1).empty());
  EXPECT_THROW(est.estimate_batch(CMatrix(CMatrix::Zero(17, 25000)), 1), std::invalid_argument);  // not B*M rows
  CMatrix bad = xb;
  bad(2 * 16 + 5, 123) = {std::nan(""), 0.0};
  try {
    est.estimate_batch(bad, 1);
    ADD_FAILURE() << "no exception for a NaN in CPI 2";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("X[2]"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------------
// Simulator
// ---------------------------------------------------------------------------------------------------

TEST(Simulate, ThreadCountInvariantAndSeedReproducible) {
  const std::vector<Target> t = table1();
  const CMatrix a = simulate(kRefUla, kRefSampling, t, 1.0, 123, 1);
  const CMatrix b = simulate(kRefUla, kRefSampling, t, 1.0, 123, 2);
  const CMatrix c = simulate(kRefUla, kRefSampling, t, 1.0, 123, 0);
  const CMatrix d = simulate(kRefUla, kRefSampling, t, 1.0, 124, 2);
  EXPECT_TRUE(a == b) << "n_threads 1 vs 2 differ";
  EXPECT_TRUE(a == c) << "n_threads 1 vs default differ";
  EXPECT_TRUE(a == simulate(kRefUla, kRefSampling, t, 1.0, 123, 1)) << "same seed not reproducible";
  // A different seed changes every sample of the noise.
  EXPECT_GT((a - d).cwiseAbs().minCoeff(), 0.0);
  // Sensors draw from distinct streams: rows of pure noise differ.
  const CMatrix n = simulate(kRefUla, Sampling(1.0, 64), {}, 1.0, 123, 1);
  for (int m = 1; m < 16; ++m) EXPECT_FALSE(n.row(m) == n.row(0)) << "row " << m;
}

TEST(Simulate, NoiseStatistics) {
  // 1e6 samples (M = 10, K = 1e5), sigma^2 = 2.5. Estimates and their standard deviations:
  //   E|n|^2 = sigma^2            sample variance, std sigma^2/1e3        -> within 2%
  //   E Re^2 = E Im^2 = sigma^2/2  std ~ 0.7e-3 sigma^2                   -> within 2%
  //   E n = 0                      std sigma/1e3                          -> |mean| <= 5e-3 sigma
  //   E n^2 = 0 (circularity)      std sigma^2/1e3                        -> |.| <= 1e-2 sigma^2
  //   lag-1 and cross-sensor correlation = 0 (std <= 3.2e-3 sigma^2)      -> |.| <= 2e-2 sigma^2
  const double s2 = 2.5;
  const CMatrix n = simulate(Ula(10, 0.1, 0.2), Sampling(1.0e6, 100000), {}, s2, 99, 2);
  const double N = static_cast<double>(n.size());
  cd mean = 0.0, pseudo = 0.0;
  double p = 0.0, pre = 0.0, pim = 0.0;
  for (Eigen::Index m = 0; m < n.rows(); ++m)
    for (Eigen::Index k = 0; k < n.cols(); ++k) {
      const cd v = n(m, k);
      mean += v;
      pseudo += v * v;
      p += std::norm(v);
      pre += v.real() * v.real();
      pim += v.imag() * v.imag();
    }
  mean /= N;
  pseudo /= N;
  const double var = p / N - std::norm(mean);
  EXPECT_NEAR(var, s2, 0.02 * s2);
  EXPECT_NEAR(pre / N, s2 / 2, 0.02 * s2 / 2);
  EXPECT_NEAR(pim / N, s2 / 2, 0.02 * s2 / 2);
  EXPECT_LE(std::abs(mean), 5e-3 * std::sqrt(s2));
  EXPECT_LE(std::abs(pseudo), 1e-2 * s2);
  cd lag1 = 0.0, cross = 0.0;
  for (Eigen::Index k = 0; k + 1 < n.cols(); ++k) lag1 += n(3, k + 1) * std::conj(n(3, k));
  for (Eigen::Index k = 0; k < n.cols(); ++k) cross += n(4, k) * std::conj(n(5, k));
  EXPECT_LE(std::abs(lag1) / (n.cols() - 1), 2e-2 * s2);
  EXPECT_LE(std::abs(cross) / n.cols(), 2e-2 * s2);
}

TEST(Simulate, NoiseFreeIsSumOfScaledAtoms) {
  // X = sum_p alpha_p A(u_p) exactly up to rounding: 1e-12 * sum |alpha_p| per entry.
  const std::vector<Target> t = table1();
  const Sampling s(25.0e6, 5001);
  const CMatrix x = simulate(kRefUla, s, t, 0.0, 1, 2);
  CMatrix ref = CMatrix::Zero(16, 5001);
  double scale = 0.0;
  for (const Target& tg : t) {
    ref += tg.amplitude * full_atom(kRefUla, s, tg.theta0_deg, tg.omega_e, tg.v_r, tg.a_r);
    scale += std::abs(tg.amplitude);
  }
  EXPECT_LE((x - ref).cwiseAbs().maxCoeff(), 1e-12 * scale);
  // Independent closed form for one target.
  const Target& t0 = t[0];
  const CMatrix a0 = dsrsic_test::atom(16, kRefUla.wavenumber(), 0.1, dsrsic_test::full_times(s.fs, 5001),
                                       std::sin(t0.theta0_deg * kDeg), t0.omega_e, t0.v_r, t0.a_r);
  const CMatrix x0 = simulate(kRefUla, s, {t0}, 0.0, 1, 1);
  EXPECT_LE((x0 - t0.amplitude * a0).cwiseAbs().maxCoeff(), 1e-12 * std::abs(t0.amplitude));
}

TEST(Simulate, RejectsBadArguments) {
  EXPECT_THROW(simulate(kSmallUla, kSmallSampling, {}, -1.0, 0), std::invalid_argument);
  EXPECT_THROW(simulate(kSmallUla, kSmallSampling, {}, std::nan(""), 0), std::invalid_argument);
  EXPECT_THROW(simulate(kSmallUla, kSmallSampling, {}, 1.0, 0, -1), std::invalid_argument);
  Target bad;
  bad.theta0_deg = 95.0;  // aggregate edit bypasses the constructor check
  EXPECT_THROW(simulate(kSmallUla, kSmallSampling, {bad}, 1.0, 0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------------
// complex64 input
// ---------------------------------------------------------------------------------------------------

TEST(Estimator, Complex64InputMatchesComplex128) {
  // The float path decimates straight into double: float rounding (~6e-8 relative) is far below the
  // noise, so the coarse indices must be identical and the refined estimates agree within 1e-4 deg,
  // 1e-3 m/s and 1e-5 relative amplitude.
  const CMatrix x = simulate(kRefUla, kRefSampling, table1(), 1.0, 11, 2);
  const CMatrixF xf = x.cast<cfloat>();
  Options o;
  o.beam_spacing_deg = 10.0;
  const Estimator est(kRefUla, kRefSampling, SearchGrid{}, o);
  const Result a = est.estimate(x, 4);
  const Result b = est.estimate(xf, 4);
  ASSERT_EQ(a.targets.size(), b.targets.size());
  for (std::size_t p = 0; p < a.targets.size(); ++p) {
    EXPECT_EQ(a.targets[p].grid_index, b.targets[p].grid_index) << "target " << p;
    EXPECT_EQ(a.targets[p].beam_theta_deg, b.targets[p].beam_theta_deg) << "target " << p;
    EXPECT_NEAR(a.targets[p].theta0_deg, b.targets[p].theta0_deg, 1e-4) << "target " << p;
    EXPECT_NEAR(a.targets[p].v_r, b.targets[p].v_r, 1e-3) << "target " << p;
    EXPECT_LE(std::abs(a.targets[p].amplitude - b.targets[p].amplitude), 1e-5 * std::abs(a.targets[p].amplitude));
  }
  EXPECT_NEAR(a.input_energy, b.input_energy, 1e-6 * a.input_energy);
}

// ---------------------------------------------------------------------------------------------------
// Accuracy
// ---------------------------------------------------------------------------------------------------

TEST(Estimator, SingleNoiseFreeTargetIsRecoveredExactly) {
  // Reference scenario with automatic decimation D = 25: one noise-free off-grid target. The block-sum
  // model is exact up to the Dirichlet taper (~1e-8 relative here), so theta0 within 1e-6 deg, v_r within
  // 1e-4 m/s, omega_e 1e-3 /s, a_r 1 m/s^2 (weakly observable) and the full-rate amplitude within 1e-6
  // relative. Without refinement the coarse grid point is reported.
  const Target t(13.37, 0.1, 3210.5, 20.0, {0.6, -0.8});
  const CMatrix x = simulate(kRefUla, kRefSampling, {t}, 0.0, 0, 2);
  const Estimator est(kRefUla, kRefSampling);
  ASSERT_EQ(est.decimation(), 25);
  const Result r = est.estimate(x, 1);
  ASSERT_EQ(r.targets.size(), 1u);
  const TargetEstimate& e = r.targets[0];
  EXPECT_EQ(r.status, RefineStatus::Converged);
  EXPECT_NEAR(e.theta0_deg, t.theta0_deg, 1e-6);
  EXPECT_NEAR(e.v_r, t.v_r, 1e-4);
  EXPECT_NEAR(e.omega_e, t.omega_e, 1e-3);
  EXPECT_NEAR(e.a_r, t.a_r, 1.0);
  EXPECT_LE(std::abs(e.amplitude - t.amplitude), 1e-6 * std::abs(t.amplitude));
  // Coarse indices: nearest grid points theta 13.5 deg (index 207), v 3200 (index 224).
  EXPECT_EQ(e.grid_index[0], 207);
  EXPECT_EQ(e.grid_index[2], 224);
  EXPECT_EQ(e.beam_theta_deg, 0.0);  // broadside sum
  // Almost everything is cancelled: residual < 1e-10 of the input (working units).
  EXPECT_LE(r.residual_energy, 1e-10 * r.input_energy);

  Options off;
  off.refine = false;
  const Result c = Estimator(kRefUla, kRefSampling, SearchGrid{}, off).estimate(x, 1);
  const SearchGrid g;
  const TargetEstimate& ce = c.targets[0];
  EXPECT_EQ(c.status, RefineStatus::NotRefined);
  EXPECT_EQ(ce.refine_status, RefineStatus::NotRefined);
  EXPECT_EQ(ce.refine_iterations, 0);
  EXPECT_NEAR(ce.theta0_deg, g.theta0_deg.point(ce.grid_index[0]), 1e-12);
  EXPECT_EQ(ce.omega_e, g.omega_e.point(ce.grid_index[1]));
  EXPECT_EQ(ce.v_r, g.v_r.point(ce.grid_index[2]));
  EXPECT_EQ(ce.a_r, g.a_r.point(ce.grid_index[3]));
}

TEST(Estimator, ZeroInputGivesFiniteZeroEstimates) {
  const Estimator est(kSmallUla, kSmallSampling, small_grid());
  const Result r = est.estimate(CMatrix(CMatrix::Zero(8, 1000)), 2);
  ASSERT_EQ(r.targets.size(), 2u);
  for (const TargetEstimate& t : r.targets) {
    EXPECT_TRUE(std::isfinite(t.theta0_deg) && std::isfinite(t.v_r) && std::isfinite(t.omega_e) && std::isfinite(t.a_r));
    EXPECT_EQ(t.amplitude, cd(0.0, 0.0));
    EXPECT_EQ(t.residual_energy, 0.0);
  }
  EXPECT_EQ(r.input_energy, 0.0);
  EXPECT_EQ(r.residual_energy, 0.0);
}

// Each truth is matched to the estimate closest in (theta0 / 1 deg, v_r / 100 m/s); the assignment
// must be one-to-one.
std::vector<const TargetEstimate*> match(const std::vector<Target>& truth, const Result& r) {
  std::vector<const TargetEstimate*> out;
  for (const Target& t : truth) {
    const TargetEstimate* best = nullptr;
    double best_d = 1e300;
    for (const TargetEstimate& e : r.targets) {
      const double d = std::hypot(e.theta0_deg - t.theta0_deg, (e.v_r - t.v_r) / 100.0);
      if (d < best_d) {
        best_d = d;
        best = &e;
      }
    }
    out.push_back(best);
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = i + 1; j < out.size(); ++j) EXPECT_NE(out[i], out[j]) << "truths " << i << ", " << j;
  return out;
}

Result expect_table1(const CMatrix& x, double theta_tol, double v_tol, double amp_tol) {
  Options o;
  o.beam_spacing_deg = 10.0;  // refine + backfitting with their defaults
  const Result r = Estimator(kRefUla, kRefSampling, SearchGrid{}, o).estimate(x, 4);
  EXPECT_EQ(r.targets.size(), 4u);
  if (r.targets.size() != 4u) return r;
  EXPECT_EQ(r.decimation, 25);
  EXPECT_EQ(r.status, RefineStatus::Converged);
  const std::vector<Target> truth = table1();
  const std::vector<const TargetEstimate*> m = match(truth, r);
  for (std::size_t p = 0; p < truth.size(); ++p) {
    EXPECT_NEAR(m[p]->theta0_deg, truth[p].theta0_deg, theta_tol) << "Table-1 target " << p;
    EXPECT_NEAR(m[p]->v_r, truth[p].v_r, v_tol) << "Table-1 target " << p;
    EXPECT_LE(std::abs(m[p]->amplitude - truth[p].amplitude), amp_tol * std::abs(truth[p].amplitude))
        << "Table-1 target " << p;
    EXPECT_LE(m[p]->refine_iterations, (1 + o.backfit_cycles) * o.max_refine_iterations);
  }
  return r;
}

TEST(Estimator, Table1NoiseFree) {
  // All four within 0.05 deg and 1 m/s, complex amplitude within 1% (refine + backfitting defaults;
  // measured with one backfit cycle: 8e-4 deg, 0.04 m/s, 1.9e-3 relative amplitude on the -10 deg target,
  // whose -12 deg neighbour is the last bias left).
  const CMatrix x = simulate(kRefUla, kRefSampling, table1(), 0.0, 0, 2);
  const Result r = expect_table1(x, 0.05, 1.0, 1e-2);
  EXPECT_LE(r.residual_energy, 1e-6 * r.input_energy);  // noise-free: almost everything is explained
  // Without backfitting the -10 / -12 deg pair biases each other by ~0.2 deg (docs/algorithm.md
  // section 4): the -10 deg target must then miss 0.05 deg, so backfitting is what the first check needs.
  Options nb;
  nb.beam_spacing_deg = 10.0;
  nb.backfit_cycles = 0;
  const Result rn = Estimator(kRefUla, kRefSampling, SearchGrid{}, nb).estimate(x, 4);
  ASSERT_EQ(rn.targets.size(), 4u);
  EXPECT_GT(std::abs(match(table1(), rn)[1]->theta0_deg - (-10.0)), 0.05);
}

TEST(Estimator, Table1Noisy) {
  // Unit noise power (SNRs as in Table 1), seed 2025: within 0.2 deg and 10 m/s, amplitude within 10%.
  expect_table1(simulate(kRefUla, kRefSampling, table1(), 1.0, 2025, 2), 0.2, 10.0, 0.1);
}

}  // namespace
