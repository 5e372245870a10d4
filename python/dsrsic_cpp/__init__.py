"""dsrsic_cpp: dynamic DOA estimation on a moving array by D-SR-SIC.

The estimator of Liu et al., "Dynamic DOA Estimation for UAV Arrays Using LEO Satellite Signals of
Opportunity via Sparse Reconstruction" (Electronics 2026, 15, 1727), as a C++17/Eigen/OpenMP core behind this
small facade. The signal model, units and signs are fixed in SPEC.md; the algorithm is docs/algorithm.md.

>>> import dsrsic_cpp as ds
>>> ula, sampling = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000)
>>> X = ds.simulate(ula, sampling, [ds.Target(10.0, 0.1, 1500.0)], noise_power=1.0, seed=1)
>>> est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
>>> round(est.estimate(X, n_targets=1).targets[0].theta0_deg)
10
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _core
from ._core import Grid, Options, Sampling, SearchGrid, Target, ULA, __version__
from ._crb import TargetCrb, crb
from ._errors import NonFiniteInputError
from ._reference_frame import resolve_reference
from ._validate import as_bool, as_int, as_real, check_instance, estimator_options
from .results import Result, TargetEstimate, _builder

__all__ = [
    "ULA",
    "Sampling",
    "Target",
    "Grid",
    "SearchGrid",
    "default_grid",
    "CoarseGridWarning",
    "NonFiniteInputError",
    "Options",
    "Estimator",
    "Result",
    "TargetEstimate",
    "simulate",
    "time_atom",
    "steering_atom",
    "full_atom",
    "decimation_factor",
    "worst_beam_gain",
    "auto_beams",
    "crb",
    "TargetCrb",
    "to_reference",
    "from_reference",
    "cpi_centre",
    "phase_centre",
    "reference",
    "scenarios",
    "__version__",
    "methods",
]

_DEFAULTS = _core.Options()
_ENUMS = {
    "search": {"decomposed": _core.Search.decomposed, "direct4d": _core.Search.direct4d},
    "joint_refine": {"off": _core.JointRefine.off, "auto": _core.JointRefine.auto, "on": _core.JointRefine.on},
    "profile": {"engineered": _core.Profile.engineered, "paper": _core.Profile.paper},
}


def _core_options(values: dict, reference: tuple[float, float]) -> _core.Options:
    """``_core.Options`` from the checked values of ``_validate.estimator_options`` (every field set)."""
    o = _core.Options()
    for name, value in values.items():
        if name in _ENUMS:
            value = _ENUMS[name][value]
        elif name == "beam_spacing_deg":
            o.auto_beam_spacing = value == "auto"
            value = None if value == "auto" else value
        elif name in ("reference_epoch", "reference_element"):
            continue
        setattr(o, name, value)
    o.reference_epoch, o.reference_element = reference
    o.validate()
    return o


_build_result, _build_target, _build_crb = _builder(Result), _builder(TargetEstimate), _builder(TargetCrb)


def _convert(r: _core.Result) -> Result:
    # One call returns every field as plain values, in the dataclasses' field order (bind_estimator.cpp,
    # result_fields; tests/python/test_api.py checks it field by field against the attributes and the
    # objects against those of the dataclasses' own constructors).
    targets, fields = r._fields()
    epoch, element = fields[-2], fields[-1]
    return _build_result([_build_target(*t[:12], _build_crb(*t[12], epoch, element), t[13]) for t in targets],
                         *fields, None)


class Estimator:
    """D-SR-SIC estimator (paper Algorithm 1), built once, then ``estimate()`` per CPI.

    Parameters
    ----------
    ula : ULA
        Array geometry.
    sampling : Sampling
        Sampling rate and snapshots per CPI; ``estimate`` expects ``X`` of shape
        ``(ula.n_sensors, sampling.n_snapshots)``.
    grid : SearchGrid, optional
        Search grids; ``None`` uses :func:`default_grid` ``(ula, sampling)``, whose steps follow the array and
        the CPI (docs/algorithm.md section 3). A grid with an axis coarser than its resolution cell (worst
        off-grid loss above 3 dB) gets a :class:`CoarseGridWarning` (a ``UserWarning``) naming the axis, the step
        and the cell.
    profile : {"engineered", "paper"}
        ``"engineered"`` (default): the engineered method (lossless decimation, grid thinning, search stream,
        map series, backfitting, joint refinement, each set by its option below). ``"paper"``: Algorithm 1
        exactly -- ``decimation=1``, ``max_thinning_loss_db=0``, ``search_decimation=1``, ``map_series=False``,
        ``backfit_cycles=0``, ``joint_refine="off"``, ``refine_compression=1``; passing one of these with another value is a ValueError.
        ``refine`` (the paper's optional local refinement), the beams and every other option stay free
        (docs/algorithm.md, "Profiles"). Every option not passed takes its default (``Options()``).
    beam_spacing_deg : float, "auto" or None
        ``None``: Step 1 on the broadside sensor sum (Eq. 23). A spacing > 0 [deg]: multi-beam pre-screening
        (Eq. 20) with beams at most that far apart over the grid's theta range. ``"auto"``: the fewest
        equally spaced beams whose worst-case normalised gain (Eq. 22) is >= ``min_beam_gain`` (Eq. 21);
        see :attr:`beam_angles_deg` and :attr:`beam_gain`.
    min_beam_gain : float
        eta_0 of ``beam_spacing_deg="auto"``, in (0, 1) (default 0.5: at most 6 dB of Step-1 SNR lost at the
        worst direction; docs/algorithm.md, "Beams"). Ignored otherwise.
    refine : bool
        Bound-constrained Levenberg-Marquardt refinement of all four parameters on the exact single-target
        cost (default True).
    backfit_cycles : int
        RELAX-style cycles after the SIC pass (each target re-refined with the others cancelled), >= 0.
    joint_refine : {"auto", "off", "on"}
        Joint refinement after the backfitting (needs ``refine``): all parameters of a cluster of targets by
        bounded Levenberg-Marquardt on the residual with the amplitudes concentrated out (variable
        projection, Gauss-Newton normal matrix); the amplitudes become the joint LS amplitudes and the
        residual energy never increases. ``"auto"`` (default): clusters of targets whose ambiguity main
        lobes overlap (``joint_cluster_cells``); ``"on"``: all targets together; ``"off"``: none
        (docs/algorithm.md section 4).
    joint_cluster_cells : float
        ``"auto"`` joins two targets whose mean direction cosines differ by less than this many array cells
        lambda/(M d) and whose mean range rates differ by less than this many Doppler cells lambda/T
        (T = K/fs), > 0 (default 2: overlapping main lobes).
    max_joint_iterations : int
        Joint Levenberg-Marquardt iteration limit per cluster, >= 1.
    joint_step_tol : float
        Joint refinement stopping tolerance on the scaled step (curvature widths), > 0.
    decimation : int
        Block-sum factor: 0 automatic (default), 1 exact full rate, or a divisor of ``n_snapshots``.
    max_decimation_loss_db : float
        Worst-case coherent loss of the automatic decimation over the search box [dB], (0, 3].
    max_thinning_loss_db : float
        Coherent loss [dB] allowed when the coarse searches thin a grid dimension the CPI cannot resolve
        (a_r in Step 1, omega_e in Step 2), in [0, 3]; 0 evaluates every grid point (paper-literal).
    map_series : bool
        Step 1 of each SIC iteration after the first updates the previous map by the truncated series of the
        cancelled atom (default True, FFT path only, truncation <= 1e-4 of the atom) instead of recomputing
        Eq. 26 on the residual (False, as Algorithm 1).
    use_fft : bool
        Step 1 by one FFT per sensor when the v_r grid maps onto FFT bins (exact); False forces the direct
        correlation.
    search_decimation : int
        Step 1 runs on a search stream: the working data low-pass filtered (Kaiser-windowed sinc, 60 dB)
        and decimated once more by D2 (docs/algorithm.md section 3); only Step 1 reads it. 0 automatic
        (default: the cheapest D2 within ``max_search_loss_db``), 1 off, or a divisor of the working length
        that keeps the stream rate above twice the largest Doppler of the search box.
    max_search_loss_db : float
        Worst-case matched-filter loss of the search stream over the v_r grid allowed by the automatic
        choice [dB], (0, 3].
    max_refine_iterations : int
        Levenberg-Marquardt iteration limit per target, >= 1.
    refine_step_tol : float
        Stopping tolerance on the scaled step, > 0.
    refine_compression : int
        Compressed refinement (docs/algorithm.md section 4): the Levenberg-Marquardt iterations run on block
        sums of D_c working samples of the residual de-rotated at the start, then one polishing pass on the
        working data ends at the exact-cost optimum. 0 automatic (default: the largest D_c dividing K' that
        leaves >= 32 blocks, if D_c >= 8), 1 off (the exact LM throughout; ``profile="paper"``), or a forced
        block length dividing K' with K' / D_c >= 4.
    search : {"decomposed", "direct4d"}
        The two 2-D searches of the paper, or the direct 4-D search baseline (Sec. 3.3).
    false_alarm : float
        Automatic target count (``n_targets=None``): per-CPI false-alarm probability of the stopping rule,
        in (0, 0.5] (docs/algorithm.md section 5).
    max_targets : int
        Automatic target count: at most this many targets, >= 1.
    n_threads : int
        OpenMP threads, in [0, 4 x processors] (0: OpenMP default). Results are identical for any value.
        ``estimate`` runs one CPI on a team of this many threads (latency); each call first measures how
        far apart the cores are and cuts only the loops that gain there, and falls back to one thread for
        a while when a team member does not answer (a busy machine). ``estimate_batch`` runs one CPI per
        thread (throughput). On a machine shared with other processes, 1 is the safe choice
        (docs/algorithm.md section 7).
    reference_epoch : float or "centre"
        Epoch ``t_ref`` [s] at which the estimates (and their ``crb``) are reported, in [-1e6, 1e6]; 0 (default)
        is the paper convention (start of the CPI), ``"centre"`` the mean sample time ``(K-1)/(2 fs)``.
        The estimator works in the paper convention and converts the final estimates exactly:
        ``sin(theta_c) = sin(theta0) + omega_e t_ref``, ``v_c = v_r + a_r t_ref + m_ref d omega_e``,
        ``alpha_c = alpha exp(-j k0 phi)`` (:func:`to_reference`); the direction cosine is clamped to [-1, 1].
    reference_element : float or "centre"
        Reference element ``m_ref`` (sensor index in ``[0, M-1]``, may be fractional); 0 (default) is
        sensor 0, ``"centre"`` the phase centre ``(M-1)/2``. With both at ``"centre"`` theta and v_r are
        decorrelated from omega_e and a_r, and their bound halves for a 1 ms CPI.
    uncertainty : bool
        Attach to every target its CRB standard deviations ``crb`` at the final joint estimates and the
        ``unobservable`` flags (docs/algorithm.md section 8; default True, ~0.06 ms for 4 targets).

    Raises
    ------
    TypeError, ValueError
        For arguments of the wrong type or outside their range, an unknown option, or an option that
        contradicts ``profile``; the message names the argument. ValueError also when the estimated work of
        one call exceeds the limit of docs/algorithm.md, "Work limits" (the message gives the estimate).
    """

    def __init__(self, ula, sampling, grid=None, *, profile="engineered", **options):
        check_instance(ula, ULA, "ula")
        check_instance(sampling, Sampling, "sampling")
        if grid is None:
            grid = default_grid(ula, sampling)
        else:
            check_instance(grid, SearchGrid, "grid")
            _warn_coarse_grid(ula, sampling, grid)
        values = estimator_options(profile, options)
        reference = resolve_reference(values["reference_epoch"], values["reference_element"], ula.n_sensors,
                                      sampling.fs, sampling.n_snapshots)
        opts = _core_options(values, reference)
        self._impl = _core.Estimator(ula, sampling, grid, opts)
        # what pickling needs to rebuild the plan in another process (the options as the caller gave them)
        self._recipe = (ula, sampling, grid, profile, dict(options))

    def __reduce__(self):
        """Pickles as its constructor arguments; unpickling rebuilds the plan (tables, FFT mapping) there."""
        ula, sampling, grid, profile, options = self._recipe
        return (_rebuild_estimator, (ula, sampling, grid, profile, options))

    def __repr__(self) -> str:
        ula, sampling, _, profile, options = self._recipe
        extra = "".join(f", {k}={v!r}" for k, v in options.items())
        return f"Estimator({ula!r}, {sampling!r}, profile={profile!r}{extra})"

    @property
    def ula(self) -> ULA:
        """The array the plan was built for."""
        return self._impl.ula

    @property
    def sampling(self) -> Sampling:
        """The sampling the plan was built for (``estimate`` expects ``sampling.n_snapshots`` snapshots)."""
        return self._impl.sampling

    @property
    def n_threads(self) -> int:
        """OpenMP threads in use: the ``n_threads`` option, 0 resolved to OpenMP's default."""
        return self._impl.n_threads

    @property
    def decimation(self) -> int:
        """Block-sum factor D in use (1 = exact full rate)."""
        return self._impl.decimation

    @property
    def search_decimation(self) -> int:
        """Search-stream factor D2 of Step 1 in use (1 = Step 1 on the working data)."""
        return self._impl.search_decimation

    @property
    def search_loss_db(self) -> float:
        """Worst-case matched-filter loss [dB] of the search stream over the v_r grid (0 when it is off)."""
        return self._impl.search_loss_db

    @property
    def beam_angles_deg(self) -> np.ndarray:
        """Steering angles [deg] of the Step-1 beams (one beam at 0 for the broadside sum; with
        ``beam_spacing_deg="auto"`` the beams the rule of Eqs. 21-22 chose)."""
        return np.asarray(self._impl.beam_angles_deg)

    @property
    def beam_gain(self) -> float:
        """Worst-case normalised gain eta_min of the Step-1 beams over the grid's theta range (Eq. 22), in
        [0, 1]: ``min over theta of max_b |w_b^H a(theta)|`` on a 0.01-deg grid (:func:`worst_beam_gain`)."""
        return self._impl.beam_gain

    @property
    def profile(self) -> str:
        """``"engineered"`` or ``"paper"`` (docs/algorithm.md, "Profiles")."""
        return self._impl.options.profile.name

    @property
    def options(self) -> Options:
        return self._impl.options

    @property
    def grid(self) -> SearchGrid:
        return self._impl.grid

    def estimate(self, X, n_targets=None, *, diagnostics=False) -> Result:
        """Estimate ``n_targets`` targets from one CPI.

        Parameters
        ----------
        X : array_like, shape (M, K)
            Waveform-compensated snapshots, sensors x snapshots, complex128 or complex64. Read in place
            when C-contiguous or time-major (the sensors of a sample adjacent, samples any fixed stride >= M
            apart: a Fortran-order array, or ``raw.T[:M]`` of a (K, C) SigMF / SDR memory map, C >= M);
            other layouts and dtypes cost a copy. Results do not depend on the layout. Must be finite. Real and integer dtypes are refused (TypeError): a real
            signal yields a mirrored ghost of every target; pass ``X.astype(complex)`` to use one on purpose.
            Any finite scale works (the data are normalised by an exact power of two inside, and amplitudes
            and energies scaled back); data whose energy overflows double precision are refused.
        n_targets : int or None
            Number of targets to extract, 0 <= n_targets <= M * K' / 3 (6 real unknowns per target in
            2 M K' real data; K' = K / decimation). ``None``: extract while the normalised
            Step-1 peak of the residual exceeds the threshold of ``false_alarm`` (at most ``max_targets``).
        diagnostics : bool
            Also compute the maps that :mod:`dsrsic_cpp.plot` draws — the Step-1 radial map of the CPI and the
            compensated spatial spectrum of each extracted target (:func:`dsrsic_cpp.diagnostics.diagnose`, in
            NumPy, about as costly as a reference-implementation pass) — into ``Result.diagnostics``.

        Returns
        -------
        Result
            Targets in extraction order (strongest matched-filter peak first).

        Raises
        ------
        NonFiniteInputError
            (a ValueError) ``X`` holds NaN or Inf: ``sensor`` / ``sample`` give the first one (in sensor, then
            sample order), ``cpi`` is None; or its block sums overflow (``sensor`` and ``sample`` None).
        """
        if n_targets is not None:
            n_targets = as_int(n_targets, "n_targets", lo=0, hi=_MAX_INT32)
        if not isinstance(X, np.ndarray):
            X = np.asarray(X)
        res = _convert(self._impl.estimate(X, n_targets))
        if as_bool(diagnostics, "diagnostics"):
            from dataclasses import replace

            from .diagnostics import diagnose

            res = replace(res, diagnostics=diagnose(self, X, res))
        return res

    def estimate_batch(self, X, n_targets=None) -> list[Result]:
        """Estimate every CPI of a batch, in parallel over CPIs (``n_threads`` OpenMP threads, GIL released).

        Parameters
        ----------
        X : array_like, shape (B, M, K)
            B CPIs, each as for :meth:`estimate` (complex64 input is decimated without a double copy).
            Read in place when C-contiguous or time-major with consecutive CPIs: strides
            ``(K s, itemsize, s)`` for a sample stride ``s >= M * itemsize``, e.g.
            ``raw[:B*K].reshape(B, K, C)[:, :, :M].transpose(0, 2, 1)`` of a (samples, C) recording.
        n_targets : int or None
            Targets per CPI, or ``None`` for the automatic count.

        Returns
        -------
        list of Result
            ``results[b]`` is identical to ``estimate(X[b], n_targets)``, for any thread count.

        Raises
        ------
        NonFiniteInputError
            As :meth:`estimate`, for the first CPI b (in batch order) with NaN or Inf: ``cpi`` is b, and the
            message starts with ``X[b]:``. Other bad CPIs raise a ValueError starting the same way.
        """
        if n_targets is not None:
            n_targets = as_int(n_targets, "n_targets", lo=0, hi=_MAX_INT32)
        if not isinstance(X, np.ndarray):
            X = np.asarray(X)
        return [_convert(r) for r in self._impl.estimate_batch(X, n_targets)]



#: n_targets crosses into C++ as an int (the estimator refuses more than M K' anyway).
_MAX_INT32 = 2**31 - 1


def _rebuild_estimator(ula, sampling, grid, profile, options):
    return Estimator(ula, sampling, grid, profile=profile, **options)

def simulate(ula, sampling, targets, *, noise_power=1.0, seed=None, n_threads=0) -> np.ndarray:
    """Simulate one CPI of the SPEC model (paper Eqs. 12, 14).

    ``x_m[k] = sum_p alpha_p exp(-j k0 (m d (sin theta0_p + omega_e_p t_k) + v_r_p t_k + a_r_p t_k^2/2))
    + n_m[k]`` with circular complex Gaussian noise of power ``noise_power`` per sample.

    Parameters
    ----------
    ula, sampling : ULA, Sampling
    targets : sequence of Target
    noise_power : float
        Noise variance per sample, >= 0 (0 gives noise-free data).
    seed : int or None
        Seed in [0, 2**64); the output is a deterministic function of it (any thread count). ``None`` draws
        a fresh seed from the operating system.
    n_threads : int
        OpenMP threads (0: default).

    Returns
    -------
    numpy.ndarray, complex128, shape (M, K)
    """
    check_instance(ula, ULA, "ula")
    check_instance(sampling, Sampling, "sampling")
    if isinstance(targets, Target):
        raise TypeError("targets: expected a sequence of Target, got a single Target (wrap it in a list)")
    targets = list(targets)
    for i, t in enumerate(targets):
        check_instance(t, Target, f"targets[{i}]")
    noise_power = as_real(noise_power, "noise_power")
    if seed is None:
        seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0])
    seed = as_int(seed, "seed", lo=0, hi=2**64 - 1)
    n_threads = as_int(n_threads, "n_threads", lo=0)
    return _core.simulate(ula, sampling, targets, noise_power, seed, n_threads)


