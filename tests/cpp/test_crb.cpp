// dsrsic::crb (dsrsic/crb.hpp): the FIM against an explicit Jacobian built with std::polar (small M, K),
// closed-form bounds (static-ULA DOA bound, single-tone frequency bound), rank-deficient cases reported as
// +inf (never NaN) and argument validation naming the field.
//
// Tolerances: FIM vs explicit Jacobian 1e-11 relative (Frobenius); closed forms 1e-6 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "dsrsic/crb.hpp"
#include "reference/direct.hpp"
#include "support.hpp"

namespace {

using namespace dsrsic;
using dsrsic_test::cd;
using dsrsic_test::kDeg;
using dsrsic_test::kPi;

constexpr double kLam = 0.2, kD = 0.1;
const double kK0 = 2.0 * kPi / kLam;
const double kInf = std::numeric_limits<double>::infinity();


// FIM = 2/sigma^2 Re(J^H J) from the explicit Jacobian (rows (m, k), columns 6 p + c).
Eigen::MatrixXd direct_fim(const Ula& ula, const Sampling& smp, const std::vector<Target>& tg, double sigma2) {
  const int M = ula.n_sensors, K = smp.n_snapshots, P = static_cast<int>(tg.size());
  Eigen::MatrixXcd J(M * K, 6 * P);
  for (int p = 0; p < P; ++p) {
    const double th = tg[p].theta0_deg * kDeg;
    const cd a = tg[p].amplitude, mj(0.0, -1.0);
    for (int m = 0; m < M; ++m) {
      for (int k = 0; k < K; ++k) {
        const double t = k / smp.fs;
        const cd A = std::polar(
            1.0, -dsrsic_test::psi(kK0, kD, m, std::sin(th), tg[p].omega_e, tg[p].v_r, tg[p].a_r, t));
        const int row = m * K + k;
        J(row, 6 * p + 0) = mj * kK0 * double(m) * kD * std::cos(th) * a * A;
        J(row, 6 * p + 1) = mj * kK0 * double(m) * kD * t * a * A;
        J(row, 6 * p + 2) = mj * kK0 * t * a * A;
        J(row, 6 * p + 3) = mj * kK0 * 0.5 * t * t * a * A;
        J(row, 6 * p + 4) = A;
        J(row, 6 * p + 5) = cd(0.0, 1.0) * A;
      }
    }
  }
  return (2.0 / sigma2) * (J.adjoint() * J).real();
}

TEST(crb, FimMatchesExplicitJacobian) {
  std::mt19937_64 gen(20240611);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const int M = 1 + trial % 4, K = 50 + 37 * trial, P = 1 + trial % 3;
    const Ula ula(M, kD, kLam);
    const Sampling smp(K / (0.5e-3 + 1.5e-3 * u(gen)), K);
    std::vector<Target> tg;
    for (int p = 0; p < P; ++p)
      tg.emplace_back(-60.0 + 120.0 * u(gen), u(gen) - 0.5, 10000.0 * (u(gen) - 0.5), 200.0 * (u(gen) - 0.5),
                      std::polar(0.3 + u(gen), 2.0 * kPi * u(gen)));
    CrbOptions opts;
    opts.noise_power = 0.2 + u(gen);
    const CrbResult r = crb(ula, smp, tg, opts);
    const Eigen::MatrixXd F = direct_fim(ula, smp, tg, opts.noise_power);
    EXPECT_LE((r.fim - F).norm(), 1e-11 * F.norm()) << "trial " << trial;
    EXPECT_TRUE(r.fim == r.fim.transpose());
    ASSERT_EQ(r.targets.size(), tg.size());
    ASSERT_EQ(r.covariance.rows(), 6 * P);
    EXPECT_FALSE(r.covariance.hasNaN());
  }
}

