// FftPlan and ChirpZ (dsrsic/detail/fft.hpp) against direct O(n^2) sums in long double, against
// Eigen::FFT (kissfft, the transform they replace) and on the DFT identities (round trip, linearity,
// Parseval), plus in-place use, thread safety and the argument checks.
//
// Error metric: relative 2-norm error ||X - X_ref||_2 / ||X_ref||_2 (house style: relative 2-norm).
// Tolerances (per precision, for random complex normal input):
//   double: kTolD * max(1, log2 n), kTolD = 1e-15
//   float:  kTolF * max(1, log2 n), kTolF = 1e-6
// For the chirp-z transform n is the FFT length L of its convolution. Measured on these inputs (x86-64,
// GCC 12): double <= 2.6e-16 on the Stockham path (n <= 4096), <= 5.6e-16 through Bluestein (n = 4999),
// <= 5.8e-16 for the chirp-z, also at f0 = 1e6 + 0.1 or df = 37; float <= 2.8e-7. The tolerances thus
// leave a margin of ~10x at small n and more at large n. The long-double references are exact to ~1e-19
// relative, far below these tolerances.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "dsrsic/detail/fft.hpp"

namespace {

using dsrsic::detail::ChirpZ;
using dsrsic::detail::FftPlan;
using dsrsic::detail::FftScale;
using dsrsic::detail::kMaxFftLength;
using ld = long double;
using cld = std::complex<long double>;

constexpr double kTolD = 1e-15;
constexpr double kTolF = 1e-6;
constexpr ld kPiL = 3.14159265358979323846264338327950288L;

const int kLengths[] = {1, 2, 3, 4, 5, 7, 8, 16, 31, 64, 100, 125, 128, 500, 1000, 1024, 2048, 4000, 4096, 4999};

template <class T>
double tol_for(int n) {
  const double base = std::is_same<T, float>::value ? kTolF : kTolD;
  return base * std::max(1.0, std::log2(static_cast<double>(n)));
}

template <class T>
std::vector<std::complex<T>> random_vector(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<std::complex<T>> x(static_cast<std::size_t>(n));
  for (auto& v : x) v = std::complex<T>(static_cast<T>(g(rng)), static_cast<T>(g(rng)));
  return x;
}

// Direct DFT in long double: X[k] = sum_j x[j] exp(sign 2 pi i (j k mod n) / n), index reduced exactly.
template <class T>
std::vector<cld> direct_dft(const std::vector<std::complex<T>>& x, int sign) {
  const int n = static_cast<int>(x.size());
  std::vector<cld> root(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    const ld a = sign * 2.0L * kPiL * r / n;
    root[r] = cld(std::cos(a), std::sin(a));
  }
  std::vector<cld> out(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    cld acc = 0;
    for (int j = 0; j < n; ++j)
      acc += cld(x[j].real(), x[j].imag()) * root[(static_cast<std::int64_t>(j) * k) % n];
    out[k] = acc;
  }
  return out;
}

// frac(a * m) in cycles, in [0, 1), for a double a and an integer m < 2^53: a m = hi + lo exactly (lo by
// fma), hi reduced by fmod (exact), so the result carries only the final rounding (~1e-16 * 1 cycle).
ld frac_product(double a, std::int64_t m) {
  const double md = static_cast<double>(m);
  const double hi = a * md, lo = std::fma(a, md, -hi);
  ld f = static_cast<ld>(std::fmod(hi, 1.0)) + static_cast<ld>(lo);
  f -= std::floor(f);
  return f;
}

// Direct chirp-z: X_k = sum_n x[n] exp(-2 pi i (f0 + k df) n), with the phase (f0 n + df k n) reduced
// modulo 1 exactly (frac_product), so the reference stays exact to rounding for any |f0|, |df| and k n;
// the sum and the exponentials in long double.
template <class T>
std::vector<cld> direct_czt(const std::vector<std::complex<T>>& x, int m, double f0, double df) {
  std::vector<cld> out(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    cld acc = 0;
    for (std::size_t n = 0; n < x.size(); ++n) {
      const std::int64_t ni = static_cast<std::int64_t>(n);
      const ld a = -2.0L * kPiL * (frac_product(f0, ni) + frac_product(df, ni * k));
      acc += cld(x[n].real(), x[n].imag()) * cld(std::cos(a), std::sin(a));
    }
    out[k] = acc;
  }
  return out;
}

template <class A, class B>
double rel_err(const std::vector<A>& got, const std::vector<B>& ref) {
  ld num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const cld g(got[i].real(), got[i].imag()), r(ref[i].real(), ref[i].imag());
    num += std::norm(g - r);
    den += std::norm(r);
  }
  return static_cast<double>(std::sqrt(num / den));
}