def time_atom(ula, sampling, v_r, a_r) -> np.ndarray:
    """Time atom of Eq. 25, ``exp(-j k0 (v_r t_k + a_r t_k^2/2))``, shape (K,)."""
    return _core.time_atom(ula, sampling, as_real(v_r, "v_r"), as_real(a_r, "a_r"))


def steering_atom(ula, sampling, theta0_deg, omega_e) -> np.ndarray:
    """Space-time steering atom of Eq. 28, ``exp(-j k0 m d (sin theta0 + omega_e t_k))``, shape (M, K)."""
    return _core.steering_atom(ula, sampling, as_real(theta0_deg, "theta0_deg"), as_real(omega_e, "omega_e"))


def full_atom(ula, sampling, theta0_deg, omega_e, v_r, a_r) -> np.ndarray:
    """Full atom of Eq. 17 (steering atom times time atom), shape (M, K)."""
    return _core.full_atom(ula, sampling, as_real(theta0_deg, "theta0_deg"), as_real(omega_e, "omega_e"),
                           as_real(v_r, "v_r"), as_real(a_r, "a_r"))


def default_grid(ula, sampling) -> SearchGrid:
    """The default search grid of an array and a CPI (``Estimator(grid=None)``; docs/algorithm.md section 3).

    The box of ``SearchGrid()`` (theta0 [-90, 90] deg, omega_e [-0.5, 0.5] 1/s, v_r [-8000, 8000] m/s,
    a_r [-100, 100] m/s^2) with steps that follow the array and the CPI ``T = K / fs``: theta0 the largest
    1-2-5 step <= the array cell ``lambda / (M d)`` [rad] / 8 at broadside, v_r the largest 1-2-5 step <= the
    Doppler cell ``lambda / T`` / 4, omega_e and a_r the largest steps whose worst off-grid loss is <= 0.25 dB
    (at least 5 and 3 points); every count odd. For the reference scenario (M = 16, d = 0.1 m,
    lambda = 0.2 m, T = 1 ms) it is exactly ``SearchGrid()``.

    Parameters
    ----------
    ula : ULA
    sampling : Sampling

    Returns
    -------
    SearchGrid

    Raises
    ------
    ValueError
        When an axis would need more than 2**20 points or N_v * N_a more than 2**24 (e.g. a 10 s CPI): pass an
        explicit, narrower grid then.
    """
    check_instance(ula, ULA, "ula")
    check_instance(sampling, Sampling, "sampling")
    return _core.default_grid(ula, sampling)


