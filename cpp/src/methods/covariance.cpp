#include "dsrsic/methods/covariance.hpp"

#include "dsrsic/detail/check.hpp"

namespace dsrsic {

Eigen::MatrixXcd sample_covariance(const Eigen::Ref<const CMatrix>& X, const SnapshotSelection& sel) {
  const int K = static_cast<int>(X.cols());
  const int M = static_cast<int>(X.rows());
  const int count = selected_count(K, sel);
  check_memory(16.0 * M * static_cast<double>(M), "covariance (M x M complex128)");
  using Strided = Eigen::Map<const CMatrix, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
  const Strided xs(X.data(), M, count, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(X.outerStride(), sel.decimation));
  Eigen::MatrixXcd R = xs * xs.adjoint();
  R /= static_cast<double>(count);
  return R;
}

}  // namespace dsrsic
