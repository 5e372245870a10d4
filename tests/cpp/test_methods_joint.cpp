// The joint dictionary, Joint-OMP and Joint-SPICE (cpp/include/dsrsic/methods/) against the direct
// references of tests/cpp/reference/direct.hpp (every phase from std::polar, every sum a plain loop).
// Tolerances: adjoint vs direct correlation 1e-10 relative (phasor recurrences vs closed-form phases of up to
// ~1e3 rad: 1e-13 per term); adjointness <D c, y> = <c, D^H y> 1e-12 relative; OMP noise-free amplitudes 1e-9.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dsrsic/methods/joint_dictionary.hpp"
#include "dsrsic/methods/joint_omp.hpp"
#include "dsrsic/methods/joint_spice.hpp"
#include "dsrsic/simulate.hpp"
#include "reference/direct.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using dsrsic_test::cd;
using dsrsic_test::kDeg;
using dsrsic_test::kSmallSampling;
using dsrsic_test::kSmallUla;

TEST(MethodsJointDictionary, AdjointMatchesDirectCorrelation) {
  const SearchGrid g = dsrsic_test::small_grid();  // 9 x 3 x 9 x 3, every axis non-trivial
  for (int D : {1, 7}) {
    const JointDictionary dict(kSmallUla, kSmallSampling, g, D);
    const CMatrix X = dsrsic_test::gaussian(8, 1000, 1.0, 21 + D);
    const CMatrix y = dict.working_data(X);
    CVector c;
    dict.adjoint(y, c, 2);
    const auto times = dsrsic_test::work_times(kSmallSampling.fs, 1000, 1);
    std::vector<double> tw;
    for (int k = 0; k < 1000; k += D) tw.push_back(times[k]);
    double err = 0.0, nrm = 0.0;
    for (long long j = 0; j < dict.n_atoms(); j += 5) {
      const auto p = dict.parameters(j);
      const cd ref = dsrsic_test::correlate(y, kSmallUla.wavenumber(), kSmallUla.spacing, tw,
                                            std::sin(p[0] * kDeg), p[1], p[2], p[3]);
      err += std::norm(c[j] - ref);
      nrm += std::norm(ref);
      // The explicit atom is the closed form too.
      if (j % 50 == 0) {
        const CMatrix A = dict.atom(j);
        const CMatrix Ad = dsrsic_test::atom(8, kSmallUla.wavenumber(), kSmallUla.spacing, tw,
                                             std::sin(p[0] * kDeg), p[1], p[2], p[3]);
        EXPECT_LT((A - Ad).cwiseAbs().maxCoeff(), 1e-11);
      }
    }
    EXPECT_LT(std::sqrt(err / nrm), 1e-10) << "D " << D;
  }
}

TEST(MethodsJointDictionary, ForwardIsTheAdjointAndThreadInvariant) {
  const JointDictionary dict(kSmallUla, kSmallSampling, dsrsic_test::small_grid(), 3);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  CVector c(dict.n_atoms());
  for (auto& v : c) v = {n01(rng), n01(rng)};
  const CMatrix y = dsrsic_test::gaussian(8, dict.n_samples(), 1.0, 6);
  CMatrix Dc1, Dc2;
  CVector Dy1, Dy2;
  dict.forward(c, Dc1, 1);
  dict.forward(c, Dc2, 2);
  dict.adjoint(y, Dy1, 1);
  dict.adjoint(y, Dy2, 2);
  EXPECT_TRUE(Dc1 == Dc2);
  EXPECT_TRUE(Dy1 == Dy2);
  const cd lhs = Eigen::Map<const CVector>(y.data(), y.size()).dot(Eigen::Map<const CVector>(Dc1.data(), y.size()));
  const cd rhs = Dy1.dot(c);
  EXPECT_LT(std::abs(lhs - rhs) / std::abs(lhs), 1e-12);
}

TEST(MethodsJointDictionary, RefusesAliasingAndOversizedGrids) {
  // v_r band 4000 m/s / 0.2 m = 20 kHz: D = 50 leaves fs/D = 20 kHz.
  EXPECT_INVALID(JointDictionary(kSmallUla, kSmallSampling, dsrsic_test::small_grid(), 50), "alias");
  EXPECT_NO_THROW(JointDictionary(kSmallUla, kSmallSampling, dsrsic_test::small_grid(), 49));
  // 3601 x 101 x 1601 x 3 atoms: 27 GB of coefficients.
  const SearchGrid huge(Grid(-90, 90, 3601), Grid(-0.5, 0.5, 101), Grid(-2000, 2000, 1601), Grid(-100, 100, 3));
  EXPECT_INVALID(JointOmp(kSmallUla, kSmallSampling, huge), "memory budget");
  EXPECT_INVALID(JointDictionary(kSmallUla, kSmallSampling, dsrsic_test::small_grid(), 0), "decimation");
}