template <class T>
class FftTyped : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(FftTyped, Precisions);

TYPED_TEST(FftTyped, ForwardAndInverseMatchDirectDft) {
  using T = TypeParam;
  for (int n : kLengths) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    const auto x = random_vector<T>(n, 1000 + n);
    std::vector<std::complex<T>> out(n);
    plan.forward(x.data(), out.data());
    EXPECT_LE(rel_err(out, direct_dft(x, -1)), tol_for<T>(n));
    plan.inverse(x.data(), out.data());
    EXPECT_LE(rel_err(out, direct_dft(x, +1)), tol_for<T>(n));
  }
}

TYPED_TEST(FftTyped, RoundTripRestoresInput) {
  using T = TypeParam;
  for (int n : kLengths) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    const auto x = random_vector<T>(n, 2000 + n);
    std::vector<std::complex<T>> X(n), y(n);
    plan.forward(x.data(), X.data());
    plan.inverse(X.data(), y.data(), FftScale::ByLength);
    EXPECT_LE(rel_err(y, x), 2 * tol_for<T>(n));
    // Unscaled inverse is n times the scaled one.
    std::vector<std::complex<T>> z(n);
    plan.inverse(X.data(), z.data(), FftScale::Unscaled);
    for (auto& v : z) v /= static_cast<T>(n);
    EXPECT_LE(rel_err(z, x), 2 * tol_for<T>(n));
  }
}

TYPED_TEST(FftTyped, Linearity) {
  using T = TypeParam;
  const std::complex<T> a(T(0.7), T(-1.3)), b(T(-2.1), T(0.4));
  for (int n : kLengths) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    const auto x = random_vector<T>(n, 3000 + n), y = random_vector<T>(n, 4000 + n);
    std::vector<std::complex<T>> s(n), X(n), Y(n), S(n), comb(n);
    for (int j = 0; j < n; ++j) s[j] = a * x[j] + b * y[j];
    plan.forward(x.data(), X.data());
    plan.forward(y.data(), Y.data());
    plan.forward(s.data(), S.data());
    for (int k = 0; k < n; ++k) comb[k] = a * X[k] + b * Y[k];
    EXPECT_LE(rel_err(S, comb), 4 * tol_for<T>(n));
  }
}

TYPED_TEST(FftTyped, Parseval) {
  using T = TypeParam;
  for (int n : kLengths) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    const auto x = random_vector<T>(n, 5000 + n);
    std::vector<std::complex<T>> X(n);
    plan.forward(x.data(), X.data());
    ld ex = 0, eX = 0;
    for (int j = 0; j < n; ++j) ex += std::norm(cld(x[j].real(), x[j].imag()));
    for (int k = 0; k < n; ++k) eX += std::norm(cld(X[k].real(), X[k].imag()));
    // ||X||^2 = n ||x||^2; relative error of a squared norm ~ 2 x that of the transform
    EXPECT_NEAR(static_cast<double>(eX / (n * ex)), 1.0, 2 * tol_for<T>(n));
  }
}

TYPED_TEST(FftTyped, InPlaceAndCallerScratchAreBitIdentical) {
  using T = TypeParam;
  for (int n : kLengths) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    const auto x = random_vector<T>(n, 6000 + n);
    for (const bool inv : {false, true}) {
      std::vector<std::complex<T>> ref(n), in_place = x, own(n);
      std::vector<std::complex<T>> scratch(plan.scratch_size());
      if (inv) {
        plan.inverse(x.data(), ref.data());
        plan.inverse(in_place.data(), in_place.data());
        plan.inverse(x.data(), own.data(), scratch.data());
      } else {
        plan.forward(x.data(), ref.data());
        plan.forward(in_place.data(), in_place.data());
        plan.forward(x.data(), own.data(), scratch.data());
      }
      for (int k = 0; k < n; ++k) {
        ASSERT_EQ(in_place[k], ref[k]) << "k = " << k << (inv ? " (inverse)" : " (forward)");
        ASSERT_EQ(own[k], ref[k]) << "k = " << k << (inv ? " (inverse)" : " (forward)");
      }
    }
  }
}