#: An axis whose worst off-grid loss (half a step) exceeds this [dB] is coarser than its resolution cell.
COARSE_GRID_LOSS_DB = 3.0


class CoarseGridWarning(UserWarning):
    """An axis of a user grid is coarser than its resolution cell for the array and CPI (worst off-grid loss
    above ``COARSE_GRID_LOSS_DB``): a target between two grid points can be missed by the coarse searches or
    taken for another one. Silence it on purpose with ``warnings.simplefilter("ignore", CoarseGridWarning)``."""

_AXIS_UNITS = {"theta0_deg": "deg", "omega_e": "1/s", "v_r": "m/s", "a_r": "m/s^2"}


def _warn_coarse_grid(ula, sampling, grid, stacklevel=3):
    """UserWarning per axis of ``grid`` coarser than its resolution cell for this array and CPI."""
    for axis, step, loss, cell in _core.grid_resolution(ula, sampling, grid):
        if loss > COARSE_GRID_LOSS_DB:
            unit = _AXIS_UNITS[axis]
            warnings.warn(f"grid.{axis}: the step {step:.4g} {unit} is coarser than the resolution cell {cell:.4g} "
                          f"{unit} of this array and CPI (worst off-grid loss {loss:.1f} dB > "
                          f"{COARSE_GRID_LOSS_DB:g} dB): a target between grid points can be missed or "
                          "mistaken; use a finer step (see dsrsic_cpp.default_grid(ula, sampling))",
                          CoarseGridWarning, stacklevel=stacklevel)


