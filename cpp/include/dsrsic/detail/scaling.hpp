// Exact power-of-two normalisation of the working data (issue 12: X * 1e150 and X * 1e-300 must give
// the estimates of X). The estimator runs on y 2^-e, whose largest real or imaginary part is in [0.5, 1),
// and the outputs are scaled back: amplitudes by 2^e, energies by 4^e. Scaling by a power of two is
// exact (no rounding) for normal numbers, so for data of ordinary size nothing changes, bit for bit.
#pragma once

#include "dsrsic/result.hpp"
#include "dsrsic/types.hpp"

namespace dsrsic::detail {

/// The working data after normalise_scale.
struct Normalised {
  bool finite = true;   ///< false: y holds NaN or Inf (then y is unchanged and the rest is 0)
  int e = 0;            ///< y was scaled by 2^-e (0 for all-zero data)
  double energy = 0.0;  ///< ||y||^2 of the scaled data, summed row by row in storage order
};

/// Scales `y` (the working data) in place by 2^-e, in two passes over y: the largest real or imaginary
/// part (and finiteness), then the scaling with the energy. Throws std::invalid_argument naming X when the
/// energy of the data, ||y||^2 / D, overflows double precision.
Normalised normalise_scale(CMatrix& y, int decimation);

/// Scales the outputs of a run on the normalised data back: amplitudes x 2^e; input, residual and per-
/// target energies, peaks and the noise power x 4^e (ratios, CRBs and parameters are unchanged).
void unscale(Result& result, int e);

}  // namespace dsrsic::detail
