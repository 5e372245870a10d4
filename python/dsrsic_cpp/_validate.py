"""Argument checks shared by the facade and the NumPy reference (messages name the argument)."""

from __future__ import annotations

import numbers
import operator

__all__ = ["as_int", "as_bool", "as_real", "check_instance"]


def as_int(value, name: str, *, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an ``int`` (bool rejected) within ``[lo, hi]``; TypeError/ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        try:
            if isinstance(value, bool):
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
    if not isinstance(value, (bool,)) and type(value).__name__ != "bool_":
        raise TypeError(f"{name}: expected a bool, got {type(value).__name__}")
    return bool(value)


def as_real(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    return float(value)


def check_instance(value, cls, name: str):
    if not isinstance(value, cls):
        raise TypeError(f"{name}: expected {cls.__name__}, got {type(value).__name__}")
    return value
