// Compressed refinement (docs/algorithm.md section 4, "Compressed refinement"): the block-compression kernel
// (and its add-back write) against direct sums, the automatic block length, and the compressed +
// polished estimate against the exact Levenberg-Marquardt estimate (same optimum within the stopping rule,
// also from a start several cells away, and with the add-back of the backfitting).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/atom_kernel.hpp"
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

const Ula& kUla = dsrsic_test::kSmallUla;            // M = 8, d = 0.1 m, lambda = 0.2 m
const Sampling& kSampling = dsrsic_test::kSmallSampling;  // fs = 1 MHz, K = 1000 (T = 1 ms)

detail::Plan make_plan(int decimation, int n_threads = 1, double step_tol = 1e-3) {
  Options o;
  o.decimation = decimation;
  o.n_threads = n_threads;
  o.refine_step_tol = step_tol;
  return detail::Plan(kUla, kSampling, dsrsic_test::small_grid(), o);
}
CMatrix working_data(const detail::Plan& plan, const std::vector<Target>& targets, double noise, std::uint64_t seed) {
  return detail::decimate<double>(simulate(kUla, kSampling, targets, noise, seed, 1), plan.decimation, 1);
}
Params params_of(const Target& t) { return {std::sin(t.theta0_deg * kDeg), t.omega_e, t.v_r, t.a_r}; }

// Direct (sincos per sample) psi_m(t; u).
double psi(const detail::TimeAxis& ax, const Params& u, int m, double t) {
  return ax.k0 * (m * ax.ula.spacing * (u[0] + u[1] * t) + u[2] * t + 0.5 * u[3] * t * t);
}

TEST(CompressedRefine, BlockLengthChoice) {
  const detail::Plan full = make_plan(1);  // K' = 1000: largest divisor <= 1000 / 32 = 31.25 is 25 (40 blocks)
  EXPECT_EQ(detail::compression_block(full, 0), 25);
  EXPECT_EQ(detail::compression_block(full, 1), 1);   // off
  EXPECT_EQ(detail::compression_block(full, 50), 50);  // forced
  const detail::Plan short_axis = make_plan(5);  // K' = 200: 200 / 32 = 6.25 < 8, too short to compress
  EXPECT_EQ(detail::compression_block(short_axis, 0), 1);
}

TEST(CompressedRefine, CompressMatchesDirectSums) {
  const detail::Plan plan = make_plan(1);
  const CMatrix r = working_data(plan, {Target(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3})}, 1.0, 3);
  const Params u0{std::sin(6.0 * kDeg), -0.3, 1100.0, -60.0};
  const cd beta(0.4, -0.7);
  for (int block : {25, 8, 500}) {  // 500 > the 256-sample chunk: a block spans several chunks
    const detail::TimeAxis axis_c(kUla, kSampling, block, 1);
    CMatrix rc, written = r;
    detail::atom_compress(plan, written, u0, beta, block, axis_c, rc);
    ASSERT_EQ(rc.rows(), 8);
    ASSERT_EQ(rc.cols(), 1000 / block);
    double err = 0.0, scale = 0.0;
    for (int m = 0; m < 8; ++m)
      for (int b = 0; b < rc.cols(); ++b) {
        cd z = 0.0;
        for (int j = b * block; j < (b + 1) * block; ++j) z += r(m, j) * std::polar(1.0, psi(plan, u0, m, plan.time(j)));
        z += beta * static_cast<double>(block);
        const cd want = z * std::polar(1.0, -psi(plan, u0, m, axis_c.time(b)));
        err = std::max(err, std::abs(rc(m, b) - want));
        scale = std::max(scale, std::abs(want));
      }
    // phasor recurrences vs sincos: ~1e-13 of the phase (|psi| < 10 rad here) times the block sums
    EXPECT_LE(err, 1e-11 * scale) << "block " << block;
  }
}

// With beta0 != 0 the compression pass also writes the add-back R <- R + beta0 A(u0).
TEST(CompressedRefine, CompressWritesTheAddBack) {
  const detail::Plan plan = make_plan(1);
  const CMatrix r = working_data(plan, {Target(-4.0, 0.1, -700.0, 20.0, {1.0, 0.5})}, 1.0, 4);
  const Params u0{std::sin(-4.1 * kDeg), 0.05, -690.0, 10.0};
  const cd beta(0.9, 0.4);
  const detail::TimeAxis axis_c(kUla, kSampling, 25, 1);
  CMatrix written = r, rc, rc_explicit;
  detail::atom_compress(plan, written, u0, beta, 25, axis_c, rc);
  CMatrix added = r;
  detail::atom_add(plan, added, u0, beta);
  EXPECT_LE((written - added).cwiseAbs().maxCoeff(), 1e-13 * added.cwiseAbs().maxCoeff());
  detail::atom_compress(plan, added, u0, 0.0, 25, axis_c, rc_explicit);  // beta0 = 0: r is not written
  EXPECT_LE((rc - rc_explicit).cwiseAbs().maxCoeff(), 1e-11 * rc_explicit.cwiseAbs().maxCoeff());
  CMatrix unchanged = r;
  detail::atom_compress(plan, unchanged, u0, 0.0, 25, axis_c, rc);
  EXPECT_TRUE(unchanged == r);
}

