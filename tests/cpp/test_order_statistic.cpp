// kth_smallest (dsrsic/detail/order_statistic.hpp), the selection behind the Step-1 map median of the
// noise estimate (docs/algorithm.md section 5): it must return exactly the value std::nth_element places
// at rank k, for every rank, on sets that take the bracketed path (n >= 2048) and on those that do not,
// including ties, zeros of both signs, infinities and samples that do not represent the set (the fallback),
// with both gather kernels (SelectKernel).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "dsrsic/detail/order_statistic.hpp"
#include "support.hpp"

namespace {

using dsrsic::detail::SelectKernel;

// kth_smallest with both gather kernels (the AVX2 one where the build dispatches and the CPU has it, and
// the portable loop): both must give the same value, which is returned.
double kth_smallest(std::vector<double>& values, std::size_t k) {
  std::vector<double> copy = values;
  const double automatic = dsrsic::detail::kth_smallest(values, k, SelectKernel::Automatic);
  const double portable = dsrsic::detail::kth_smallest(copy, k, SelectKernel::Portable);
  EXPECT_TRUE(automatic == portable || (std::isnan(automatic) && std::isnan(portable)))
      << "k = " << k << ": automatic " << automatic << ", portable " << portable;
  return automatic;
}

double expected(std::vector<double> v, std::size_t k) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Exponential map-like values (the noise cells of a Step-1 map), with a few large "target" cells.
std::vector<double> map_like(std::mt19937_64& rng, std::size_t n) {
  std::exponential_distribution<double> e(1.0);
  std::vector<double> v(n);
  for (double& x : v) x = e(rng);
  for (std::size_t i = 0; i < n; i += 997) v[i] = 1e6;
  return v;
}

TEST(OrderStatistic, EqualsNthElementOnMapLikeSets) {
  std::mt19937_64 rng(2026);
  for (std::size_t n : {1u, 2u, 3u, 63u, 2047u, 2048u, 2049u, 6099u, 20000u})
    for (double q : {0.0, 0.01, 0.5, 0.99, 1.0}) {
      const std::vector<double> v = map_like(rng, n);
      const std::size_t k = std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n)));
      std::vector<double> work = v;
      EXPECT_EQ(kth_smallest(work, k), expected(v, k)) << "n = " << n << ", k = " << k;
    }
}

TEST(OrderStatistic, EqualsNthElementWithTiesZerosAndInfinities) {
  std::mt19937_64 rng(7);
  const double inf = std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 1 + rng() % 8000;
    std::vector<double> v(n);
    for (double& x : v) {
      switch (rng() % 5) {
        case 0: x = 0.0; break;
        case 1: x = -0.0; break;
        case 2: x = static_cast<double>(rng() % 4); break;  // heavy ties
        case 3: x = trial % 7 == 0 ? inf : 1.5; break;
        default: x = std::ldexp(1.0 + static_cast<double>(rng() % 1000) / 1000.0, static_cast<int>(rng() % 80) - 40);
      }
    }
    const std::size_t k = rng() % n;
    std::vector<double> work = v;
    const double got = kth_smallest(work, k), want = expected(v, k);
    EXPECT_EQ(got, want) << "trial " << trial << ", n = " << n << ", k = " << k;
  }
}

TEST(OrderStatistic, EqualsNthElementOnLatticeValuesForEveryRankNearTheMedian) {
  // Values on a coarse lattice (many ties, many equal to the bracket ends lo and hi) and a smooth
  // exponential set: every rank around the median takes the bracketed path and must match std::nth_element.
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> e(1.0);
  for (int kind = 0; kind < 2; ++kind) {
    std::vector<double> v(6099);
    for (double& x : v) x = kind == 0 ? std::floor(e(rng) * 256.0) / 256.0 : e(rng);
    for (std::size_t k = v.size() / 2 - 150; k <= v.size() / 2 + 150; ++k) {
      std::vector<double> work = v;
      ASSERT_EQ(kth_smallest(work, k), expected(v, k)) << "kind " << kind << ", k = " << k;
    }
  }
}

TEST(OrderStatistic, UnrepresentativeSampleFallsBackToTheExactSelection) {
  // The regular sample reads positions i * (n / 256) + (n / 512): put the largest values exactly there,
  // so the bracket misses rank k and the full selection must give the answer.
  const std::size_t n = 256 * 40;
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<double>(i % 1000) * 1e-3;
  for (std::size_t i = 0; i < 256; ++i) v[i * 40 + 20] = 1e9 + static_cast<double>(i);
  for (std::size_t k : {std::size_t{0}, n / 2, n - 300, n - 1}) {
    std::vector<double> work = v;
    EXPECT_EQ(kth_smallest(work, k), expected(v, k)) << "k = " << k;
  }
}

TEST(OrderStatistic, ConstantAndTieHeavySetsMatchNthElement) {
  // A constant set, and sets where one value fills most of the bracket (lo == hi, or nearly every value
  // gathered).
  for (std::size_t n : {1024u, 6099u, 50000u}) {
    for (int kind = 0; kind < 3; ++kind) {
      std::vector<double> v(n, 2.5);
      if (kind == 1)
        for (std::size_t i = 0; i < n; i += 3) v[i] = 1.0 + static_cast<double>(i) * 1e-6;  // one third below
      if (kind == 2)
        for (std::size_t i = 0; i < n; i += 2) v[i] = static_cast<double>(i % 7);  // ties everywhere
      for (std::size_t k : {std::size_t{0}, n / 3, n / 2, n - 1}) {
        std::vector<double> work = v;
        EXPECT_EQ(kth_smallest(work, k), expected(v, k)) << "n = " << n << ", kind " << kind << ", k = " << k;
      }
    }
  }
}

TEST(OrderStatistic, HistogramBinsAtExtremeScalesMatchNthElement) {
  // The histogram of the bracket [lo, hi] bins by (x - lo) * 256 / (hi - lo): with subnormal values that
  // factor overflows, with half the values near -1.5e308 and half near +1.5e308 hi - lo does (both fall back to
  // std::nth_element on the gathered values); in between, one dense cluster inside one bin and values on
  // the bin edges. Every rank around the median must match.
  std::mt19937_64 rng(17);
  std::exponential_distribution<double> e(1.0);
  for (int kind = 0; kind < 4; ++kind) {
    std::vector<double> v(6099);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double x = e(rng);
      switch (kind) {
        case 0: v[i] = std::ldexp(x, -1060); break;                   // subnormal: 256 / width overflows
        case 1: v[i] = (i % 2 ? 1.0 : -1.0) * (1.5e308 - x * 1e300); break;  // hi - lo overflows
        case 2: v[i] = i % 3 ? 1.0 + x * 1e-9 : x; break;              // a cluster far inside one bin
        default: v[i] = std::floor(x * 4096.0) / 4096.0;               // values on the bin edges
      }
    }
    for (std::size_t k = v.size() / 2 - 40; k <= v.size() / 2 + 40; ++k) {
      std::vector<double> work = v;
      ASSERT_EQ(kth_smallest(work, k), expected(v, k)) << "kind " << kind << ", k = " << k;
    }
  }
}

TEST(OrderStatistic, RankOutOfRangeThrows) {
  std::vector<double> empty;
  EXPECT_INVALID(dsrsic::detail::kth_smallest(empty, 0), "out of range");
  std::vector<double> three{1.0, 2.0, 3.0};
  EXPECT_INVALID(dsrsic::detail::kth_smallest(three, 3), "out of range for 3 values");
  EXPECT_INVALID(dsrsic::detail::kth_smallest(three, 3, SelectKernel::Portable), "out of range for 3 values");
}

}  // namespace
