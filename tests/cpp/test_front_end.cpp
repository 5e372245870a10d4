// Block-sum decimation front end (docs/algorithm.md section 2): detail::decimate against a plain loop,
// the Dirichlet-gain model of a decimated tone / atom, and the automatic choice of D
// (dsrsic::decimation_factor and the Estimator's plan).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/stages.hpp"
#include "reference/direct.hpp"

namespace {

using namespace dsrsic;
using dsrsic_test::cd;
using dsrsic_test::kPi;

CMatrixF random_float(int rows, int cols, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  CMatrixF x(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) x(r, c) = cfloat(u(gen), u(gen));
  return x;
}

// Plain loop and library sum the same terms in the same order, in double: the only allowed difference
// is rounding, bounded here by 1e-14 * sum |x| per output sample.
template <class Mat>
void expect_block_sums(const Mat& x, const CMatrix& y, int D) {
  const CMatrix ref = dsrsic_test::block_sum(x, D);
  ASSERT_EQ(y.rows(), ref.rows());
  ASSERT_EQ(y.cols(), ref.cols());
  for (Eigen::Index m = 0; m < y.rows(); ++m)
    for (Eigen::Index j = 0; j < y.cols(); ++j) {
      double scale = 0.0;
      for (int r = 0; r < D; ++r) scale += std::abs(cd(x(m, j * D + r)));
      ASSERT_LE(std::abs(y(m, j) - ref(m, j)), 1e-14 * scale) << "m=" << m << " j=" << j << " D=" << D;
    }
}

TEST(FrontEnd, DecimateDoubleMatchesDirectLoop) {
  const CMatrix x = dsrsic_test::gaussian(3, 250, 1.0, 42);
  for (int D : {1, 5, 25})
    for (int threads : {1, 2}) {
      const CMatrix y = detail::decimate<double>(x, D, threads);
      EXPECT_EQ(y.cols(), 250 / D);
      expect_block_sums(x, y, D);
    }
  // D = 1 is the identity.
  EXPECT_EQ(detail::decimate<double>(x, 1, 1), x);
}

TEST(FrontEnd, DecimateFloatMatchesDirectLoop) {
  const CMatrixF x = random_float(3, 250, 43);
  for (int D : {1, 5, 25}) {
    const CMatrix y = detail::decimate<float>(x, D, 2);
    EXPECT_EQ(y.cols(), 250 / D);
    expect_block_sums(x, y, D);
  }
}

// The front end streams rows in groups of four (a full group, a partial last group) and, inside a team, cuts
// each group into ranges of blocks: every row count and every cut gives the same bits as the same rows
// decimated alone, one at a time, outside a team (members forced near, so that the team cuts its loop).
TEST(FrontEnd, DecimateRowGroupsAndTeamPiecesGiveTheSameBits) {
  const detail::ScopedTeamLocality near(detail::TeamLocality::Near);
  for (int M : {1, 2, 4, 5, 7, 9, 16})
    for (int D : {1, 5, 25}) {
      const CMatrix x = dsrsic_test::gaussian(M, 250 * 3, 1.0, 50 + M);
      const CMatrixF xf = random_float(M, 250 * 3, 60 + M);
      const CMatrix y1 = detail::decimate<double>(x, D, 1);
      const CMatrix yf1 = detail::decimate<float>(xf, D, 1);
      expect_block_sums(x, y1, D);
      expect_block_sums(xf, yf1, D);
      for (int m = 0; m < M; ++m) {  // each row alone: no row group around it
        const CMatrix row = x.row(m);
        const CMatrixF rowf = xf.row(m);
        EXPECT_EQ(CMatrix(detail::decimate<double>(row, D, 1)), CMatrix(y1.row(m))) << "M=" << M << " m=" << m;
        EXPECT_EQ(CMatrix(detail::decimate<float>(rowf, D, 1)), CMatrix(yf1.row(m))) << "M=" << M << " m=" << m;
      }
      for (int threads : {2, 3}) {
        CMatrix y2, yf2;
        detail::run_team(threads, [&] {
          y2 = detail::decimate<double>(x, D, threads);
          yf2 = detail::decimate<float>(xf, D, threads);
          return 0;
        });
        EXPECT_EQ(y2, y1) << "M=" << M << " D=" << D << " threads=" << threads;
        EXPECT_EQ(yf2, yf1) << "M=" << M << " D=" << D << " threads=" << threads;
      }
    }
}

TEST(FrontEnd, DecimateHonoursOuterStride) {
  // A (3, 250) block of a wider row-major matrix: the Ref binds without a copy, rows 300 apart.
  const CMatrix wide = dsrsic_test::gaussian(4, 300, 1.0, 44);
  const Eigen::Ref<const CMatrix> view = wide.block(1, 0, 3, 250);
  ASSERT_EQ(view.outerStride(), 300);
  const CMatrix y = detail::decimate<double>(view, 5, 2);
  expect_block_sums(CMatrix(wide.block(1, 0, 3, 250)), y, 5);
}

TEST(FrontEnd, ToneBlockSumIsDirichletGainAtBlockCentre) {
  // x[k] = exp(j (2 pi f k / fs + phi0)) summed over blocks of D equals
  // D G_D(f) exp(j (2 pi f t_j fs + phi0)) at the block centre t_j = (j D + (D-1)/2) / fs.
  // Tolerance 1e-9 relative to D (phases reach 2 pi 3e5 * 1e-3 ~ 2e3 rad).
  const double fs = 25.0e6;
  const int K = 25000;
  const double phi0 = 0.4;
  for (int D : {1, 5, 25})
    for (double f : {0.0, 1234.5, -40.0e3, 40004.25, 3.0e5, -1.1e6}) {
      CMatrix x(1, K);
      for (int k = 0; k < K; ++k) x(0, k) = std::polar(1.0, 2.0 * kPi * f * k / fs + phi0);
      const CMatrix y = detail::decimate<double>(x, D, 1);
      const double g = dsrsic_test::dirichlet(f, D, fs);
      const std::vector<double> tj = dsrsic_test::work_times(fs, K, D);
      double err = 0.0;
      for (int j = 0; j < K / D; ++j)
        err = std::max(err, std::abs(y(0, j) - D * g * std::polar(1.0, 2.0 * kPi * f * tj[j] + phi0)));
      EXPECT_LE(err, 1e-9 * D) << "D=" << D << " f=" << f << " G=" << g;
    }
}

TEST(FrontEnd, DecimatedAtomIsScaledAtomAtBlockCentres) {
  // Every atom of the box maps to D G_D(f) A(u) at t_j with f = -(v_r + a_r t + m d omega_e) / lambda
  // its instantaneous frequency (docs/algorithm.md section 2); the a_r chirp curvature inside a block
  // leaves a relative error ~ k0 a_r D^2 / (24 fs^2) ~ 1e-10 here. Tolerance 1e-8 relative to D.
  const Ula ula(16, 0.1, 0.2);
  const Sampling s(25.0e6, 25000);
  const int D = 25;
  const double th = 25.0, w = 0.5, v = -8000.0, a = 100.0;
  const CMatrix x = full_atom(ula, s, th, w, v, a);
  const CMatrix y = detail::decimate<double>(x, D, 2);
  const std::vector<double> tj = dsrsic_test::work_times(s.fs, s.n_snapshots, D);
  const CMatrix A = dsrsic_test::atom(16, ula.wavenumber(), ula.spacing, tj, std::sin(th * dsrsic_test::kDeg),
                                      w, v, a);
  double err = 0.0;
  for (int m = 0; m < 16; ++m)
    for (int j = 0; j < s.n_snapshots / D; ++j) {
      const double f = -(v + a * tj[j] + m * ula.spacing * w) / ula.wavelength;
      err = std::max(err, std::abs(y(m, j) - D * dsrsic_test::dirichlet(f, D, s.fs) * A(m, j)));
    }
  EXPECT_LE(err, 1e-8 * D);
}

// f_max of docs/algorithm.md section 2.
double f_max(const Ula& ula, const Sampling& s, const SearchGrid& g) {
  auto mx = [](const Grid& gr) { return std::max(std::abs(gr.lo), std::abs(gr.hi)); };
  return (mx(g.v_r) + mx(g.a_r) * (s.n_snapshots - 1) / s.fs +
          (ula.n_sensors - 1) * ula.spacing * mx(g.omega_e)) /
         ula.wavelength;
}

double loss_db(double f, int D, double fs) { return -20.0 * std::log10(dsrsic_test::dirichlet(f, D, fs)); }

TEST(FrontEnd, ReferenceScenarioDecimatesBy25) {
  const Ula ula(16, 0.1, 0.2);
  const Sampling s(25.0e6, 25000);
  const SearchGrid g;
  EXPECT_NEAR(f_max(ula, s, g), 40.0e3, 10.0);  // "40.0 kHz" (docs): 40004.25 Hz, within 10 Hz
  EXPECT_EQ(decimation_factor(ula, s, g, 0.05), 25);
  EXPECT_EQ(Estimator(ula, s, g, Options{}).decimation(), 25);
  // Loss at f_max for D = 25: 0.023 dB (docs), within 1e-3 dB; bound 0.05 dB <=> G >= 10^(-0.05/20).
  const double fm = f_max(ula, s, g);
  EXPECT_NEAR(loss_db(fm, 25, s.fs), 0.023, 1e-3);
  EXPECT_GE(dsrsic_test::dirichlet(fm, 25, s.fs), std::pow(10.0, -0.05 / 20.0));
  // The next divisor of 25000 (40) already exceeds the bound: 25 is the largest admissible one.
  EXPECT_GT(loss_db(fm, 40, s.fs), 0.05);
}

TEST(FrontEnd, PrimeSnapshotCountGivesNoDecimation) {
  const Ula ula(16, 0.1, 0.2);
  const SearchGrid g;
  EXPECT_EQ(decimation_factor(ula, Sampling(25.0e6, 24989), g, 0.05), 1);  // 24989 is prime
  EXPECT_EQ(decimation_factor(ula, Sampling(1.0e6, 997), g, 3.0), 1);      // 997 is prime
  EXPECT_EQ(decimation_factor(ula, Sampling(1.0e6, 1), g, 0.05), 1);
}

TEST(FrontEnd, AutomaticDecimationIsLargestDivisorWithinLossBound) {
  // Independent search: the largest divisor D of K with -20 log10 G_D(f_max) <= loss (G_D > 0).
  struct Case {
    Ula ula;
    Sampling s;
    SearchGrid g;
    double loss;
  };
  const SearchGrid narrow(Grid(-60.0, 60.0, 5), Grid(-0.5, 0.5, 3), Grid(-2000.0, 2000.0, 9),
                          Grid(-100.0, 100.0, 3));
  const Case cases[] = {
      {Ula(16, 0.1, 0.2), Sampling(25.0e6, 25000), SearchGrid{}, 0.05},
      {Ula(16, 0.1, 0.2), Sampling(25.0e6, 25000), SearchGrid{}, 3.0},
      {Ula(16, 0.1, 0.2), Sampling(25.0e6, 25000), SearchGrid{}, 0.5},
      {Ula(8, 0.1, 0.2), Sampling(1.0e6, 1000), narrow, 0.05},
      {Ula(8, 0.1, 0.2), Sampling(1.0e6, 1000), narrow, 1.0},
      {Ula(4, 0.07, 0.3), Sampling(2.0e5, 720), narrow, 0.2},
  };
  for (const Case& c : cases) {
    const int D = decimation_factor(c.ula, c.s, c.g, c.loss);
    const int K = c.s.n_snapshots;
    const double fm = f_max(c.ula, c.s, c.g);
    ASSERT_GE(D, 1);
    ASSERT_EQ(K % D, 0) << "D=" << D;
    if (D > 1) {
      EXPECT_GE(dsrsic_test::dirichlet(fm, D, c.s.fs), std::pow(10.0, -c.loss / 20.0)) << "D=" << D;
    }
    int expected = 1;
    for (int d = K; d > 1; --d) {
      if (K % d) continue;
      const double gd = dsrsic_test::dirichlet(fm, d, c.s.fs);
      if (gd > 0 && -20.0 * std::log10(gd) <= c.loss) {
        expected = d;
        break;
      }
    }
    EXPECT_EQ(D, expected) << "K=" << K << " fs=" << c.s.fs << " loss=" << c.loss << " f_max=" << fm;
  }
}

TEST(FrontEnd, InputEnergyIsWorkingEnergyOverD) {
  // Result.input_energy = ||Y||^2 / D (docs/algorithm.md section 4), relative 1e-12; for white noise its
  // expectation is M K sigma^2 / D (in-band fraction only): 16000 complex samples -> relative std 0.8%,
  // checked within 5%.
  const Ula ula(16, 0.1, 0.2);
  const Sampling s(25.0e6, 25000);
  const Estimator est(ula, s);
  ASSERT_EQ(est.decimation(), 25);
  const double sigma2 = 2.0;
  const CMatrix x = simulate(ula, s, {}, sigma2, 2024, 2);
  const Result r = est.estimate(x, 0);
  EXPECT_EQ(r.decimation, 25);
  const double ey = dsrsic_test::energy(dsrsic_test::block_sum(x, 25)) / 25.0;
  EXPECT_NEAR(r.input_energy, ey, 1e-12 * ey);
  EXPECT_EQ(r.residual_energy, r.input_energy);  // nothing cancelled
  EXPECT_NEAR(r.input_energy, 16.0 * 25000.0 * sigma2 / 25.0, 0.05 * 16.0 * 25000.0 * sigma2 / 25.0);
}

}  // namespace
