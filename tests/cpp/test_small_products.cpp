// Small dense complex products (detail/small_products.hpp) against direct std::complex sums: every length
// from 0 to 21 (vector body and scalar tails), odd shapes, and the fixed summation order of combine_rows.
#include <complex>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "dsrsic/detail/small_products.hpp"

namespace {

using dsrsic::CMatrix;
using dsrsic::cdouble;

std::vector<cdouble> random_vector(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> g;
  std::vector<cdouble> v(n);
  for (cdouble& x : v) x = {g(rng), g(rng)};
  return v;
}

TEST(SmallProducts, CaxpyMatchesTheDirectUpdateForEveryLength) {
  // y[i] += c x[i]: one complex multiply-add per element, relative 1e-15 (two roundings at most)
  std::mt19937_64 rng(11);
  const cdouble c(0.7, -1.3);
  for (int n = 0; n <= 21; ++n) {
    const std::vector<cdouble> x = random_vector(rng, n), y0 = random_vector(rng, n);
    std::vector<cdouble> y = y0;
    dsrsic::detail::caxpy(n, c, x.data(), y.data());
    for (int i = 0; i < n; ++i) {
      const cdouble want = y0[i] + c * x[i];
      EXPECT_NEAR(std::abs(y[i] - want), 0.0, 1e-15 * (1.0 + std::abs(want))) << n << " " << i;
    }
  }
  std::vector<cdouble> one = {cdouble(1.0, 2.0)};
  dsrsic::detail::caxpy(0, c, one.data(), one.data());  // n = 0 touches nothing
  EXPECT_EQ(one[0], cdouble(1.0, 2.0));
}

TEST(SmallProducts, DotuIsTheUnconjugatedSumForEveryLength) {
  std::mt19937_64 rng(12);
  for (int n = 0; n <= 21; ++n) {
    const std::vector<cdouble> x = random_vector(rng, n), y = random_vector(rng, n);
    cdouble want = 0.0;
    double scale = 0.0;
    for (int j = 0; j < n; ++j) {
      want += x[j] * y[j];
      scale += std::abs(x[j]) * std::abs(y[j]);
    }
    const cdouble got = dsrsic::detail::dotu(n, x.data(), y.data());
    EXPECT_NEAR(std::abs(got - want), 0.0, 1e-15 * (1.0 + scale)) << n;
  }
  // not conjugated: x = y = i gives -1
  const std::vector<cdouble> i5(5, cdouble(0.0, 1.0));
  EXPECT_EQ(dsrsic::detail::dotu(5, i5.data(), i5.data()), cdouble(-5.0, 0.0));
}

TEST(SmallProducts, CombineRowsIsTheMatrixProduct) {
  // odd shapes (19 x 16 beams of 125 stream samples as in Table 1, and tiny ones)
  std::mt19937_64 rng(13);
  std::normal_distribution<double> g;
  for (const auto& [n, M, L] :
       {std::tuple{19, 16, 125}, std::tuple{1, 1, 1}, std::tuple{3, 5, 7}, std::tuple{2, 1, 0}}) {
    CMatrix a(n, M), x(M, L);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = {g(rng), g(rng)};
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = {g(rng), g(rng)};
    CMatrix out(7, 7);  // wrong shape on entry: resized
    dsrsic::detail::combine_rows(a, x, out);
    ASSERT_EQ(out.rows(), n);
    ASSERT_EQ(out.cols(), L);
    for (int b = 0; b < n; ++b)
      for (int j = 0; j < L; ++j) {
        cdouble want = 0.0;
        double scale = 0.0;
        for (int m = 0; m < M; ++m) {
          want += a(b, m) * x(m, j);
          scale += std::abs(a(b, m)) * std::abs(x(m, j));
        }
        EXPECT_NEAR(std::abs(out(b, j) - want), 0.0, 1e-15 * (1.0 + scale)) << n << " " << b << " " << j;
      }
  }
}

TEST(SmallProducts, RankUpdateAddsAlphaGF) {
  // B += alpha G F (the map-update series): odd row counts (scalar tail), 1 to 3 terms, and the shape check
  std::mt19937_64 rng(14);
  std::normal_distribution<double> g;
  const cdouble alpha(-0.4, 0.9);
  for (const auto& [n, cols, nk] :
       {std::tuple{19, 321, 2}, std::tuple{1, 3, 1}, std::tuple{4, 5, 3}, std::tuple{7, 1, 2}}) {
    Eigen::MatrixXcd G(n, nk), F(nk, cols), B(n, cols);
    for (Eigen::Index i = 0; i < G.size(); ++i) G.data()[i] = {g(rng), g(rng)};
    for (Eigen::Index i = 0; i < F.size(); ++i) F.data()[i] = {g(rng), g(rng)};
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = {g(rng), g(rng)};
    const Eigen::MatrixXcd B0 = B;
    dsrsic::detail::rank_update(G, F, alpha, B);
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < cols; ++c) {
        cdouble want = B0(i, c);
        double scale = std::abs(B0(i, c));
        for (int k = 0; k < nk; ++k) {
          want += (alpha * F(k, c)) * G(i, k);
          scale += std::abs(alpha) * std::abs(F(k, c)) * std::abs(G(i, k));
        }
        EXPECT_NEAR(std::abs(B(i, c) - want), 0.0, 1e-15 * (1.0 + scale)) << n << " " << i << " " << c;
      }
  }
  Eigen::MatrixXcd G(3, 2), F(3, 4), B(3, 4);  // G has 2 terms, F 3
  EXPECT_THROW(dsrsic::detail::rank_update(G, F, alpha, B), std::invalid_argument);
}

}  // namespace