def decimation_factor(ula, sampling, grid=None, max_loss_db=_DEFAULTS.max_decimation_loss_db) -> int:
    """Automatic block-sum factor D of docs/algorithm.md section 2 for this array, sampling and grid.

    D depends only on the grid's box; ``None`` uses the box of :func:`default_grid`, that of
    ``SearchGrid()`` (so it also answers for a CPI whose default grid would be refused as too large)."""
    grid = SearchGrid() if grid is None else check_instance(grid, SearchGrid, "grid")
    return _core.decimation_factor(ula, sampling, grid, as_real(max_loss_db, "max_loss_db"))


def _theta_range(theta):
    if theta is None:
        return SearchGrid().theta0_deg
    if isinstance(theta, SearchGrid):
        return theta.theta0_deg
    return check_instance(theta, Grid, "theta")


def worst_beam_gain(ula, beams_deg, theta=None) -> float:
    """Worst-case normalised beam gain of Eq. 22, ``min over theta of max_b |w_b^H a(theta)|``.

    Parameters
    ----------
    ula : ULA
    beams_deg : array_like, shape (N_b,)
        Beam steering angles [deg], finite, in [-90, 90], at least one (``[0.0]``: the broadside sum).
    theta : Grid, SearchGrid or None
        The direction range ``[lo, hi]`` (of a Grid, or of a SearchGrid's ``theta0_deg``; None: the default
        grid's), sampled every 0.01 deg with both ends included.

    Returns
    -------
    float
        eta_min in [0, 1] (weights ``w_b = a(theta_b) / M``).
    """
    check_instance(ula, ULA, "ula")
    theta = _theta_range(theta)
    b = np.asarray(beams_deg)
    if b.dtype.kind not in "iuf":
        raise TypeError(f"beams_deg: expected real angles [deg], got dtype {b.dtype}")
    b = b.astype(np.float64).ravel() if b.ndim <= 1 else None
    if b is None or b.size == 0 or not np.all(np.isfinite(b)) or np.any(np.abs(b) > 90.0):
        raise ValueError("beams_deg: expected a non-empty 1-D array of finite angles in [-90, 90] deg")
    return _core.worst_beam_gain(ula, theta, b.tolist())


