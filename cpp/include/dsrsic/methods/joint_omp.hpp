// Joint-OMP over the joint (theta0, v_r[, omega_e, a_r]) dictionary (paper Sec. 4.1, Exp. 6; Pati et al.
// 1993 orthogonal matching pursuit): with y = vec of the working data (joint_dictionary.hpp), r_0 = y,
//   j_p = argmax_j |a_j^H r_{p-1}|   (all atoms have the same norm; ties: lowest j; chosen atoms excluded)
//   s_p = argmin_s ||y - A_{S_p} s||  (least-squares re-fit on the support, column-pivoting Householder QR)
//   r_p = y - A_{S_p} s_p,            p = 1 .. P.
// The correlations are evaluated matrix-free (JointDictionary::adjoint); only the P chosen atoms are formed.
// Targets in selection order; amplitudes are the final re-fit s_P; parameters are grid values (NaN for
// one-point omega_e / a_r axes: not estimated).
#pragma once

#include <Eigen/Core>

#include "dsrsic/methods/joint_dictionary.hpp"
#include "dsrsic/methods/method_result.hpp"

namespace dsrsic {

struct JointOmpOptions {
  int decimation = 1;  ///< keep every D-th snapshot (Exps. 6-7 decimate), in [1, K]; see joint_dictionary.hpp
  int n_threads = 0;   ///< OpenMP threads (0: default); results independent of it
  void validate() const;
};

class JointOmp {
 public:
  JointOmp(const Ula& ula, const Sampling& sampling, const SearchGrid& grid, const JointOmpOptions& options = {});
  /// n_targets in [1, min(N_atoms, M K')].
  MethodResult estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const;
  const JointDictionary& dictionary() const { return dict_; }
  const JointOmpOptions& options() const { return options_; }

 private:
  JointOmpOptions options_;
  JointDictionary dict_;
};

}  // namespace dsrsic
