"""One registry for D-SR-SIC and the paper's baselines (Sec. 4.1), so that timings and accuracies compare
on the same footing.

>>> import dsrsic_cpp as ds
>>> from dsrsic_cpp import methods
>>> methods.names()
['dsrsic', 'music', 'cbf', 'esprit', 'joint_omp', 'joint_spice', 'grid4d']
>>> ula, sampling = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 2500)
>>> X = ds.simulate(ula, sampling, [ds.Target(10.0, 0.0, 1500.0)], noise_power=0.1, seed=1)
>>> round(methods.create("esprit", ula, sampling).estimate(X, 1).targets[0].theta0_deg, 1)
10.0

Methods (the equations are in the C++ headers ``cpp/include/dsrsic/methods/*.hpp``):

* ``"dsrsic"``: :class:`dsrsic_cpp.Estimator` (paper Algorithm 1); options as its keywords.
* ``"grid4d"``: the direct 4-D matched search, ``Estimator(search="direct4d")`` (Sec. 3.3).
* ``"music"``, ``"cbf"``: sample covariance over the full CPI (``sub_cpi=1``) or the first K/``sub_cpi``
  snapshots (paper Exps. 2/4: 10), spectrum on the grid's theta0 axis, peaks by successive parabolic
  interpolation. ``spectrum(X)`` returns the spectrum for Fig. 3/8-style plots.
* ``"esprit"``: TLS-ESPRIT on the same covariance choices (not in the paper; the strongest static peer).
  Gridless: the grid is not used.
* ``"joint_omp"``, ``"joint_spice"``: sparse methods over the joint dictionary theta0 x omega_e x v_r x a_r
  of the grid (one-point axes fix that parameter), applied matrix-free. Default grid: the paper's coarse
  joint grid (Exp. 6), :func:`coarse_joint_grid`.

Every method accepts ``decimation=D`` (keep every D-th snapshot, T_CPI unchanged: paper Exps. 6-7) except
``"dsrsic"``/``"grid4d"``, whose ``decimation`` is the Estimator's block-sum factor. Parameters a method does
not estimate are NaN in the :class:`MethodResult` (never 0); grid indices it does not have are -1. The
baselines need ``n_targets`` (they have no stopping rule). ``estimate`` releases the GIL, and its result does
not depend on ``n_threads``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._core import Grid, Sampling, SearchGrid, ULA
from ._crb import TargetCrb
from ._validate import as_bool, as_int, as_real, check_instance
from .results import Result, TargetEstimate

__all__ = ["names", "create", "coarse_joint_grid", "MethodResult", "Spectrum", "Music", "Cbf", "Esprit",
           "JointOmp", "JointSpice", "Dsrsic", "Grid4d"]

_NAN = math.nan


def coarse_joint_grid() -> SearchGrid:
    """The paper's coarse joint grid (Exp. 6): theta0 in [-90, 90] deg step 2 (91 points), v_r in
    [-8000, 8000] m/s step 400 (41 points), omega_e = a_r = 0 (one point each): 3731 atoms."""
    return SearchGrid(Grid(-90.0, 90.0, 91), Grid(0.0, 0.0, 1), Grid(-8000.0, 8000.0, 41), Grid(0.0, 0.0, 1))


@dataclass(frozen=True)
class Spectrum:
    """A spatial spectrum: ``theta_deg`` (grid [deg]) and ``values`` (linear, >= 0)."""

    theta_deg: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class MethodResult(Result):
    """A :class:`~dsrsic_cpp.results.Result` of a baseline, with the baseline's diagnostics.

    Fields the baseline does not compute are NaN (``input_energy``, ``noise_power``, ``threshold``, and per
    target ``detection_statistic``, ``beam_theta_deg``, ``crb``, and the parameters it does not estimate).
    ``status`` is ``"converged"``/``"max_iterations"`` for Joint-SPICE, ``"not_refined"`` otherwise.

    Attributes
    ----------
    method : str
        Registry name.
    iterations : int
        Joint-SPICE updates (0 otherwise).
    inner_iterations : int
        Joint-SPICE conjugate-gradient iterations, summed (0 otherwise).
    objective : tuple of float
        Joint-SPICE objective ``y^H R^{-1} y / ||y||^2`` at each iterate before its update (non-increasing).
    n_snapshots_used : int
        Snapshots read after decimation and sub-CPI selection.
    """

    method: str = ""
    iterations: int = 0
    inner_iterations: int = 0
    objective: tuple = ()
    n_snapshots_used: int = 0


def _status(s) -> str:
    return {"converged": "converged", "max_iterations": "max_iterations"}.get(s.name, "not_refined")


def _convert(r, method: str, decimation: int, input_energy: float = _NAN) -> MethodResult:
    nan_crb = TargetCrb(_NAN, _NAN, _NAN, _NAN)
    targets = [
        TargetEstimate(theta0_deg=t.theta0_deg, omega_e=t.omega_e, v_r=t.v_r, a_r=t.a_r,
                       amplitude=complex(t.amplitude), residual_energy=t.residual_energy, peak=t.peak,
                       detection_statistic=_NAN, beam_theta_deg=_NAN,
                       grid_index=tuple(int(i) for i in t.grid_index), refine_status="not_refined",
                       refine_iterations=0, crb=nan_crb, unobservable=(False, False, False, False))
        for t in r.targets
    ]
    residual = targets[-1].residual_energy if targets else _NAN
    return MethodResult(targets=targets, decimation=decimation, input_energy=input_energy,
                        residual_energy=residual, noise_power=_NAN, threshold=_NAN, automatic_count=False,
                        status=_status(r.status), method=method, iterations=r.iterations,
                        inner_iterations=r.inner_iterations, objective=tuple(r.objective),
                        n_snapshots_used=r.n_snapshots_used)


def _as_cpi(X) -> np.ndarray:
    return X if isinstance(X, np.ndarray) else np.asarray(X)


def _n_targets(n_targets, name: str) -> int:
    if n_targets is None:
        raise ValueError(f"n_targets: {name} needs the number of targets (it has no stopping rule), got None")
    return as_int(n_targets, "n_targets", lo=1)


def _common(ula, sampling, grid, default=None):
    """The grid of a method: ``grid``, or ``default()``, or (``default=None``) :func:`dsrsic_cpp.default_grid`."""
    check_instance(ula, ULA, "ula")
    check_instance(sampling, Sampling, "sampling")
    if grid is not None:
        return check_instance(grid, SearchGrid, "grid")
    if default is None:
        from . import default_grid

        return default_grid(ula, sampling)
    return default()


def _fill(opts, **values):
    for k, (v, lo) in values.items():
        setattr(opts, k, as_int(v, k, lo=lo) if isinstance(lo, int) else as_real(v, k))
    opts.validate()
    return opts


class _Method:
    name = ""

    def __repr__(self) -> str:
        return f"<dsrsic_cpp.methods {self.name!r}>"

    def estimate(self, X, n_targets) -> MethodResult:
        """Estimate ``n_targets`` sources from one CPI ``X`` of shape ``(M, K)`` (complex; complex64 and
        real input are converted, non-contiguous input costs a copy); the GIL is released."""
        n = _n_targets(n_targets, self.name)
        return _convert(self._impl.estimate(_as_cpi(X), n), self.name, self._decimation)


_MU, _CB, _ES = _core.MusicOptions(), _core.CbfOptions(), _core.EspritOptions()
_OMP, _SP = _core.JointOmpOptions(), _core.JointSpiceOptions()


class Music(_Method):
    """MUSIC (music.hpp): ``P(theta) = 1 / (||E_n^H a(theta)||^2 / M)`` on the grid's theta0 axis.

    Parameters
    ----------
    ula, sampling : ULA, Sampling
    grid : SearchGrid, optional
        Only its theta0 axis is used (default ``default_grid(ula, sampling)``: [-90, 90] deg, 0.5 deg for
        M = 16, d = lambda/2).
    sub_cpi : int
        1 = full CPI, s = the first K/s snapshots (paper: 10), in [1, K].
    decimation : int
        Keep every D-th snapshot, >= 1.
    peak_refinements : int
        Successive parabolic refinements of each peak after the grid fit (step / 8 each), in [0, 20].
    n_threads : int
        OpenMP threads over the grid (0: default).
    """

    name = "music"

    def __init__(self, ula, sampling, grid=None, *, sub_cpi=_MU.sub_cpi, decimation=_MU.decimation,
                 peak_refinements=_MU.peak_refinements, n_threads=_MU.n_threads):
        grid = _common(ula, sampling, grid)
        o = _fill(_core.MusicOptions(), sub_cpi=(sub_cpi, 1), decimation=(decimation, 1),
                  peak_refinements=(peak_refinements, 0), n_threads=(n_threads, 0))
        self._decimation = o.decimation
        self._impl = _core.Music(ula, sampling, grid.theta0_deg, o)

    def spectrum(self, X, n_targets=None) -> Spectrum:
        """Pseudo-spectrum with an ``n_targets``-dimensional signal subspace (required, 1 <= n < M)."""
        n = _n_targets(n_targets, "MUSIC's spectrum (signal-subspace dimension)")
        theta, values = self._impl.spectrum(_as_cpi(X), n)
        return Spectrum(np.asarray(theta), np.asarray(values))


class Cbf(_Method):
    """Conventional beamforming (cbf.hpp): ``P(theta) = a^H R a / M``; options as :class:`Music`."""

    name = "cbf"

    def __init__(self, ula, sampling, grid=None, *, sub_cpi=_CB.sub_cpi, decimation=_CB.decimation,
                 peak_refinements=_CB.peak_refinements, n_threads=_CB.n_threads):
        grid = _common(ula, sampling, grid)
        o = _fill(_core.CbfOptions(), sub_cpi=(sub_cpi, 1), decimation=(decimation, 1),
                  peak_refinements=(peak_refinements, 0), n_threads=(n_threads, 0))
        self._decimation = o.decimation
        self._impl = _core.Cbf(ula, sampling, grid.theta0_deg, o)

    def spectrum(self, X, n_targets=None) -> Spectrum:
        """Beam power on the grid (``n_targets`` is accepted for symmetry with MUSIC and ignored)."""
        theta, values = self._impl.spectrum(_as_cpi(X))
        return Spectrum(np.asarray(theta), np.asarray(values))


class Esprit(_Method):
    """TLS-ESPRIT (esprit.hpp), gridless (``grid`` is accepted and not used); ``sub_cpi``, ``decimation``
    as :class:`Music`."""

    name = "esprit"

    def __init__(self, ula, sampling, grid=None, *, sub_cpi=_ES.sub_cpi, decimation=_ES.decimation):
        _common(ula, sampling, grid, SearchGrid)
        o = _fill(_core.EspritOptions(), sub_cpi=(sub_cpi, 1), decimation=(decimation, 1))
        self._decimation = o.decimation
        self._impl = _core.Esprit(ula, sampling, o)


class _JointMethod(_Method):
    """The joint methods' shared parts: a compiled plan over the joint dictionary of ``grid``."""

    @property
    def n_atoms(self) -> int:
        return self._impl.n_atoms

    @property
    def fft_len(self) -> int:
        """L of the FFT path along v_r (0: direct sums)."""
        return self._impl.fft_len