TEST(crb, CovarianceInvertsReducedFim) {
  const Ula ula(6, kD, kLam);
  const Sampling smp(4e5, 400);
  const std::vector<Target> tg = {Target(10, 0.1, 1500, 0, {1.0, 0.0}), Target(-20, -0.2, -900, 30, {0.0, 0.6})};
  CrbOptions opts;
  opts.known = {Param::OmegaE, Param::AR};
  const CrbResult r = crb(ula, smp, tg, opts);
  std::vector<int> free_idx;
  for (int p = 0; p < 2; ++p)
    for (int c : {0, 2, 4, 5}) free_idx.push_back(6 * p + c);
  const int n = static_cast<int>(free_idx.size());
  Eigen::MatrixXd Fr(n, n), Cr(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      Fr(a, b) = r.fim(free_idx[a], free_idx[b]);
      Cr(a, b) = r.covariance(free_idx[a], free_idx[b]);
    }
  // Compare in unit-diagonal scaling (the raw entries span many orders of magnitude).
  const Eigen::VectorXd s = Fr.diagonal().cwiseSqrt();
  const Eigen::MatrixXd prod = s.asDiagonal().inverse() * Fr * Cr * s.asDiagonal();
  EXPECT_LE((prod - Eigen::MatrixXd::Identity(n, n)).norm(), 1e-10);
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(r.targets[p].omega_e, 0.0);
    EXPECT_EQ(r.targets[p].a_r, 0.0);
    EXPECT_EQ(r.covariance.row(6 * p + 1).norm(), 0.0);
    EXPECT_EQ(r.covariance.col(6 * p + 3).norm(), 0.0);
    EXPECT_DOUBLE_EQ(r.targets[p].v_r, std::sqrt(r.covariance(6 * p + 2, 6 * p + 2)));
    EXPECT_DOUBLE_EQ(r.targets[p].theta0_deg, std::sqrt(r.covariance(6 * p, 6 * p)) / kDeg);
  }
}

// var(sin theta0) = 6 sigma^2 / (|alpha|^2 K (k0 d)^2 M (M^2 - 1)) with omega_e, v_r, a_r known (the time
// phase is known, so the K snapshots add coherently: one complex tone in m = 0..M-1, K looks).
TEST(crb, StaticUlaDoaBound) {
  for (int M : {2, 5, 16}) {
    for (double th : {0.0, -40.0, 65.0}) {
      const int K = 300;
      const double sigma2 = 0.7;
      const cd alpha = std::polar(0.4, 0.3);
      CrbOptions opts;
      opts.noise_power = sigma2;
      opts.known = {Param::OmegaE, Param::VR, Param::AR};
      const CrbResult r = crb(Ula(M, kD, kLam), Sampling(3e5, K), {Target(th, 0.2, -1700, 40, alpha)}, opts);
      const double var_s = 6 * sigma2 / (std::norm(alpha) * K * std::pow(kK0 * kD, 2) * M * (M * M - 1.0));
      const double expected = std::sqrt(var_s) / std::cos(th * kDeg) / kDeg;
      EXPECT_NEAR(r.targets[0].theta0_deg / expected, 1.0, 1e-6) << "M = " << M << ", theta0 = " << th;
      EXPECT_EQ(r.targets[0].v_r, 0.0);
    }
  }
}

// var(f) = 6 sigma^2 fs^2 / ((2 pi)^2 |alpha|^2 M K (K^2 - 1)), var(v_r) = lambda^2 var(f), for one tone
// (theta0, omega_e, a_r known, or M = 1 where theta0 and omega_e do not enter the model at all).
TEST(crb, SingleToneBound) {
  const int K = 500;
  const double fs = 5e5, sigma2 = 2.0;
  const cd alpha(1.3, -0.4);
  for (int M : {1, 2, 7}) {
    for (bool theta_known : {true, false}) {
      if (!theta_known && M > 1) continue;
      CrbOptions opts;
      opts.noise_power = sigma2;
      opts.known = theta_known ? std::vector<Param>{Param::Theta0, Param::OmegaE, Param::AR}
                               : std::vector<Param>{Param::AR};
      const CrbResult r = crb(Ula(M, kD, kLam), Sampling(fs, K), {Target(12.0, 0.3, 2500, -30, alpha)}, opts);
      const double var_f = 6 * sigma2 * fs * fs / (4 * kPi * kPi * std::norm(alpha) * M * K * (K * double(K) - 1));
      EXPECT_NEAR(r.targets[0].v_r / (kLam * std::sqrt(var_f)), 1.0, 1e-6) << "M = " << M;
      EXPECT_EQ(r.targets[0].theta0_deg, theta_known ? 0.0 : kInf);
      EXPECT_EQ(r.targets[0].omega_e, theta_known ? 0.0 : kInf);
    }
  }
}