TYPED_TEST(FftTyped, AgreesWithEigenFft) {
  using T = TypeParam;
  for (int n : kLengths) {
    if (n == 1) continue;  // Eigen 3.4's kissfft segfaults for n = 1 (FftPlan handles it: see the DFT test)
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    const auto x = random_vector<T>(n, 7000 + n);
    Eigen::FFT<T> eig;  // default flags: unscaled forward, inverse scaled by 1/n
    std::vector<std::complex<T>> ours(n), theirs(n);
    plan.forward(x.data(), ours.data());
    eig.fwd(theirs.data(), x.data(), n);
    EXPECT_LE(rel_err(ours, theirs), 2 * tol_for<T>(n));
    plan.inverse(x.data(), ours.data(), FftScale::ByLength);
    eig.inv(theirs.data(), x.data(), n);
    EXPECT_LE(rel_err(ours, theirs), 2 * tol_for<T>(n));
    eig.SetFlag(Eigen::FFT<T>::Unscaled);
    plan.inverse(x.data(), ours.data(), FftScale::Unscaled);
    eig.inv(theirs.data(), x.data(), n);
    EXPECT_LE(rel_err(ours, theirs), 2 * tol_for<T>(n));
  }
}

// Lane layout helpers: sequence l of four, value j at (8 j + l, 8 j + 4 + l).
template <class T>
std::vector<T> to_lanes(const std::vector<std::vector<std::complex<T>>>& seqs, int n) {
  std::vector<T> out(static_cast<std::size_t>(8) * n, T(0));
  for (std::size_t l = 0; l < seqs.size(); ++l)
    for (int j = 0; j < n; ++j) {
      out[8 * j + l] = seqs[l][j].real();
      out[8 * j + 4 + l] = seqs[l][j].imag();
    }
  return out;
}

template <class T>
std::vector<std::complex<T>> lane(const std::vector<T>& data, int l, int n) {
  std::vector<std::complex<T>> out(n);
  for (int j = 0; j < n; ++j) out[j] = std::complex<T>(data[8 * j + l], data[8 * j + 4 + l]);
  return out;
}

TYPED_TEST(FftTyped, LanesMatchDirectDftAndSingleTransforms) {
  using T = TypeParam;
  for (int n : kLengths) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    std::vector<std::vector<std::complex<T>>> x;
    for (int l = 0; l < 4; ++l) x.push_back(random_vector<T>(n, 8000 + 10 * n + l));
    const std::vector<T> in = to_lanes(x, n);
    for (const bool inv : {false, true}) {
      SCOPED_TRACE(inv ? "inverse" : "forward");
      std::vector<T> out(in.size()), in_place = in, own(in.size()), scratch(plan.lanes_scratch_size());
      if (inv) {
        plan.inverse_lanes(in.data(), out.data());
        plan.inverse_lanes(in_place.data(), in_place.data());
        plan.inverse_lanes(in.data(), own.data(), scratch.data());
      } else {
        plan.forward_lanes(in.data(), out.data());
        plan.forward_lanes(in_place.data(), in_place.data());
        plan.forward_lanes(in.data(), own.data(), scratch.data());
      }
      for (int l = 0; l < 4; ++l) {
        SCOPED_TRACE("lane " + std::to_string(l));
        const auto got = lane(out, l, n);
        EXPECT_LE(rel_err(got, direct_dft(x[l], inv ? +1 : -1)), tol_for<T>(n));
        std::vector<std::complex<T>> single(n);
        inv ? plan.inverse(x[l].data(), single.data()) : plan.forward(x[l].data(), single.data());
        EXPECT_LE(rel_err(got, single), 2 * tol_for<T>(n));
        if (plan.uses_bluestein()) {  // each lane through the one-sequence path: the same bits
          for (int k = 0; k < n; ++k) ASSERT_EQ(got[k], single[k]) << "k = " << k;
        }
      }
      for (std::size_t i = 0; i < out.size(); ++i) {  // in place and caller scratch: the same bits
        ASSERT_EQ(in_place[i], out[i]) << "i = " << i;
        ASSERT_EQ(own[i], out[i]) << "i = " << i;
      }
    }
  }
}