def auto_beams(ula, theta=None, min_beam_gain=_DEFAULTS.min_beam_gain) -> tuple[np.ndarray, float]:
    """The beams of ``beam_spacing_deg="auto"`` (Eq. 21): the smallest ``N_b >= 2`` of equally spaced beams
    over ``[lo, hi]`` whose :func:`worst_beam_gain` is >= ``min_beam_gain``, and that gain.

    ``theta`` as for :func:`worst_beam_gain`; ``min_beam_gain`` in (0, 1). One beam at ``lo`` (gain 1) when
    ``lo == hi``. ValueError (with the numbers) if more than 4096 beams would be needed.
    """
    check_instance(ula, ULA, "ula")
    theta = _theta_range(theta)
    eta0 = estimator_options("engineered", {"min_beam_gain": min_beam_gain})["min_beam_gain"]
    angles, gain = _core.auto_beams(ula, theta, eta0)
    return np.asarray(angles), float(gain)


def cpi_centre(sampling) -> float:
    """Mean sample time ``(K-1)/(2 fs)`` [s] of the CPI (what ``reference_epoch="centre"`` means)."""
    check_instance(sampling, Sampling, "sampling")
    return _core.cpi_centre(sampling)


def phase_centre(ula) -> float:
    """Phase centre ``(M-1)/2`` of the array (what ``reference_element="centre"`` means)."""
    check_instance(ula, ULA, "ula")
    return _core.phase_centre(ula)


