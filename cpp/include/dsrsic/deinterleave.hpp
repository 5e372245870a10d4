// Recording layout conversion: the time-major interleaved samples of a multichannel recording (SigMF and
// most SDR files: the sample of channel c at time k is element k * n_channels + c; integer I/Q pairs for
// `ci8` / `ci16_le`) to the estimator's (M, K) row-major complex layout, with a channel selection:
//
//   out[m, k] = in[k, channels[m]]          (complex input: cf32 -> complex<float>, cf64 -> complex<double>)
//   out[m, k] = (I[k, c] + j Q[k, c]),  c = channels[m]   (integer input, converted exactly to float)
//
// for m < M, k < K. The copy runs near the memory speed of a plain copy: integer pairs by blocks of
// kDeinterleaveBlock time samples of every channel (one block of input rows stays in L1 while each output
// row receives a contiguous run), complex samples one input row at a time into the M output rows
// (cpp/src/deinterleave.cpp). NumPy's strided assignment of the same conversion took ~5 ms per Table-1
// CPI (16 x 25000 ci16 samples), this ~0.5-1 ms (2026-12-22).
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>

namespace dsrsic {

/// Time samples per block of the transpose (blocks of kDeinterleaveBlock x n_channels inputs).
inline constexpr std::ptrdiff_t kDeinterleaveBlock = 256;

/// Integer I/Q pairs (ci16_le: `in` holds 2 * n_samples * n_channels int16 values, I then Q) to complex<float>.
/// `channels` holds M distinct or repeated indices in [0, n_channels); out is M x n_samples row-major with
/// row stride `out_stride` (elements). Returns true iff every converted sample is finite (always, for
/// integers; the float overloads test the exponent bits on the way, instead of a second pass). Throws
/// std::invalid_argument for sizes < 0, M < 1, a channel out of range or out_stride < n_samples.
bool deinterleave(const std::int16_t* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels, const int* channels,
                  int M, std::complex<float>* out, std::ptrdiff_t out_stride);
/// ci8 I/Q pairs to complex<float> (as above).
bool deinterleave(const std::int8_t* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels, const int* channels,
                  int M, std::complex<float>* out, std::ptrdiff_t out_stride);
/// cf32 samples to complex<float> (a selection and transpose, no conversion).
bool deinterleave(const std::complex<float>* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels,
                  const int* channels, int M, std::complex<float>* out, std::ptrdiff_t out_stride);
/// cf64 samples to complex<double>.
bool deinterleave(const std::complex<double>* in, std::ptrdiff_t n_samples, std::ptrdiff_t n_channels,
                  const int* channels, int M, std::complex<double>* out, std::ptrdiff_t out_stride);

}  // namespace dsrsic