TYPED_TEST(FftTyped, LanesAreIndependentAndScaleByLength) {
  using T = TypeParam;
  for (int n : {1, 5, 125, 500, 1009}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<T> plan(n);
    const auto x = random_vector<T>(n, 9000 + n);
    // the same sequence in lane 2 beside zeros and beside other data: bit-identical results in lane 2
    const std::vector<std::complex<T>> zero(n, std::complex<T>(0, 0));
    std::vector<T> a = to_lanes<T>({zero, zero, x, zero}, n);
    std::vector<T> b = to_lanes<T>({random_vector<T>(n, 1), random_vector<T>(n, 2), x, random_vector<T>(n, 3)}, n);
    plan.inverse_lanes(a.data(), a.data());
    plan.inverse_lanes(b.data(), b.data());
    const auto la = lane(a, 2, n), lb = lane(b, 2, n);
    for (int k = 0; k < n; ++k) ASSERT_EQ(la[k], lb[k]) << "k = " << k;
    for (int l : {0, 1, 3})
      for (const auto& v : lane(a, l, n)) ASSERT_EQ(v, std::complex<T>(0, 0));
    // ByLength is the unscaled inverse divided by n
    std::vector<T> c = to_lanes<T>({zero, zero, x, zero}, n), d(c.size());
    plan.inverse_lanes(c.data(), d.data(), FftScale::ByLength);
    const auto ld2 = lane(d, 2, n);
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(ld2[k].real(), la[k].real() / n, 4 * std::numeric_limits<T>::epsilon() * std::abs(la[k]) / n + 1e-30);
      EXPECT_NEAR(ld2[k].imag(), la[k].imag() / n, 4 * std::numeric_limits<T>::epsilon() * std::abs(la[k]) / n + 1e-30);
    }
  }
}

TEST(Fft, PathSelection) {
  for (int n : kLengths) {
    const FftPlan<double> plan(n);
    int r = n;
    for (int p : {2, 3, 5})
      while (r % p == 0) r /= p;
    const bool smooth = (r == 1);
    EXPECT_EQ(plan.uses_bluestein(), !smooth) << "n = " << n;
    EXPECT_EQ(plan.size(), n);
    if (!smooth) {
      const int L = plan.bluestein_length();
      EXPECT_GE(L, 2 * n - 1) << "n = " << n;
      EXPECT_EQ(plan.scratch_size(), 2 * L);
    } else {
      EXPECT_EQ(plan.bluestein_length(), 0);
      EXPECT_EQ(plan.scratch_size(), n);
    }
  }
}

TEST(Fft, ImpulseAndToneAreExactToRounding) {
  for (int n : {1, 4, 125, 2048, 31, 4999}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<double> plan(n);
    std::vector<std::complex<double>> x(n, 0.0), X(n);
    x[0] = 1.0;
    plan.forward(x.data(), X.data());
    for (int k = 0; k < n; ++k) EXPECT_NEAR(std::abs(X[k] - 1.0), 0.0, 1e-14) << "k = " << k;
    // tone on bin 3 (mod n): X = n e_3
    const int k0 = 3 % n;
    for (int j = 0; j < n; ++j)
      x[j] = std::polar(1.0, 2.0 * static_cast<double>(kPiL) * ((static_cast<std::int64_t>(k0) * j) % n) / n);
    plan.forward(x.data(), X.data());
    for (int k = 0; k < n; ++k)
      EXPECT_NEAR(std::abs(X[k] - (k == k0 ? static_cast<double>(n) : 0.0)), 0.0, 1e-13 * n) << "k = " << k;
  }
}