def _frame_args(ula, target, sampling, reference_epoch, reference_element):
    check_instance(ula, ULA, "ula")
    check_instance(target, Target, "target")
    if sampling is None:
        if isinstance(reference_epoch, str):
            raise ValueError("reference_epoch: 'centre' needs the sampling (pass sampling=...)")
        fs, K = 1.0, 1
    else:
        check_instance(sampling, Sampling, "sampling")
        fs, K = sampling.fs, sampling.n_snapshots
    return resolve_reference(reference_epoch, reference_element, ula.n_sensors, fs, K)


def to_reference(ula, target, *, reference_epoch=0.0, reference_element=0.0, sampling=None) -> Target:
    """A paper-convention :class:`Target` (as for ``simulate``) described at ``(t_ref, m_ref)``.

    ``sin(theta_c) = sin(theta0) + omega_e t_ref``, ``omega_e`` unchanged,
    ``v_c = v_r + a_r t_ref + m_ref d omega_e``, ``a_r`` unchanged,
    ``alpha_c = alpha exp(-j k0 (m_ref d (sin theta0 + omega_e t_ref) + v_r t_ref + a_r t_ref**2/2))``
    (exact: the phase of the SPEC model is identical in ``(m, t)``; ``dsrsic/reference_frame.hpp``).

    Parameters
    ----------
    ula : ULA
    target : Target
        Paper convention (t = 0, sensor 0).
    reference_epoch : float or "centre"
        ``t_ref`` [s], finite; ``"centre"`` needs ``sampling``.
    reference_element : float or "centre"
        ``m_ref`` in ``[0, M-1]``.
    sampling : Sampling, optional
        Only to resolve ``"centre"``.

    Raises
    ------
    ValueError
        If ``|sin(theta0) + omega_e t_ref| > 1`` or an argument is out of range.
    """
    t_ref, m_ref = _frame_args(ula, target, sampling, reference_epoch, reference_element)
    return _core.to_reference(ula, target, t_ref, m_ref)


def from_reference(ula, target, *, reference_epoch=0.0, reference_element=0.0, sampling=None) -> Target:
    """Inverse of :func:`to_reference`: a :class:`Target` described at ``(t_ref, m_ref)`` -> paper convention.

    Raises ValueError if ``|sin(theta_c) - omega_e t_ref| > 1`` or an argument is out of range.
    """
    t_ref, m_ref = _frame_args(ula, target, sampling, reference_epoch, reference_element)
    return _core.from_reference(ula, target, t_ref, m_ref)


from . import reference, scenarios  # noqa: E402  (the NumPy oracle and the paper's scenarios)
from . import methods  # noqa: E402  (the registry of D-SR-SIC and the baselines)
