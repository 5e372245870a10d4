"""Argument checks shared by the facade and the NumPy reference (messages name the argument)."""

from __future__ import annotations

import math
import numbers
import operator

import numpy as np

__all__ = ["as_int", "as_bool", "as_real", "check_instance", "is_int", "finite_float", "check_ula",
           "check_sampling", "target_list", "OPTION_DEFAULTS", "PAPER_STAGES", "PROFILES", "SEARCHES",
           "JOINT_POLICIES", "estimator_options"]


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


# --- estimator options: the one validation path of the facade and the NumPy reference ------------------------

PROFILES = ("engineered", "paper")
SEARCHES = ("decomposed", "direct4d")
JOINT_POLICIES = ("auto", "off", "on")

#: Defaults of the estimator options, field by field those of the C++ ``dsrsic::Options``
#: (cpp/include/dsrsic/options.hpp; tests/python/test_api.py checks that they agree). ``beam_spacing_deg`` is
#: None (broadside sum), ``"auto"`` (Eqs. 21-22) or a spacing [deg]; enums are their lower-case names.
OPTION_DEFAULTS = {
    "beam_spacing_deg": None,
    "min_beam_gain": 0.5,
    "refine": True,
    "backfit_cycles": 1,
    "joint_refine": "auto",
    "joint_cluster_cells": 2.0,
    "max_joint_iterations": 30,
    "joint_step_tol": 1e-3,
    "decimation": 0,
    "max_decimation_loss_db": 0.05,
    "max_thinning_loss_db": 0.01,
    "map_series": True,
    "use_fft": True,
    "search_decimation": 0,
    "max_search_loss_db": 0.01,
    "max_refine_iterations": 30,
    "refine_step_tol": 1e-3,
    "refine_compression": 0,
    "search": "decomposed",
    "false_alarm": 1e-3,
    "max_targets": 8,
    "n_threads": 0,
    "reference_epoch": 0.0,
    "reference_element": 0.0,
    "uncertainty": True,
}

#: The stage options fixed by ``profile="paper"`` (C++ ``paper_options``): value and what it means.
PAPER_STAGES = {
    "decimation": (1, "full-rate data, no block sums"),
    "max_thinning_loss_db": (0.0, "full grids, no thinning"),
    "search_decimation": (1, "Step 1 on the data, no search stream"),
    "map_series": (False, "Eq. 26 recomputed on every residual"),
    "backfit_cycles": (0, "no backfitting"),
    "joint_refine": ("off", "no joint refinement"),
    "refine_compression": (1, "the exact refinement on the working data, no compressed iterations"),
}


def _real_in(name, value, lo, hi, *, lo_open, hi_open, what):
    value = as_real(value, name)
    ok = math.isfinite(value) and (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
    if not ok:
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    return value


def _positive(what):
    return lambda name, v: _real_in(name, v, 0.0, math.inf, lo_open=True, hi_open=True, what=what)


def _db(lo_open):
    what = "a value in (0, 3] dB" if lo_open else "a value in [0, 3] dB (0 = no thinning)"
    return lambda name, v: _real_in(name, v, 0.0, 3.0, lo_open=lo_open, hi_open=False, what=what)


#: Integer options are C++ ``int``: larger values are refused here by name (pybind11 would refuse them
#: with its generic "incompatible function arguments").
INT_MAX = 2**31 - 1


def _int_from(lo):
    return lambda name, v: as_int(v, name, lo=lo, hi=INT_MAX)


def _choice(choices):
    def check(name, v):
        if not isinstance(v, str) or v not in choices:
            raise ValueError(f"{name}: expected one of {sorted(choices)}, got {v!r}")
        return v
    return check


def _beam_spacing(name, v):
    if v is None or (isinstance(v, str) and v == "auto"):
        return v
    if isinstance(v, str):
        raise TypeError(f"{name}: expected None (broadside sum), 'auto' or a spacing [deg], got {v!r}")
    v = as_real(v, name)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name}: expected None (broadside sum), 'auto' or a finite spacing > 0 [deg], got {v!r}")
    return v


def _reference(name, v):  # resolved by the estimator, which knows M, fs and K (_reference_frame)
    return v


_CHECKS = {
    "beam_spacing_deg": _beam_spacing,
    "min_beam_gain": lambda name, v: _real_in(name, v, 0.0, 1.0, lo_open=True, hi_open=True,
                                              what="a worst-case normalised beam gain in (0, 1)"),
    "refine": lambda name, v: as_bool(v, name),
    "backfit_cycles": _int_from(0),
    "joint_refine": _choice(JOINT_POLICIES),
    "joint_cluster_cells": _positive("a finite number of resolution cells > 0"),
    "max_joint_iterations": _int_from(1),
    "joint_step_tol": _positive("a finite value > 0"),
    "decimation": _int_from(0),
    "max_decimation_loss_db": _db(True),
    "max_thinning_loss_db": _db(False),
    "map_series": lambda name, v: as_bool(v, name),
    "use_fft": lambda name, v: as_bool(v, name),
    "search_decimation": _int_from(0),
    "max_search_loss_db": _db(True),
    "max_refine_iterations": _int_from(1),
    "refine_step_tol": _positive("a finite value > 0"),
    "refine_compression": _int_from(0),
    "search": _choice(SEARCHES),
    "false_alarm": lambda name, v: _real_in(name, v, 0.0, 0.5, lo_open=True, hi_open=False,
                                            what="a probability in (0, 0.5]"),
    "max_targets": _int_from(1),
    "n_threads": _int_from(0),
    "reference_epoch": _reference,
    "reference_element": _reference,
    "uncertainty": lambda name, v: as_bool(v, name),
}
assert _CHECKS.keys() == OPTION_DEFAULTS.keys()


def estimator_options(profile, given: dict, *, owner: str = "Estimator") -> dict:
    """The checked options of an estimator: ``OPTION_DEFAULTS``, the profile's stage values, then ``given``.

    Parameters
    ----------
    profile : {"engineered", "paper"}
        ``"paper"`` fixes the options of ``PAPER_STAGES`` (Algorithm 1 exactly); passing one of them with
        another value is a ValueError naming the option and the profile.
    given : dict
        The options passed explicitly (keyword arguments of the estimator).
    owner : str
        Name used in the message for an unknown option.

    Returns
    -------
    dict
        Every option of ``OPTION_DEFAULTS`` (plus ``"profile"``), converted (``float``/``int``/``bool``/``str``);
        ``reference_epoch`` / ``reference_element`` unresolved (``"centre"`` allowed).

    Raises
    ------
    TypeError
        An unknown option, or an option of the wrong type (the message names it).
    ValueError
        An option out of range, an unknown profile, or a contradiction with ``profile="paper"``.
    """
    if not isinstance(profile, str) or profile not in PROFILES:
        raise ValueError(f"profile: expected one of {list(PROFILES)}, got {profile!r}")
    unknown = sorted(set(given) - OPTION_DEFAULTS.keys())
    if unknown:
        raise TypeError(f"{owner}: unexpected option {unknown[0]!r} (options: {', '.join(OPTION_DEFAULTS)})")
    out = dict(OPTION_DEFAULTS)
    for name, value in given.items():
        out[name] = _CHECKS[name](name, value)
    if profile == "paper":
        for name, (value, meaning) in PAPER_STAGES.items():
            if name in given and out[name] != value:
                raise ValueError(f"{name}={given[name]!r} contradicts profile='paper' (Algorithm 1: {meaning}, "
                                 f"{name}={value!r})")
            out[name] = value
    out["profile"] = profile
    return out