TEST(Fft, ConcurrentConstUseIsBitIdenticalToSerial) {
  const int n_threads = 4;
  for (int n : {2048, 4000, 4999}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const FftPlan<double> plan(n);
    std::vector<std::vector<std::complex<double>>> in(n_threads), serial(n_threads), par(n_threads);
    for (int t = 0; t < n_threads; ++t) {
      in[t] = random_vector<double>(n, 8000 + 10 * n + t);
      serial[t].resize(n);
      par[t].resize(n);
      plan.forward(in[t].data(), serial[t].data());
    }
    std::vector<std::thread> pool;
    for (int t = 0; t < n_threads; ++t)
      pool.emplace_back([&, t] {
        for (int rep = 0; rep < 20; ++rep) plan.forward(in[t].data(), par[t].data());
      });
    for (auto& th : pool) th.join();
    for (int t = 0; t < n_threads; ++t) EXPECT_EQ(par[t], serial[t]) << "thread " << t;
  }
}

TEST(Fft, LargeLengths) {
  // Beyond the direct-DFT sizes: a long smooth length against Eigen::FFT, and a prime length on the
  // Bluestein path by round trip and Parseval (kissfft's generic butterfly is O(n^2) there).
  {
    const int n = 3 << 16;  // 196608 = 2^16 3
    const FftPlan<double> plan(n);
    const auto x = random_vector<double>(n, 31337);
    std::vector<std::complex<double>> ours(n), theirs(n);
    plan.forward(x.data(), ours.data());
    Eigen::FFT<double> eig;
    eig.fwd(theirs.data(), x.data(), n);
    EXPECT_LE(rel_err(ours, theirs), 2 * tol_for<double>(n));
  }
  {
    const int n = 65537;  // prime
    const FftPlan<double> plan(n);
    ASSERT_TRUE(plan.uses_bluestein());
    const auto x = random_vector<double>(n, 4242);
    std::vector<std::complex<double>> X(n), y(n);
    plan.forward(x.data(), X.data());
    plan.inverse(X.data(), y.data(), FftScale::ByLength);
    EXPECT_LE(rel_err(y, x), 2 * tol_for<double>(n));
    ld ex = 0, eX = 0;
    for (int j = 0; j < n; ++j) ex += std::norm(cld(x[j].real(), x[j].imag()));
    for (int k = 0; k < n; ++k) eX += std::norm(cld(X[k].real(), X[k].imag()));
    EXPECT_NEAR(static_cast<double>(eX / (n * ex)), 1.0, 2 * tol_for<double>(n));
  }
}

TEST(Fft, InvalidLengthThrows) {
  for (int n : {0, -1, -4096, kMaxFftLength + 1}) {
    try {
      FftPlan<double> plan(n);
      ADD_FAILURE() << "no exception for n = " << n;
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("n (transform length)"), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::to_string(n)), std::string::npos) << msg;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------
// Chirp-z
// ---------------------------------------------------------------------------------------------------------
struct CztCase {
  int n_in, n_out;
};
const CztCase kCztCases[] = {{125, 321}, {1000, 321}, {1, 1}, {1, 7}, {7, 1}, {31, 64}, {500, 500}, {64, 2048}};

TYPED_TEST(FftTyped, ChirpZMatchesDirectEvaluation) {
  using T = TypeParam;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const CztCase& c : kCztCases) {
    // random f0 in [-3, 3] (several periods), df on the scale of a zoom (|df| <= 2/N) and one coarse
    // grid (|df| up to 0.7, several periods across the output)
    for (const double df_scale : {2.0 / c.n_in, 0.7}) {
      const double f0 = 3.0 * u(rng), df = df_scale * u(rng);
      SCOPED_TRACE("N = " + std::to_string(c.n_in) + ", M = " + std::to_string(c.n_out) +
                   ", f0 = " + std::to_string(f0) + ", df = " + std::to_string(df));
      const ChirpZ<T> czt(c.n_in, c.n_out, f0, df);
      EXPECT_GE(czt.fft_length(), c.n_in + c.n_out - 1);
      const auto x = random_vector<T>(c.n_in, 9000 + c.n_in + c.n_out);
      std::vector<std::complex<T>> out(c.n_out), own(c.n_out), scratch(czt.scratch_size());
      czt.apply(x.data(), out.data());
      EXPECT_LE(rel_err(out, direct_czt(x, c.n_out, f0, df)), tol_for<T>(czt.fft_length()));
      czt.apply(x.data(), own.data(), scratch.data());
      EXPECT_EQ(own, out);
    }
  }
}

