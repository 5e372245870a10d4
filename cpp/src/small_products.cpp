// Small dense complex products (dsrsic/detail/small_products.hpp).
#include "dsrsic/detail/small_products.hpp"

#include <vector>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/simd4.hpp"

namespace dsrsic::detail {

namespace {

using simd::V4;

// y[i] += c x[i] on interleaved (re, im) arrays of n complex numbers; c = (cr, ci).
DSRSIC_ALWAYS_INLINE void caxpy_body(int n, double cr, double ci, const double* x, double* y) {
  const V4 vr = simd::splat(cr);
  const V4 vi = V4{-ci, ci, -ci, ci};  // (cr + i ci)(xr + i xi) = (cr xr - ci xi) + i (cr xi + ci xr)
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const V4 x0 = simd::load(x + 2 * i), x1 = simd::load(x + 2 * i + 4);
    simd::store(y + 2 * i, simd::load(y + 2 * i) + (vr * x0 + vi * simd::swap_pairs(x0)));
    simd::store(y + 2 * i + 4, simd::load(y + 2 * i + 4) + (vr * x1 + vi * simd::swap_pairs(x1)));
  }
  for (; i < n; ++i) {
    const double xr = x[2 * i], xi = x[2 * i + 1];
    y[2 * i] += cr * xr + (-ci) * xi;
    y[2 * i + 1] += cr * xi + ci * xr;
  }
}

DSRSIC_TARGET_CLONES void caxpy_d(int n, double cr, double ci, const double* x, double* y) {
  caxpy_body(n, cr, ci, x, y);
}

// rank_update's columns [c0, c1): b(:, c) += coef[k + nk c] g(:, k) for k = 0, 1, ... in order, each term as
// caxpy_d (the same operations on every element, so the same bits), without a call per (column, term).
DSRSIC_TARGET_CLONES void rank_update_d(int n, int nk, int c0, int c1, const double* coef, const double* g,
                                        std::ptrdiff_t ldg, double* b, std::ptrdiff_t ldb) {
  for (int c = c0; c < c1; ++c)
    for (int k = 0; k < nk; ++k)
      caxpy_body(n, coef[2 * (k + static_cast<std::ptrdiff_t>(nk) * c)],
                 coef[2 * (k + static_cast<std::ptrdiff_t>(nk) * c) + 1], g + 2 * k * ldg, b + 2 * c * ldb);
}

// sum_j x[j] y[j]: lanes of a = x * re(y), b = x * im(y) in two interleaved sets (even / odd pairs of samples).
DSRSIC_TARGET_CLONES void dotu_d(int n, const double* x, const double* y, double out[2]) {
  V4 a0 = simd::splat(0.0), b0 = a0, a1 = a0, b1 = a0;
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const V4 x0 = simd::load(x + 2 * j), y0 = simd::load(y + 2 * j);
    const V4 x1 = simd::load(x + 2 * j + 4), y1 = simd::load(y + 2 * j + 4);
    a0 += x0 * simd::dup_even(y0);  // (xr yr, xi yr, ...)
    b0 += x0 * simd::dup_odd(y0);   // (xr yi, xi yi, ...)
    a1 += x1 * simd::dup_even(y1);
    b1 += x1 * simd::dup_odd(y1);
  }
  const V4 a = a0 + a1, b = b0 + b1;
  double re = (simd::lane(a, 0) + simd::lane(a, 2)) - (simd::lane(b, 1) + simd::lane(b, 3));
  double im = (simd::lane(a, 1) + simd::lane(a, 3)) + (simd::lane(b, 0) + simd::lane(b, 2));
  for (; j < n; ++j) {
    const double xr = x[2 * j], xi = x[2 * j + 1], yr = y[2 * j], yi = y[2 * j + 1];
    re += xr * yr - xi * yi;
    im += xr * yi + xi * yr;
  }
  out[0] = re;
  out[1] = im;
}

