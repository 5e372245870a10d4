// Refinement (docs/algorithm.md section 4): exact derivatives of J(u) = |c(u)|^2 / (M K') against
// central finite differences, and the bound-constrained Levenberg-Marquardt maximiser (recovery of a
// noise-free off-grid target, box constraints, status and iteration accounting).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <vector>

#include "dsrsic/dsrsic.hpp"
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/detail/stages.hpp"
#include "reference/direct.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using detail::Params;
using dsrsic_test::cd;
using dsrsic_test::kDeg;

const Ula& kUla = dsrsic_test::kSmallUla;
const Sampling& kSampling = dsrsic_test::kSmallSampling;
using dsrsic_test::small_grid;
detail::Plan make_plan(int decimation, int max_iterations = 30, std::optional<double> step_tol = std::nullopt) {
  Options o;
  o.decimation = decimation;
  o.max_refine_iterations = max_iterations;
  if (step_tol) o.refine_step_tol = *step_tol;
  return detail::Plan(kUla, kSampling, small_grid(), o);
}
CMatrix working_data(const detail::Plan& plan, const std::vector<Target>& targets, double noise, std::uint64_t seed) {
  return detail::decimate<double>(simulate(kUla, kSampling, targets, noise, seed, 1), plan.decimation, 1);
}
double cost(const detail::Plan& plan, const CMatrix& r, const Params& u) {
  return std::norm(detail::correlate(plan, r, u)) / (static_cast<double>(plan.n_sensors) * plan.n_work);
}
Params add(Params u, int p, double h) {
  u[p] += h;
  return u;
}

TEST(Refine, CostDerivativesMatchFiniteDifferences) {
  // Step h_p moves the phase at the array end / CPI end by 3e-3 rad:
  //   s0: k0 d (M-1) h = 3e-3,  omega_e: k0 d (M-1) T h,  v_r: k0 T h,  a_r: k0 T^2 / 2 h.
  // In scaled coordinates x_p = u_p / h_p all four are equally sensitive; central differences then have
  // a truncation error ~ (3e-3)^2 / 6 ~ 2e-6 relative and a rounding error ~ 1e-13 J / (3e-3)^2 ~ 1e-8
  // relative to the curvature scale. Tolerance (relative 1e-5):
  //   gradient: |G_fd - G|_p <= 1e-5 * max(|G_p|, sqrt(J |H_pp|))      (scaled coordinates)
  //   Hessian:  |H_fd - H|_pq <= 1e-5 * sqrt(|H_pp H_qq|)
  // Decimation 5 (t0 != 0) and noise exercise the moment formulas in full generality.
  const detail::Plan plan = make_plan(5);
  const double k0 = plan.k0, d = kUla.spacing, T = kSampling.duration();
  const double phase_step = 3e-3;
  const double h[4] = {phase_step / (k0 * d * 7), phase_step / (k0 * d * 7 * T), phase_step / (k0 * T),
                       phase_step / (0.5 * k0 * T * T)};
  const Target truth(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3});
  const CMatrix r = working_data(plan, {truth, Target(-12.0, 0.0, -700.0, 0.0, {0.2, 0.0})}, 0.5, 31);
  // Near, not at, the target: 0.01 in s0 (~0.6 deg), 0.3 /s, 30 m/s, 40 m/s^2.
  const Params u = {std::sin(7.3 * kDeg) + 0.01, 0.5, 1264.5, 77.0};
  const detail::CostDerivatives cd0 = detail::cost_derivatives(plan, r, u);

  // Value and amplitude against the direct sum (relative 1e-12).
  const cd ref_c = dsrsic_test::correlate(r, k0, d, dsrsic_test::work_times(kSampling.fs, 1000, 5), u[0], u[1],
                                          u[2], u[3]);
  EXPECT_LE(std::abs(cd0.c - ref_c), 1e-12 * std::abs(ref_c));
  EXPECT_NEAR(cd0.cost, std::norm(cd0.c) / (8.0 * 200.0), 1e-14 * cd0.cost);

  const double J = cost(plan, r, u);
  double G[4], Gfd[4], H[4][4], Hfd[4][4];
  for (int p = 0; p < 4; ++p) {
    G[p] = cd0.grad(p) * h[p];
    Gfd[p] = (cost(plan, r, add(u, p, h[p])) - cost(plan, r, add(u, p, -h[p]))) / 2.0;
    for (int q = 0; q < 4; ++q) H[p][q] = cd0.hess(p, q) * h[p] * h[q];
    Hfd[p][p] = cost(plan, r, add(u, p, h[p])) - 2.0 * J + cost(plan, r, add(u, p, -h[p]));
  }
  for (int p = 0; p < 4; ++p)
    for (int q = p + 1; q < 4; ++q) {
      const double pp = cost(plan, r, add(add(u, p, h[p]), q, h[q]));
      const double pm = cost(plan, r, add(add(u, p, h[p]), q, -h[q]));
      const double mp = cost(plan, r, add(add(u, p, -h[p]), q, h[q]));
      const double mm = cost(plan, r, add(add(u, p, -h[p]), q, -h[q]));
      Hfd[p][q] = Hfd[q][p] = (pp - pm - mp + mm) / 4.0;
    }
  for (int p = 0; p < 4; ++p) {
    const double tol = 1e-5 * std::max(std::abs(G[p]), std::sqrt(J * std::abs(H[p][p])));
    EXPECT_NEAR(G[p], Gfd[p], tol) << "gradient component " << p;
    for (int q = 0; q < 4; ++q) {
      EXPECT_NEAR(H[p][q], Hfd[p][q], 1e-5 * std::sqrt(std::abs(H[p][p] * H[q][q])))
          << "Hessian entry (" << p << ", " << q << ")";
      EXPECT_NEAR(cd0.hess(p, q), cd0.hess(q, p), 1e-15 * std::abs(cd0.hess(p, q)));  // symmetric
    }
  }
  // Not a degenerate point: the gradient is far from zero in scaled units.
  EXPECT_GT(std::abs(G[0]) + std::abs(G[2]), 1e-3 * std::sqrt(J * std::abs(H[0][0])));
}

