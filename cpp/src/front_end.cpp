// Block-sum decimation front end (docs/algorithm.md section 2): Y[m, j] = sum_{r<D} X[m, j D + r],
// accumulated in double whatever the input precision (complex64 input needs no full-size copy).
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

namespace {

// Block sums of one row: out[j] = sum_{r<D} in[j D + r] (interleaved re/im), accumulated in double.
// Partial sums over r mod 4 (and two blocks at a time) break the add latency chain so that the loop runs
// at memory speed; the summation order is fixed (and the same for both element types).
template <class T>
DSRSIC_ALWAYS_INLINE void block_sum(const T* p, int D, double* out) {
#ifdef DSRSIC_HAVE_VECTOR_EXT
  typedef double v4d __attribute__((vector_size(32)));  // GCC/Clang vector extension: ymm or 2 x xmm
  v4d a0 = {0, 0, 0, 0}, a1 = {0, 0, 0, 0};  // (re, im) of r = 0, 1 and of r = 2, 3 (mod 4)
  int r = 0;
  for (; r + 4 <= D; r += 4) {
    v4d x0, x1;
    if constexpr (std::is_same_v<T, double>) {
      std::memcpy(&x0, p + 2 * r, sizeof x0);
      std::memcpy(&x1, p + 2 * r + 4, sizeof x1);
    } else {
      x0 = v4d{p[2 * r], p[2 * r + 1], p[2 * r + 2], p[2 * r + 3]};
      x1 = v4d{p[2 * r + 4], p[2 * r + 5], p[2 * r + 6], p[2 * r + 7]};
    }
    a0 += x0;
    a1 += x1;
  }
#else  // portable fallback: the same four-lane partial sums, element by element (same order, same result)
  double a0[4] = {0, 0, 0, 0}, a1[4] = {0, 0, 0, 0};
  int r = 0;
  for (; r + 4 <= D; r += 4)
    for (int q = 0; q < 4; ++q) {
      a0[q] += static_cast<double>(p[2 * r + q]);
      a1[q] += static_cast<double>(p[2 * r + 4 + q]);
    }
#endif
  double re = (a0[0] + a0[2]) + (a1[0] + a1[2]);
  double im = (a0[1] + a0[3]) + (a1[1] + a1[3]);
  for (; r < D; ++r) {
    re += static_cast<double>(p[2 * r]);
    im += static_cast<double>(p[2 * r + 1]);
  }
  out[0] = re;
  out[1] = im;
}

// Rows streamed side by side by the front end: one core reads the CPI from memory faster from four
// sequential streams than from one, because the hardware prefetchers then keep more lines in flight
// (docs/algorithm.md section 2, "Row streams": 260-412 us instead of 418-563 us per Table-1 CPI on the
// 2026-12-22 Zen 3 host); eight streams gained nothing over four in a plain read loop.
constexpr int kRowStreams = 4;

// Block sums of blocks [j0, j1) of `rows` (<= kRowStreams) consecutive rows: row s starts at in + s * in_stride
// and its sums go to out + s * out_stride (elements of T and of double, interleaved re/im). The blocks of the
// rows are interleaved, which also keeps several independent add chains in flight; each block's summation
// order is block_sum's, whatever the interleaving (the same bits as one row at a time).
template <class T>
DSRSIC_ALWAYS_INLINE void block_sums(const T* in, std::ptrdiff_t in_stride, int rows, int j0, int j1, int D,
                                     double* out, std::ptrdiff_t out_stride) {
  if (rows == kRowStreams) {
    for (int j = j0; j < j1; ++j)
      for (int s = 0; s < kRowStreams; ++s)
        block_sum(in + s * in_stride + 2 * static_cast<std::ptrdiff_t>(j) * D, D, out + s * out_stride + 2 * j);
    return;
  }
  for (int j = j0; j < j1; ++j)
    for (int s = 0; s < rows; ++s)
      block_sum(in + s * in_stride + 2 * static_cast<std::ptrdiff_t>(j) * D, D, out + s * out_stride + 2 * j);
}

// One target-cloned overload per input precision (target_clones needs a non-template function), as
// block_sums_tm for the time-major layout below.
DSRSIC_TARGET_CLONES void block_sums_rm(const double* in, std::ptrdiff_t in_stride, int rows, int j0, int j1, int D,
                                        double* out, std::ptrdiff_t out_stride) {
  block_sums(in, in_stride, rows, j0, j1, D, out, out_stride);
}
DSRSIC_TARGET_CLONES void block_sums_rm(const float* in, std::ptrdiff_t in_stride, int rows, int j0, int j1, int D,
                                        double* out, std::ptrdiff_t out_stride) {
  block_sums(in, in_stride, rows, j0, j1, D, out, out_stride);
}

// The same on complex rows (strides in complex elements).
template <class T>
void block_sums_any(const std::complex<T>* in, std::ptrdiff_t in_stride, int rows, int j0, int j1, int D,
                    std::complex<double>* out, std::ptrdiff_t out_stride) {
  block_sums_rm(reinterpret_cast<const T*>(in), 2 * in_stride, rows, j0, j1, D, reinterpret_cast<double*>(out),
                2 * out_stride);
}

}  // namespace

