// Dictionary atoms of the SPEC model, evaluated at t_k = k / fs.
//   time atom     (Eq. 25): d_TA[k]    = exp(-j k0 (v_r t_k + a_r t_k^2 / 2))
//   steering atom (Eq. 28): A_SA[m, k] = exp(-j k0 m d (sin theta0 + omega_e t_k))
//   full atom     (Eq. 17): A[m, k]    = A_SA[m, k] * d_TA[k]
// with k0 = 2 pi / lambda. Generated with the same phasor recurrence as the estimator's hot loops.
#pragma once

#include "dsrsic/geometry.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic {

CVector time_atom(const Ula& ula, const Sampling& sampling, double v_r, double a_r);
CMatrix steering_atom(const Ula& ula, const Sampling& sampling, double theta0_deg, double omega_e);
CMatrix full_atom(const Ula& ula, const Sampling& sampling, double theta0_deg, double omega_e, double v_r,
                  double a_r);

}  // namespace dsrsic