// Noise-free off-grid target at full rate: the truth is then the exact maximiser of J, so how close the
// refinement gets is set by its stopping rule (a step below refine_step_tol curvature widths).
//  * tight stopping rule (refine_step_tol = 1e-10): theta0 within 1e-6 deg, v_r within 1e-4 m/s;
//  * default rule (1e-5): within 1e-4 deg and 1e-2 m/s (the curvature widths here are 5.6 deg of s0 and
//    78 m/s, so one step of 1e-5 widths is 5.6e-5 deg / 7.8e-4 m/s; the last step is usually far smaller).
// omega_e and a_r are only weakly observable over T = 1 ms (curvature widths ~1.4e2 /s and ~1.5e5 m/s^2),
// so they are checked to 1e-3 1/s and 1 m/s^2 (tight) and 1e-2 1/s and 10 m/s^2 (default).
struct Tolerance {
  std::optional<double> step_tol;
  double theta, v, w, a;
};
const Tolerance kTight{1e-10, 1e-6, 1e-4, 1e-3, 1.0};
const Tolerance kDefault{std::nullopt, 1e-4, 1e-2, 1e-2, 10.0};

void expect_recovers(const Target& truth, const Params& start, const Tolerance& tol) {
  const detail::Plan plan = make_plan(1, 30, tol.step_tol);
  const CMatrix r = working_data(plan, {truth}, 0.0, 0);
  const detail::Refinement rf = detail::refine(plan, r, start);
  EXPECT_EQ(rf.status, RefineStatus::Converged);
  EXPECT_GE(rf.iterations, 1);
  EXPECT_LE(rf.iterations, plan.options.max_refine_iterations);
  EXPECT_NEAR(std::asin(rf.u[0]) / kDeg, truth.theta0_deg, tol.theta);
  EXPECT_NEAR(rf.u[1], truth.omega_e, tol.w);
  EXPECT_NEAR(rf.u[2], truth.v_r, tol.v);
  EXPECT_NEAR(rf.u[3], truth.a_r, tol.a);
  // J at the optimum is |alpha|^2 M K' (relative 1e-8), c = <A, R> and cost agree with correlate.
  const double norm = 8.0 * 1000.0;
  EXPECT_NEAR(rf.cost, std::norm(truth.amplitude) * norm, 1e-8 * std::norm(truth.amplitude) * norm);
  EXPECT_LE(std::abs(rf.c - detail::correlate(plan, r, rf.u)), 1e-12 * std::abs(rf.c));
  EXPECT_GE(rf.cost, cost(plan, r, start));
}

TEST(Refine, RecoversOffGridTargetInsideTheBox) {
  const Target truth(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3});
  // Perturbed start: +1.2 deg, -60 m/s, omega_e and a_r at the coarse grid value 0.
  const Params start = {std::sin(8.5 * kDeg), 0.0, 1174.5, 0.0};
  expect_recovers(truth, start, kTight);
  expect_recovers(truth, start, kDefault);
}

TEST(Refine, RecoversTargetWithDriftAndAccelerationOnTheBounds) {
  // omega_e and a_r on the box bounds (0.5 /s, -100 m/s^2): the coordinates are frozen at the bound
  // when the gradient points outwards, and the rest must still converge to the truth.
  const Target truth(-13.1, 0.5, -777.7, -100.0, {-0.2, 1.1});
  const Params start = {std::sin(-12.0 * kDeg), 0.0, -740.0, 0.0};
  expect_recovers(truth, start, kTight);
  expect_recovers(truth, start, kDefault);
}