template <class T>
void decimate_into(const Eigen::Ref<const RowMatrix<std::complex<T>>>& x, int D, int n_threads, CMatrix& y) {
  const int M = static_cast<int>(x.rows());
  const int Kw = static_cast<int>(x.cols()) / D;
  y.resize(M, Kw);  // no allocation when y already has this shape
  // Tasks: groups of kRowStreams rows, each cut into `spans` ranges of blocks in a team (pieces for every
  // member; one read of the CPI, team_pieces_any), whole rows otherwise.
  const int groups = (M + kRowStreams - 1) / kRowStreams;
  const bool team = n_threads > 1 && team_tasks();
  const int spans = team ? std::max(1, std::min(Kw, (kPiecesPerMember * team_width() + groups - 1) / groups)) : 1;
  const int tasks = groups * spans;
  const int tw = team ? team_pieces_any(tasks) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int task = piece_begin(pk, tw, tasks); task < piece_begin(pk + 1, tw, tasks); ++task) {
      const int g = task / spans, c = task % spans;
      const int m0 = g * kRowStreams, rows = std::min(M - m0, kRowStreams);
      block_sums_any(x.data() + m0 * x.outerStride(), x.outerStride(), rows, piece_begin(c, spans, Kw),
                     piece_begin(c + 1, spans, Kw), D, y.row(m0).data(), y.outerStride());
    }
  };
  DSRSIC_TEAM_PIECES(tw, piece);
}

template <class T>
CMatrix decimate(const Eigen::Ref<const RowMatrix<std::complex<T>>>& x, int D, int n_threads) {
  CMatrix y;
  decimate_into<T>(x, D, n_threads, y);
  return y;
}

template void decimate_into<double>(const Eigen::Ref<const RowMatrix<std::complex<double>>>&, int, int, CMatrix&);
template void decimate_into<float>(const Eigen::Ref<const RowMatrix<std::complex<float>>>&, int, int, CMatrix&);
template CMatrix decimate<double>(const Eigen::Ref<const RowMatrix<std::complex<double>>>&, int, int);
template CMatrix decimate<float>(const Eigen::Ref<const RowMatrix<std::complex<float>>>&, int, int);

