// Sample-bracketed selection of an order statistic (dsrsic/detail/order_statistic.hpp).
#include "dsrsic/detail/order_statistic.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "dsrsic/detail/check.hpp"

namespace dsrsic::detail {

namespace {

constexpr std::size_t kSample = 256;        // regular sample that brackets rank k
constexpr std::size_t kBracketFrom = 2048;  // smaller sets go straight to std::nth_element
constexpr double kBracketSigmas = 3.0;      // half-width of the bracket in sample-rank standard deviations

}  // namespace

double kth_smallest(std::vector<double>& values, std::size_t k) {
  const std::size_t n = values.size();
  DSRSIC_CHECK(k < n, "kth_smallest: rank ", k, " out of range for ", n, " values");
  if (n >= kBracketFrom) {
    std::array<double, kSample> sample;
    const std::size_t stride = n / kSample;
    for (std::size_t i = 0; i < kSample; ++i) sample[i] = values[i * stride + stride / 2];
    const double p = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
    const double centre = p * kSample, half = kBracketSigmas * std::sqrt(kSample * p * (1.0 - p)) + 1.0;
    const auto r_lo = static_cast<std::size_t>(std::max(0.0, std::floor(centre - half)));
    const auto r_hi = static_cast<std::size_t>(std::min<double>(kSample - 1, std::ceil(centre + half)));
    std::nth_element(sample.begin(), sample.begin() + r_lo, sample.end());
    const double lo = sample[r_lo];
    std::nth_element(sample.begin() + r_lo, sample.begin() + r_hi, sample.end());
    const double hi = sample[r_hi];
    // one pass, no data-dependent branch: every value is written at gathered[kept], which advances when
    // the value is in [lo, hi]
    thread_local std::vector<double> gathered;
    if (gathered.size() < n + 1) gathered.resize(n + 1);
    std::size_t below = 0, kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = values[i];
      below += x < lo;
      gathered[kept] = x;
      kept += (x >= lo) & (x <= hi);
    }
    if (below <= k && k < below + kept) {
      const auto r = static_cast<std::ptrdiff_t>(k - below);
      std::nth_element(gathered.begin(), gathered.begin() + r, gathered.begin() + static_cast<std::ptrdiff_t>(kept));
      return gathered[static_cast<std::size_t>(r)];
    }
    // rank k outside the bracket (a sample unlike the whole set): fall through to the full selection
  }
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace dsrsic::detail
