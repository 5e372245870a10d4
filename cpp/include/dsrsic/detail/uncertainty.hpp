// Per-target CRB of the final estimates, attached to every TargetEstimate (docs/algorithm.md section 8).
//
// The FIM of dsrsic/crb.hpp is evaluated at the final paper-convention estimates of all P targets jointly
// (amplitudes at full rate, noise power Result::noise_power), inverted with the rules of crb() (parameters
// pinned by a one-point grid are known), transformed to the reported reference (G C G^T), and reported
// as standard deviations. Same-target blocks use the closed-form moments of detail::self_moments. A
// cross-target block needs S_pq[i][l] = sum_{m,k} m^i t_k^l exp(i (psi_p - psi_q)) over the K full-rate
// snapshots; it is evaluated on the K' working samples t_j of the front end:
//
//   sum_k g(t_k) e^{i phi(t_k)} ~= D G_D(f_pq) sum_j g(t_j) e^{i phi(t_j)}       (block sum of a tone,
//                                   f_pq = mean difference frequency, G_D the Dirichlet gain of Sec. 2),
//   e^{i k0 m d dw t} = e^{i k0 m d dw t_c} sum_{n<N} (i k0 m d dw (t - t_c))^n / n!,  t_c = the CPI centre,
//
// so S_pq[i][l] = D G_D sum_n (i k0 d dw)^n/n! Z[i+n] sum_r C(l,r) t_c^(l-r) U[n+r] with the array sums
// Z[i] = sum_m m^i e^{i k0 m d (ds + dw t_c)} and one phasor pass U[r] = sum_j (t_j - t_c)^r e^{i k0 (dv t_j +
// da t_j^2/2)}, r < N + 4 <= 10. N (<= 6) is the smallest order whose first omitted term, bounded by
// x^N/N! with x = k0 d (M-1) |dw| max|t - t_c|, is <= 1e-6; a pair with a larger x is summed directly over
// the sensors on the working samples (M passes). The remaining error is that of the block-sum rule for the
// polynomial and chirp factors, O((D/K)^2): <= 2e-6 of the self-moment scale for the Table-1 CPI, and the
// resulting standard deviations agree with the exact crb() to < 1e-6 relative (tests: 1e-5).
#pragma once

#include <complex>
#include <vector>

#include "dsrsic/detail/fim.hpp"
#include "dsrsic/detail/plan.hpp"
#include "dsrsic/result.hpp"

namespace dsrsic::detail {

/// Cross moments S_pq on the working time axis of `plan` (see above; the centred powers (t_j - t_c)^r are
/// the plan's tau_pow, t_c = Plan::t_centre).
FimMoments cross_moments_working(const Plan& plan, const Target& tp, const Target& tq);

/// Fills TargetEstimate::crb and ::unobservable of out.targets from the paper-convention estimates
/// `paper` (one per target, full-rate amplitudes) and out.noise_power.
void attach_uncertainty(const Plan& plan, const std::vector<Target>& paper, Result& out);

}  // namespace dsrsic::detail