// Noisy two-target CPIs: the compressed + polished estimate is the exact-cost optimum again (the exact LM
// from the same start reaches it too); both stop on a 1e-6-width step, so they agree to ~1e-6 curvature
// widths, far inside the CRB (the widths are 5.6 deg of s0 / 78 m/s; checked to 1e-4 deg and 2e-3 m/s).
TEST(CompressedRefine, EqualsTheExactRefinement) {
  const detail::Plan plan = make_plan(1, 1, 1e-6);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const std::vector<Target> truth{Target(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3}),
                                    Target(-12.0, -0.1, -800.0, 0.0, {0.0, 0.6})};
    CMatrix r = working_data(plan, truth, 1.0, seed);
    const Params start{std::sin(7.5 * kDeg), 0.0, 1260.0, 0.0};
    const detail::Refinement exact = detail::refine(plan, r, start);
    const detail::Refinement comp = detail::refine_compressed(plan, r, start, 0.0, 25);
    EXPECT_EQ(comp.status, RefineStatus::Converged);
    EXPECT_NEAR(std::asin(comp.u[0]) / kDeg, std::asin(exact.u[0]) / kDeg, 1e-4) << seed;
    EXPECT_NEAR(comp.u[2], exact.u[2], 2e-3) << seed;
    EXPECT_NEAR(comp.u[1], exact.u[1], 1e-3) << seed;
    EXPECT_NEAR(comp.u[3], exact.u[3], 1.0) << seed;
    // the amplitude from the Taylor expansion of the polishing pass is the correlation at the final point
    EXPECT_LE(std::abs(comp.c - detail::correlate(plan, r, comp.u)), 1e-8 * std::abs(comp.c)) << seed;
    EXPECT_NEAR(comp.cost, std::norm(comp.c) / 8000.0, 1e-12 * comp.cost);
  }
}

// The SIC pass with one omega_e point compresses around the Step-1 cell with s0 = 0 (docs/algorithm.md
// section 4, "Step 2 shares the SIC pass's compression"): the compression's sensor sums are Step 2's time
// sums, so the Step-2 peak from them is steering_search's (same cell, interpolated s0 within 1e-12), and
// the refinement from the Step-2 start on that compression reaches an exact-cost optimum with polishing
// and stays at J >= J(centre), near it, without.
TEST(CompressedRefine, CompressionAroundTheStep1CellGivesStep2AndTheRefinement) {
  const detail::Plan plan = make_plan(1, 1, 1e-6);
  ASSERT_EQ(plan.w_search.size(), 1u);
  for (std::uint64_t seed : {4u, 5u, 6u}) {
    const std::vector<Target> truth{Target(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3}),
                                    Target(-12.0, -0.1, -800.0, 0.0, {0.0, 0.6})};
    CMatrix r = working_data(plan, truth, 1.0, seed);
    const detail::RadialPeak rp = detail::radial_search(plan, r);
    const double v = plan.v_grid[rp.i_v], a = plan.a_grid[rp.i_a], w = plan.w_grid[plan.w_search[0]];
    const detail::SteeringPeak direct = detail::steering_search(plan, plan, r, v, a);
    const Params centre{0.0, w, v, a};
    Eigen::MatrixXcd q(plan.n_sensors, 1);
    const detail::Compression cmp = detail::compress(plan, r, centre, 0.0, 25, q.data());
    // the sensor sums are the direct sums sum_j R[m, j] exp(+i psi_m(t_j; centre))
    for (int m = 0; m < plan.n_sensors; ++m) {
      cd want = 0.0;
      for (int j = 0; j < plan.n_work; ++j) want += r(m, j) * std::polar(1.0, psi(plan, centre, m, plan.time(j)));
      EXPECT_LE(std::abs(q(m, 0) - want), 1e-11 * std::abs(want) + 1e-12) << "seed " << seed << ", m = " << m;
    }
    EXPECT_LE(std::abs(cmp.c_centre - q.sum()), 1e-12 * std::abs(cmp.c_centre));
    const detail::SteeringPeak shared = detail::steering_peak(plan, plan, q);
    EXPECT_EQ(shared.i_theta, direct.i_theta) << seed;
    EXPECT_EQ(shared.i_omega, direct.i_omega) << seed;
    EXPECT_NEAR(shared.s_interp, direct.s_interp, 1e-12) << seed;
    EXPECT_NEAR(shared.value, direct.value, 1e-10 * direct.value) << seed;
    const Params start{shared.s_interp, w, rp.v_interp, a};
    // polished: an optimum of the exact cost (the exact LM restarted there stays; from the Step-2 start it
    // may stop at its iteration limit below it, as for seed 6, hence J >= that of the exact LM from start)
    const detail::Refinement exact = detail::refine(plan, r, start);
    const detail::Refinement comp = detail::refine_compressed(plan, r, cmp, start, 1e-6, true);
    const detail::Refinement again = detail::refine(plan, r, comp.u);
    EXPECT_NEAR(std::asin(comp.u[0]) / kDeg, std::asin(again.u[0]) / kDeg, 1e-4) << seed;
    EXPECT_NEAR(comp.u[2], again.u[2], 2e-3) << seed;
    EXPECT_GE(comp.cost, exact.cost * (1.0 - 1e-12)) << seed;
    EXPECT_LE(std::abs(comp.c - detail::correlate(plan, r, comp.u)), 1e-8 * std::abs(comp.c)) << seed;
    const detail::Refinement sic = detail::refine_compressed(plan, r, cmp, start, 1e-2, false);
    EXPECT_GE(std::norm(sic.c), std::norm(cmp.c_centre) * (1.0 - 1e-12)) << seed;
    EXPECT_NEAR(std::asin(sic.u[0]) / kDeg, std::asin(exact.u[0]) / kDeg, 0.05) << seed;
    EXPECT_NEAR(sic.u[2], exact.u[2], 2.0) << seed;
  }
}

