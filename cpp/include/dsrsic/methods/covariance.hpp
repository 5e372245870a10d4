// Sample covariance of the quasi-stationary baselines (MUSIC, CBF, ESPRIT):
//   R = (1 / K_s) sum_{k in S} x[k] x[k]^H,   x[k] = X[:, k]  (no mean removal: the snapshots are zero-mean),
// over the selected snapshots S of snapshot_selection.hpp (full or sub-CPI, optionally decimated).
#pragma once

#include <Eigen/Core>

#include "dsrsic/methods/snapshot_selection.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

/// R (M x M, Hermitian) of X (M x K). Throws std::invalid_argument for a bad selection, an M x M matrix
/// over the memory budget, or non-finite X (naming the first bad element).
Eigen::MatrixXcd sample_covariance(const Eigen::Ref<const CMatrix>& X, const SnapshotSelection& sel);

}  // namespace dsrsic
