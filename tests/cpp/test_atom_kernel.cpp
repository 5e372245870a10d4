// The full-atom kernels (dsrsic/detail/atom_kernel.hpp) against direct sums with one std::polar per term,
// over the shapes their tiling has to get right: M = 1, 2, 3 (odd sensor counts end the even/odd phasor
// chains early), 5, 16; K' = 1 .. 1023 including partial four-sample tiles, partial 256-sample chunks and
// more than one phasor re-seed; compression blocks that straddle tiles (3, 5, 25, 7) or hold several
// (2). Thread-count invariance is exact (bit for bit) above the parallel threshold.
// Tolerances: sums within 1e-12 of sum |terms| (each term is exact to ~1e-15 relative; the recurrences
// add < 1e-13 phase error over a chunk); element-wise updates within 1e-12 absolute (unit-modulus atoms).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/time_axis.hpp"

namespace {

using dsrsic::CMatrix;
using dsrsic::Sampling;
using dsrsic::Ula;
using dsrsic::detail::Params;
using dsrsic::detail::TimeAxis;
using cd = std::complex<double>;

CMatrix random_data(int M, int K, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  CMatrix r(M, K);
  for (int m = 0; m < M; ++m)
    for (int j = 0; j < K; ++j) r(m, j) = {g(rng), g(rng)};
  return r;
}

// exp(+i psi_m(t; u)) of the atom's conjugate phase, psi = k0 (m d (s0 + w t) + v t + a t^2 / 2).
cd phasor(const TimeAxis& ax, const Params& u, int m, double t) {
  const double psi = ax.k0 * (m * ax.ula.spacing * (u[0] + u[1] * t) + u[2] * t + 0.5 * u[3] * t * t);
  return std::polar(1.0, psi);
}

// A target-like point: 25 deg, drift, 4.5 km/s, 85 m/s^2 (phases of ~1e3 rad over the CPI).
const Params kU = {0.42261826174069944, 0.2, 4500.0, 85.0};

struct Shape {
  int M, K;
};
const Shape kShapes[] = {{1, 1}, {1, 7}, {2, 4}, {2, 5}, {3, 3}, {3, 257}, {5, 255}, {5, 256},
                         {16, 1000}, {16, 1023}, {2, 600}};

TEST(AtomKernel, MomentsAndCorrelateMatchDirectSums) {
  for (const Shape& s : kShapes) {
    const TimeAxis ax(Ula(s.M, 0.1, 0.2), Sampling(1e6, s.K), 1, 1);
    const CMatrix r = random_data(s.M, s.K, 11u + s.K);
    cd ref[3][5] = {};
    double mag = 0.0;
    for (int m = 0; m < s.M; ++m)
      for (int j = 0; j < s.K; ++j) {
        const double t = ax.time(j);
        const cd z = r(m, j) * phasor(ax, kU, m, t);
        mag += std::abs(z);
        for (int q = 0; q < 3; ++q)
          for (int l = 0; q + l <= 4; ++l) ref[q][l] += std::pow(m, q) * std::pow(t, l) * z;
      }
    cd mu[3][5];
    dsrsic::detail::atom_moments(ax, r, kU, mu);
    for (int q = 0; q < 3; ++q)
      for (int l = 0; q + l <= 4; ++l) {
        const double unit = mag * std::pow(std::max(1, s.M - 1), q) * std::pow(ax.time(s.K - 1), l);
        EXPECT_LE(std::abs(mu[q][l] - ref[q][l]), 1e-12 * unit)
            << "M=" << s.M << " K=" << s.K << " moment (" << q << ", " << l << ")";
      }
    const cd c = dsrsic::detail::atom_correlate(ax, r, kU);
    EXPECT_LE(std::abs(c - ref[0][0]), 1e-12 * mag) << "M=" << s.M << " K=" << s.K;
    EXPECT_EQ(c, mu[0][0]) << "correlate and moments sum in the same order";
  }
}

TEST(AtomKernel, AddMatchesDirectUpdateAndEnergy) {
  const cd alpha(0.7, -0.3);
  for (const Shape& s : kShapes) {
    const TimeAxis ax(Ula(s.M, 0.1, 0.2), Sampling(1e6, s.K), 1, 1);
    CMatrix r = random_data(s.M, s.K, 5u + s.K);
    CMatrix ref = r;
    for (int m = 0; m < s.M; ++m)
      for (int j = 0; j < s.K; ++j) ref(m, j) += alpha * std::conj(phasor(ax, kU, m, ax.time(j)));
    const double e = dsrsic::detail::atom_add(ax, r, kU, alpha);
    EXPECT_LE((r - ref).cwiseAbs().maxCoeff(), 1e-12) << "M=" << s.M << " K=" << s.K;
    EXPECT_NEAR(e, ref.squaredNorm(), 1e-12 * ref.squaredNorm()) << "M=" << s.M << " K=" << s.K;
  }
}

TEST(AtomKernel, CompressMatchesDirectBlockSumsAndWritesTheAddBack) {
  struct Case {
    int M, K, block;
  };
  // M = 33: more sensors than the kernel's stack accumulators hold (its heap path)
  const Case cases[] = {{16, 1000, 25}, {3, 21, 3}, {2, 10, 5}, {5, 14, 7}, {1, 8, 2}, {16, 1000, 8}, {3, 1200, 300},
                        {33, 100, 25}, {32, 100, 25}};
  const cd beta(0.4, 0.9);
  for (const Case& cs : cases) {
    const Ula ula(cs.M, 0.1, 0.2);
    const Sampling smp(1e6, cs.K);
    const TimeAxis ax(ula, smp, 1, 1), axc(ula, smp, cs.block, 1);
    for (const cd b0 : {cd(0.0), beta}) {
      CMatrix r = random_data(cs.M, cs.K, 3u + cs.K);
      const CMatrix r0 = r;
      CMatrix out;
      const cd c0 = dsrsic::detail::atom_compress(ax, r, kU, b0, cs.block, axc, out);
      const int nb = cs.K / cs.block;
      ASSERT_EQ(out.rows(), cs.M);
      ASSERT_EQ(out.cols(), nb);
      cd c_ref = 0.0;
      double mag = 0.0;
      for (int m = 0; m < cs.M; ++m)
        for (int b = 0; b < nb; ++b) {
          cd zb = 0.0;
          double mb = 0.0;
          for (int j = b * cs.block; j < (b + 1) * cs.block; ++j) {
            const cd z = r0(m, j) * phasor(ax, kU, m, ax.time(j));
            zb += z;
            mb += std::abs(z);
          }
          zb += b0 * static_cast<double>(cs.block);
          c_ref += zb;
          mag += mb + std::abs(b0) * cs.block;
          const cd expect = zb * std::conj(phasor(axc, kU, m, axc.time(b)));
          EXPECT_LE(std::abs(out(m, b) - expect), 1e-12 * (mb + std::abs(b0) * cs.block + 1.0))
              << "M=" << cs.M << " K=" << cs.K << " block=" << cs.block << " (m, b) = (" << m << ", " << b << ")";
        }
      EXPECT_LE(std::abs(c0 - c_ref), 1e-12 * mag);
      double werr = 0.0;
      for (int m = 0; m < cs.M; ++m)
        for (int j = 0; j < cs.K; ++j)
          werr = std::max(werr, std::abs(r(m, j) - (r0(m, j) + b0 * std::conj(phasor(ax, kU, m, ax.time(j))))));
      EXPECT_LE(werr, 1e-12) << "add-back, M=" << cs.M << " K=" << cs.K << " block=" << cs.block;
    }
  }
}

// The passes inside a team of `threads` (as Estimator::estimate runs them) against one thread, bit for bit.
void expect_passes_independent_of_threads(int M, int K, int threads) {
  const Ula ula(M, 0.1, 0.2);
  const Sampling smp(25e6, K);
  const TimeAxis a1(ula, smp, 1, 1), a2(ula, smp, 1, threads), c1(ula, smp, 25, 1), c2(ula, smp, 25, threads);
  const CMatrix r = random_data(M, K, 9);
  cd m1[3][5], m2[3][5];
  CMatrix x1 = r, x2 = r, o1, o2;
  dsrsic::detail::atom_moments(a1, r, kU, m1);
  const cd c_one = dsrsic::detail::atom_correlate(a1, r, kU);
  const double e_one = dsrsic::detail::atom_add(a1, x1, kU, {0.3, 0.1});
  const cd z_one = dsrsic::detail::atom_compress(a1, x1, kU, {0.2, -0.5}, 25, c1, o1);
  cd c_team, z_team;
  double e_team = 0.0;
  // members taken as near (whatever this machine measures), so that the passes are cut into pieces
  const dsrsic::detail::ScopedTeamLocality near(dsrsic::detail::TeamLocality::Near);
  dsrsic::detail::run_team(threads, [&] {
#ifdef _OPENMP
    EXPECT_TRUE(dsrsic::detail::team_tasks() || threads == 1);  // a serial build runs the passes directly
#endif
    dsrsic::detail::atom_moments(a2, r, kU, m2);
    c_team = dsrsic::detail::atom_correlate(a2, r, kU);
    e_team = dsrsic::detail::atom_add(a2, x2, kU, {0.3, 0.1});
    z_team = dsrsic::detail::atom_compress(a2, x2, kU, {0.2, -0.5}, 25, c2, o2);
    return 0;
  });
  for (int q = 0; q < 3; ++q)
    for (int l = 0; q + l <= 4; ++l) EXPECT_EQ(m1[q][l], m2[q][l]) << "M=" << M << " K=" << K;
  EXPECT_EQ(c_one, c_team);
  EXPECT_EQ(e_one, e_team);
  EXPECT_EQ(z_one, z_team);
  EXPECT_EQ(o1, o2);
  EXPECT_EQ(x1, x2);
}

TEST(AtomKernel, ResultsDoNotDependOnTheThreadCount) {
  // 16 x 1000 (the Table-1 working data: four chunks), 16 x 10000 (40 chunks), 5 x 1025 (a partial last
  // chunk, 5125 samples), on teams of 2 and 3
  expect_passes_independent_of_threads(16, 1000, 2);
  expect_passes_independent_of_threads(16, 10000, 2);
  expect_passes_independent_of_threads(5, 1025, 3);
}

}  // namespace
