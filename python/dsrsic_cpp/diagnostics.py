"""The maps behind one estimate, for plots: :func:`diagnose` -> :class:`Diagnostics`.

Computed in NumPy from public pieces (the estimator's grid, beams and block-sum factor D,
:func:`dsrsic_cpp.full_atom`, :func:`dsrsic_cpp.from_reference`, :func:`dsrsic_cpp.reference.decimate`) on
the block-summed working data ``Y[m, j] = sum_r X[m, j D + r]`` at block centres ``t_j`` (docs/algorithm.md
section 2), with ``k0 = 2 pi / lambda``, ``K'`` = K / D blocks:

* Step-1 radial map (paper Eqs. 20, 25, 26) of the CPI: beam outputs ``y_b[j] = sum_m conj(w_b[m]) Y[m, j]``,
  ``w_b[m] = exp(-j k0 m d sin theta_b) / M``, correlated with the time atoms,
  ``P1[b, a, v] = |sum_j exp(+j k0 (v t_j + a t_j^2 / 2)) y_b[j]|^2 / K'`` over every beam and every a_r and
  v_r point of the grid. (The compiled Step 1 may run on a further decimated search stream and a thinned
  a_r subset; its map differs from this one by at most ``max_search_loss_db``.)
* Per extracted target p (extraction order), the compensated spatial spectrum (Eqs. 27, 29): the residual
  before p was cancelled, ``R_p = X - sum_{q<p} alpha_q A(u_q)`` (full-rate atoms, Eq. 17), block-summed,
  compensated by p's range terms, ``Xc = R_p exp(+j k0 (v_p t + a_p t^2 / 2))``, then
  ``P2_p(theta) = |sum_{m,j} exp(+j k0 m d (sin theta + omega_p t_j)) Xc[m, j]|^2 / (M K')`` over the theta
  grid at p's estimated omega_e. Its peak sits at p's theta0.

All target parameters are converted to the paper convention (t = 0 at the CPI start, sensor 0) first, so
the maps do not depend on the estimator's ``reference_epoch`` / ``reference_element``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Diagnostics", "diagnose"]


@dataclass(frozen=True)
class Diagnostics:
    """Maps of one CPI and its estimate (see the module docstring for the formulas).

    Attributes
    ----------
    beam_angles_deg : ndarray, (N_b,)
        Steering angles of the Step-1 beams [deg].
    a_r : ndarray, (N_a,)
        a_r grid [m/s^2].
    v_r : ndarray, (N_v,)
        v_r grid [m/s].
    radial_map : ndarray, (N_b, N_a, N_v)
        Step-1 map P1 of the CPI (working units: |.|^2 / K' of the block sums; noise alone gives a mean of
        about ``D * noise_power / M``).
    theta_deg : ndarray, (N_theta,)
        theta0 grid [deg].
    spatial_spectra : ndarray, (P, N_theta)
        Compensated spatial spectrum P2 of each extracted target, in extraction order.
    targets : list of Target
        The extracted targets in the paper convention (what the maps were computed with).
    decimation : int
        Block-sum factor D of the working data.
    noise_level : float
        Median of ``radial_map`` / ln 2: the noise level of the map (the detection statistic's denominator).
    """

    beam_angles_deg: np.ndarray
    a_r: np.ndarray
    v_r: np.ndarray
    radial_map: np.ndarray
    theta_deg: np.ndarray
    spatial_spectra: np.ndarray
    targets: list = field(default_factory=list)
    decimation: int = 1
    noise_level: float = 0.0


def _points(g) -> np.ndarray:
    return np.asarray(g.points(), dtype=np.float64)


def diagnose(estimator, X, result) -> Diagnostics:
    """Step-1 radial map and per-target compensated spatial spectra of ``result = estimator.estimate(X)``.

    Parameters
    ----------
    estimator : Estimator
        The estimator that produced ``result``.
    X : array_like, shape (M, K)
        The CPI it was applied to (finite; complex).
    result : Result
        Its estimate (any reference epoch/element).

    Returns
    -------
    Diagnostics

    Raises
    ------
    TypeError, ValueError
        ``X`` not of the estimator's shape or not finite, ``result`` not a Result.
    """
    import dsrsic_cpp as ds
    from dsrsic_cpp.reference import decimate

    from .stream import estimator_geometry

    ula, sampling = estimator_geometry(estimator)
    M, K = ula.n_sensors, sampling.n_snapshots
    X = np.asarray(X)
    if X.shape != (M, K):
        raise ValueError(f"X: expected shape ({M}, {K}) (sensors, snapshots), got {X.shape}")
    if not np.issubdtype(X.dtype, np.number):
        raise TypeError(f"X: expected numeric samples, got dtype {X.dtype}")
    X = X.astype(np.complex128, copy=False)
    if not np.all(np.isfinite(X)):
        raise ValueError("X: contains NaN or Inf")
    if not hasattr(result, "targets") or not hasattr(result, "reference_epoch"):
        raise TypeError(f"result: expected a dsrsic_cpp.Result, got {type(result).__name__}")

    D = int(estimator.decimation)
    fs, k0, d = sampling.fs, 2.0 * np.pi / ula.wavelength, ula.spacing
    m = np.arange(M, dtype=np.float64)
    grid = estimator.grid
    theta, v, a = _points(grid.theta0_deg), _points(grid.v_r), _points(grid.a_r)
    beams = np.asarray(estimator.beam_angles_deg, dtype=np.float64)

    # Step-1 radial map of the CPI (Eqs. 20, 25, 26)
    Y, t = decimate(X, D, fs)
    Kp = t.size
    W = np.exp(-1j * k0 * m[None, :] * d * np.sin(np.radians(beams))[:, None]) / M  # (N_b, M)
    Yb = np.conj(W) @ Y  # (N_b, K')
    E = np.exp(1j * k0 * v[:, None] * t[None, :])  # (N_v, K')
    P1 = np.empty((beams.size, a.size, v.size))
    for ia, ar in enumerate(a):
        Z = E @ (Yb * np.exp(1j * k0 * 0.5 * ar * t**2)[None, :]).T  # (N_v, N_b)
        P1[:, ia, :] = (np.abs(Z) ** 2 / Kp).T

    # Per-target compensated spatial spectra (Eqs. 27, 29) of the residual before each cancellation
    paper = [ds.from_reference(ula, ds.Target(e.theta0_deg, e.omega_e, e.v_r, e.a_r, e.amplitude),
                               reference_epoch=result.reference_epoch, reference_element=result.reference_element,
                               sampling=sampling) for e in result.targets]
    steer = np.exp(1j * k0 * d * m[None, :] * np.sin(np.radians(theta))[:, None])  # (N_theta, M)
    P2 = np.empty((len(paper), theta.size))
    R = X.copy()
    for p, tg in enumerate(paper):
        Yr, _ = decimate(R, D, fs)
        Xc = Yr * np.exp(1j * k0 * (tg.v_r * t + 0.5 * tg.a_r * t**2))[None, :]
        S = np.sum(np.exp(1j * k0 * m[:, None] * d * tg.omega_e * t[None, :]) * Xc, axis=1)  # (M,)
        P2[p] = np.abs(steer @ S) ** 2 / (M * Kp)
        R -= tg.amplitude * ds.full_atom(ula, sampling, tg.theta0_deg, tg.omega_e, tg.v_r, tg.a_r)
    med = float(np.partition(P1.ravel(), P1.size // 2)[P1.size // 2])
    return Diagnostics(beam_angles_deg=beams, a_r=a, v_r=v, radial_map=P1, theta_deg=theta, spatial_spectra=P2,
                       targets=paper, decimation=D, noise_level=med / np.log(2.0))
