#include "dsrsic/methods/covariance.hpp"

#include "dsrsic/detail/check.hpp"

namespace dsrsic {

Eigen::MatrixXcd sample_covariance(const Eigen::Ref<const CMatrix>& X, const SnapshotSelection& sel) {
  const int K = static_cast<int>(X.cols());
  const int M = static_cast<int>(X.rows());
  const int count = selected_count(K, sel);
  check_memory(16.0 * M * static_cast<double>(M), "covariance (M x M complex128)");
  // Contiguous selected snapshots (a view when D = 1, a copy of the kept columns otherwise), so that the
  // product runs on Eigen's blocked GEMM kernel.
  Eigen::MatrixXcd R;
  if (sel.decimation == 1) {
    const auto xs = X.leftCols(count);
    R.noalias() = xs * xs.adjoint();
  } else {
    check_memory(16.0 * M * static_cast<double>(count), "decimated snapshots (M x K_s complex128)");
    CMatrix xs(M, count);
    for (int m = 0; m < M; ++m)
      for (int k = 0; k < count; ++k) xs(m, k) = X(m, static_cast<Eigen::Index>(k) * sel.decimation);
    R.noalias() = xs * xs.adjoint();
  }
  R /= static_cast<double>(count);
  return R;
}

}  // namespace dsrsic
