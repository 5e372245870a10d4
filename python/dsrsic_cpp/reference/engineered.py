"""Pure-NumPy mirror of the engineered (default) D-SR-SIC path: the bit-level oracle of the compiled fast path.

This module is a literal, readable transcription of ``docs/algorithm.md``; it is written for clarity, not
for speed, and serves as the oracle the compiled :class:`dsrsic_cpp.Estimator` is tested against. Every
stage is spelled out with explicit arrays so that each line can be checked against the document:

* atoms (Eqs. 17, 25, 28)                     ``A[m, k] = exp(-1j * psi_m(t_k; u))`` with
  ``psi_m(t; u) = k0 * (m*d*(s0 + omega_e*t) + v_r*t + 0.5*a_r*t**2)``, ``k0 = 2*pi/lambda``;
* decimation front end (algorithm.md Sec. 2)   ``Y[m, j] = sum_r X[m, j*D + r]`` at block centres
  ``t_j = (j*D + (D-1)/2)/fs``, gain ``G_D(f) = sin(pi f D/fs) / (D sin(pi f/fs))``;
* Step 1 (Eq. 26)                              ``P1[b, ia, iv] = |sum_j exp(+1j*k0*(v t_j + a t_j**2/2)) y_b[j]|**2 / K'``
  with beam outputs ``y_b[j] = sum_m conj(w_b[m]) R[m, j]`` (Eq. 20);
* Step 2 (Eqs. 27, 29)                         ``P2[ith, iw] = |sum_{m,j} exp(+1j*k0*m*d*(s + omega t_j)) Xc[m, j]|**2 / (M K')``;
* refinement                                   bounded Levenberg-Marquardt on ``J(u) = |c(u)|**2 / (M K')``,
  ``c(u) = sum_{m,j} R[m, j] exp(+1j*psi_m(t_j; u))``;
* Step 3 (Eqs. 30, 31)                         ``alpha = <A, R>_F / (M K')``, ``R <- R - alpha A``;
* joint refinement (algorithm.md Sec. 4)       bounded Levenberg-Marquardt on ``||P_A^perp Y||**2`` over the
  parameters of a cluster, amplitudes by ``np.linalg.lstsq`` (variable projection, explicit Jacobian);
* direct 4-D search (Sec. 3.3)                 ``P4 = |<A(u), R>_F|**2 / (M K')`` over the full grid;
* reported reference (algorithm.md Sec. 8)      estimates converted exactly to ``(t_ref, m_ref)``
  (:mod:`dsrsic_cpp._reference_frame`); per-target CRB from the exact full-rate FIM at the final estimates
  (:func:`dsrsic_cpp.reference.bounds.fisher_information_moments`), ``G C G^T``, times ``noise_power``.

Parameter objects are duck-typed: ``ula.n_sensors, ula.spacing, ula.wavelength``; ``sampling.fs,
sampling.n_snapshots``; targets ``t.theta0_deg, t.omega_e, t.v_r, t.a_r, t.amplitude``; search grids
``grid.theta0_deg / .omega_e / .v_r / .a_r`` each with ``.lo, .hi, .n``. The pybind11 classes of the compiled
module and ``types.SimpleNamespace`` stand-ins both work.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace

import numpy as np

from .. import _reference_frame
from .._reference_frame import from_reference, to_reference
from .._validate import as_int, check_sampling, check_ula, estimator_options, finite_float, is_int
from ..results import Result, TargetEstimate
from . import bounds
from .bounds import crb  # the NumPy Cramer-Rao bound (explicit Jacobian), same API as dsrsic_cpp.crb

__all__ = [
    "Estimator",
    "auto_beams",
    "worst_beam_gain",
    "crb",
    "decimate",
    "decimation_factor",
    "from_reference",
    "full_atom",
    "simulate",
    "steering_atom",
    "time_atom",
    "to_reference",
]

#: Upper bound on the size of one block of generated atoms (bytes), to bound the memory of the searches.
_CHUNK_BYTES = 64 * 2**20
#: Initial Levenberg-Marquardt damping (reset for every refinement, algorithm.md Sec. 4).
_LM_MU0 = 1e-3
#: Floor of the damping and number of tries (mu x10 each) after which "no step improves J" is declared.
_LM_MU_MIN = 1e-12
#: Relative changes of J below this are rounding (J sums ~M K' terms): such a step is accepted.
_ROUNDOFF = 1e-12
#: Refinement tolerance of the SIC pass when backfitting refines every target again (algorithm.md Sec. 4).
_SIC_STEP_TOL = 1e-2
_LM_MAX_TRIES = 12
#: Compressed refinement (algorithm.md Sec. 4): at least this many blocks (a one-cell Doppler offset moves the
#: phase by <= 2 pi / 32 per block), and blocks of at least this many working samples (else it is off).
_MIN_COMPRESSED_BLOCKS = 32
_MIN_COMPRESSION_BLOCK = 8

#: Step of the direction grid of the worst-case beam gain [deg] and the beam cap (C++ dsrsic/beams.hpp).
BEAM_GAIN_STEP_DEG = 0.01
MAX_AUTO_BEAMS = 4096


# ----------------------------------------------------------------------------------------------------------
# Validation helpers
# ----------------------------------------------------------------------------------------------------------


_is_int = is_int
_finite_float = finite_float
_check_ula = check_ula
_check_sampling = check_sampling


def _check_axis(name: str, g, lo_min: float | None = None, hi_max: float | None = None) -> None:
    lo = _finite_float(f"grid.{name}.lo", g.lo)
    hi = _finite_float(f"grid.{name}.hi", g.hi)
    n = g.n
    if not _is_int(n) or n < 1:
        raise ValueError(f"grid.{name}.n: expected an integer >= 1, got {n!r}")
    if lo > hi:
        raise ValueError(f"grid.{name}: expected lo <= hi, got lo={lo!r}, hi={hi!r}")
    if n == 1 and lo != hi:
        raise ValueError(f"grid.{name}: n = 1 requires lo == hi, got lo={lo!r}, hi={hi!r}")
    if lo_min is not None and lo < lo_min:
        raise ValueError(f"grid.{name}.lo: expected >= {lo_min}, got {lo!r}")
    if hi_max is not None and hi > hi_max:
        raise ValueError(f"grid.{name}.hi: expected <= {hi_max}, got {hi!r}")


def _check_grid(grid) -> None:
    _check_axis("theta0_deg", grid.theta0_deg, lo_min=-90.0, hi_max=90.0)
    _check_axis("omega_e", grid.omega_e)
    _check_axis("v_r", grid.v_r)
    _check_axis("a_r", grid.a_r)


def _default_grid(M, d, lam, fs, K):
    """``dsrsic_cpp.default_grid`` of the (checked, possibly duck-typed) array and sampling."""
    from dsrsic_cpp import ULA, Sampling, default_grid  # lazy: the compiled module supplies it

    return default_grid(ULA(M, d, lam), Sampling(fs, K))


def _grid_points(g) -> np.ndarray:
    """The ``n`` points ``lo + i*(hi - lo)/(n - 1)`` of a ``Grid`` (``[lo]`` if ``n == 1``)."""
    lo, hi, n = float(g.lo), float(g.hi), int(g.n)
    if n == 1:
        return np.array([lo])
    i = np.arange(n, dtype=np.float64)
    return lo + i * (hi - lo) / (n - 1)


def _as_data(X, M: int, K: int) -> np.ndarray:
    """Validate one CPI ``X`` of shape (M, K) and return it as a complex128 array (always a copy)."""
    arr = np.asarray(X)
    if arr.dtype.kind not in "iufc":
        raise TypeError(f"X: expected a numeric (complex or real) array, got dtype {arr.dtype}")
    if arr.shape != (M, K):
        raise ValueError(f"X: expected shape ({M}, {K}) (sensors x snapshots), got {arr.shape}")
    arr = np.array(arr, dtype=np.complex128)  # float32/complex64 -> complex128 for all computations
    if not np.all(np.isfinite(arr)):
        raise ValueError("X contains NaN or Inf")
    return arr


def _times(sampling, t) -> np.ndarray:
    """``t`` as a float64 vector; ``None`` means the full-rate times ``t_k = k/fs``."""
    if t is None:
        fs, K = _check_sampling(sampling)
        return np.arange(K, dtype=np.float64) / fs
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1:
        raise ValueError(f"t: expected a 1-D array of times [s], got shape {t.shape}")
    return t


# ----------------------------------------------------------------------------------------------------------
# Atoms (Eqs. 17, 25, 28)
# ----------------------------------------------------------------------------------------------------------


def _psi(k0: float, d: float, M: int, s0, omega_e, v_r, a_r, t: np.ndarray) -> np.ndarray:
    """Conjugate phase ``psi_m(t; u) = k0*(m*d*(s0 + omega_e*t) + v_r*t + 0.5*a_r*t**2)``, shape (M, len(t))."""
    m = np.arange(M, dtype=np.float64)[:, None]
    tt = t[None, :]
    return k0 * (m * d * (s0 + omega_e * tt) + v_r * tt + 0.5 * a_r * tt**2)


def time_atom(ula, sampling, v_r, a_r, t=None) -> np.ndarray:
    """Time atom (Eq. 25): ``d_TA[k] = exp(-1j*k0*(v_r*t_k + 0.5*a_r*t_k**2))``, shape (len(t),).

    ``t=None`` uses the full-rate times ``t_k = k/fs``; pass block centres for decimated data.
    """
    _, _, lam = _check_ula(ula)
    t = _times(sampling, t)
    k0 = 2.0 * np.pi / lam
    return np.exp(-1j * k0 * (v_r * t + 0.5 * a_r * t**2))


def steering_atom(ula, sampling, theta0_deg, omega_e, t=None) -> np.ndarray:
    """Space-time steering atom (Eq. 28): ``A_SA[m, k] = exp(-1j*k0*m*d*(sin(theta0) + omega_e*t_k))``.

    Shape (M, len(t)); ``t=None`` uses ``t_k = k/fs``.
    """
    M, d, lam = _check_ula(ula)
    t = _times(sampling, t)
    k0 = 2.0 * np.pi / lam
    s0 = np.sin(np.radians(theta0_deg))
    m = np.arange(M, dtype=np.float64)[:, None]
    return np.exp(-1j * k0 * m * d * (s0 + omega_e * t[None, :]))


def full_atom(ula, sampling, theta0_deg, omega_e, v_r, a_r, t=None) -> np.ndarray:
    """Full atom (Eq. 17): ``A[m, k] = exp(-1j*psi_m(t_k; u))``, shape (M, len(t)).

    Equals ``steering_atom(...) * time_atom(...)[None, :]``; every entry has modulus 1.
    """
    M, d, lam = _check_ula(ula)
    t = _times(sampling, t)
    k0 = 2.0 * np.pi / lam
    s0 = np.sin(np.radians(theta0_deg))
    return np.exp(-1j * _psi(k0, d, M, s0, omega_e, v_r, a_r, t))


def simulate(ula, sampling, targets: Iterable, *, noise_power: float = 1.0, seed=None) -> np.ndarray:
    """Simulate one CPI ``X = sum_p alpha_p * A(u_p) + N``, shape (M, K), complex128.

    A target's jerk ``j_r`` (if it has one) multiplies its atom by ``exp(-j k0 j_r t_k^3 / 6)``.

    ``N`` is circular complex Gaussian with variance ``noise_power`` per sample: real and imaginary parts
    are each ``N(0, noise_power/2)``, drawn from ``np.random.default_rng(seed)`` (real part array first).
    """
    M, _, _ = _check_ula(ula)
    _, K = _check_sampling(sampling)
    noise_power = _finite_float("noise_power", noise_power)
    if noise_power < 0:
        raise ValueError(f"noise_power: expected >= 0, got {noise_power!r}")
    X = np.zeros((M, K), dtype=np.complex128)
    t = np.arange(K) / float(sampling.fs)
    for tg in targets:
        A = full_atom(ula, sampling, tg.theta0_deg, tg.omega_e, tg.v_r, tg.a_r)
        j_r = float(getattr(tg, "j_r", 0.0))
        if j_r != 0.0:  # third-order range term j_r t^3 / 6 (Exp. 3), not part of the estimator's model
            A = A * np.exp(-1j * (2 * math.pi / float(ula.wavelength)) * j_r * t**3 / 6)
        X += complex(tg.amplitude) * A
    if noise_power > 0:
        rng = np.random.default_rng(seed)
        re = rng.standard_normal((M, K))
        im = rng.standard_normal((M, K))
        X += np.sqrt(noise_power / 2.0) * (re + 1j * im)
    return X


# ----------------------------------------------------------------------------------------------------------
# Decimation front end (algorithm.md Sec. 2)
# ----------------------------------------------------------------------------------------------------------


def _dirichlet_gain(f: float, D: int, fs: float) -> float:
    """Real block-sum gain ``G_D(f) = sin(pi*f*D/fs) / (D*sin(pi*f/fs))``; ``G_1 = 1``."""
    if D == 1:
        return 1.0
    x = np.pi * f / fs
    den = D * np.sin(x)
    if abs(np.sin(x)) < 1e-12:  # f a multiple of fs: the L'Hopital limit
        return float(np.cos(D * x) / np.cos(x))
    return float(np.sin(D * x) / den)


def _f_max(M: int, d: float, lam: float, fs: float, K: int, grid) -> float:
    """Bound on the instantaneous frequency of the compensated signal over the search box [Hz]."""
    v_max = max(abs(float(grid.v_r.lo)), abs(float(grid.v_r.hi)))
    a_max = max(abs(float(grid.a_r.lo)), abs(float(grid.a_r.hi)))
    w_max = max(abs(float(grid.omega_e.lo)), abs(float(grid.omega_e.hi)))
    return (v_max + a_max * (K - 1) / fs + (M - 1) * d * w_max) / lam


def _divisors(K: int) -> list[int]:
    small, large = [], []
    i = 1
    while i * i <= K:
        if K % i == 0:
            small.append(i)
            if i != K // i:
                large.append(K // i)
        i += 1
    return small + large[::-1]


def decimation_factor(ula, sampling, grid, max_loss_db: float = 0.05) -> int:
    """Automatic block-sum factor: the largest divisor ``D`` of ``K`` with ``-20 log10 G_D(f_max) <= max_loss_db``.

    ``f_max = (max|v_r| + max|a_r|*(K-1)/fs + (M-1)*d*max|omega_e|) / lambda`` over the search box
    (algorithm.md Sec. 2). Uses metadata only. A non-positive gain counts as an infinite loss.
    """
    M, d, lam = _check_ula(ula)
    fs, K = _check_sampling(sampling)
    if grid is None:
        grid = _default_grid(M, d, lam, fs, K)
    _check_grid(grid)
    max_loss_db = _finite_float("max_decimation_loss_db", max_loss_db)
    if not (0 < max_loss_db <= 3):
        raise ValueError(f"max_decimation_loss_db: expected a value in (0, 3] dB, got {max_loss_db!r}")
    f_max = _f_max(M, d, lam, fs, K, grid)
    best = 1
    for D in _divisors(K):
        if K // D < 4:  # keep at least 4 working samples (algorithm.md Sec. 2)
            continue
        G = _dirichlet_gain(f_max, D, fs)
        if G <= 0.0:
            continue
        loss_db = -20.0 * math.log10(G)
        if loss_db <= max_loss_db:
            best = D
    return best


def decimate(X, D: int, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """Block sums ``Y[m, j] = sum_{r=0}^{D-1} X[m, j*D + r]`` and block centres ``t_j = (j*D + (D-1)/2)/fs``.

    ``D`` must divide ``K = X.shape[1]``; ``D = 1`` returns a copy of ``X`` and ``t_k = k/fs``.
    """
    X = np.asarray(X)
    if X.ndim != 2:
        raise ValueError(f"X: expected a 2-D array (sensors x snapshots), got shape {X.shape}")
    if not _is_int(D) or D < 1:
        raise ValueError(f"D: expected an integer >= 1, got {D!r}")
    M, K = X.shape
    if K % D != 0:
        raise ValueError(f"D: expected a divisor of K = {K}, got {D}")
    fs = _finite_float("fs", fs)
    Kp = K // D
    Y = X.reshape(M, Kp, D).sum(axis=2)  # Y[m, j] = sum_r X[m, j*D + r]
    t = (np.arange(Kp, dtype=np.float64) * D + (D - 1) / 2.0) / fs
    return Y, t


# ----------------------------------------------------------------------------------------------------------
# Search stream of Step 1 (algorithm.md Sec. 3, "Search stream")
# ----------------------------------------------------------------------------------------------------------

#: Stop-band attenuation of the search-stream low-pass [dB].
_SEARCH_STOPBAND_DB = 60.0


def _kaiser_length(transition_cycles: float, factor: int) -> int:
    """Kaiser's length estimate for ``_SEARCH_STOPBAND_DB`` and a transition of ``transition_cycles`` (cycles
    per working sample), rounded up to the parity of ``factor`` (the taps centre on the stream time stamps)."""
    A = _SEARCH_STOPBAND_DB
    n = int(math.ceil((A - 7.95) / (2.285 * 2.0 * math.pi * transition_cycles))) + 1
    if (n - factor) % 2:
        n += 1
    return n


class _SearchStream:
    """``y''[n] = sum_i h[i] y[n*D2 + offset + i]`` (zero outside the record) as an explicit ``(K'', K')``
    matrix ``F``; stream times ``tau``; per-cell norms ``||F^T e_v||^2`` and the worst matched-filter loss."""

    def __init__(self, Kp: int, t: np.ndarray, dt_work: float, k0: float, f_band: float, v: np.ndarray,
                 factor: int):
        if factor < 1 or Kp % factor:
            raise ValueError("search_decimation: expected 0 (automatic), 1 (off) or a divisor of the working "
                             f"length K' = {Kp}, got {factor}")
        self.factor = int(factor)
        self.n_out = Kp // factor
        # tau_n = centre of the n-th group of factor working samples
        self.tau = t.reshape(self.n_out, factor).mean(axis=1) if factor > 1 else t.copy()
        if factor == 1:
            self.F = None
            self.taps = np.zeros(0)
            self.cell_norm = np.full(v.size, float(Kp))
            self.loss_db = 0.0
            return
        transition = 1.0 / (dt_work * factor) - 2.0 * f_band
        if not transition > 0:
            raise ValueError(f"search_decimation: {factor} leaves no transition band (stream rate "
                             f"{1.0 / (dt_work * factor)} Hz <= twice the largest Doppler {f_band} Hz)")
        N = _kaiser_length(transition * dt_work, factor)
        beta = 0.1102 * (_SEARCH_STOPBAND_DB - 8.7)
        x = (np.arange(N) - 0.5 * (N - 1)) / factor
        h = np.sinc(x) * np.kaiser(N, beta)
        self.taps = h / h.sum()
        offset = (factor - N) // 2
        F = np.zeros((self.n_out, Kp))
        for n in range(self.n_out):
            j = n * factor + offset + np.arange(N)
            ok = (j >= 0) & (j < Kp)
            F[n, j[ok]] = self.taps[ok]
        self.F = F
        G = np.exp(1j * k0 * v[:, None] * self.tau[None, :]) @ F  # rows g_v = F^T e_v
        self.cell_norm = np.sum(np.abs(G) ** 2, axis=1)
        dot = np.sum(G * np.exp(-1j * k0 * v[:, None] * t[None, :]), axis=1)
        eta = np.abs(dot) ** 2 / (Kp * self.cell_norm)
        self.loss_db = float(-10.0 * np.log10(eta.min())) if eta.min() > 0 else math.inf

    def apply(self, Y: np.ndarray) -> np.ndarray:
        return Y if self.F is None else Y @ self.F.T


def _choose_search_stream(Kp, t, dt_work, k0, f_band, v, n_rows, fft_len, forced, budget_db) -> _SearchStream:
    """Automatic choice of D2 (algorithm.md Sec. 3): least modelled cost within the loss budget."""
    if forced > 0:
        return _SearchStream(Kp, t, dt_work, k0, f_band, v, forced)

    def cost(factor, n_taps):
        Kpp = Kp / factor
        c = n_rows * Kpp * n_taps if factor > 1 else 0.0
        if fft_len > 0:
            L = fft_len / factor
            c += 2.0 * n_rows * L * math.log2(max(2.0, L))
        else:
            c += n_rows * Kpp * v.size
        return c

    cand = [(cost(1, 0), -1, 1)]
    for f in range(2, Kp // 4 + 1):
        if Kp % f or (fft_len > 0 and fft_len % f):
            continue
        transition = 1.0 / (dt_work * f) - 2.0 * f_band
        if not transition > 0:
            continue
        n_taps = _kaiser_length(transition * dt_work, f)
        if n_taps > Kp:
            continue
        cand.append((cost(f, n_taps), -f, f))
    for _, _, f in sorted(cand):  # least cost first, ties to the larger D2
        st = _SearchStream(Kp, t, dt_work, k0, f_band, v, f)
        if st.loss_db <= budget_db:
            return st
    return _SearchStream(Kp, t, dt_work, k0, f_band, v, 1)


# ----------------------------------------------------------------------------------------------------------
# Matched-filter cost and its exact derivatives (refinement)
# ----------------------------------------------------------------------------------------------------------


def _parabolic_offset(fm: float, f0: float, fp: float) -> float:
    """Vertex offset in [-0.5, 0.5] (grid steps) of the parabola through three samples around a maximum."""
    den = fm - 2.0 * f0 + fp
    if not den < 0:
        return 0.0
    return float(np.clip(0.5 * (fm - fp) / den, -0.5, 0.5))


def _block_times(K: int, D: int, fs: float) -> tuple[int, np.ndarray]:
    """(K', t_j) of the working data: block centres t_j = (j D + (D-1)/2)/fs."""
    Kp = K // D
    return Kp, (np.arange(Kp) * D + (D - 1) / 2.0) / fs


def _thinning_loss_a(da: float, k0: float, t: np.ndarray) -> float:
    """Coherent loss [dB] of an a_r error ``da`` after the v_r search absorbed the linear part:
    residual phase ``k0 da (t^2 - LS line through t^2)/2`` (algorithm.md Sec. 3)."""
    if t.size < 3 or da == 0:
        return 0.0
    c1, c0 = np.polyfit(t, t**2, 1)
    return float(-20 * np.log10(abs(np.mean(np.exp(0.5j * k0 * da * (t**2 - c0 - c1 * t))))))


def _thinning_loss_w(dw: float, k0: float, d: float, M: int, t: np.ndarray) -> float:
    """Coherent loss [dB] of an omega_e error ``dw`` after s0 and v_r absorbed the separable parts:
    residual phase ``k0 d dw (m - mbar)(t - tbar)`` (algorithm.md Sec. 3)."""
    if M < 2 or t.size < 2 or dw == 0:
        return 0.0
    m = np.arange(M)[:, None] - (M - 1) / 2
    return float(-20 * np.log10(abs(np.mean(np.exp(1j * k0 * d * dw * m * (t[None, :] - t.mean()))))))


def _thin(points: np.ndarray, budget_db: float, loss) -> np.ndarray:
    """Smallest evenly spread index subset whose worst distance to a kept point costs <= budget_db."""
    n = points.size
    if budget_db <= 0 or n <= 1:
        return np.arange(n)
    for nk in range(1, n):
        kept = np.array([(n - 1) // 2]) if nk == 1 else np.array(
            [int(np.floor(k * (n - 1) / (nk - 1) + 0.5)) for k in range(nk)])
        worst = np.max(np.min(np.abs(points[:, None] - points[kept][None, :]), axis=1))
        if loss(worst) <= budget_db:
            return kept
    return np.arange(n)


def _cost(R: np.ndarray, t: np.ndarray, ula, u) -> float:
    """``J(u) = |c(u)|**2 / (M K')`` with ``c(u) = sum_{m,j} R[m, j] exp(+1j*psi_m(t_j; u))``."""
    M, Kp = R.shape
    _, d, lam = _check_ula(ula)
    k0 = 2.0 * np.pi / lam
    s0, omega_e, v_r, a_r = (float(x) for x in u)
    c = np.sum(R * np.exp(1j * _psi(k0, d, M, s0, omega_e, v_r, a_r, t)))
    return float(abs(c) ** 2 / (M * Kp))


def _cost_derivatives(R: np.ndarray, t: np.ndarray, ula, u, add=None, taylor: bool = False):
    """``(J, grad, hess)`` of ``J(u) = |c(u)|**2/(M K')`` at ``u = (s0, omega_e, v_r, a_r)`` on the time axis
    ``t`` (the working axis, or the block centres of the compressed refinement); with ``add = (u_a, beta)``
    of the data ``R + beta A(u_a)``; with ``taylor`` also ``(c, dc/du, d2c/du2)`` (``(J, grad, hess, c, dc,
    d2c)``), the Taylor terms of ``c`` (``dc = 1j c_p``, ``d2c = -c_pq``).

    ``psi = sum_p u_p g_p`` with ``g = k0*(m*d, m*d*t, t, t**2/2)``, so ``dc/du_p = 1j*c_p`` and
    ``d2c/du_p du_q = -c_pq`` with ``c_p = sum g_p R e^{j psi}`` and ``c_pq = sum g_p g_q R e^{j psi}``.
    Then ``dJ/du_p = 2 Re(conj(c) * 1j c_p)/(M K')`` and
    ``d2J/du_p du_q = 2 Re(c_p conj(c_q) - conj(c) c_pq)/(M K')``. All of them are combinations of the
    moments ``mu[i, l] = sum_{m,j} m**i t_j**l R e^{j psi}``, formed here for i <= 2, l <= 4; only the 12 of
    algorithm.md (l <= 4 - i) are used (``mu[1, 4]``, ``mu[2, 3]`` and ``mu[2, 4]`` never enter, since
    ``i_p + i_q <= 2`` and ``l_p + l_q <= 4`` with ``i_p = 1`` only for ``l_p <= 1``).
    """
    M, Kp = R.shape
    _, d, lam = _check_ula(ula)
    k0 = 2.0 * np.pi / lam
    s0, omega_e, v_r, a_r = (float(x) for x in u)
    if add is not None:
        u_a, beta = add
        R = R + beta * np.exp(-1j * _psi(k0, d, M, *(float(x) for x in u_a), t))
    E = R * np.exp(1j * _psi(k0, d, M, s0, omega_e, v_r, a_r, t))  # R e^{j psi}, shape (M, K')

    m = np.arange(M, dtype=np.float64)
    m_pow = [m**i for i in range(3)]  # m**0, m**1, m**2
    t_pow = [t**l for l in range(5)]  # t**0 .. t**4
    mu = np.empty((3, 5), dtype=np.complex128)
    for i in range(3):
        for l in range(5):
            mu[i, l] = np.sum(m_pow[i][:, None] * t_pow[l][None, :] * E)

    # g_p = k0 * coef[p] * m**i_p * t**l_p for p = (s0, omega_e, v_r, a_r)
    coef = (d, d, 1.0, 0.5)
    i_of = (1, 1, 0, 0)
    l_of = (0, 1, 1, 2)
    c = mu[0, 0]
    c_p = np.array([k0 * coef[p] * mu[i_of[p], l_of[p]] for p in range(4)])
    c_pq = np.empty((4, 4), dtype=np.complex128)
    for p in range(4):
        for q in range(4):
            c_pq[p, q] = k0**2 * coef[p] * coef[q] * mu[i_of[p] + i_of[q], l_of[p] + l_of[q]]

    norm = M * Kp
    J = float(abs(c) ** 2 / norm)
    grad = 2.0 * np.real(np.conj(c) * 1j * c_p) / norm
    hess = 2.0 * np.real(c_p[:, None] * np.conj(c_p)[None, :] - np.conj(c) * c_pq) / norm
    if taylor:
        return J, grad, hess, c, 1j * c_p, -c_pq
    return J, grad, hess


def compression_block(Kp: int, option: int) -> int:
    """Block length ``D_c`` of the compressed refinement (algorithm.md Sec. 4) for ``refine_compression``:
    ``1`` off, ``D_c > 1`` as given, ``0`` the largest divisor of ``K'`` leaving at least
    ``_MIN_COMPRESSED_BLOCKS`` blocks if it is at least ``_MIN_COMPRESSION_BLOCK`` (else 1: off)."""
    if option == 1:
        return 1
    if option > 1:
        return int(option)
    for block in range(Kp // _MIN_COMPRESSED_BLOCKS, _MIN_COMPRESSION_BLOCK - 1, -1):
        if Kp % block == 0:
            return block
    return 1


def _bounded_step(damped, g, u, lo, hi):
    """Solve ``damped @ delta = g``; a coordinate whose step leaves ``[lo, hi]`` is pinned at that bound and
    the others are re-solved given its displacement (algorithm.md Sec. 4). None if not positive definite."""
    n = g.size
    delta = np.zeros(n)
    pinned = np.zeros(n, dtype=bool)
    for _round in range(n + 1):
        act = ~pinned
        if not np.any(act):
            break
        A = damped[np.ix_(act, act)]
        rhs = g[act] - damped[np.ix_(act, pinned)] @ delta[pinned]
        try:
            np.linalg.cholesky(A)
        except np.linalg.LinAlgError:
            return None
        delta[act] = np.linalg.solve(A, rhs)
        target = u + delta
        out = act & ((target < lo) | (target > hi))
        if not np.any(out):
            break
        delta[out] = np.where(target[out] < lo[out], lo[out], hi[out]) - u[out]
        pinned |= out
    return delta


def _lm_maximise(x0, lo, hi, evaluate, linearize, max_iterations: int, tol: float, *,
                 unevaluated_final_step: bool = False, on_unevaluated=None, strict: bool = False):
    """Bounded, damped Levenberg-Marquardt maximisation of a cost ``J`` over ``lo <= x <= hi`` (algorithm.md
    Sec. 4), shared by ``Estimator._refine`` and ``Estimator._joint_refine`` (the compiled
    ``detail::lm_maximise``).

    ``evaluate(x)`` returns ``(J, state)`` at ``x`` (``None`` if ``J`` is undefined there: the try is
    rejected); ``linearize(state)`` returns ``(grad, N, weight)`` there: the gradient of ``J``, its normal
    matrix ``N`` (negative Hessian or Gauss-Newton matrix) and the width weights ``w > 0`` of the step
    measure ``max |delta_x| sqrt(|N_xx| / w_x)`` (curvature widths). Coordinates at a bound whose gradient
    points outwards, fixed ones (``lo == hi``) and unobservable ones (``N_xx == 0``; a Gauss-Newton
    ``N = 2 Re(X^H X)`` formed as a product has no negative diagonal) are frozen; the damped system
    ``(N_FF + mu diag|N_FF|) delta_F = grad_F`` is solved with pinning at the box (``_bounded_step``).
    Damping ``mu`` starts at 1e-3, is divided by 10 after an accepted step (>= 1e-12) and multiplied by 10
    after a rejected one (``J`` lower by more than rounding, or the damped system not positive definite).
    Converged when an accepted step is below ``tol`` curvature widths, when nothing is free or ``J <= 0``,
    when ``_LM_MAX_TRIES`` tries in a row improve nothing, or (``unevaluated_final_step``) when a proposed step
    with ``mu <= 1e-2`` is already below ``tol`` (taken unevaluated).

    ``strict`` (the compressed refinement, C++ ``LmSettings::strict``): an accepted step below ``tol`` stops
    only if it was taken with ``mu <= 1e-2``, and a coordinate pinned by ``_bounded_step`` lands exactly on
    its bound.

    Returns ``(x, state, status, iterations)`` with ``state`` the evaluation at ``x`` (after an unevaluated
    final step ``None``, or ``on_unevaluated(x_last, state_last, x)`` when that is given) and status ``"converged"``, ``"max_iterations"`` or ``"not_refined"`` (``J``
    undefined at the clipped start).
    """
    x = np.clip(np.asarray(x0, dtype=np.float64), lo, hi)
    ev = evaluate(x)
    if ev is None:
        return x, None, "not_refined", 0
    J, state = ev
    mu = _LM_MU0
    for it in range(1, max_iterations + 1):
        if not J > 0:
            return x, state, "converged", it
        grad, N, weight = linearize(state)
        n_diag = np.abs(np.diag(N))
        frozen = ((x <= lo) & (grad <= 0)) | ((x >= hi) & (grad >= 0)) | (lo == hi) | ~(n_diag > 0)
        free = ~frozen
        if not np.any(free):
            return x, state, "converged", it
        N_FF, g_F = N[np.ix_(free, free)], grad[free]
        inv_width = np.sqrt(n_diag[free] / weight[free])
        accepted, damped = False, False
        for _try in range(_LM_MAX_TRIES):
            damped = N_FF + mu * np.diag(np.abs(np.diag(N_FF)))
            delta_F = _bounded_step(damped, g_F, x[free], lo[free], hi[free])
            if delta_F is None:  # damped system not positive definite
                mu *= 10.0
                continue
            delta = np.zeros_like(x)
            delta[free] = delta_F
            trial = np.clip(x + delta, lo, hi)
            if strict:  # a pinned coordinate (delta = bound - x) lands exactly on its bound
                trial = np.where(free & (delta == lo - x), lo, np.where(free & (delta == hi - x), hi, trial))
            step = float(np.max(np.abs(trial - x)[free] * inv_width))
            if unevaluated_final_step and step < tol and mu <= 1e-2:
                # the (nearly undamped) Newton step is already below the tolerance: take it unevaluated
                final = None if on_unevaluated is None else on_unevaluated(x, state, trial)
                return trial, final, "converged", it
            ev_trial = evaluate(trial)
            if ev_trial is None or ev_trial[0] < J * (1.0 - _ROUNDOFF):  # worse beyond rounding: damp more
                mu *= 10.0
                continue
            x, (J, state) = trial, ev_trial
            damped = mu > 1e-2
            mu = max(mu / 10.0, _LM_MU_MIN)
            accepted = True
            break
        if not accepted or (step < tol and not (strict and damped)):
            return x, state, "converged", it
    return x, state, "max_iterations", max_iterations


# ----------------------------------------------------------------------------------------------------------
# Beams (Eqs. 20-22)
# ----------------------------------------------------------------------------------------------------------


def _uniform_beams(lo: float, hi: float, n_b: int) -> np.ndarray:
    """``n_b`` beams ``lo + b (hi - lo) / (n_b - 1)`` (one at ``lo`` for ``n_b = 1``)."""
    if n_b == 1:
        return np.array([lo])
    b = np.arange(n_b, dtype=np.float64)
    return lo + b * (hi - lo) / (n_b - 1)


def _gain(M: int, kd: float, x: np.ndarray) -> np.ndarray:
    """``|sum_m exp(1j*kd*m*x)| / M`` for every element of ``x = sin theta - sin theta_b`` (direct sum)."""
    m = np.arange(M, dtype=np.float64)
    return np.abs(np.exp(1j * kd * m[:, None] * x[None, :]).sum(axis=0)) / M


def _beam_gains(M: int, kd: float, s_dir: np.ndarray, s_beam: np.ndarray) -> np.ndarray:
    """``|w_b^H a(theta)|`` for every beam (rows) and direction (columns)."""
    out = np.empty((s_beam.size, s_dir.size))
    for i, sb in enumerate(s_beam):
        out[i] = _gain(M, kd, s_dir - sb)
    return out


def _reaches(M: int, kd: float, s_dir: np.ndarray, s_beam: np.ndarray, eta0: float) -> bool:
    """``max_b gain >= eta0`` at every direction (same predicate as ``worst gain >= eta0``): the two beams
    adjacent in sine first, every beam where both fall short; directions in blocks, stopping at a failure."""
    nb = s_beam.size
    for start in range(0, s_dir.size, 512):
        s = s_dir[start:start + 512]
        hi = np.searchsorted(s_beam, s)
        g = np.maximum(_gain(M, kd, s - s_beam[np.minimum(hi, nb - 1)]), _gain(M, kd, s - s_beam[np.maximum(hi - 1, 0)]))
        for i in np.flatnonzero(g < eta0):  # in order: the first short direction is usually a failure
            if _gain(M, kd, s[i] - s_beam).max() < eta0:
                return False
    return True


def _gain_directions(lo: float, hi: float) -> np.ndarray:
    """sin(theta) on the 0.01-deg grid F over [lo, hi], both ends included (``ceil(span/0.01) + 1`` points)."""
    span = hi - lo
    n = math.ceil(span / BEAM_GAIN_STEP_DEG) + 1 if span > 0 else 1
    th = lo + np.arange(n, dtype=np.float64) * (span / (n - 1)) if n > 1 else np.array([lo])
    th[-1] = hi
    return np.sin(np.radians(th))


def worst_beam_gain(ula, lo: float, hi: float, beams_deg) -> float:
    """eta_min of Eq. 22: ``min over theta in F of max_b |w_b^H a(theta)|`` with ``w_b = a(theta_b)/M``."""
    M, d, lam = _check_ula(ula)
    s_dir = _gain_directions(float(lo), float(hi))
    s_beam = np.sin(np.radians(np.asarray(beams_deg, dtype=np.float64)))
    best = np.zeros(s_dir.size)
    for start in range(0, s_beam.size, 64):  # bounded memory: 64 beams at a time
        best = np.maximum(best, _beam_gains(M, 2 * np.pi / lam * d, s_dir, s_beam[start:start + 64]).max(axis=0))
    return float(best.min())


def auto_beams(ula, lo: float, hi: float, min_beam_gain: float) -> tuple[np.ndarray, float]:
    """Eq. 21: the smallest ``N_b = 2, 3, ...`` (spacing ``(hi - lo)/(N_b - 1)``) whose ``worst_beam_gain``
    is >= ``min_beam_gain``, and that gain; one beam at ``lo`` (gain 1) when ``lo == hi``. ValueError if no
    ``N_b <= MAX_AUTO_BEAMS`` reaches it."""
    lo, hi = float(lo), float(hi)
    if not hi > lo:
        return np.array([lo]), 1.0
    M, d, lam = _check_ula(ula)
    kd = 2 * np.pi / lam * d
    s_dir = _gain_directions(lo, hi)
    for n_b in range(2, MAX_AUTO_BEAMS + 1):
        beams = _uniform_beams(lo, hi, n_b)
        if _reaches(M, kd, s_dir, np.sin(np.radians(beams)), min_beam_gain):
            return beams, worst_beam_gain(ula, lo, hi, beams)
    raise ValueError(f"min_beam_gain: no set of at most {MAX_AUTO_BEAMS} beams over theta in [{lo}, {hi}] deg "
                     f"reaches a worst-case gain of {min_beam_gain}")


# ----------------------------------------------------------------------------------------------------------
# Estimator
# ----------------------------------------------------------------------------------------------------------


class Estimator:
    """NumPy reference of :class:`dsrsic_cpp.Estimator` (same constructor, ``estimate`` and ``Result``).

    Parameters
    ----------
    ula, sampling : array and sampling descriptions (duck-typed, see the module docstring).
    grid : SearchGrid or None
        Search box and coarse grids; ``None`` uses ``dsrsic_cpp.default_grid(ula, sampling)``.
    beam_spacing_deg : float or None
        ``None``: broadside sensor sum (Eq. 23); ``Delta > 0``: ``ceil(span/Delta) + 1`` beams (Eq. 20).
    refine : bool
        Bounded Levenberg-Marquardt refinement of each coarse peak (default on).
    backfit_cycles : int
        RELAX-style cycles after the SIC pass (each target re-refined with the others cancelled), >= 0.
    joint_refine : {"auto", "off", "on"}
        Joint variable-projection refinement of clusters after the backfitting (algorithm.md Sec. 4).
    joint_cluster_cells : float
        ``"auto"``: targets closer than this many array and Doppler cells form a cluster, > 0.
    max_joint_iterations, joint_step_tol : int, float
        Joint Levenberg-Marquardt iteration limit per cluster (>= 1) and scaled-step tolerance (> 0).
    decimation : int
        ``0`` automatic, ``1`` full rate, ``D > 1`` a divisor of K (algorithm.md Sec. 2).
    max_decimation_loss_db : float
        Worst-case front-end loss allowed by the automatic choice [dB].
    max_thinning_loss_db : float
        Coherent-loss budget [dB] for thinning unresolvable grid dimensions in the coarse searches
        (algorithm.md Sec. 3); 0 evaluates every grid point.
    use_fft : bool
        The reference always evaluates Step 1 by direct correlation (the compiled FFT path computes the same
        sums); the flag only enters the automatic choice of the search-stream factor, as in the compiled code.
    search_decimation : int
        Step-1 search stream (algorithm.md Sec. 3): ``0`` automatic, ``1`` off, ``D2 > 1`` a divisor of K'.
    max_search_loss_db : float
        Worst-case matched-filter loss of the search stream over the v_r grid allowed by the automatic
        choice [dB], in (0, 3].
    max_refine_iterations : int
        Levenberg-Marquardt iteration limit (>= 1).
    refine_compression : int
        Compressed refinement (algorithm.md Sec. 4): ``0`` automatic block length, ``1`` off (the exact LM
        on the working data throughout), ``D_c > 1`` a forced block length dividing K' (K' / D_c >= 4).
    refine_step_tol : float
        Convergence threshold on the scaled step ``max_p |delta_p| sqrt(|N_pp|)``.
    search : {"decomposed", "direct4d"}
        Two 2-D searches (Steps 1-2) or the exhaustive 4-D baseline (Sec. 3.3).
    false_alarm, max_targets : float, int
        Automatic target count (``n_targets=None``): false-alarm probability per CPI and cap (Sec. 5).
    n_threads : int
        Accepted for signature compatibility and ignored (the reference is single-threaded).
    reference_epoch, reference_element : float or "centre"
        Reference of the reported estimates (as in :class:`dsrsic_cpp.Estimator`; algorithm.md Sec. 8).
    uncertainty : bool
        Per-target CRB and ``unobservable`` flags; here from the exact full-rate FIM (``O(P**2 M K)``, about
        0.1 s for the Table-1 CPI).
    """

    def __init__(self, ula, sampling, grid=None, *, profile="engineered", **options):
        # The one validation path of the compiled facade (dsrsic_cpp._validate.estimator_options): same
        # options, defaults, profile rules and messages; the divisibility checks need K and follow.
        self._M, self._d, self._lam = _check_ula(ula)
        self._fs, self._K = _check_sampling(sampling)
        if grid is None:
            grid = _default_grid(self._M, self._d, self._lam, self._fs, self._K)
        if isinstance(grid, dict) or not all(hasattr(grid, a) for a in ("theta0_deg", "omega_e", "v_r", "a_r")):
            raise TypeError(f"grid: expected SearchGrid, got {type(grid).__name__}")
        _check_grid(grid)
        o = estimator_options(profile, options, owner="reference.Estimator")
        self.profile = o["profile"]
        beam_spacing_deg, min_beam_gain = o["beam_spacing_deg"], o["min_beam_gain"]
        refine, backfit_cycles, joint_refine = o["refine"], o["backfit_cycles"], o["joint_refine"]
        joint_cluster_cells, max_joint_iterations = o["joint_cluster_cells"], o["max_joint_iterations"]
        joint_step_tol, decimation = o["joint_step_tol"], o["decimation"]
        if decimation > 0 and (decimation > self._K or self._K % decimation != 0):
            raise ValueError("decimation: expected 0 (automatic), 1 (full rate) or a divisor of "
                             f"n_snapshots = {self._K}, got {decimation}")
        max_decimation_loss_db, max_thinning_loss_db = o["max_decimation_loss_db"], o["max_thinning_loss_db"]
        use_fft = o["use_fft"]  # only enters the search-stream choice (direct correlation here)
        # map_series: the reference always recomputes Eq. 26 on the residual (the compiled series update is
        # exact up to its 1e-4 truncation); recorded for the stage record only.
        self.map_series = o["map_series"]
        search_decimation, max_search_loss_db = o["search_decimation"], o["max_search_loss_db"]
        max_refine_iterations, refine_step_tol, search = o["max_refine_iterations"], o["refine_step_tol"], o["search"]
        false_alarm, max_targets, n_threads = o["false_alarm"], o["max_targets"], o["n_threads"]
        self.reference_epoch, self.reference_element = _reference_frame.resolve_reference(
            o["reference_epoch"], o["reference_element"], self._M, self._fs, self._K)
        self.uncertainty = o["uncertainty"]
        self.min_beam_gain = min_beam_gain

        self.ula = ula
        self.sampling = sampling
        self.grid = grid
        self.beam_spacing_deg = beam_spacing_deg
        self.refine = bool(refine)
        self.backfit_cycles = int(backfit_cycles)
        self.joint_refine = joint_refine
        self.joint_cluster_cells = float(joint_cluster_cells)
        self.max_joint_iterations = int(max_joint_iterations)
        self.joint_step_tol = float(joint_step_tol)
        self.false_alarm = float(false_alarm)
        self.max_targets = int(max_targets)
        self.max_decimation_loss_db = max_decimation_loss_db
        self.max_refine_iterations = int(max_refine_iterations)
        self.refine_step_tol = refine_step_tol
        self.search = search
        self.n_threads = int(n_threads)
        self._k0 = 2.0 * np.pi / self._lam

        # Coarse grids; theta is searched in direction-cosine space s = sin(theta).
        self._theta_deg = _grid_points(grid.theta0_deg)
        self._s = np.sin(np.radians(self._theta_deg))
        self._omega = _grid_points(grid.omega_e)
        self._v = _grid_points(grid.v_r)
        self._a = _grid_points(grid.a_r)
        self._v_step = float(self._v[1] - self._v[0]) if self._v.size > 1 else 0.0
        self._theta_step = float(self._theta_deg[1] - self._theta_deg[0]) if self._theta_deg.size > 1 else 0.0

        # Refinement box: s0 in [sin theta_lo, sin theta_hi], the other three in their grid bounds.
        self._box_lo = np.array([np.sin(np.radians(float(grid.theta0_deg.lo))), float(grid.omega_e.lo),
                                 float(grid.v_r.lo), float(grid.a_r.lo)])
        self._box_hi = np.array([np.sin(np.radians(float(grid.theta0_deg.hi))), float(grid.omega_e.hi),
                                 float(grid.v_r.hi), float(grid.a_r.hi)])

        # Beam layout (Eq. 20; "auto": the rule of Eqs. 21-22, auto_beams).
        th_lo, th_hi = float(grid.theta0_deg.lo), float(grid.theta0_deg.hi)
        if beam_spacing_deg is None:
            self.beam_angles_deg = np.array([0.0])
        elif beam_spacing_deg == "auto":
            self.beam_angles_deg, _ = auto_beams(ula, th_lo, th_hi, min_beam_gain)
        elif th_hi == th_lo:
            self.beam_angles_deg = np.array([th_lo])
        else:
            n_b = math.ceil((th_hi - th_lo) / beam_spacing_deg) + 1
            if n_b > MAX_AUTO_BEAMS:
                raise ValueError(f"beam_spacing_deg: {beam_spacing_deg} deg over [{th_lo}, {th_hi}] needs {n_b} "
                                 f"beams, more than {MAX_AUTO_BEAMS}")
            self.beam_angles_deg = _uniform_beams(th_lo, th_hi, n_b)
        self.beam_gain = worst_beam_gain(ula, th_lo, th_hi, self.beam_angles_deg)

        if decimation == 0:
            decimation = decimation_factor(ula, sampling, grid, max_decimation_loss_db)
        self.decimation = int(decimation)

        # Coarse-search subsets (algorithm.md Sec. 3): a_r (Step 1) and omega_e (Step 2) points that are
        # evaluated; the others are within max_thinning_loss_db of a kept point.
        _, t_work = _block_times(self._K, self.decimation, self._fs)
        self.a_search = _thin(self._a, max_thinning_loss_db,
                              lambda da: _thinning_loss_a(da, self._k0, t_work))
        self.w_search = _thin(self._omega, max_thinning_loss_db,
                              lambda dw: _thinning_loss_w(dw, self._k0, self._d, self._M, t_work))

        # Step-1 search stream (algorithm.md Sec. 3): the FFT eligibility of the compiled code at the working
        # rate (L = lambda / (dv dt) an integer >= K') enters the cost model of the automatic choice.
        Kp = self._K // self.decimation
        dt_work = self.decimation / self._fs
        fft_len = 0
        if use_fft and self._v.size > 1:
            L_real = self._lam / (float(grid.v_r.hi - grid.v_r.lo) / (int(grid.v_r.n) - 1) * dt_work)
            L_round = round(L_real)
            if abs(L_real - L_round) <= 1e-9 * L_real and Kp <= L_round <= 2**22:
                fft_len = int(L_round)
        self._stream = _choose_search_stream(
            Kp, t_work, dt_work, self._k0, _f_max(self._M, self._d, self._lam, self._fs, self._K, grid), self._v,
            min(self._M, self.beam_angles_deg.size), fft_len, search_decimation, max_search_loss_db)
        self.search_decimation = self._stream.factor
        self.search_loss_db = self._stream.loss_db

        # Compressed refinement (algorithm.md Sec. 4): block length D_c (1 = the exact LM only).
        compression = o["refine_compression"]
        if compression > 1 and (Kp % compression != 0 or Kp // compression < 4):
            raise ValueError("refine_compression: a forced block length must divide the working length "
                             f"K' = {Kp} and leave K' / D_c >= 4 blocks, got {compression}")
        self.refine_compression = compression
        self._compression_block = compression_block(Kp, compression)

    # ------------------------------------------------------------------------------------------------------

    def estimate(self, X, n_targets=None) -> Result:
        """Extract ``n_targets`` targets from one CPI ``X`` of shape (M, K) (Algorithm 1)."""
        M, K, D = self._M, self._K, self.decimation
        Kp = K // D
        automatic = n_targets is None
        if automatic:
            cap = min(self.max_targets, M * Kp)
        else:
            n_targets = as_int(n_targets, "n_targets", lo=0)
            if n_targets > M * Kp:
                raise ValueError(f"n_targets: expected 0 <= n_targets <= M*K' = {M * Kp}, got {n_targets}")
            cap = n_targets
        X = _as_data(X, M, K)

        Y, t = decimate(X, D, self._fs)
        input_energy = float(np.vdot(Y, Y).real) / D
        R = Y.copy()
        targets, params, alphas = [], [], []
        joint = {"status": "not_refined", "iterations": 0, "targets": 0, "clusters": 0, "backfit_cycles": 0}
        search_decimation, searched_grid = 0, (0, 0, 0, 0)
        n_cells = self.beam_angles_deg.size * self.a_search.size * self._v.size
        threshold = float(np.log(n_cells) - np.log(self.false_alarm))  # no overflow for a tiny false_alarm
        for _ in range(int(cap)):
            if automatic or self.search == "decomposed":
                P1 = self._step1_map(R, t)  # Step 1, also the stopping-rule statistic
                search_decimation = self._stream.factor
                stat = self._detection(P1)
            else:
                stat = 0.0  # the Direct-4D search with a fixed count needs no Step-1 map
            if automatic and not stat >= threshold:
                break
            if self.search == "decomposed":
                (ith, iw, iv, ia), beam_deg, start = self._decomposed_search(R, t, P1)
                searched_grid = (self._s.size, self.w_search.size, self._v.size, self.a_search.size)
            else:
                searched_grid = (self._s.size, self._omega.size, self._v.size, self._a.size)
                ith, iw, iv, ia = self._direct4d_search(R, t)
                beam_deg = 0.0  # no Step-1 beam in the 4-D search; reported as 0.0 like the compiled estimator
                start = None
            u = np.array([self._s[ith], self._omega[iw], self._v[iv], self._a[ia]])
            if start is None:
                start = u
            compressed = self.refine and self._compression_block > 1
            if self.refine:
                # backfitting refines every target again with the others cancelled: the SIC pass stops at a
                # looser tolerance (algorithm.md Sec. 4)
                refit_later = self.backfit_cycles > 0 and (automatic or cap > 1)
                tol = max(self.refine_step_tol, _SIC_STEP_TOL) if refit_later else None
                # the compressed refinement stops at its compressed optimum when the backfitting surely
                # refines this target again: a fixed count above one, or the automatic count from its second
                # target on (the refit after each extraction then covers the first one too)
                polish = not (self.backfit_cycles > 0 and (len(params) >= 1 if automatic else cap > 1))
                if compressed:
                    # one omega_e point: the compression around the Step-1 cell (s0 = 0), which the compiled
                    # estimator shares with Step 2 (algorithm.md Sec. 4, "Compressed refinement")
                    centre = ((0.0, self._omega[iw], self._v[iv], self._a[ia])
                              if self.search == "decomposed" and self.w_search.size == 1 else None)
                    u, c, status, n_iter = self._refine_compressed(R, t, start, 0.0, tol, polish, centre)
                else:
                    u, status, n_iter = self._refine(R, t, start, tol)
            else:
                status, n_iter = "not_refined", 0

            # Step 3: LS amplitude and SIC update on the working data (with the compressed refinement the
            # amplitude comes from its polishing pass).
            if compressed:
                alpha_work, peak = c / R.size, float(abs(c) ** 2 / R.size)
                R = R - alpha_work * self._atom(u, t)
            else:
                alpha_work, peak, R = self._cancel(R, t, u)
            residual_energy = float(np.vdot(R, R).real) / D
            params.append(u)
            alphas.append(alpha_work)
            targets.append(self._target(u, alpha_work, peak, residual_energy, beam_deg, (ith, iw, iv, ia),
                                        status, n_iter, stat))
            if automatic:
                # RELAX (and the joint refinement): re-fit all targets found so far before testing the
                # residual for the next one
                R = self._backfit(R, t, targets, params, alphas, joint)
                R = self._joint(R, t, targets, params, alphas, joint)

        if not automatic:
            R = self._backfit(R, t, targets, params, alphas, joint)
            R = self._joint(R, t, targets, params, alphas, joint)

        if not self.refine:
            status = "not_refined"
        elif any(tg.refine_status == "max_iterations" for tg in targets):
            status = "max_iterations"
        else:
            status = "converged"
        residual_energy = float(np.vdot(R, R).real) / D
        dof = M * Kp - 6 * len(targets)
        noise_power = residual_energy / dof if dof > 0 else 0.0
        if self.uncertainty and targets:
            targets = self._uncertainty(params, alphas, targets, noise_power)
        # Stage record; the reference recomputes every Step-1 map (map_updates = 0).
        return Result(targets=targets, profile=self.profile, decimation=D, search_decimation=search_decimation,
                      searched_grid=tuple(int(n) for n in searched_grid), map_updates=0,
                      backfit_cycles=joint["backfit_cycles"], joint_clusters=joint["clusters"],
                      input_energy=input_energy, residual_energy=residual_energy,
                      noise_power=noise_power, threshold=threshold,
                      automatic_count=automatic, status=status, joint_status=joint["status"],
                      joint_iterations=joint["iterations"], joint_targets=joint["targets"],
                      reference_epoch=self.reference_epoch,
                      reference_element=self.reference_element)

    def _paper(self, u, alpha_work):
        """(theta0_deg, omega_e, v_r, a_r, alpha) in the paper convention, alpha at full rate (Sec. 2)."""
        M, K, D = self._M, self._K, self.decimation
        f_bar = (u[2] + u[3] * (K - 1) / (2.0 * self._fs) + (M - 1) / 2.0 * self._d * u[1]) / self._lam
        alpha = alpha_work / (D * _dirichlet_gain(f_bar, D, self._fs))
        return (float(np.degrees(np.arcsin(np.clip(u[0], -1.0, 1.0)))), float(u[1]), float(u[2]), float(u[3]),
                complex(alpha))

    def _uncertainty(self, params, alphas, targets, noise_power):
        """Per-target CRB (algorithm.md Sec. 8): the exact full-rate FIM of all targets at the final
        estimates (moment form, :func:`dsrsic_cpp.reference.bounds.fisher_information_moments`), grid dimensions with one point known, inverse, ``G C G^T`` to the reported
        reference, std times ``sqrt(noise_power)``; ``unobservable`` = range > 0 and std >= range."""
        from types import SimpleNamespace

        rows = [self._paper(u, a) for u, a in zip(params, alphas)]
        paper = [SimpleNamespace(theta0_deg=r[0], omega_e=r[1], v_r=r[2], a_r=r[3], amplitude=r[4]) for r in rows]
        g = self.grid
        width = [float(g.theta0_deg.hi - g.theta0_deg.lo), float(g.omega_e.hi - g.omega_e.lo),
                 float(g.v_r.hi - g.v_r.lo), float(g.a_r.hi - g.a_r.lo)]
        known = tuple(name for name, w in zip(("theta0_deg", "omega_e", "v_r", "a_r"), width) if not w > 0)
        F = bounds.fisher_information_moments(self.ula, self.sampling, paper, 1.0)
        cov = bounds.covariance(F, known)
        t_ref, m_ref = self.reference_epoch, self.reference_element
        if t_ref != 0.0 or m_ref != 0.0:
            cov = _reference_frame.transform_covariance(
                cov, [_reference_frame.jacobian(self._d, self._lam, r, t_ref, m_ref) for r in rows])
        per_target = bounds.bounds_from_covariance(cov, math.sqrt(max(0.0, noise_power)), (t_ref, m_ref))
        out = []
        for tg, b in zip(targets, per_target):
            sd = (b.theta0_deg, b.omega_e, b.v_r, b.a_r)
            flags = tuple(bool(w > 0 and not s < w) for s, w in zip(sd, width))
            out.append(replace(tg, crb=b, unobservable=flags))
        return out

    # ------------------------------------------------------------------------------------------------------

    def _backfit(self, R, t, targets, params, alphas, record):
        """RELAX-style backfitting (algorithm.md Sec. 4): ``backfit_cycles`` cycles, each target re-refined
        with all the others cancelled, in extraction order. Updates the lists and ``record["backfit_cycles"]``
        in place, returns R."""
        n = len(targets)
        cycles = self.backfit_cycles if (self.refine and n > 1) else 0
        record["backfit_cycles"] += cycles
        for _cycle in range(cycles):
            for p in range(n):
                if self._compression_block > 1:
                    # target p is added back inside the refinement; add-back and cancellation in one update
                    u, c, status, n_iter = self._refine_compressed(R, t, params[p], alphas[p], None)
                    alpha_work, peak = c / R.size, float(abs(c) ** 2 / R.size)
                    R = R + alphas[p] * self._atom(params[p], t) - alpha_work * self._atom(u, t)
                else:
                    R = R + alphas[p] * self._atom(params[p], t)
                    u, status, n_iter = self._refine(R, t, params[p])
                    alpha_work, peak, R = self._cancel(R, t, u)
                params[p], alphas[p] = u, alpha_work
                old = targets[p]
                targets[p] = self._target(u, alpha_work, peak, old.residual_energy, old.beam_theta_deg,
                                          old.grid_index, status, old.refine_iterations + n_iter,
                                          old.detection_statistic)
        return R

    def _joint_clusters(self, params):
        """Clusters refined jointly (algorithm.md Sec. 4): ``"on"`` all targets, ``"auto"`` the connected
        components of "closer than ``joint_cluster_cells`` array cells lambda/(M d) in mean sin(theta) and
        Doppler cells lambda/T in mean v_r" (means at the working time centre), ``"off"`` none; only
        clusters of two or more targets, each sorted, in order of their first member."""
        n = len(params)
        if n < 2 or self.joint_refine == "off":
            return []
        if self.joint_refine == "on":
            return [list(range(n))]
        _, t = _block_times(self._K, self.decimation, self._fs)
        t_bar = 0.5 * (t[0] + t[-1])
        s_cell = self._lam / (self._M * self._d)
        v_cell = self._lam * self._fs / self._K
        label = list(range(n))
        for p in range(n):
            for q in range(p + 1, n):
                ds = (params[p][0] + params[p][1] * t_bar) - (params[q][0] + params[q][1] * t_bar)
                dv = (params[p][2] + params[p][3] * t_bar) - (params[q][2] + params[q][3] * t_bar)
                close_s = self._M == 1 or abs(ds) / s_cell < self.joint_cluster_cells
                if close_s and abs(dv) / v_cell < self.joint_cluster_cells:
                    old, new = max(label[p], label[q]), min(label[p], label[q])
                    label = [new if lb == old else lb for lb in label]
        clusters = {}
        for p in range(n):
            clusters.setdefault(label[p], []).append(p)
        return [c for c in clusters.values() if len(c) >= 2]

    def _joint(self, R, t, targets, params, alphas, joint):
        """Joint refinement of every cluster (needs ``refine``); updates the lists and ``joint`` (status,
        iterations, targets) in place, returns R."""
        if not self.refine:
            return R
        joint["targets"] = 0
        joint["clusters"] = 0
        norm = R.size
        for members in self._joint_clusters(params):
            R, status, n_iter = self._joint_refine(R, t, params, alphas, members)
            joint["iterations"] += n_iter
            if status == "not_refined":
                continue
            joint["targets"] += len(members)
            joint["clusters"] += 1
            if joint["status"] != "max_iterations":
                joint["status"] = status
            for p in members:
                old = targets[p]
                # J(u_p) of the final residual + target p: the residual is orthogonal to every cluster atom
                targets[p] = self._target(params[p], alphas[p], abs(alphas[p]) ** 2 * norm, old.residual_energy,
                                          old.beam_theta_deg, old.grid_index, old.refine_status,
                                          old.refine_iterations, old.detection_statistic)
        return R

    def _joint_refine(self, R, t, params, alphas, members):
        """Variable-projection refinement of ``members`` (algorithm.md Sec. 4); returns (R, status, iterations).

        ``Y = R + sum_p alpha_p A(u_p)``; minimise ``||Y - A(U) alpha||**2`` with ``alpha = lstsq(A(U), Y)``
        over the stacked ``U`` (each ``u_p`` in the box) by bounded Levenberg-Marquardt on the Gauss-Newton
        normal matrix of the projected residual, ``N = 2 Re((P^perp J_U)^H P^perp J_U)``, gradient
        ``2 Re(J_U^H r)``, where column ``(p, k)`` of ``J_U`` is ``d(alpha_p a_p)/du_pk = -1j alpha_p g_k a_p``
        (``g = k0 (m d, m d t, t, t**2/2)``), by the driver of ``_refine`` (``_lm_maximise``); the scaled step
        of coordinate ``(p, k)`` is ``|delta| sqrt(N_kk / (|alpha_p|**2 M K'))``.
        The result is kept only if the residual energy did not grow.
        """
        M, Kp = R.shape
        n = len(members)
        k0, d = self._k0, self._d
        lo, hi = np.tile(self._box_lo, n), np.tile(self._box_hi, n)
        Y = R.copy()
        for p in members:
            Y = Y + alphas[p] * self._atom(params[p], t)
        y = Y.ravel()
        m = np.arange(M, dtype=np.float64)[:, None] * np.ones((1, Kp))
        tt = np.ones((M, 1)) * t[None, :]
        g = [(k0 * d * m).ravel(), (k0 * d * m * tt).ravel(), (k0 * tt).ravel(), (0.5 * k0 * tt**2).ravel()]

        def evaluate(theta):
            A = np.stack([self._atom(theta[4 * i:4 * i + 4], t).ravel() for i in range(n)], axis=1)
            if np.linalg.matrix_rank(A) < n:
                return None
            alpha = np.linalg.lstsq(A, y, rcond=None)[0]
            r = y - A @ alpha
            return float(np.vdot(y, y).real - np.vdot(r, r).real), (A, alpha, r)  # J = ||P_A y||^2

        def linearize(state):
            A, alpha, r = state
            JU = np.stack([-1j * alpha[i] * g[k] * A[:, i] for i in range(n) for k in range(4)], axis=1)
            JU_perp = JU - A @ np.linalg.lstsq(A, JU, rcond=None)[0]  # P^perp J_U
            N = 2.0 * np.real(JU_perp.conj().T @ JU_perp)
            grad = 2.0 * np.real(JU.conj().T @ r)
            return grad, N, np.repeat(np.abs(alpha) ** 2 * M * Kp, 4)

        theta, state, status, it = _lm_maximise(np.concatenate([params[p] for p in members]), lo, hi, evaluate,
                                                linearize, self.max_joint_iterations, self.joint_step_tol)
        if state is None:  # singular Gram matrix at the start
            return R, "not_refined", 0
        A, alpha, r = state
        R_new = r.reshape(M, Kp)
        if not float(np.vdot(R_new, R_new).real) <= float(np.vdot(R, R).real):
            return R, "not_refined", it
        for i, p in enumerate(members):
            params[p] = theta[4 * i:4 * i + 4].copy()
            alphas[p] = complex(alpha[i])
        return R_new, status, it

    def _atom(self, u, t):
        """Full atom A(u) on the working time axis (Eq. 17)."""
        return np.exp(-1j * _psi(self._k0, self._d, self._M, u[0], u[1], u[2], u[3], t))

    def _cancel(self, R, t, u):
        """Step 3 (Eqs. 30, 31): returns (alpha_work, J(u), R - alpha_work A(u))."""
        A = self._atom(u, t)
        inner = np.vdot(A, R)  # <A, R>_F = sum conj(A) * R
        # LS projection onto one atom: equals np.linalg.lstsq(A.reshape(-1, 1), R.reshape(-1))[0][0]
        # because ||A||_F^2 = A.size for a unit-modulus atom.
        alpha_work = inner / A.size
        return alpha_work, float(abs(inner) ** 2 / A.size), R - alpha_work * A

    def _target(self, u, alpha_work, peak, residual_energy, beam_deg, index, status, n_iter, stat):
        """A TargetEstimate with the full-rate amplitude alpha_work / (D G_D(f_bar)) (algorithm.md Sec. 2),
        reported at (reference_epoch, reference_element) with the direction cosine clamped to [-1, 1]
        (algorithm.md Sec. 8)."""
        th, om, vr, ar, alpha = self._paper(u, alpha_work)
        t_ref, m_ref = self.reference_epoch, self.reference_element
        if t_ref != 0.0 or m_ref != 0.0:
            sc, vr, factor = _reference_frame.shift(self._d, self._lam, float(np.clip(u[0], -1.0, 1.0)), om, vr,
                                                    ar, t_ref, m_ref)
            th = float(np.degrees(np.arcsin(np.clip(sc, -1.0, 1.0))))
            alpha = complex(alpha * factor)
        return TargetEstimate(
            theta0_deg=th,
            omega_e=om,
            v_r=vr,
            a_r=ar,
            amplitude=alpha,
            residual_energy=float(residual_energy),
            peak=float(peak),
            detection_statistic=float(stat),
            beam_theta_deg=float(beam_deg),
            grid_index=tuple(int(i) for i in index),
            refine_status=status,
            refine_iterations=int(n_iter),
        )

    def _step1_map(self, R: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Step 1 (Eqs. 20, 25, 26): ``P1[b, ka, iv]`` over the beams, the a_r subset and the v_r grid."""
        M, Kp = R.shape
        k0, d = self._k0, self._d
        m = np.arange(M, dtype=np.float64)

        # Beams (Eq. 20): w_b[m] = exp(-1j*k0*m*d*sin(theta_b))/M, y_b[j] = sum_m conj(w_b[m]) R[m, j].
        s_b = np.sin(np.radians(self.beam_angles_deg))
        W = np.exp(-1j * k0 * m[None, :] * d * s_b[:, None]) / M  # (N_b, M)
        Yb = np.conj(W) @ R  # (N_b, K')
        n_b = Yb.shape[0]

        # Step 1 (Eq. 26) on the search stream (algorithm.md Sec. 3): per kept a_r, dechirp the beam outputs,
        # filter and decimate them (y'' = F (chirp_a y_b); F = I when the stream is off), then correlate with
        # the Doppler phasors exp(+1j*k0*v*tau_n) and normalise each cell by ||F^T e_v||^2 (= K' for F = I).
        st = self._stream
        a_pts = self._a[self.a_search]  # only the a_r points of the thinned subset (algorithm.md Sec. 3)
        n_a, n_v = a_pts.size, self._v.size
        P1 = np.empty((n_b, n_a, n_v))
        chunk = max(1, _CHUNK_BYTES // (st.n_out * 16))
        for ka, a in enumerate(a_pts):
            Ys = st.apply(Yb * np.exp(1j * k0 * 0.5 * a * t**2)[None, :])  # (N_b, K'')
            for start in range(0, n_v, chunk):
                sl = slice(start, min(start + chunk, n_v))
                E = np.exp(1j * k0 * self._v[sl, None] * st.tau[None, :])  # (rows, K'')
                Z = E @ Ys.T  # (rows, N_b)
                P1[:, ka, sl] = (np.abs(Z) ** 2 / st.cell_norm[sl, None]).T
        return P1

    def _detection(self, P1: np.ndarray) -> float:
        """Stopping-rule statistic (algorithm.md Sec. 5): the map maximum over the noise estimate
        ``sigma_w^2 / M = median(P1) / ln 2`` (P1 ~ sigma_w^2/M Exp(1) for noise alone)."""
        # element size//2 of the sorted cells (the upper median for an even count, as the compiled code)
        med = float(np.partition(P1.ravel(), P1.size // 2)[P1.size // 2])
        peak = float(P1.max())
        if med > 0:
            return peak * np.log(2.0) / med
        return np.inf if peak > 0 else 0.0

    def _decomposed_search(self, R: np.ndarray, t: np.ndarray, P1: np.ndarray):
        """Steps 1 and 2 from the Step-1 map: returns ``((ith, iw, iv, ia), beam_theta_deg, start)``."""
        M, Kp = R.shape
        k0, d = self._k0, self._d
        m = np.arange(M, dtype=np.float64)
        n_v = self._v.size
        # Global maximum; np.argmax on the C-ordered (b, ia, iv) array breaks ties to the smallest b, ia, iv.
        b, ka, iv = np.unravel_index(int(np.argmax(P1)), P1.shape)
        ia = int(self.a_search[ka])
        v_start = self._v[iv]
        if 0 < iv < n_v - 1:  # parabolic interpolation of |.| over the v_r grid: the refinement's start
            v_start += _parabolic_offset(*np.sqrt(P1[b, ka, iv - 1:iv + 2])) * self._v_step
        # Step 2 (Eqs. 27, 29): compensate the common phase, then correlate with the steering atoms.
        v_hat, a_hat = self._v[iv], self._a[ia]
        Xc = R * np.exp(1j * k0 * (v_hat * t + 0.5 * a_hat * t**2))[None, :]
        # The Frobenius inner product sum_{m,j} exp(+1j*k0*m*d*(s + omega*t_j)) Xc[m, j] is evaluated as
        # sum_m exp(+1j*k0*m*d*s) * S[omega, m] with the per-(omega, m) time sums
        # S[omega, m] = sum_j exp(+1j*k0*m*d*omega*t_j) Xc[m, j] -- the same sum, regrouped.
        w_pts = self._omega[self.w_search]  # thinned omega_e subset
        n_th, n_w = self._s.size, w_pts.size
        S = np.empty((n_w, M), dtype=np.complex128)
        for iw_ in range(n_w):
            S[iw_] = np.sum(np.exp(1j * k0 * m[:, None] * d * w_pts[iw_] * t[None, :]) * Xc, axis=1)
        steer = np.exp(1j * k0 * m[None, None, :] * d * self._s[:, None, None])  # (N_theta, 1 -> N_omega, M)
        P2 = np.abs(np.sum(steer * S[None, :, :], axis=2)) ** 2 / (M * Kp)  # (N_theta, N_omega)
        ith, kw = np.unravel_index(int(np.argmax(P2)), P2.shape)  # ties -> smallest ith, then iw
        iw = int(self.w_search[kw])
        th_start = self._theta_deg[ith]
        if 0 < ith < n_th - 1:
            th_start += _parabolic_offset(*np.sqrt(P2[ith - 1:ith + 2, kw])) * self._theta_step
        start = np.array([np.sin(np.radians(th_start)), self._omega[iw], v_start, self._a[ia]])
        return (int(ith), int(iw), int(iv), int(ia)), float(self.beam_angles_deg[b]), start

    def _direct4d_search(self, R: np.ndarray, t: np.ndarray):
        """Exhaustive ``P4 = |<A(u), R>_F|**2/(M K')`` over the full grid; atoms generated on the fly."""
        M, Kp = R.shape
        shape = (self._s.size, self._omega.size, self._v.size, self._a.size)
        n_total = int(np.prod(shape))
        P4 = np.empty(n_total)
        chunk = max(1, _CHUNK_BYTES // (M * Kp * 16))
        m = np.arange(M, dtype=np.float64)[None, :, None]
        tt = t[None, None, :]
        for start in range(0, n_total, chunk):
            idx = np.arange(start, min(start + chunk, n_total))
            ith, iw, iv, ia = np.unravel_index(idx, shape)
            s = self._s[ith][:, None, None]
            w = self._omega[iw][:, None, None]
            v = self._v[iv][:, None, None]
            a = self._a[ia][:, None, None]
            psi = self._k0 * (m * self._d * (s + w * tt) + v * tt + 0.5 * a * tt**2)
            A = np.exp(-1j * psi)  # full atoms (n, M, K')
            inner = np.einsum("nmk,mk->n", np.conj(A), R)  # <A, R>_F
            P4[idx] = np.abs(inner) ** 2 / (M * Kp)
        # argmax on the C-ordered (N_theta, N_omega, N_v, N_a) array: ties -> smallest index tuple.
        return tuple(int(i) for i in np.unravel_index(int(np.argmax(P4)), shape))

    def _refine(self, R: np.ndarray, t: np.ndarray, u0: np.ndarray, tol=None):
        """Bounded Levenberg-Marquardt maximisation of J(u) (``_lm_maximise``); returns ``(u, status, iterations)``.

        algorithm.md Sec. 4: ``N = -Hessian`` (exact), the scaled step is ``|delta_p| sqrt(|N_pp| / J)``
        (curvature widths) with tolerance ``refine_step_tol`` unless ``tol`` is given; a proposed step with
        ``mu <= 1e-2`` already below it is taken unevaluated. Coordinates on which J does not depend at all
        (``N_pp == 0``, e.g. s0 and omega_e for M = 1) are frozen.
        """

        def evaluate(u):
            J, grad, hess = _cost_derivatives(R, t, self.ula, u)
            return J, (J, grad, hess)

        def linearize(state):
            J, grad, hess = state
            return grad, -hess, np.full(4, J)

        u, _, status, it = _lm_maximise(u0, self._box_lo, self._box_hi, evaluate, linearize,
                                        self.max_refine_iterations,
                                        self.refine_step_tol if tol is None else tol, unevaluated_final_step=True)
        return u, status, it

    def _refine_compressed(self, R: np.ndarray, t: np.ndarray, u0: np.ndarray, beta0: complex, tol=None,
                           polish: bool = True, centre=None):
        """Compressed refinement (algorithm.md Sec. 4) of ``Y = R + beta0 A(u0)`` from ``u0``; returns
        ``(u, c, status, iterations)`` with ``c = <A(u), Y>_F``.

        Blocks of ``D_c`` working samples: ``z[m, b] = sum_{j in b} R[m, j] exp(+1j psi_m(t_j; u0)) + beta0 D_c``,
        ``R_c[m, b] = z[m, b] exp(-1j psi_m(tau_b; u0))`` on the block centres ``tau_b`` (the time axis of
        decimation ``D D_c``); the LM of ``_refine`` on ``(R_c, tau)`` from ``u0``, then on ``(Y, t)`` from the
        compressed optimum. After an unevaluated final step ``c`` is the second-order Taylor expansion of
        the last evaluation; iterations are those of both runs, the status that of the second. If the final
        ``J`` is below ``J(u0)`` (``|sum z|**2 / (M K')``), the exact ``_refine`` from ``u0`` on ``Y`` instead.
        ``polish=False`` (the SIC pass when the backfitting refines the target again): the compressed optimum
        and its ``c`` (the block-sum approximation, same scale) without the second run, unless the compressed
        ``J`` fell below ``J(u0)`` or the optimum lies more than one Doppler cell from ``u0``.
        ``centre`` (the SIC pass with one omega_e point, ``beta0 = 0``): the blocks are de-rotated around
        ``centre`` instead of ``u0`` (the Step-1 cell with ``s0 = 0``, whose sensor sums are Step 2's time
        sums in the compiled estimator); the LM still starts from ``u0``, and the checks above compare with
        ``J(centre)`` and the distance from ``centre``.
        """
        M, Kp = R.shape
        block = self._compression_block
        nb = Kp // block
        k0, d = self._k0, self._d
        _, tau = _block_times(self._K, self.decimation * block, self._fs)
        centre = u0 if centre is None else np.asarray(centre, dtype=np.float64)
        rot = R * np.exp(1j * _psi(k0, d, M, *(float(x) for x in centre), t))
        z = rot.reshape(M, nb, block).sum(axis=2) + beta0 * block
        Rc = z * np.exp(-1j * _psi(k0, d, M, *(float(x) for x in centre), tau))
        tol = self.refine_step_tol if tol is None else tol

        def lm(data, axis, start, add):
            def evaluate(u):
                st = _cost_derivatives(data, axis, self.ula, u, add, taylor=True)
                return st[0], st

            def linearize(state):
                J, grad, hess = state[:3]
                return grad, -hess, np.full(4, J)

            def taylor(x, state, x_new):
                c, dc, d2c = state[3:]
                delta = x_new - x
                return (None, None, None, c + dc @ delta + 0.5 * delta @ d2c @ delta)

            u, state, status, it = _lm_maximise(start, self._box_lo, self._box_hi, evaluate, linearize,
                                                self.max_refine_iterations, tol, unevaluated_final_step=True,
                                                on_unevaluated=taylor, strict=True)
            return u, state[3], status, it

        u_c, c_c, status_c, it_c = lm(Rc, tau, u0, None)
        if not polish and abs(c_c) ** 2 >= abs(z.sum()) ** 2 * (1.0 - 1e-12):
            # accepted within one Doppler cell of the centre (largest |m d dw + dv + da t| / lambda over the array
            # corners and the CPI ends, times T), where the compressed cost is accurate
            dw, dv, da = (float(u_c[i] - centre[i]) for i in (1, 2, 3))
            T = self._K / self._fs
            worst = max(abs(md * dw + dv + da * tt) for md in (0.0, (M - 1) * d) for tt in (0.0, T))
            if worst / self._lam * T <= 1.0:
                return u_c, complex(c_c), status_c, it_c
        u, c, status, it = lm(R, t, u_c, None if beta0 == 0 else (centre, beta0))
        # never below J(centre): otherwise the exact LM from u0 on Y = R + beta0 A(centre)
        if abs(c) ** 2 < abs(z.sum()) ** 2 * (1.0 - 1e-12):
            Y = R + beta0 * self._atom(centre, t)
            u, status, it_e = self._refine(Y, t, u0, tol)
            return u, complex(np.vdot(self._atom(u, t), Y)), status, it_e + it + it_c
        return u, complex(c), status, it + it_c

