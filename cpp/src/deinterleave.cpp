// Blocked transpose of time-major interleaved recordings (dsrsic/deinterleave.hpp).
#include "dsrsic/deinterleave.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "dsrsic/detail/check.hpp"

namespace dsrsic {

namespace {

void check_sizes(std::ptrdiff_t n_samples, std::ptrdiff_t n_channels, const int* channels, int M,
                 std::ptrdiff_t out_stride) {
  DSRSIC_CHECK(n_samples >= 0, "deinterleave: n_samples must be >= 0, got ", n_samples);
  DSRSIC_CHECK(n_channels >= 1, "deinterleave: n_channels must be >= 1, got ", n_channels);
  DSRSIC_CHECK(M >= 1, "deinterleave: expected at least one selected channel, got ", M);
  DSRSIC_CHECK(out_stride >= n_samples, "deinterleave: out_stride must be >= n_samples (", n_samples, "), got ",
               out_stride);
  for (int m = 0; m < M; ++m)
    DSRSIC_CHECK(channels[m] >= 0 && channels[m] < n_channels, "deinterleave: channels[", m, "] = ", channels[m],
                 " out of range [0, ", n_channels, ")");
}

// One sample of channel c at time k: I/Q pair for integer inputs, the complex value otherwise.
template <class In, class Out>
inline Out sample(const In* in, std::ptrdiff_t i) {
  if constexpr (std::is_integral_v<In>) {
    using F = typename Out::value_type;
    return Out(static_cast<F>(in[2 * i]), static_cast<F>(in[2 * i + 1]));
  } else {
    return Out(in[i]);
  }
}

// Integer I/Q: per block of kDeinterleaveBlock time samples, output row by output row (each row receives a
// contiguous run; the block's input rows stay in L1 across the M rows). Complex samples: time sample by
// time sample, every selected channel of one input row to its output row (one sequential read stream, M
// sequential write streams), which measured faster for the plain copies (cf32: 0.72 against 0.85-1.1 ms
// per Table-1 CPI for the row-by-row order, 2026-12-22, scratch benchmark, a 0.57 ms plain copy beside).
template <class In, class Out>
bool transpose(const In* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels, const int* channels, int M,
               Out* out, std::ptrdiff_t out_stride) {
  check_sizes(n_samples, n_channels, channels, M, out_stride);
  if constexpr (std::is_integral_v<In>) {
    for (std::ptrdiff_t k0 = 0; k0 < n_samples; k0 += kDeinterleaveBlock) {
      const std::ptrdiff_t k1 = std::min(n_samples, k0 + kDeinterleaveBlock);
      for (int m = 0; m < M; ++m) {
        const std::ptrdiff_t c = channels[m];
        Out* row = out + m * out_stride;
        for (std::ptrdiff_t k = k0; k < k1; ++k) row[k] = sample<In, Out>(in, k * n_channels + c);
      }
    }
    return true;  // integers are finite
  } else {
    // the finiteness check on the way: a component is Inf or NaN iff its exponent bits are all ones
    using F = typename In::value_type;
    using Bits = std::conditional_t<sizeof(F) == 4, std::uint32_t, std::uint64_t>;
    constexpr Bits kExp = sizeof(F) == 4 ? Bits(0x7f800000u) : Bits(0x7ff0000000000000ull);
    Bits bad = 0;
    for (std::ptrdiff_t k = 0; k < n_samples; ++k) {
      const In* src = in + k * n_channels;
      for (int m = 0; m < M; ++m) {
        const In v = src[channels[m]];
        out[m * out_stride + k] = Out(v);
        Bits b[2];
        std::memcpy(b, &v, sizeof b);
        bad |= static_cast<Bits>((b[0] & kExp) == kExp) | static_cast<Bits>((b[1] & kExp) == kExp);
      }
    }
    return bad == 0;
  }
}

}  // namespace

bool deinterleave(const std::int16_t* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels, const int* channels,
                  int M, std::complex<float>* out, std::ptrdiff_t out_stride) {
  return transpose(in, n_samples, n_channels, channels, M, out, out_stride);
}

bool deinterleave(const std::int8_t* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels, const int* channels,
                  int M, std::complex<float>* out, std::ptrdiff_t out_stride) {
  return transpose(in, n_samples, n_channels, channels, M, out, out_stride);
}

bool deinterleave(const std::complex<float>* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels,
                  const int* channels, int M, std::complex<float>* out, std::ptrdiff_t out_stride) {
  return transpose(in, n_samples, n_channels, channels, M, out, out_stride);
}

bool deinterleave(const std::complex<double>* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels,
                  const int* channels, int M, std::complex<double>* out, std::ptrdiff_t out_stride) {
  return transpose(in, n_samples, n_channels, channels, M, out, out_stride);
}

}  // namespace dsrsic