TEST(Refine, StaysInsideTheBoxWhenTruthIsOutside) {
  // Box: theta0 in [-20, 20] deg, omega_e in [-0.5, 0.5], v_r in [-2000, 2000], a_r in [-100, 100].
  const detail::Plan plan = make_plan(1);
  struct Case {
    Target truth;
    Params start;
  };
  const Case cases[] = {
      {Target(25.0, 0.9, 2150.0, 180.0, {1.0, 0.0}), {std::sin(20.0 * kDeg), 0.5, 2000.0, 100.0}},
      {Target(-24.0, -0.8, -2100.0, -250.0, {0.0, 1.0}), {std::sin(-19.0 * kDeg), 0.0, -1950.0, 0.0}},
      // Start outside the box too: it is clipped first.
      {Target(10.0, 0.0, 500.0, 400.0, {1.0, 0.0}), {std::sin(30.0 * kDeg), 2.0, 3000.0, 500.0}},
  };
  for (const Case& c : cases) {
    const CMatrix r = working_data(plan, {c.truth}, 0.0, 0);
    const detail::Refinement rf = detail::refine(plan, r, c.start);
    for (int p = 0; p < 4; ++p) {
      EXPECT_GE(rf.u[p], plan.lower[p]) << "parameter " << p << " theta0 " << c.truth.theta0_deg;
      EXPECT_LE(rf.u[p], plan.upper[p]) << "parameter " << p << " theta0 " << c.truth.theta0_deg;
    }
    EXPECT_EQ(rf.status, RefineStatus::Converged);
    EXPECT_LE(rf.iterations, plan.options.max_refine_iterations);
    EXPECT_TRUE(std::isfinite(rf.cost));
  }
}

TEST(Refine, OutOfBoxAccelerationIsPinnedAndTheRestStaysAccurate) {
  // a_r = 250 m/s^2 lies beyond the box (upper 100): a_r must end exactly on the bound. Over 1 ms the
  // remaining 150 m/s^2 is a phase of at most k0 * 150 * T^2 / 2 = 2.4e-3 rad, so theta0 and v_r stay
  // close: 1e-3 deg and 0.5 m/s (the best linear fit of the residual chirp shifts v_r by ~0.07 m/s).
  const detail::Plan plan = make_plan(1);
  const Target truth(4.4, 0.1, 880.0, 250.0, {1.0, 0.0});
  const CMatrix r = working_data(plan, {truth}, 0.0, 0);
  const detail::Refinement rf = detail::refine(plan, r, {std::sin(5.0 * kDeg), 0.0, 1000.0, 0.0});
  EXPECT_EQ(rf.u[3], plan.upper[3]);
  EXPECT_NEAR(std::asin(rf.u[0]) / kDeg, truth.theta0_deg, 1e-3);
  EXPECT_NEAR(rf.u[2], truth.v_r, 0.5);
  EXPECT_EQ(rf.status, RefineStatus::Converged);
}

TEST(Refine, FixedCoordinateOfAPointGridIsNotMoved) {
  // a_r grid Grid(30, 30, 1): lower == upper, the coordinate is fixed at 30 even though the truth is 0.
  Options o;
  o.decimation = 1;
  const detail::Plan plan(kUla, kSampling,
                          SearchGrid(Grid(-20.0, 20.0, 9), Grid(0.0, 0.0, 1), Grid(-2000.0, 2000.0, 9), Grid(30.0, 30.0, 1)),
                          o);
  const CMatrix r = working_data(plan, {Target(3.0, 0.3, 600.0, 0.0)}, 0.0, 0);
  const detail::Refinement rf = detail::refine(plan, r, {std::sin(5.0 * kDeg), 0.0, 500.0, 30.0});
  EXPECT_EQ(rf.u[1], 0.0);
  EXPECT_EQ(rf.u[3], 30.0);
  EXPECT_NEAR(std::asin(rf.u[0]) / kDeg, 3.0, 0.05);  // omega_e = 0.3 forced to 0: small theta bias
  EXPECT_NEAR(rf.u[2], 600.0, 1.0);
}

TEST(Refine, IterationLimitIsReported) {
  // One LM iteration from a start 1.5 deg / 80 m/s away cannot meet the default step tolerance.
  const detail::Plan plan = make_plan(1, 1);
  const Target truth(7.3, 0.2, 1234.5, 37.0, {0.8, 0.3});
  const CMatrix r = working_data(plan, {truth}, 0.0, 0);
  const Params start = {std::sin(8.8 * kDeg), 0.0, 1154.5, 0.0};
  const detail::Refinement rf = detail::refine(plan, r, start);
  EXPECT_EQ(rf.status, RefineStatus::MaxIterationsReached);
  EXPECT_EQ(rf.iterations, 1);
  EXPECT_GE(rf.cost, cost(plan, r, start));  // an accepted step never decreases J
}

TEST(Refine, ZeroDataConvergesImmediatelyWithoutNaN) {
  const detail::Plan plan = make_plan(1);
  const CMatrix r = CMatrix::Zero(8, 1000);
  const Params start = {0.1, 0.0, 100.0, 0.0};
  const detail::Refinement rf = detail::refine(plan, r, start);
  EXPECT_EQ(rf.status, RefineStatus::Converged);
  EXPECT_EQ(rf.u, start);
  EXPECT_EQ(rf.cost, 0.0);
}

}  // namespace
