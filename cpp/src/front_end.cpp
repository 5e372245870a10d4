// Block-sum decimation front end (docs/algorithm.md section 2): Y[m, j] = sum_{r<D} X[m, j D + r],
// accumulated in double whatever the input precision (complex64 input needs no full-size copy).
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

template <class T>
CMatrix decimate(const Eigen::Ref<const RowMatrix<std::complex<T>>>& x, int D, int n_threads) {
  const int M = static_cast<int>(x.rows());
  const int Kw = static_cast<int>(x.cols()) / D;
  CMatrix y(M, Kw);
#pragma omp parallel for schedule(static) num_threads(n_threads)
  for (int m = 0; m < M; ++m) {
    const std::complex<T>* in = x.data() + m * x.outerStride();  // Ref of a row-major matrix: unit inner stride
    for (int j = 0; j < Kw; ++j) {
      double re = 0.0, im = 0.0;
      for (int r = 0; r < D; ++r) {
        const std::complex<T> v = in[static_cast<Eigen::Index>(j) * D + r];
        re += static_cast<double>(v.real());
        im += static_cast<double>(v.imag());
      }
      y(m, j) = {re, im};
    }
  }
  return y;
}

template CMatrix decimate<double>(const Eigen::Ref<const RowMatrix<std::complex<double>>>&, int, int);
template CMatrix decimate<float>(const Eigen::Ref<const RowMatrix<std::complex<float>>>&, int, int);

double energy(const CMatrix& r, int n_threads) {
  const int M = static_cast<int>(r.rows());
  std::vector<double> row(M);
#pragma omp parallel for schedule(static) num_threads(n_threads)
  for (int m = 0; m < M; ++m) row[m] = r.row(m).squaredNorm();
  double e = 0.0;
  for (double v : row) e += v;
  return e;
}

}  // namespace dsrsic::detail