// With the start as the centre, the Compression overload is refine_compressed itself, bit for bit.
TEST(CompressedRefine, CompressionAtTheStartIsTheOneCallForm) {
  const detail::Plan plan = make_plan(1, 1, 1e-6);
  CMatrix r = working_data(plan, {Target(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3})}, 1.0, 8);
  const Params start{std::sin(7.5 * kDeg), 0.0, 1260.0, 0.0};
  CMatrix r2 = r;
  const detail::Refinement one = detail::refine_compressed(plan, r, start, 0.0, 25);
  const detail::Refinement two = detail::refine_compressed(plan, r2, detail::compress(plan, r2, start, 0.0, 25), start,
                                                           0.0, true);
  for (int p = 0; p < 4; ++p) EXPECT_EQ(one.u[p], two.u[p]) << p;
  EXPECT_EQ(one.c, two.c);
  EXPECT_EQ(one.iterations, two.iterations);
}

// Starts away from the optimum: 0.45 Doppler cells (90 m/s) and 1.5 deg inside the main lobe, where the
// compressed + polished refinement ends at the optimum the exact LM reaches from the truth; and 2.5 cells
// (500 m/s), beyond the main lobe, where both LMs (local maximisers) end at the same sidelobe maximum. The
// polishing runs in both cases (it is never skipped).
TEST(CompressedRefine, FarStartConverges) {
  const detail::Plan plan = make_plan(1, 1, 1e-6);
  const Target truth(5.0, 0.0, 1000.0, 0.0, {2.0, 0.0});
  CMatrix r = working_data(plan, {truth}, 1.0, 9);
  const detail::Refinement at_truth = detail::refine(plan, r, params_of(truth));
  for (const Params& start : {Params{std::sin(6.5 * kDeg), 0.0, 1090.0, 0.0}, Params{std::sin(6.5 * kDeg), 0.0, 1500.0, 0.0}}) {
    const detail::Refinement exact = start[2] < 1200.0 ? at_truth : detail::refine(plan, r, start);
    const detail::Refinement comp = detail::refine_compressed(plan, r, start, 0.0, 25);
    EXPECT_EQ(comp.status, RefineStatus::Converged);
    EXPECT_NEAR(std::asin(comp.u[0]) / kDeg, std::asin(exact.u[0]) / kDeg, 1e-4) << start[2];
    EXPECT_NEAR(comp.u[2], exact.u[2], 2e-3) << start[2];
    EXPECT_GE(comp.iterations, 3);  // compressed iterations plus at least one polishing iteration
  }
  EXPECT_NEAR(at_truth.u[2], 1000.0, 5.0);  // the main-lobe start found the target
}

