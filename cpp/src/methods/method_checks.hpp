// Private checks shared by the baselines: CPI shape/finiteness and OpenMP thread resolution.
#pragma once

#include <cmath>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/geometry.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic::detail {

/// X must be (M, K) and finite; the message names the first bad element.
inline void check_cpi(const Eigen::Ref<const CMatrix>& X, const Ula& ula, const Sampling& sampling) {
  DSRSIC_CHECK(X.rows() == ula.n_sensors && X.cols() == sampling.n_snapshots, "X: expected shape (",
               ula.n_sensors, ", ", sampling.n_snapshots, ") (sensors x snapshots), got (", X.rows(), ", ",
               X.cols(), ")");
  for (Eigen::Index m = 0; m < X.rows(); ++m) {
    for (Eigen::Index k = 0; k < X.cols(); ++k) {
      const cdouble v = X(m, k);
      DSRSIC_CHECK(std::isfinite(v.real()) && std::isfinite(v.imag()), "X: contains NaN or Inf at (", m, ", ",
                   k, ")");
    }
  }
}

}  // namespace dsrsic::detail
