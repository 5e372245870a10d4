"""Argument checks shared by the facade and the NumPy reference (messages name the argument)."""

from __future__ import annotations

import math
import numbers
import operator

import numpy as np

__all__ = ["as_int", "as_bool", "as_real", "check_instance", "is_int", "finite_float", "check_ula",
           "check_sampling", "target_list"]


def _is_bool(value) -> bool:
    return isinstance(value, (bool, np.bool_))


def as_int(value, name: str, *, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an ``int`` within ``[lo, hi]``: Python and NumPy integers (anything with ``__index__``)
    are accepted, ``bool``/``numpy.bool_`` and floats are not; TypeError/ValueError naming ``name``."""
    if _is_bool(value) or not isinstance(value, numbers.Integral):
        try:
            if _is_bool(value) or isinstance(value, (float, np.floating)):
                raise TypeError
            value = operator.index(value)
        except TypeError:
            raise TypeError(f"{name}: expected an integer, got {type(value).__name__}") from None
    value = int(value)
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        rng = f"[{lo if lo is not None else '-inf'}, {hi if hi is not None else 'inf'}]"
        raise ValueError(f"{name}: expected an integer in {rng}, got {value}")
    return value


def as_bool(value, name: str) -> bool:
    """``value`` as a ``bool``: Python ``bool`` and ``numpy.bool_`` only (not 0/1); TypeError naming ``name``."""
    if not _is_bool(value):
        raise TypeError(f"{name}: expected a bool, got {type(value).__name__}")
    return bool(value)


def as_real(value, name: str) -> float:
    """``value`` as a ``float``: Python/NumPy integers and floats (any ``numbers.Real``), not ``bool`` or
    ``numpy.bool_``; TypeError naming ``name``, ValueError for an integer outside the double range."""
    if _is_bool(value) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{name}: expected a real number within the double range, got {value!r}") from None


def check_instance(value, cls, name: str):
    if not isinstance(value, cls):
        raise TypeError(f"{name}: expected {cls.__name__}, got {type(value).__name__}")
    return value


# --- duck-typed checks shared by the NumPy reference modules (reference/engineered.py, reference/bounds.py) ---------


def is_int(x) -> bool:
    """True for Python/NumPy integers; bool is *not* an integer here."""
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def finite_float(name: str, x) -> float:
    """``float(x)``, TypeError if not a number, ValueError if not finite (message names ``name``)."""
    try:
        value = float(x)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a real number, got {x!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return value


def check_ula(ula) -> tuple[int, float, float]:
    """(M, d, lambda) of any object with n_sensors >= 1, spacing > 0, wavelength > 0."""
    if not all(hasattr(ula, a) for a in ("n_sensors", "spacing", "wavelength")):
        raise TypeError(f"ula: expected ULA, got {type(ula).__name__}")
    M = ula.n_sensors
    if not is_int(M) or M < 1:
        raise ValueError(f"ula.n_sensors: expected an integer >= 1, got {M!r}")
    d = finite_float("ula.spacing", ula.spacing)
    lam = finite_float("ula.wavelength", ula.wavelength)
    if d <= 0:
        raise ValueError(f"ula.spacing: expected > 0 [m], got {d!r}")
    if lam <= 0:
        raise ValueError(f"ula.wavelength: expected > 0 [m], got {lam!r}")
    return int(M), d, lam


def check_sampling(sampling) -> tuple[float, int]:
    """(fs, K) of any object with fs > 0 and n_snapshots >= 1."""
    if not all(hasattr(sampling, a) for a in ("fs", "n_snapshots")):
        raise TypeError(f"sampling: expected Sampling, got {type(sampling).__name__}")
    fs = finite_float("sampling.fs", sampling.fs)
    if fs <= 0:
        raise ValueError(f"sampling.fs: expected > 0 [Hz], got {fs!r}")
    K = sampling.n_snapshots
    if not is_int(K) or K < 1:
        raise ValueError(f"sampling.n_snapshots: expected an integer >= 1, got {K!r}")
    return fs, int(K)


def target_list(targets, name: str = "targets", *, allow_empty: bool = True) -> list:
    """``targets`` as a list; a single target (anything with theta0_deg) or a non-iterable is a TypeError."""
    if hasattr(targets, "theta0_deg"):
        raise TypeError(f"{name}: expected a sequence of Target, got a single Target (wrap it in a list)")
    try:
        out = list(targets)
    except TypeError:
        raise TypeError(f"{name}: expected a sequence of Target, got {type(targets).__name__}") from None
    if not out and not allow_empty:
        raise ValueError(f"{name}: expected at least one target, got none")
    return out
