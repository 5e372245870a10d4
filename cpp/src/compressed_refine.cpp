// Compressed refinement (docs/algorithm.md section 4, "Compressed refinement"): the single-target
// refinement of paper Sec. 3.2 / Algorithm 1 line 8, J(u) = |c(u)|^2 / (M K'), with most LM iterations on
// block sums of the de-rotated residual instead of the M x K' working data.
//
// For a start u0 one pass forms z[m, b] = sum_{j in b} R[m, j] exp(+i psi_m(t_j; u0)) over B = K' / D_c
// blocks of D_c working samples; the compressed data R_c[m, b] = z[m, b] exp(-i psi_m(tau_b; u0)) on the
// block centres tau_b has the cost
//   c_c(u) = sum_{m,b} R_c e^{i psi_m(tau_b; u)} = sum_{m,b} z[m, b] e^{i (psi_m(tau_b; u) - psi_m(tau_b; u0))},
// the exact c(u) up to the change of psi(u) - psi(u0) inside one block (2 pi / B per block for a one-cell
// Doppler offset; a tone at that offset passes with the real Dirichlet gain of the block sum, so the
// target's own optimum does not move). The chirp of the de-rotation is applied per sample; the same pass
// writes the backfitting's add-back R + beta0 A(u0). The unchanged LM driver runs on (R_c, tau_b), then polishes on the working data from the compressed optimum: its first
// evaluation is one moment pass, and a proposed step below step_tol is taken unevaluated with c from the
// Taylor expansion of that pass, so the result is the exact-cost optimum again (within the tolerance).
// The SIC pass skips the polishing when backfitting refines the target again (refine_compressed's polish
// argument): its estimate only has to cancel the target well enough for the next detection.
#include <algorithm>
#include <cmath>

#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/lm_driver.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

int compression_block(const TimeAxis& axis, int option) {
  if (option == 1) return 1;
  if (option > 1) return option;
  const int kw = axis.n_work;
  for (int block = kw / kMinCompressedBlocks; block >= kMinCompressionBlock; --block)
    if (kw % block == 0) return block;
  return 1;
}

namespace {

// Largest instantaneous-frequency difference between the atoms of u and u0 over the array and the CPI,
// |m d dw + dv + da t| / lambda at the corners m in {0, M-1}, t in {0, T}, in Doppler cells (x T): the
// compressed cost is accurate within about one cell of u0 (docs/algorithm.md section 4).
double cells_apart(const Plan& plan, const Params& u0, const Params& u) {
  const double dw = u[1] - u0[1], dv = u[2] - u0[2], da = u[3] - u0[3];
  const double aperture = (plan.n_sensors - 1) * plan.ula.spacing, T = plan.sampling.duration();
  double worst = 0.0;
  for (double md : {0.0, aperture})
    for (double t : {0.0, T}) worst = std::max(worst, std::abs(md * dw + dv + da * t));
  return worst / plan.ula.wavelength * T;
}

}  // namespace

Compression compress(const Plan& plan, CMatrix& r, const Params& centre, std::complex<double> beta0, int block,
                     std::complex<double>* sensor_sums) {
  // The block centres tau_b = t0 + dt (b D_c + (D_c - 1) / 2) are the time axis of decimation D D_c (the
  // plan keeps the one of its default block).
  Compression cmp{block == plan.compressed_block && plan.compressed_axis
                      ? plan.compressed_axis
                      : std::make_shared<const TimeAxis>(plan.ula, plan.sampling, plan.decimation * block, 1),
                  CMatrix(), centre, {}};
  cmp.c_centre = atom_compress(plan, r, centre, beta0, block, *cmp.axis, cmp.data, sensor_sums);
  return cmp;
}

Refinement refine_compressed(const Plan& plan, CMatrix& r, const Compression& cmp, const Params& start,
                             double step_tol, bool polish) {
  LmSettings settings = refine_settings(plan.options, step_tol);
  settings.strict = true;  // the compressed start and the polishing start may be far from the optimum
  Refinement coarse = refine_on(*cmp.axis, cmp.data, start, plan.lower, plan.upper, settings, true);
  const double norm = static_cast<double>(plan.n_sensors) * plan.n_work;
  // Without polishing (the SIC pass when backfitting refines the target again on the working data): the
  // compressed optimum and its c, unless the compressed J fell below J(centre) or the optimum lies more
  // than one Doppler cell from the centre, where the compressed cost is no longer accurate (then polish
  // after all).
  if (!polish && std::norm(coarse.c) >= std::norm(cmp.c_centre) * (1.0 - 1e-12) &&
      cells_apart(plan, cmp.centre, coarse.u) <= 1.0) {
    coarse.cost = std::norm(coarse.c) / norm;  // J in working units (c_c approximates c: same scale)
    return coarse;
  }
  Refinement res = refine_on(plan, r, coarse.u, plan.lower, plan.upper, settings, true);
  res.iterations += coarse.iterations;
  // The LM never lowers J from its start; the compressed start could in principle lead the polishing to a
  // lower local maximum. Then the exact LM from `start` (rare; r holds Y) keeps J(u) >= J(centre) when the
  // centre is the start, so the cancellation never leaves more energy than the start's (the backfitting's
  // residual never increases).
  const double j_centre = std::norm(cmp.c_centre) / norm;
  if (res.cost < j_centre * (1.0 - 1e-12)) {
    Refinement exact = refine(plan, r, start, step_tol);
    exact.iterations += res.iterations;
    return exact;
  }
  return res;
}

Refinement refine_compressed(const Plan& plan, CMatrix& r, const Params& u0, std::complex<double> beta0,
                             int block, double step_tol, bool polish) {
  return refine_compressed(plan, r, compress(plan, r, u0, beta0, block), u0, step_tol, polish);
}

}  // namespace dsrsic::detail
