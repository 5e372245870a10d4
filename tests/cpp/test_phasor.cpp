// Phasor recurrences (dsrsic/detail/phasor.hpp) against direct std::polar evaluation.
//
// The recurrence re-seeds exactly every kResync = 64 samples, so n in {63, 64, 65} straddles the first
// re-seed, 1 and 2 exercise the shortest loops and 25000 is the full-rate length of the reference
// scenario. Phases reach |psi| ~ 1e3 .. 3e3 rad, where the direct reference itself carries a phase
// rounding of ~eps |psi| ~ 5e-13 rad.
//
// Tolerances: element-wise results (quad_phasor, add_conj_phasor) within 1e-12 absolute (unit-modulus
// phasors); sums (dot_phasor, moments_phasor) within 1e-12 * sum_j |term_j|, i.e. 1e-12 relative to n
// for unit-modulus data.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "dsrsic/detail/phasor.hpp"
#include "reference/direct.hpp"

namespace {

using dsrsic::detail::QuadPhase;
using dsrsic_test::cd;

constexpr double kElemTol = 1e-12;  // absolute, per unit-modulus element
constexpr double kSumTol = 1e-12;   // relative to sum_j |term_j|

const int kLengths[] = {1, 2, 63, 64, 65, 1000, 25000};

// (c0, c1, c2): zero phase, pure constant, linear, small chirp, and two large-phase cases
// (|psi| from 1e3 up to ~3e3 rad).
const QuadPhase kPhases[] = {
    {0.0, 0.0, 0.0},
    {-2.5, 0.0, 0.0},
    {0.3, 0.1, 0.0},
    {0.7, -1.9, 2.5e-5},
    {1.0e3, 0.04, 1.6e-6},   // psi in [1e3, 3e3] rad for n = 25000
    {-1.2e3, 1.5, -1.0e-6},  // psi in [-1.2e3, 3e2] rad for n = 1000; n = 25000 is skipped
};

// Keeps the reference's own rounding (~eps |psi|) well below the 1e-12 tolerance: |psi| <= 3.5e3 rad.
bool phase_in_range(const QuadPhase& p, int n) {
  const double jmax = n - 1;
  return std::abs(p.c0) + std::abs(p.c1) * jmax + std::abs(p.c2) * jmax * jmax <= 3.5e3;
}

std::vector<cd> random_data(int n, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<cd> x(static_cast<std::size_t>(n));
  for (auto& v : x) v = cd(u(gen), u(gen));
  return x;
}

TEST(Phasor, QuadPhasorMatchesDirectExp) {
  for (int n : kLengths)
    for (const QuadPhase& p : kPhases) {
      if (!phase_in_range(p, n)) continue;
      std::vector<cd> out(static_cast<std::size_t>(n));
      dsrsic::detail::quad_phasor(p, n, out.data());
      double err = 0.0;
      for (int j = 0; j < n; ++j)
        err = std::max(err, std::abs(out[j] - dsrsic_test::quad_exp(p.c0, p.c1, p.c2, j)));
      EXPECT_LE(err, kElemTol) << "n=" << n << " c=(" << p.c0 << ", " << p.c1 << ", " << p.c2 << ")";
    }
}

TEST(Phasor, QuadPhasorHasUnitModulus) {
  // Drift of |r|: |q| picks up ~eps per step and r accumulates it, so within one 64-sample block the
  // modulus error grows like j^2/2 eps <= 2.3e-13 (measured 1.03e-13 here). Tolerance 5e-13.
  const QuadPhase p{1.0e3, 0.04, 1.6e-6};
  const int n = 25000;
  std::vector<cd> out(n);
  dsrsic::detail::quad_phasor(p, n, out.data());
  double err = 0.0;
  for (const cd& v : out) err = std::max(err, std::abs(std::abs(v) - 1.0));
  EXPECT_LE(err, 5e-13);
}

TEST(Phasor, DotPhasorMatchesDirectSum) {
  std::uint64_t seed = 11;
  for (int n : kLengths)
    for (const QuadPhase& p : kPhases) {
      if (!phase_in_range(p, n)) continue;
      const std::vector<cd> x = random_data(n, seed++);
      cd ref = 0.0;
      double scale = 0.0;
      for (int j = 0; j < n; ++j) {
        ref += x[j] * dsrsic_test::quad_exp(p.c0, p.c1, p.c2, j);
        scale += std::abs(x[j]);
      }
      const cd got = dsrsic::detail::dot_phasor(x.data(), n, p);
      EXPECT_LE(std::abs(got - ref), kSumTol * scale)
          << "n=" << n << " c=(" << p.c0 << ", " << p.c1 << ", " << p.c2 << ")";
    }
}

TEST(Phasor, MomentsPhasorMatchesDirectSums) {
  // Two time axes: the working axis of a decimated CPI (t0 = 12 / fs, dt = 25 / fs, fs = 25 MHz) and
  // an integer axis (t0 = 0, dt = 1) whose t^7 reaches 25000^7 ~ 6e30 (relative accuracy is what counts).
  struct Axis {
    double t0, dt;
  };
  const Axis axes[] = {{12.0 / 25e6, 25.0 / 25e6}, {0.0, 1.0}, {-3.0e-4, 7.0e-7}};
  const int moment_counts[] = {1, 5, 8};
  std::uint64_t seed = 101;
  for (int n : kLengths)
    for (const QuadPhase& p : kPhases) {
      if (!phase_in_range(p, n)) continue;
      const std::vector<cd> x = random_data(n, seed++);
      for (const Axis& ax : axes)
        for (int nm : moment_counts) {
          std::vector<cd> got(8, cd(-7.0, -7.0));  // sentinel beyond nm must stay untouched
          dsrsic::detail::moments_phasor(x.data(), n, p, ax.t0, ax.dt, nm, got.data());
          for (int l = 0; l < nm; ++l) {
            cd ref = 0.0;
            double scale = 0.0;
            for (int j = 0; j < n; ++j) {
              const double t = ax.t0 + ax.dt * j;
              const double tl = std::pow(t, l);
              ref += tl * x[j] * dsrsic_test::quad_exp(p.c0, p.c1, p.c2, j);
              scale += std::abs(tl) * std::abs(x[j]);
            }
            EXPECT_LE(std::abs(got[l] - ref), kSumTol * scale)
                << "n=" << n << " l=" << l << " t0=" << ax.t0 << " dt=" << ax.dt << " c=(" << p.c0
                << ", " << p.c1 << ", " << p.c2 << ")";
          }
          for (int l = nm; l < 8; ++l) EXPECT_EQ(got[l], cd(-7.0, -7.0)) << "moment " << l << " written";
        }
    }
}

TEST(Phasor, AddConjPhasorMatchesDirect) {
  const cd alphas[] = {cd(1.0, 0.0), cd(-0.3, 2.2), cd(0.0, -1.0)};
  std::uint64_t seed = 1001;
  for (int n : kLengths)
    for (const QuadPhase& p : kPhases) {
      if (!phase_in_range(p, n)) continue;
      for (const cd& alpha : alphas) {
        const std::vector<cd> x0 = random_data(n, seed++);
        std::vector<cd> x = x0;
        dsrsic::detail::add_conj_phasor(x.data(), n, p, alpha);
        double err = 0.0;
        for (int j = 0; j < n; ++j)
          err = std::max(err,
                         std::abs(x[j] - (x0[j] + alpha * std::conj(dsrsic_test::quad_exp(p.c0, p.c1, p.c2, j)))));
        EXPECT_LE(err, kElemTol * std::abs(alpha)) << "n=" << n << " alpha=" << alpha;
      }
    }
}

TEST(Phasor, AddThenSubtractRestoresData) {
  // x + alpha e^{-i psi} - alpha e^{-i psi} == x up to two roundings per element (|x|, |alpha| ~ 1).
  const QuadPhase p{1.0e3, 0.04, 1.6e-6};
  const int n = 25000;
  const std::vector<cd> x0 = random_data(n, 7);
  std::vector<cd> x = x0;
  dsrsic::detail::add_conj_phasor(x.data(), n, p, cd(0.8, -0.6));
  dsrsic::detail::add_conj_phasor(x.data(), n, p, -cd(0.8, -0.6));
  double err = 0.0;
  for (int j = 0; j < n; ++j) err = std::max(err, std::abs(x[j] - x0[j]));
  EXPECT_LE(err, 1e-15);
}

}  // namespace
