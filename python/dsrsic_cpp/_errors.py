"""Exceptions that carry more than a message (the other bad inputs are plain TypeError / ValueError)."""

from __future__ import annotations

__all__ = ["NonFiniteInputError"]


class NonFiniteInputError(ValueError):
    """``X`` holds NaN or Inf, or finite values so large that their block sums overflow double precision.

    Raised by :meth:`dsrsic_cpp.Estimator.estimate` and :meth:`~dsrsic_cpp.Estimator.estimate_batch` (from the
    C++ ``dsrsic::NonFiniteInput``) before any estimation. A ``ValueError``: ``except ValueError`` catches it.
    The attributes survive pickling (a Dask worker's error reaches the client whole).

    Attributes
    ----------
    cpi : int or None
        Index ``b`` of the CPI within the batch (the message starts ``X[b]:``); None for one CPI.
    sensor, sample : int or None
        Position ``(m, k)`` of the first non-finite value, in sensor then sample order; None when every
        value is finite and their block sums overflowed.
    """

    def __init__(self, message: str, cpi: int | None = None, sensor: int | None = None,
                 sample: int | None = None):
        super().__init__(message)
        self.cpi, self.sensor, self.sample = cpi, sensor, sample

    def __reduce__(self):
        return type(self), (str(self), self.cpi, self.sensor, self.sample)
