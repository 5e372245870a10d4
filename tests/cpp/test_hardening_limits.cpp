// Issue 12 in C++ (second half): default grid, off-grid resolution, interrupt hook, work limits, exact scaling.
#include <gtest/gtest.h>

#include <limits>

#include <atomic>
#include <cmath>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/interrupt.hpp"
#include "dsrsic/detail/scaling.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using dsrsic_test::kSmallSampling;
using dsrsic_test::kSmallUla;
using dsrsic_test::small_grid;

void expect_same_grid(const Grid& a, const Grid& b) {
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_EQ(a.n, b.n);
}

TEST(DefaultGrid, ReferenceScenarioIsSearchGrid) {
  const SearchGrid g = default_grid(Ula(16, 0.1, 0.2), Sampling(25e6, 25000)), ref;
  expect_same_grid(g.theta0_deg, ref.theta0_deg);
  expect_same_grid(g.omega_e, ref.omega_e);
  expect_same_grid(g.v_r, ref.v_r);
  expect_same_grid(g.a_r, ref.a_r);
}

TEST(DefaultGrid, VrStepFollowsTheCpi) {
  // T = 10 ms: Doppler cell 20 m/s, step 5 m/s; T = 40 ms: cell 5 m/s, 1-2-5 step 1 m/s
  EXPECT_EQ(default_grid(Ula(16, 0.1, 0.2), Sampling(1e6, 10000)).v_r.n, 3201);
  EXPECT_EQ(default_grid(Ula(16, 0.1, 0.2), Sampling(1e6, 40000)).v_r.n, 16001);
  EXPECT_INVALID(default_grid(Ula(16, 0.1, 0.2), Sampling(1e5, 1000000)), "pass an explicit grid");
}

TEST(DefaultGrid, ResolutionFlagsACoarseGrid) {
  const auto res = grid_resolution(Ula(16, 0.1, 0.2), Sampling(1e6, 10000), SearchGrid());
  EXPECT_EQ(res[2].axis, "v_r");
  EXPECT_GT(res[2].worst_loss_db, 3.0);  // 50 m/s steps in a 20 m/s cell
  EXPECT_NEAR(res[2].cell, 0.886 * 20.0, 0.2);
  EXPECT_LT(res[0].worst_loss_db, 0.1);
}

std::atomic<int> g_hook_calls{0};
bool stop_now() {
  ++g_hook_calls;
  return true;
}

TEST(Interrupt, HookStopsAnEstimateAndTheFlagClears) {
  const Estimator est(kSmallUla, kSmallSampling, small_grid(), Options{});
  const CMatrix x = CMatrix::Constant(8, 1000, {1.0, 0.5});
  detail::set_interrupt_hook(&stop_now);
  EXPECT_THROW(est.estimate(x, 2), detail::Interrupted);
  EXPECT_TRUE(detail::interrupt_pending());
  EXPECT_GE(g_hook_calls.load(), 1);
  detail::set_interrupt_hook(nullptr);
  EXPECT_THROW(est.estimate(x, 2), detail::Interrupted);  // the flag stays up until cleared
  detail::clear_interrupt();
  EXPECT_EQ(est.estimate(x, 2).targets.size(), 2u);
}

// A hook that runs an estimate of another shape on the polling thread, as a Python signal handler that
// PyErr_CheckSignals() runs may: the outer call keeps its own working data (estimator.cpp, WorkingData) and
// gives the bits of a call without the hook.
std::atomic<int> g_nested_calls{0};
thread_local bool g_in_hook = false;
bool nested_estimate() {
  if (g_in_hook) return false;
  g_in_hook = true;
  const Estimator small(kSmallUla, kSmallSampling, small_grid(), Options{});
  const CMatrix x = simulate(kSmallUla, kSmallSampling, {Target(-20.0, 0.0, -900.0, 0.0, {1.0, 0.0})}, 0.5, 5, 1);
  EXPECT_EQ(small.estimate(x, 1).targets.size(), 1u);
  ++g_nested_calls;
  g_in_hook = false;
  return false;
}

TEST(Interrupt, EstimateInsideTheHookLeavesTheOuterCallUnchanged) {
  Options o;
  o.beam_spacing_deg = 10.0;
  const Ula ula(16, 0.1, 0.2);
  const Sampling sampling(25e6, 25000);
  const Estimator est(ula, sampling, SearchGrid(), o);
  const CMatrix x = simulate(ula, sampling,
                             {Target(25.0, 0.2, 4500.0, 85.0, {0.56, 0.0}), Target(-10.0, -0.1, 2000.0, -40.0, {0.32, 0.0})},
                             1.0, 7, 1);
  const Result want = est.estimate(x, 2);
  detail::set_interrupt_hook(&nested_estimate);
  // the hook runs at most once per 20 ms on a thread: repeat until it has run inside some calls
  for (int i = 0; i < 200 && g_nested_calls.load() < 3; ++i) dsrsic_test::expect_identical(est.estimate(x, 2), want);
  detail::set_interrupt_hook(nullptr);
  EXPECT_GE(g_nested_calls.load(), 3);
}

TEST(WorkLimits, AbsurdCyclesRefusedWithTheCost) {
  Options o;
  o.backfit_cycles = 1000000;
  const Estimator est(Ula(16, 0.1, 0.2), Sampling(25e6, 25000), SearchGrid(), o);
  EXPECT_INVALID(est.estimate(CMatrix(CMatrix::Zero(16, 25000)), 2), "complex multiply-adds");
  EXPECT_INVALID(est.estimate(CMatrix(CMatrix::Zero(16, 25000)), 5334), "unidentifiable");
}

TEST(Scaling, PowerOfTwoIsExact) {
  // 3e-300 (normal) and 3e-310 (subnormal: 2^-e alone overflows, two factors) and ordinary data
  for (const double v : {3.0e-300, 3.0e-310, 0.75, 5.0e7}) {
    CMatrix y = CMatrix::Constant(2, 3, {v, -v / 3.0});
    y(1, 2) = {v / 7.0, v / 2.0};
    const CMatrix y0 = y;
    const detail::Normalised s = detail::normalise_scale(y, 1);
    EXPECT_TRUE(s.finite);
    const double peak = std::max(y.real().cwiseAbs().maxCoeff(), y.imag().cwiseAbs().maxCoeff());
    EXPECT_TRUE(peak >= 0.5 && peak < 1.0) << v;
    EXPECT_EQ((y * std::ldexp(1.0, s.e) - y0).norm(), 0.0) << v;  // exact: a power of two
    EXPECT_NEAR(s.energy, y.squaredNorm(), 1e-15 * y.squaredNorm()) << v;
  }
  CMatrix zero = CMatrix::Zero(2, 2);
  const detail::Normalised z = detail::normalise_scale(zero, 1);
  EXPECT_EQ(z.e, 0);
  EXPECT_EQ(z.energy, 0.0);
  EXPECT_TRUE(z.finite);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    CMatrix y = CMatrix::Constant(3, 5, {1.0, 2.0});
    y(2, 4) = {0.5, bad};
    const CMatrix y0 = y;
    EXPECT_FALSE(detail::normalise_scale(y, 1).finite);
    for (int i = 0; i < 14; ++i) EXPECT_EQ(y(i / 5, i % 5), y0(i / 5, i % 5));  // untouched (the finite part)
  }
  CMatrix huge = CMatrix::Constant(4, 4, {1e300, 0.0});
  EXPECT_INVALID(detail::normalise_scale(huge, 1), "overflows double precision");
}

}  // namespace
