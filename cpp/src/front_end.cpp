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

DSRSIC_TARGET_CLONES void block_sums_d(const double* in, std::ptrdiff_t in_stride, int rows, int j0, int j1, int D,
                                       double* out, std::ptrdiff_t out_stride) {
  block_sums(in, in_stride, rows, j0, j1, D, out, out_stride);
}
DSRSIC_TARGET_CLONES void block_sums_f(const float* in, std::ptrdiff_t in_stride, int rows, int j0, int j1, int D,
                                       double* out, std::ptrdiff_t out_stride) {
  block_sums(in, in_stride, rows, j0, j1, D, out, out_stride);
}

// The same on complex rows (strides in complex elements).
inline void block_sums_any(const std::complex<double>* in, std::ptrdiff_t in_stride, int rows, int j0, int j1,
                           int D, std::complex<double>* out, std::ptrdiff_t out_stride) {
  block_sums_d(reinterpret_cast<const double*>(in), 2 * in_stride, rows, j0, j1, D, reinterpret_cast<double*>(out),
               2 * out_stride);
}
inline void block_sums_any(const std::complex<float>* in, std::ptrdiff_t in_stride, int rows, int j0, int j1, int D,
                           std::complex<double>* out, std::ptrdiff_t out_stride) {
  block_sums_f(reinterpret_cast<const float*>(in), 2 * in_stride, rows, j0, j1, D, reinterpret_cast<double*>(out),
               2 * out_stride);
}

}  // namespace

template <class T>
CMatrix decimate(const Eigen::Ref<const RowMatrix<std::complex<T>>>& x, int D, int n_threads) {
  const int M = static_cast<int>(x.rows());
  const int Kw = static_cast<int>(x.cols()) / D;
  CMatrix y(M, Kw);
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
  return y;
}

template CMatrix decimate<double>(const Eigen::Ref<const RowMatrix<std::complex<double>>>&, int, int);
template CMatrix decimate<float>(const Eigen::Ref<const RowMatrix<std::complex<float>>>&, int, int);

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