// The backfitting form: R without the target, plus beta0 A(u0) added back by the compression pass, gives the
// exact refinement of the data with the target and leaves that data in r.
TEST(CompressedRefine, AddBackInsideTheRefinement) {
  const detail::Plan plan = make_plan(1, 1, 1e-6);
  const Target truth(-6.0, 0.1, -1500.0, 20.0, {1.0, -0.4});
  const CMatrix y = working_data(plan, {truth}, 1.0, 5);
  const Params u0{std::sin(-5.9 * kDeg), 0.0, -1490.0, 0.0};
  const cd beta0 = detail::correlate(plan, y, u0) / 8000.0;
  CMatrix r = y;
  detail::cancel(plan, r, u0, beta0);  // the residual of the SIC pass: target removed at u0
  const detail::Refinement exact = detail::refine(plan, y, u0);
  const detail::Refinement comp = detail::refine_compressed(plan, r, u0, beta0, 25);
  EXPECT_NEAR(std::asin(comp.u[0]) / kDeg, std::asin(exact.u[0]) / kDeg, 1e-4);
  EXPECT_NEAR(comp.u[2], exact.u[2], 2e-3);
  EXPECT_LE(std::abs(comp.c - exact.c), 1e-7 * std::abs(exact.c));
  EXPECT_LE((r - y).cwiseAbs().maxCoeff(), 1e-12 * y.cwiseAbs().maxCoeff());
}

// The passes split time into fixed chunks (blocks) summed in a fixed order: 1 and 2 threads give the same bits.
TEST(CompressedRefine, ThreadCountDoesNotChangeResults) {
  const Ula ula(16, 0.1, 0.2);
  const Sampling sampling(1.0e6, 10000);  // M K' = 160000 samples: 625 chunk tasks per pass on 2 threads
  const SearchGrid grid = dsrsic_test::small_grid();
  const std::vector<Target> truth{Target(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3}), Target(-12.0, -0.1, -800.0, 0.0, {0.0, 0.6})};
  const CMatrix x = simulate(ula, sampling, truth, 1.0, 7, 1);
  Options one, two;
  one.n_threads = 1;
  two.n_threads = 2;
  one.decimation = two.decimation = 1;  // the working data is the full-rate data
  const detail::Plan p1(ula, sampling, grid, one), p2(ula, sampling, grid, two);
  const CMatrix r = detail::decimate<double>(x, 1, 1);
  const Params start{std::sin(7.5 * kDeg), 0.0, 1260.0, 0.0};
  CMatrix r1 = r, r2 = r;
  const detail::Refinement a = detail::refine_compressed(p1, r1, start, {0.1, 0.2}, 25);
  // the 2-thread plan inside a team, as Estimator::estimate runs it (the chunks are pieces; members taken
  // as near whatever this machine measures)
  const detail::ScopedTeamLocality near(detail::TeamLocality::Near);
  const detail::Refinement b =
      detail::run_team(2, [&] { return detail::refine_compressed(p2, r2, start, {0.1, 0.2}, 25); });
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.c, b.c);
  EXPECT_TRUE(r1 == r2);
  const double e_one = detail::cancel(p1, r1, a.u, a.c / 160000.0);
  EXPECT_EQ(e_one, detail::run_team(2, [&] { return detail::cancel(p2, r2, a.u, a.c / 160000.0); }));
  EXPECT_TRUE(r1 == r2);
  const Estimator e1(ula, sampling, grid, one), e2(ula, sampling, grid, two);
  const Result ra = e1.estimate(x, 2), rb = e2.estimate(x, 2);
  ASSERT_EQ(ra.targets.size(), rb.targets.size());
  for (std::size_t p = 0; p < ra.targets.size(); ++p) {
    EXPECT_EQ(ra.targets[p].theta0_deg, rb.targets[p].theta0_deg);
    EXPECT_EQ(ra.targets[p].v_r, rb.targets[p].v_r);
    EXPECT_EQ(ra.targets[p].amplitude, rb.targets[p].amplitude);
  }
  EXPECT_EQ(ra.residual_energy, rb.residual_energy);
}

TEST(CompressedRefine, ForcedBlockLengthIsChecked) {
  Options o;
  o.decimation = 1;
  o.refine_compression = 7;  // does not divide K' = 1000
  EXPECT_THROW(Estimator(kUla, kSampling, dsrsic_test::small_grid(), o), std::invalid_argument);
  o.refine_compression = 500;  // leaves 2 < 4 blocks
  EXPECT_THROW(Estimator(kUla, kSampling, dsrsic_test::small_grid(), o), std::invalid_argument);
  o.refine_compression = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.refine_compression = 40;
  EXPECT_NO_THROW(Estimator(kUla, kSampling, dsrsic_test::small_grid(), o));
}

}  // namespace
