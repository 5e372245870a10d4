// TLS-ESPRIT on the full CPI or a sub-CPI (not in the paper; the strongest static peer).
//   E_s = the P largest eigenvectors of R (covariance.hpp), E_1 = rows 0..M-2, E_2 = rows 1..M-1;
//   [E_1 E_2]^H [E_1 E_2] = V diag(.) V^H (eigenvalues descending), V = [V_11 V_12; V_21 V_22] (P x P blocks),
//   Psi = -V_12 V_22^{-1},  phi_p = eig(Psi) ~ exp(-j k0 d sin theta_p)   (a_{m+1} = a_m exp(-j k0 d u)),
//   sin theta_p = -arg(phi_p) / (k0 d), clamped to [-1, 1] (unambiguous for d <= lambda / 2).
// Order: by the LS source power p = diag(A^+ (R - sigma^2 I) A^+^H) (sigma^2 = mean of the M - P smallest
// eigenvalues, A the steering matrix at the estimates), largest first; reported as MethodTarget::peak.
#pragma once

#include <Eigen/Core>

#include "dsrsic/geometry.hpp"
#include "dsrsic/methods/method_result.hpp"
#include "dsrsic/methods/snapshot_selection.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

struct EspritOptions {
  int sub_cpi = 1;     ///< 1 = full CPI, s = the first K/s snapshots, in [1, K]
  int decimation = 1;  ///< keep every D-th snapshot, in [1, K]
  void validate() const;
};

class Esprit {
 public:
  Esprit(const Ula& ula, const Sampling& sampling, const EspritOptions& options = {});
  /// n_targets sources, 1 <= n_targets < M (needs M >= 2).
  MethodResult estimate(const Eigen::Ref<const CMatrix>& X, int n_targets) const;
  const Ula& ula() const { return ula_; }
  const Sampling& sampling() const { return sampling_; }
  const EspritOptions& options() const { return options_; }

 private:
  Ula ula_;
  Sampling sampling_;
  EspritOptions options_;
};

}  // namespace dsrsic