class JointOmp(_JointMethod):
    """Joint-OMP (joint_omp.hpp) over the joint dictionary of ``grid`` (default :func:`coarse_joint_grid`).

    Parameters
    ----------
    decimation : int
        Keep every D-th snapshot (>= 1); refused when fs/D is not above the grid's Doppler band.
    use_fft : bool
        Correlate along v_r by one FFT per (theta0, omega_e, a_r) when the v_r grid maps onto DFT bins of the
        working rate (``lambda fs / (D dv)`` an integer), else by direct sums; same result to rounding.
    n_threads : int
        OpenMP threads (0: default).
    """

    name = "joint_omp"

    def __init__(self, ula, sampling, grid=None, *, decimation=_OMP.decimation, use_fft=_OMP.use_fft,
                 n_threads=_OMP.n_threads):
        grid = _common(ula, sampling, grid, coarse_joint_grid)
        o = _fill(_core.JointOmpOptions(), decimation=(decimation, 1), n_threads=(n_threads, 0))
        o.use_fft = as_bool(use_fft, "use_fft")
        self._decimation = o.decimation
        self._impl = _core.JointOmp(ula, sampling, grid, o)


class JointSpice(_JointMethod):
    """Joint-SPICE (joint_spice.hpp), single-snapshot SPICE over the joint dictionary of ``grid``.

    Parameters
    ----------
    decimation : int
        As :class:`JointOmp`.
    max_iterations : int
        SPICE update cap, in [1, 100000].
    tol : float
        Stop when ``||p_new - p|| <= tol ||p||``, in (0, 1).
    cg_tol : float
        Conjugate-gradient relative residual for ``R^{-1} y``, in (0, 0.1].
    max_cg_iterations : int
        CG cap per update, >= 1.
    use_fft : bool
        As :class:`JointOmp`.
    n_threads : int
        OpenMP threads (0: default).
    """

    name = "joint_spice"

    def __init__(self, ula, sampling, grid=None, *, decimation=_SP.decimation, max_iterations=_SP.max_iterations,
                 tol=_SP.tol, cg_tol=_SP.cg_tol, max_cg_iterations=_SP.max_cg_iterations, use_fft=_SP.use_fft,
                 n_threads=_SP.n_threads):
        grid = _common(ula, sampling, grid, coarse_joint_grid)
        o = _fill(_core.JointSpiceOptions(), decimation=(decimation, 1), max_iterations=(max_iterations, 1),
                  tol=(tol, None), cg_tol=(cg_tol, None), max_cg_iterations=(max_cg_iterations, 1),
                  n_threads=(n_threads, 0))
        o.use_fft = as_bool(use_fft, "use_fft")
        self._decimation = o.decimation
        self._impl = _core.JointSpice(ula, sampling, grid, o)

    def powers(self, X):
        """(atom powers p in the flat grid order of joint_dictionary.hpp, MethodResult of the iterations)."""
        p, info = self._impl.powers(_as_cpi(X))
        return np.asarray(p), _convert(info, self.name, self._decimation)


