// Private helper of the joint baselines: least-squares amplitudes of y on a set of explicit atoms and the
// MethodTarget of an atom (NaN for a one-point omega_e / a_r axis: that parameter is fixed, not estimated).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "dsrsic/methods/joint_dictionary.hpp"
#include "dsrsic/methods/method_result.hpp"

namespace dsrsic::detail {

/// Columns = vec (row-major) of the explicit atoms of `support`.
inline Eigen::MatrixXcd support_matrix(const JointDictionary& dict, const std::vector<long long>& support) {
  const Eigen::Index N = static_cast<Eigen::Index>(dict.n_sensors()) * dict.n_samples();
  Eigen::MatrixXcd A(N, static_cast<Eigen::Index>(support.size()));
  for (size_t p = 0; p < support.size(); ++p) {
    const CMatrix a = dict.atom(support[p]);
    A.col(static_cast<Eigen::Index>(p)) = Eigen::Map<const CVector>(a.data(), N);
  }
  return A;
}

inline MethodTarget joint_target(const JointDictionary& dict, long long j) {
  const auto par = dict.parameters(j);
  const auto idx = dict.index(j);
  MethodTarget t;
  t.theta0_deg = par[0];
  t.v_r = par[2];
  if (dict.grid().omega_e.n > 1) t.omega_e = par[1];
  if (dict.grid().a_r.n > 1) t.a_r = par[3];
  t.grid_index = idx;
  return t;
}

}  // namespace dsrsic::detail