TEST(crb, RankDeficiencyIsInfNeverNaN) {
  // M = 1: theta0 and omega_e unidentifiable, v_r and a_r finite.
  {
    const CrbResult r = crb(Ula(1, kD, kLam), Sampling(1e5, 100),
                            {Target(10.0, 0.1, 500.0, 3.0), Target(-5.0, 0.0, -800.0, 0.0, {0.5, 0.0})}, {});
    for (const auto& b : r.targets) {
      EXPECT_EQ(b.theta0_deg, kInf);
      EXPECT_EQ(b.omega_e, kInf);
      EXPECT_TRUE(std::isfinite(b.v_r) && b.v_r > 0);
      EXPECT_TRUE(std::isfinite(b.a_r) && b.a_r > 0);
    }
    EXPECT_FALSE(r.covariance.hasNaN());
    EXPECT_TRUE(r.fim.allFinite());
  }
  // Two identical targets with equal amplitudes: not separable at all.
  {
    const Target t(10.0, 0.1, 500.0, 3.0);
    const CrbResult r = crb(Ula(4, kD, kLam), Sampling(1e5, 100), {t, t}, {});
    for (const auto& b : r.targets) {
      EXPECT_EQ(b.theta0_deg, kInf);
      EXPECT_EQ(b.omega_e, kInf);
      EXPECT_EQ(b.v_r, kInf);
      EXPECT_EQ(b.a_r, kInf);
    }
    EXPECT_FALSE(r.covariance.hasNaN());
  }
  // Zero amplitude: no motion parameter enters the data.
  {
    const CrbResult r = crb(Ula(4, kD, kLam), Sampling(1e5, 100), {Target(10.0, 0.1, 500.0, 3.0, 0.0)}, {});
    EXPECT_EQ(r.targets[0].theta0_deg, kInf);
    EXPECT_EQ(r.targets[0].a_r, kInf);
    EXPECT_FALSE(r.covariance.hasNaN());
  }
}

TEST(crb, Validation) {
  const Ula ula(4, kD, kLam);
  const Sampling smp(1e5, 100);
  const std::vector<Target> tg = {Target(5.0, 0.0, 100.0)};
  CrbOptions bad;
  bad.noise_power = 0.0;
  EXPECT_INVALID(crb(ula, smp, tg, bad), "noise_power");
  bad.noise_power = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID(crb(ula, smp, tg, bad), "noise_power");
  bad.noise_power = kInf;
  EXPECT_INVALID(crb(ula, smp, tg, bad), "noise_power");
  CrbOptions dup;
  dup.known = {Param::VR, Param::AR, Param::VR};
  EXPECT_INVALID(crb(ula, smp, tg, dup), "known: duplicate entry v_r");
  CrbOptions out_of_range;
  out_of_range.known = {static_cast<Param>(7)};
  EXPECT_INVALID(crb(ula, smp, tg, out_of_range), "known[0]");
  EXPECT_INVALID(crb(ula, smp, {}, CrbOptions{}), "targets");
  std::vector<Target> bad_t = {Target(5.0), Target(1.0)};
  bad_t[1].theta0_deg = 100.0;
  EXPECT_INVALID(crb(ula, smp, bad_t, CrbOptions{}), "targets[1].theta0_deg");
  bad_t[1] = Target(1.0);
  bad_t[1].v_r = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID(crb(ula, smp, bad_t, CrbOptions{}), "targets[1].v_r");
}

}  // namespace