TEST(ChirpZ, LargeFrequenciesKeepRoundingLevelAccuracy) {
  // f0 far outside [-1/2, 1/2) and a large df: the phases are reduced exactly, so the error does not grow
  // with |f0| or |df| t^2 (the reference uses the same f0, df doubles).
  const int N = 1000, M = 321;
  const auto x = random_vector<double>(N, 77);
  for (const auto& fd : {std::pair<double, double>{1234.5678, 1e-3}, {-0.25, 37.0123}, {1e6 + 0.1, -3.3e-4}}) {
    SCOPED_TRACE("f0 = " + std::to_string(fd.first) + ", df = " + std::to_string(fd.second));
    const ChirpZ<double> czt(N, M, fd.first, fd.second);
    std::vector<std::complex<double>> out(M);
    czt.apply(x.data(), out.data());
    EXPECT_LE(rel_err(out, direct_czt(x, M, fd.first, fd.second)), tol_for<double>(czt.fft_length()));
  }
}

TEST(ChirpZ, OnDftBinsEqualsFft) {
  // f0 = k0 / N, df = 1 / N, M = N: the zoom DFT is the FFT rotated by k0 bins. For N not a power of two
  // the doubles f0, df miss k0 / N, 1 / N by delta_f0, delta_df (~1e-19), which moves the phase of term
  // (k, n) by up to phi = 2 pi (N - 1) (delta_f0 + (N - 1) delta_df) and the result by up to
  // sqrt(N) phi relative (||dE||_2 <= ||dE||_F <= N phi, ||X|| ~ sqrt(N) ||x||): added to the tolerance.
  for (int N : {125, 128, 1000, 31, 2}) {
    SCOPED_TRACE("N = " + std::to_string(N));
    const int k0 = 5 % N;
    const double f0 = static_cast<double>(k0) / N, df = 1.0 / N;
    const ld d_f0 = std::fabs(static_cast<ld>(f0) - static_cast<ld>(k0) / N);
    const ld d_df = std::fabs(static_cast<ld>(df) - 1.0L / N);
    const double phi = static_cast<double>(2.0L * kPiL * (N - 1) * (d_f0 + (N - 1) * d_df));
    const ChirpZ<double> czt(N, N, f0, df);
    const FftPlan<double> plan(N);
    const auto x = random_vector<double>(N, 99 + N);
    std::vector<std::complex<double>> zoom(N), X(N), rotated(N);
    czt.apply(x.data(), zoom.data());
    plan.forward(x.data(), X.data());
    for (int k = 0; k < N; ++k) rotated[k] = X[(k + k0) % N];
    EXPECT_LE(rel_err(zoom, rotated), tol_for<double>(czt.fft_length()) + std::sqrt(N) * phi);
    if (N == 128 || N == 2) {
      EXPECT_EQ(phi, 0.0);  // dyadic: f0, df exact
    }
    // in place (N == M)
    std::vector<std::complex<double>> y = x;
    czt.apply(y.data(), y.data());
    EXPECT_EQ(y, zoom);
  }
}

TEST(ChirpZ, InvalidArgumentsThrow) {
  const double nan = std::nan(""), inf = HUGE_VAL;
  struct Bad {
    int n_in, n_out;
    double f0, df;
    const char* name;
  };
  const Bad bad[] = {
      {0, 10, 0.0, 0.01, "n_in"},
      {-3, 10, 0.0, 0.01, "n_in"},
      {10, 0, 0.0, 0.01, "n_out"},
      {10, -1, 0.0, 0.01, "n_out"},
      {kMaxFftLength, 2, 0.0, 0.01, "n_in + n_out - 1"},
      {2, 2147483647, 0.0, 0.01, "n_in + n_out - 1"},
      {10, 10, nan, 0.01, "f0"},
      {10, 10, inf, 0.01, "f0"},
      {10, 10, 0.0, nan, "df"},
      {10, 10, 0.0, -inf, "df"},
  };
  for (const Bad& b : bad) {
    try {
      ChirpZ<double> czt(b.n_in, b.n_out, b.f0, b.df);
      ADD_FAILURE() << "no exception for " << b.name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(b.name), std::string::npos) << e.what();
    }
  }
}

}  // namespace