// out(b, :) = sum_m a(b, m) x(m, :) for one output row of L complex numbers; x row m at x + 2 m ldx. Blocks of
// four outputs stay in registers across m: acc += re(a) x and acc2 += im(a) swap(x), combined at the end as
// acc + (-1, 1, -1, 1) acc2 (the same two products and one subtraction / addition per term as caxpy).
DSRSIC_TARGET_CLONES void combine_row_d(int M, int L, const double* a, const double* x, std::ptrdiff_t ldx,
                                        double* out) {
  const V4 sign = V4{-1.0, 1.0, -1.0, 1.0};
  int j = 0;
  for (; j + 4 <= L; j += 4) {
    V4 s0 = simd::splat(0.0), s1 = s0, t0 = s0, t1 = s0;
    for (int m = 0; m < M; ++m) {
      const double* xm = x + 2 * (m * ldx + j);
      const V4 x0 = simd::load(xm), x1 = simd::load(xm + 4);
      const V4 ar = simd::splat(a[2 * m]), ai = simd::splat(a[2 * m + 1]);
      s0 += ar * x0;
      s1 += ar * x1;
      t0 += ai * simd::swap_pairs(x0);
      t1 += ai * simd::swap_pairs(x1);
    }
    simd::store(out + 2 * j, s0 + sign * t0);
    simd::store(out + 2 * j + 4, s1 + sign * t1);
  }
  for (; j < L; ++j) {
    double sr = 0.0, si = 0.0, tr = 0.0, ti = 0.0;
    for (int m = 0; m < M; ++m) {
      const double xr = x[2 * (m * ldx + j)], xi = x[2 * (m * ldx + j) + 1];
      sr += a[2 * m] * xr;
      si += a[2 * m] * xi;
      tr += a[2 * m + 1] * xi;
      ti += a[2 * m + 1] * xr;
    }
    out[2 * j] = sr - tr;
    out[2 * j + 1] = si + ti;
  }
}

}  // namespace

void rank_update(const Eigen::MatrixXcd& g, const Eigen::MatrixXcd& f, cdouble alpha, Eigen::MatrixXcd& b) {
  DSRSIC_CHECK(g.cols() == f.rows() && g.rows() == b.rows() && f.cols() == b.cols(), "rank_update: shapes (",
               b.rows(), " x ", b.cols(), ") += (", g.rows(), " x ", g.cols(), ") (", f.rows(), " x ", f.cols(), ")");
  // column by column, term by term: b(:, c) += (alpha f(k, c)) g(:, k), k = 0, 1, ...; the coefficients
  // alpha f(k, c) first (here, outside the cloned kernel, so that their rounding is the same in every clone)
  const int n = static_cast<int>(g.rows());
  const int cols = static_cast<int>(f.cols()), nk = static_cast<int>(g.cols());
  thread_local std::vector<cdouble> coef;
  coef.resize(static_cast<std::size_t>(nk) * cols);
  for (int c = 0; c < cols; ++c)
    for (int k = 0; k < nk; ++k)
      coef[static_cast<std::size_t>(k) + static_cast<std::size_t>(nk) * c] = alpha * f(k, c);
  const double* cf = reinterpret_cast<const double*>(coef.data());
  const double* gp = reinterpret_cast<const double*>(g.data());
  double* bp = reinterpret_cast<double*>(b.data());
  // in pieces of columns inside a CPI's team (each column alone: the result does not depend on the threads)
  const int tw = (team_tasks() && static_cast<long long>(cols) * nk * n >= 4096) ? team_pieces(cols) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    rank_update_d(n, nk, piece_begin(pk, tw, cols), piece_begin(pk + 1, tw, cols), cf, gp, g.outerStride(), bp,
                  b.outerStride());
  };
  DSRSIC_TEAM_PIECES(tw, piece);
}

void caxpy(int n, cdouble c, const cdouble* x, cdouble* y) {
  caxpy_d(n, c.real(), c.imag(), reinterpret_cast<const double*>(x), reinterpret_cast<double*>(y));
}

cdouble dotu(int n, const cdouble* x, const cdouble* y) {
  double out[2];
  dotu_d(n, reinterpret_cast<const double*>(x), reinterpret_cast<const double*>(y), out);
  return {out[0], out[1]};
}

void combine_rows(const CMatrix& a, const CMatrix& x, CMatrix& out) {
  const int n = static_cast<int>(a.rows()), M = static_cast<int>(a.cols()), L = static_cast<int>(x.cols());
  out.resize(n, L);
  // in pieces of output rows inside a CPI's team (each row alone: the result does not depend on the threads)
  const int tw = (team_tasks() && static_cast<long long>(n) * M * L >= 16384) ? team_pieces(n) : 1;
  const auto piece = [&](int pk) DSRSIC_INLINE_LAMBDA {
    for (int b = piece_begin(pk, tw, n); b < piece_begin(pk + 1, tw, n); ++b) {
      combine_row_d(M, L, reinterpret_cast<const double*>(a.row(b).data()), reinterpret_cast<const double*>(x.data()),
                    static_cast<std::ptrdiff_t>(x.cols()), reinterpret_cast<double*>(out.row(b).data()));
    }
  };
  DSRSIC_TEAM_PIECES(tw, piece);
}

}  // namespace dsrsic::detail
