"""Pure-NumPy oracles of the compiled code (they import nothing from ``dsrsic_cpp._core``'s estimator).

* :mod:`.engineered` -- a line-by-line mirror of the engineered default path (decimation, thinning, the
  search stream, the exact Levenberg-Marquardt schedule, backfitting, joint refinement): the bit-level
  oracle of the compiled fast path. Its names are re-exported here, so ``reference.Estimator`` is it.
* :mod:`.literal` -- the paper-literal oracle: Eqs. 20-31 of Algorithm 1 as written (full rate, full grids,
  ``np.linalg.lstsq`` amplitudes, a scipy L-BFGS-B local refinement); it imports nothing of the engineered
  path, so it checks the design of the fast path against the paper rather than its transcription.
* :mod:`.baselines` -- short literal NumPy versions of the paper's baselines (sample-covariance MUSIC, CBF,
  TLS-ESPRIT, Joint-OMP, Joint-SPICE on an explicit dictionary), the oracles of :mod:`dsrsic_cpp.methods`.
* :mod:`.bounds` -- the exact Cramer-Rao bound (explicit Jacobian and moment form).
"""

from . import baselines, bounds, engineered, literal
from .engineered import (
    Estimator,
    crb,
    decimate,
    decimation_factor,
    from_reference,
    full_atom,
    simulate,
    steering_atom,
    time_atom,
    to_reference,
)

__all__ = ["Estimator", "baselines", "bounds", "crb", "decimate", "decimation_factor", "engineered",
           "from_reference", "full_atom", "literal", "simulate", "steering_atom", "time_atom", "to_reference"]
