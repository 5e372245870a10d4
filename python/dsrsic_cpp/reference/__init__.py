"""Pure-NumPy oracles of the compiled code (they import nothing from ``dsrsic_cpp._core``'s estimator).

* :mod:`.engineered` -- a line-by-line mirror of the engineered default path (decimation, thinning, the
  search stream, the exact Levenberg-Marquardt schedule, backfitting, joint refinement): the bit-level
  oracle of the compiled fast path. Its names are re-exported here, so ``reference.Estimator`` is it.
* :mod:`.bounds` -- the exact Cramer-Rao bound (explicit Jacobian and moment form).
"""

from . import baselines, bounds, engineered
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

__all__ = ["Estimator", "baselines", "bounds", "crb", "decimate", "decimation_factor", "engineered", "from_reference",
           "full_atom", "simulate", "steering_atom", "time_atom", "to_reference"]
