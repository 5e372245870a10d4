// Sample-bracketed selection of an order statistic (dsrsic/detail/order_statistic.hpp).
#include "dsrsic/detail/order_statistic.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/multiversion.hpp"

#if DSRSIC_X86_DISPATCH
#include <immintrin.h>
#endif

namespace dsrsic::detail {

namespace {

constexpr std::size_t kSample = 256;        // regular sample that brackets rank k
constexpr std::size_t kBracketFrom = 2048;  // smaller sets go straight to std::nth_element
constexpr double kBracketSigmas = 3.0;      // half-width of the bracket in sample-rank standard deviations
constexpr int kBins = 256;                  // histogram of the bracket [lo, hi]
constexpr std::size_t kHistogramFrom = 64;  // fewer gathered values go straight to std::nth_element

// Bin of x in [lo, hi]: (x - lo) * scale with scale = kBins / (hi - lo) finite; non-decreasing in x, so rank r
// of the gathered values lies in the bin where their cumulative count passes r.
inline int bin_of(double x, double lo, double scale) {
  return std::min(static_cast<int>((x - lo) * scale), kBins - 1);
}

// The value of rank r among v[0, n) (all in [lo, hi], hi - lo finite and > 0): a histogram of the n values
// over kBins equal bins, then the values of the bin holding rank r are moved to the front (branch-free
// compaction, as the gather) and std::nth_element finishes on those few. The branches of
// std::nth_element on ~1000 random values mispredict about every other comparison (~25 us per median of a
// 6099-cell map inside a CPI); the histogram and the compaction have no data-dependent branch.
double select_by_histogram(double* v, std::size_t n, std::size_t r, double lo, double scale) {
  std::array<std::uint32_t, kBins> count{};
  for (std::size_t i = 0; i < n; ++i) ++count[static_cast<std::size_t>(bin_of(v[i], lo, scale))];
  int sel = 0;
  std::size_t before = 0;  // values in the bins below sel
  while (before + count[static_cast<std::size_t>(sel)] <= r) before += count[static_cast<std::size_t>(sel++)];
  std::size_t m = 0;  // in place: m <= i, and v[i] is read before v[m] is written
  for (std::size_t i = 0; i < n; ++i) {
    const double x = v[i];
    v[m] = x;
    m += bin_of(x, lo, scale) == sel;
  }
  const auto rr = static_cast<std::ptrdiff_t>(r - before);
  std::nth_element(v, v + rr, v + m);
  return v[r - before];
}

// The bracket pass: counts the values below lo and copies those in [lo, hi], in their order, to g[0, kept);
// returns kept. g needs room for n + 3 values (the vector version stores 4 lanes at a time).
std::size_t gather_scalar(const double* v, std::size_t n, double lo, double hi, double* g, std::size_t& below) {
  // no data-dependent branch: every value is written at g[kept], which advances when it is in [lo, hi]
  std::size_t b = 0, kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = v[i];
    b += x < lo;
    g[kept] = x;
    kept += (x >= lo) & (x <= hi);
  }
  below = b;
  return kept;
}

#if DSRSIC_X86_DISPATCH
// The same pass with AVX2 (the scalar loop is bound by its store chain, ~2.9 cycles per value; this one
// stores four lanes compacted by a permutation from a 16-entry table, ~0.9): the same values in the same
// order, so the selection after it is unchanged. NaN compares false as in the scalar loop.
struct CompressTable {
  alignas(32) std::int32_t lanes[16][8];
  CompressTable() : lanes{} {
    for (int mask = 0; mask < 16; ++mask) {
      int k = 0;
      for (int l = 0; l < 4; ++l)
        if (mask >> l & 1) {
          lanes[mask][2 * k] = 2 * l;
          lanes[mask][2 * k + 1] = 2 * l + 1;
          ++k;
        }
    }
  }
};
const CompressTable kCompress;

__attribute__((target("avx2,popcnt"))) std::size_t gather_avx2(const double* v, std::size_t n, double lo, double hi,
                                                                 double* g, std::size_t& below) {
  const __m256d vlo = _mm256_set1_pd(lo), vhi = _mm256_set1_pd(hi);
  __m256i under = _mm256_setzero_si256();  // per lane: minus the count of values below lo
  std::size_t kept = 0, i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d x = _mm256_loadu_pd(v + i);
    under = _mm256_add_epi64(under, _mm256_castpd_si256(_mm256_cmp_pd(x, vlo, _CMP_LT_OQ)));
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(x, vlo, _CMP_GE_OQ), _mm256_cmp_pd(x, vhi, _CMP_LE_OQ));
    const int mask = _mm256_movemask_pd(in);
    const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress.lanes[mask]));
    _mm256_storeu_pd(g + kept, _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(x), perm)));
    kept += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
  }
  alignas(32) std::int64_t lanes[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), under);
  std::size_t tail_below = 0;
  kept += gather_scalar(v + i, n - i, lo, hi, g + kept, tail_below);
  below = static_cast<std::size_t>(-(lanes[0] + lanes[1] + lanes[2] + lanes[3])) + tail_below;
  return kept;
}

// a static initialiser may run before libgcc's own CPU detection: __builtin_cpu_init() first
const bool kHaveAvx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt"));
#endif

std::size_t gather(const double* v, std::size_t n, double lo, double hi, double* g, std::size_t& below,
                   SelectKernel kernel) {
#if DSRSIC_X86_DISPATCH
  if (kernel == SelectKernel::Automatic && kHaveAvx2) return gather_avx2(v, n, lo, hi, g, below);
#else
  (void)kernel;
#endif
  return gather_scalar(v, n, lo, hi, g, below);
}

}  // namespace

double kth_smallest(std::vector<double>& values, std::size_t k, SelectKernel kernel) {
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
    thread_local std::vector<double> gathered;
    if (gathered.size() < n + 3) gathered.resize(n + 3);
    std::size_t below = 0;
    const std::size_t kept = gather(values.data(), n, lo, hi, gathered.data(), below, kernel);
    if (below <= k && k < below + kept) {
      const std::size_t r = k - below;  // rank among the gathered values
      const double width = hi - lo;
      const double scale = kBins / width;  // inf for a subnormal width, NaN-free: width > 0 below
      if (kept >= kHistogramFrom && width > 0.0 && std::isfinite(width) && std::isfinite(scale))
        return select_by_histogram(gathered.data(), kept, r, lo, scale);
      const auto rr = static_cast<std::ptrdiff_t>(r);
      std::nth_element(gathered.begin(), gathered.begin() + rr, gathered.begin() + static_cast<std::ptrdiff_t>(kept));
      return gathered[r];
    }
    // rank k outside the bracket (a sample unlike the whole set): fall through to the full selection
  }
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace dsrsic::detail