// Two on-grid (theta0, v_r) atoms, omega_e = a_r = 0 axes of one point.
SearchGrid joint_grid() {
  return SearchGrid(Grid(-30.0, 30.0, 31), Grid(0.0, 0.0, 1), Grid(-2000.0, 2000.0, 21), Grid(0.0, 0.0, 1));
}

CMatrix two_atoms(const Sampling& s) {
  return simulate(kSmallUla, s, {Target(10.0, 0.0, 600.0, 0.0, {1.0, 0.5}), Target(-16.0, 0.0, -1400.0, 0.0, {0.0, -0.6})},
                  0.0, 0, 1);
}

TEST(MethodsJointOmp, NoiseFreeOnGridAtomsExact) {
  const CMatrix X = two_atoms(kSmallSampling);
  const MethodResult r1 = JointOmp(kSmallUla, kSmallSampling, joint_grid(), {4, 1}).estimate(X, 2);
  const MethodResult r2 = JointOmp(kSmallUla, kSmallSampling, joint_grid(), {4, 2}).estimate(X, 2);
  ASSERT_EQ(r1.targets.size(), 2u);
  EXPECT_EQ(r1.targets[0].theta0_deg, 10.0);
  EXPECT_EQ(r1.targets[0].v_r, 600.0);
  EXPECT_EQ(r1.targets[1].theta0_deg, -16.0);
  EXPECT_EQ(r1.targets[1].v_r, -1400.0);
  EXPECT_LT(std::abs(r1.targets[0].amplitude - cdouble(1.0, 0.5)), 1e-9);
  EXPECT_LT(std::abs(r1.targets[1].amplitude - cdouble(0.0, -0.6)), 1e-9);
  EXPECT_LT(r1.targets[1].residual_energy, 1e-18);
  EXPECT_TRUE(std::isnan(r1.targets[0].omega_e));
  EXPECT_TRUE(std::isnan(r1.targets[0].a_r));
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(r1.targets[p].grid_index, r2.targets[p].grid_index);
    EXPECT_EQ(r1.targets[p].amplitude, r2.targets[p].amplitude);
  }
}

TEST(MethodsJointSpice, NoiseFreeOnGridAtomsAndMonotoneObjective) {
  const Sampling s(1.0e6, 200);  // T = 0.2 ms
  const SearchGrid g(Grid(-30.0, 30.0, 16), Grid(0.0, 0.0, 1), Grid(-2000.0, 2000.0, 11), Grid(0.0, 0.0, 1));
  const CMatrix X = simulate(kSmallUla, s, {Target(10.0, 0.0, 400.0, 0.0, {1.0, 0.5}), Target(-18.0, 0.0, -1200.0)},
                             0.0, 0, 1);
  JointSpiceOptions o;
  o.decimation = 2;
  o.max_iterations = 40;
  o.tol = 1e-6;
  o.n_threads = 1;
  const MethodResult r = JointSpice(kSmallUla, s, g, o).estimate(X, 2);
  ASSERT_EQ(r.targets.size(), 2u);
  EXPECT_EQ(r.targets[0].theta0_deg, 10.0);
  EXPECT_EQ(r.targets[0].v_r, 400.0);
  EXPECT_EQ(r.targets[1].theta0_deg, -18.0);
  EXPECT_EQ(r.targets[1].v_r, -1200.0);
  EXPECT_LT(std::abs(r.targets[0].amplitude - cdouble(1.0, 0.5)), 1e-9);
  ASSERT_GE(r.objective.size(), 2u);
  for (size_t i = 1; i < r.objective.size(); ++i) EXPECT_LE(r.objective[i], r.objective[i - 1] * (1.0 + 1e-9)) << i;
  o.n_threads = 2;
  const MethodResult r2 = JointSpice(kSmallUla, s, g, o).estimate(X, 2);
  EXPECT_EQ(r.objective, r2.objective);
  EXPECT_INVALID(JointSpice(kSmallUla, s, g, o).estimate(X, 0), "n_targets");
  o.tol = 0.0;
  EXPECT_INVALID(JointSpice(kSmallUla, s, g, o), "tol");
}

}  // namespace