namespace {

// Block sums of blocks [j0, j1) of every sensor of a time-major CPI: p points at sample 0 of sensor 0,
// `stride` values of T (interleaved re/im) per time sample, M sensors; out (M, K') row-major, `out_stride`
// doubles per row. Per sensor, the four partial sums over r mod 4 of block_sum, each summed in r order, are
// combined as block_sum combines them ((r=0 + r=1) + (r=2 + r=3)), then the tail r >= 4 floor(D/4) is added
// in order: the same bits as the row-major path. block_sums_chunk: n values (n <= W; n = W: a compile-time
// trip count, the 4 x W accumulators in registers) of one block, down its D rows (which sit in L1); the
// remainder of a row and the whole kernel without the vector extension. block_sums_chunks8 below: the
// vector passes.
template <int W, bool kFull, class T>
DSRSIC_ALWAYS_INLINE void block_sums_chunk(const T* blk, std::ptrdiff_t stride, int D, int w, double* out,
                                           std::ptrdiff_t out_stride, int i0) {
  double s0[W] = {}, s1[W] = {}, s2[W] = {}, s3[W] = {};
  const int n = kFull ? W : w;
  const int d4 = D / 4 * 4;
  for (int r = 0; r < d4; r += 4) {
    const T* x = blk + static_cast<std::ptrdiff_t>(r) * stride;
    for (int i = 0; i < n; ++i) s0[i] += static_cast<double>(x[i]);
    for (int i = 0; i < n; ++i) s1[i] += static_cast<double>(x[stride + i]);
    for (int i = 0; i < n; ++i) s2[i] += static_cast<double>(x[2 * stride + i]);
    for (int i = 0; i < n; ++i) s3[i] += static_cast<double>(x[3 * stride + i]);
  }
  double v[W];
  for (int i = 0; i < n; ++i) v[i] = (s0[i] + s1[i]) + (s2[i] + s3[i]);
  for (int r = d4; r < D; ++r) {
    const T* x = blk + static_cast<std::ptrdiff_t>(r) * stride;
    for (int i = 0; i < n; ++i) v[i] += static_cast<double>(x[i]);
  }
  for (int i = 0; i < n; i += 2) {  // values i, i + 1: re, im of sensor (i0 + i) / 2 (i0, n even)
    double* o = out + ((i0 + i) / 2) * out_stride;
    o[0] = v[i];
    o[1] = v[i + 1];
  }
}

#ifdef DSRSIC_HAVE_VECTOR_EXT
// Eight values (re, im of four consecutive sensors) converted to double: two 4-lane vectors.
typedef double v4d_tm __attribute__((vector_size(32)));
template <class T>
DSRSIC_ALWAYS_INLINE void load8(const T* x, v4d_tm& lo, v4d_tm& hi) {
  if constexpr (std::is_same_v<T, double>) {
    std::memcpy(&lo, x, sizeof lo);
    std::memcpy(&hi, x + 4, sizeof hi);
  } else {
    // element-wise, as block_sum widens: GCC makes one vcvtps2pd ymm of it in the AVX2 clone (a
    // __builtin_convertvector of a 4-float vector went through the stack in two halves, ~2x slower)
    lo = v4d_tm{x[0], x[1], x[2], x[3]};
    hi = v4d_tm{x[4], x[5], x[6], x[7]};
  }
}

// NC consecutive chunks of eight values (re, im of 4 NC sensors) as block_sums_chunk<8, true> each, with
// explicit vectors (the same operations in the same order per value), taken a whole row segment at a time:
// row r's 8 NC values, then row r + 1's, so that the block is read in address order (reading it chunk by
// chunk, down the rows in 32/64-byte pieces, ran the time-major front end at about half the row-major
// speed from memory: bench_stages "front end, time-major", 2026-12-22).
template <int NC, class T>
DSRSIC_ALWAYS_INLINE void block_sums_chunks8(const T* blk, std::ptrdiff_t stride, int D, double* out,
                                             std::ptrdiff_t out_stride, int i0) {
  v4d_tm acc[4][NC][2];  // [r mod 4][chunk][lo/hi]
  for (int p = 0; p < 4; ++p)
    for (int c = 0; c < NC; ++c) acc[p][c][0] = acc[p][c][1] = v4d_tm{0, 0, 0, 0};
  v4d_tm lo, hi;
  const int d4 = D / 4 * 4;
  for (int r = 0; r < d4; r += 4) {
    const T* x = blk + static_cast<std::ptrdiff_t>(r) * stride;
    for (int p = 0; p < 4; ++p)
      for (int c = 0; c < NC; ++c) {
        load8(x + p * stride + 8 * c, lo, hi);
        acc[p][c][0] += lo;
        acc[p][c][1] += hi;
      }
  }
  v4d_tm va[NC], vb[NC];
  for (int c = 0; c < NC; ++c) {
    va[c] = (acc[0][c][0] + acc[1][c][0]) + (acc[2][c][0] + acc[3][c][0]);
    vb[c] = (acc[0][c][1] + acc[1][c][1]) + (acc[2][c][1] + acc[3][c][1]);
  }
  for (int r = d4; r < D; ++r)
    for (int c = 0; c < NC; ++c) {
      load8(blk + static_cast<std::ptrdiff_t>(r) * stride + 8 * c, lo, hi);
      va[c] += lo;
      vb[c] += hi;
    }
  for (int c = 0; c < NC; ++c) {
    double* o = out + ((i0 + 8 * c) / 2) * out_stride;
    o[0] = va[c][0];
    o[1] = va[c][1];
    o[out_stride] = va[c][2];
    o[out_stride + 1] = va[c][3];
    o[2 * out_stride] = vb[c][0];
    o[2 * out_stride + 1] = vb[c][1];
    o[3 * out_stride] = vb[c][2];
    o[3 * out_stride + 1] = vb[c][3];
  }
}
#endif

template <class T>
DSRSIC_ALWAYS_INLINE void block_sums_time_major(const T* p, std::ptrdiff_t stride, int M, int j0, int j1, int D,
                                                double* out, std::ptrdiff_t out_stride) {
  constexpr int kW = 8;
  // chunks per pass: four (16 sensors) measured best of 1-4 (bench_stages "front end, time-major", three
  // alternating runs, 2026-12-22: complex128 370-411 us with 4, 487-525 with 2, 572-663 with 1; complex64
  // 233-294 / 264-288 / 254-298). Interleaving four runs of blocks, as the row-major path interleaves rows,
  // was slower (complex128 429-494 us), and so was a software prefetch 50-200 rows ahead (complex64 277-407
  // against 213-223 us without, three alternating runs).
  constexpr int kNC = 4;
  const int n2 = 2 * M;
  for (int j = j0; j < j1; ++j) {
    const T* blk = p + static_cast<std::ptrdiff_t>(j) * D * stride;
    double* o = out + 2 * static_cast<std::ptrdiff_t>(j);
    int i0 = 0;
#ifdef DSRSIC_HAVE_VECTOR_EXT
    for (; i0 + kNC * kW <= n2; i0 += kNC * kW) block_sums_chunks8<kNC>(blk + i0, stride, D, o, out_stride, i0);
    switch ((n2 - i0) / kW) {
      case 3: block_sums_chunks8<3>(blk + i0, stride, D, o, out_stride, i0); break;
      case 2: block_sums_chunks8<2>(blk + i0, stride, D, o, out_stride, i0); break;
      case 1: block_sums_chunks8<1>(blk + i0, stride, D, o, out_stride, i0); break;
      default: break;
    }
    i0 += (n2 - i0) / kW * kW;
#else
    for (; i0 + kW <= n2; i0 += kW) block_sums_chunk<kW, true>(blk + i0, stride, D, kW, o, out_stride, i0);
#endif
    if (i0 < n2) block_sums_chunk<kW, false>(blk + i0, stride, D, n2 - i0, o, out_stride, i0);
  }
}

// One target-cloned overload per input precision (target_clones needs a non-template function).
DSRSIC_TARGET_CLONES void block_sums_tm(const double* p, std::ptrdiff_t stride, int M, int j0, int j1, int D,
                                        double* out, std::ptrdiff_t out_stride) {
  block_sums_time_major(p, stride, M, j0, j1, D, out, out_stride);
}
DSRSIC_TARGET_CLONES void block_sums_tm(const float* p, std::ptrdiff_t stride, int M, int j0, int j1, int D,
                                        double* out, std::ptrdiff_t out_stride) {
  block_sums_time_major(p, stride, M, j0, j1, D, out, out_stride);
}

}  // namespace