class Dsrsic:
    """``"dsrsic"``: :class:`dsrsic_cpp.Estimator` with the given keywords; ``estimate`` as the Estimator's."""

    name = "dsrsic"
    _search = {}

    def __init__(self, ula, sampling, grid=None, **options):
        from . import Estimator

        self._impl = Estimator(ula, sampling, grid, **self._search, **options)

    def __repr__(self) -> str:
        return f"<dsrsic_cpp.methods {self.name!r}>"

    def estimate(self, X, n_targets=None) -> Result:
        return self._impl.estimate(X, n_targets)


class Grid4d(Dsrsic):
    """``"grid4d"``: the direct 4-D matched search, ``Estimator(search="direct4d")`` (paper Sec. 3.3)."""

    name = "grid4d"
    _search = {"search": "direct4d"}

    def __init__(self, ula, sampling, grid=None, **options):
        if "search" in options:
            raise TypeError("search: not an option of 'grid4d' (it is search='direct4d')")
        super().__init__(ula, sampling, grid, **options)


_REGISTRY = {"dsrsic": Dsrsic, "music": Music, "cbf": Cbf, "esprit": Esprit, "joint_omp": JointOmp,
             "joint_spice": JointSpice, "grid4d": Grid4d}


def names() -> list[str]:
    """Registry names, in the paper's order: ours, the covariance baselines, the joint sparse ones, 4-D."""
    return list(_REGISTRY)


def create(name, ula, sampling, grid=None, **options):
    """Build method ``name`` (see :func:`names`) for this array and sampling.

    Parameters
    ----------
    name : str
    ula, sampling : ULA, Sampling
    grid : SearchGrid, optional
        Spectral methods use its theta0 axis; the joint methods its theta0 x omega_e x v_r x a_r grid;
        ``"dsrsic"``/``"grid4d"`` all of it. ``None``: each method's documented default.
    **options
        Keyword options of the method's class (unknown names raise TypeError).

    Returns
    -------
    An object with ``estimate(X, n_targets) -> Result`` (and ``spectrum(X)`` for ``"music"``/``"cbf"``).
    """
    if not isinstance(name, str):
        raise TypeError(f"name: expected a str, got {type(name).__name__}")
    if name not in _REGISTRY:
        raise ValueError(f"name: expected one of {names()}, got {name!r}")
    return _REGISTRY[name](ula, sampling, grid, **options)
