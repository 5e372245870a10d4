// dsrsic::deinterleave (dsrsic/deinterleave.hpp) against the direct gather out[m, k] = in[k, channels[m]],
// exactly (a copy; integers convert to float exactly), for every input type, channel selections that
// reorder and repeat, sizes around the transpose's block, an output row stride above n_samples, and its
// std::invalid_argument for bad sizes and channels.
#include <gtest/gtest.h>

#include <complex>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <random>
#include <stdexcept>
#include <vector>

#include "dsrsic/deinterleave.hpp"

namespace {

using cf = std::complex<float>;
using cd = std::complex<double>;

struct Case {
  std::ptrdiff_t n, C;
  std::vector<int> channels;
};
const Case kCases[] = {{0, 2, {1}}, {1, 1, {0}}, {255, 3, {2, 0}}, {256, 16, {15, 0, 7, 7}},
                       {257, 5, {4, 1, 0, 3, 2}}, {1000, 16, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15}}};

template <class In>
std::vector<In> random_input(std::ptrdiff_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<In> v(static_cast<std::size_t>(count));
  if constexpr (std::is_integral_v<In>) {
    std::uniform_int_distribution<int> u(std::numeric_limits<In>::min(), std::numeric_limits<In>::max());
    for (In& x : v) x = static_cast<In>(u(rng));
  } else {
    std::normal_distribution<typename In::value_type> g;
    for (In& x : v) x = In(g(rng), g(rng));
  }
  return v;
}

template <class In, class Out>
void expect_gather(int values_per_sample) {
  for (const Case& cs : kCases) {
    const int M = static_cast<int>(cs.channels.size());
    const std::ptrdiff_t stride = cs.n + 3;  // rows padded: the padding stays untouched
    const std::vector<In> in = random_input<In>(cs.n * cs.C * values_per_sample, 7u + static_cast<unsigned>(cs.n));
    std::vector<Out> out(static_cast<std::size_t>(M * stride), Out(-99.0f, -99.0f));
    EXPECT_TRUE(dsrsic::deinterleave(in.data(), cs.n, cs.C, cs.channels.data(), M, out.data(), stride));
    for (int m = 0; m < M; ++m) {
      for (std::ptrdiff_t k = 0; k < cs.n; ++k) {
        const std::ptrdiff_t i = k * cs.C + cs.channels[m];
        Out want;
        if constexpr (std::is_integral_v<In>)
          want = Out(static_cast<float>(in[2 * i]), static_cast<float>(in[2 * i + 1]));
        else
          want = Out(in[i]);
        ASSERT_EQ(out[m * stride + k], want) << "n=" << cs.n << " C=" << cs.C << " m=" << m << " k=" << k;
      }
      for (std::ptrdiff_t k = cs.n; k < stride; ++k) ASSERT_EQ(out[m * stride + k], Out(-99.0f, -99.0f));
    }
  }
}

TEST(Deinterleave, Int16PairsMatchTheGather) { expect_gather<std::int16_t, cf>(2); }
TEST(Deinterleave, Int8PairsMatchTheGather) { expect_gather<std::int8_t, cf>(2); }
TEST(Deinterleave, ComplexFloatMatchesTheGather) { expect_gather<cf, cf>(1); }
TEST(Deinterleave, ComplexDoubleMatchesTheGather) { expect_gather<cd, cd>(1); }

// The float overloads report a non-finite component of a selected channel (and only of a selected one).
template <class C>
void expect_finiteness_reported() {
  using F = typename C::value_type;
  const F bads[] = {std::numeric_limits<F>::quiet_NaN(), std::numeric_limits<F>::infinity(),
                    -std::numeric_limits<F>::infinity()};
  const int ch[] = {2, 0};
  for (const F bad : bads)
    for (int part = 0; part < 2; ++part) {
      std::vector<C> in = random_input<C>(300 * 3, 3u), out(2 * 300);
      EXPECT_TRUE(dsrsic::deinterleave(in.data(), 300, 3, ch, 2, out.data(), 300));
      in[299 * 3 + 1] = part ? C(0, bad) : C(bad, 0);  // channel 1: not selected
      EXPECT_TRUE(dsrsic::deinterleave(in.data(), 300, 3, ch, 2, out.data(), 300));
      in[17 * 3 + 2] = part ? C(0, bad) : C(bad, 0);  // channel 2: selected
      EXPECT_FALSE(dsrsic::deinterleave(in.data(), 300, 3, ch, 2, out.data(), 300));
    }
}

TEST(Deinterleave, FloatOverloadsReportNonFiniteSamples) {
  expect_finiteness_reported<cf>();
  expect_finiteness_reported<cd>();
}

TEST(Deinterleave, BadSizesAndChannelsThrow) {
  const std::vector<cf> in(8);
  std::vector<cf> out(8);
  const int ok[] = {0, 1}, bad_hi[] = {2}, bad_lo[] = {-1};
  EXPECT_THROW(dsrsic::deinterleave(in.data(), -1, 2, ok, 1, out.data(), 4), std::invalid_argument);
  EXPECT_THROW(dsrsic::deinterleave(in.data(), 4, 0, ok, 1, out.data(), 4), std::invalid_argument);
  EXPECT_THROW(dsrsic::deinterleave(in.data(), 4, 2, ok, 0, out.data(), 4), std::invalid_argument);
  EXPECT_THROW(dsrsic::deinterleave(in.data(), 4, 2, ok, 2, out.data(), 3), std::invalid_argument);
  EXPECT_THROW(dsrsic::deinterleave(in.data(), 4, 2, bad_hi, 1, out.data(), 4), std::invalid_argument);
  EXPECT_THROW(dsrsic::deinterleave(in.data(), 4, 2, bad_lo, 1, out.data(), 4), std::invalid_argument);
  EXPECT_NO_THROW(dsrsic::deinterleave(in.data(), 4, 2, ok, 2, out.data(), 4));
}

}  // namespace