template <class T>
void decimate_time_major_into(const TimeMajor<std::complex<T>>& x, int D, int n_threads, CMatrix& y) {
  const int M = static_cast<int>(x.rows());
  const int Kw = static_cast<int>(x.cols()) / D;
  y.resize(M, Kw);  // no allocation when y already has this shape
  // Pieces: ranges of blocks (all sensors each) in a team, the whole CPI otherwise.
  const bool team = n_threads > 1 && team_tasks();
  const int spans = team ? std::max(1, std::min(Kw, kPiecesPerMember * team_width())) : 1;
  const int tw = team ? team_pieces_any(spans) : 1;
  const T* base = reinterpret_cast<const T*>(x.data());
  const std::ptrdiff_t stride = 2 * x.outerStride();
  double* out = reinterpret_cast<double*>(y.data());
  const std::ptrdiff_t out_stride = 2 * y.outerStride();
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int c = piece_begin(pk, tw, spans); c < piece_begin(pk + 1, tw, spans); ++c)
      block_sums_tm(base, stride, M, piece_begin(c, spans, Kw), piece_begin(c + 1, spans, Kw), D, out, out_stride);
  };
  DSRSIC_TEAM_PIECES(tw, piece);
}

template <class T>
CMatrix decimate_time_major(const TimeMajor<std::complex<T>>& x, int D, int n_threads) {
  CMatrix y;
  decimate_time_major_into<T>(x, D, n_threads, y);
  return y;
}

template void decimate_time_major_into<double>(const TimeMajor<std::complex<double>>&, int, int, CMatrix&);
template void decimate_time_major_into<float>(const TimeMajor<std::complex<float>>&, int, int, CMatrix&);
template CMatrix decimate_time_major<double>(const TimeMajor<std::complex<double>>&, int, int);
template CMatrix decimate_time_major<float>(const TimeMajor<std::complex<float>>&, int, int);

double energy(const CMatrix& r, int n_threads) {
  (void)n_threads;  // used by the pragma only (a serial build ignores it)
  const int M = static_cast<int>(r.rows());
  std::vector<double> row(M);
#pragma omp parallel for schedule(static) num_threads(n_threads) if (r.size() >= (1 << 17))
  for (int m = 0; m < M; ++m) row[m] = r.row(m).squaredNorm();
  double e = 0.0;
  for (double v : row) e += v;
  return e;
}

}  // namespace dsrsic::detail
