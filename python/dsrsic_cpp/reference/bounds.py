"""NumPy reference of the exact deterministic Cramer-Rao bound (the oracle of :func:`dsrsic_cpp._crb.crb`).

Built literally from the definitions, for clarity rather than speed:

* mean   ``mu[m, k] = sum_p alpha_p A_p[m, k]``,
  ``A_p[m, k] = exp(-1j*k0*(m*d*(sin(theta0_p) + omega_e_p*t_k) + v_r_p*t_k + 0.5*a_r_p*t_k**2))``,
  ``t_k = k/fs``, ``k0 = 2*pi/lambda``, white circular noise of variance ``sigma**2 = noise_power``;
* Jacobian ``J = d mu / d eta`` (``M*K x 6P`` complex, rows ``(m, k)``), parameters per target
  ``eta_p = (theta0 [rad], omega_e, v_r, a_r, Re alpha_p, Im alpha_p)``, closed-form columns::

      d mu/d theta0   = -1j*k0*m*d*cos(theta0) * alpha * A
      d mu/d omega_e  = -1j*k0*m*d*t_k         * alpha * A
      d mu/d v_r      = -1j*k0*t_k             * alpha * A
      d mu/d a_r      = -1j*k0*0.5*t_k**2      * alpha * A
      d mu/d Re alpha = A,     d mu/d Im alpha = 1j * A

* Slepian-Bangs ``FIM = 2/sigma**2 * Re(J^H J)``;
* rows/columns of the ``known`` parameters removed, parameters with a zero FIM diagonal (they do not enter
  the model) reported unidentifiable, the rest scaled to unit diagonal and inverted with
  ``np.linalg.inv`` (or, when the scaled matrix is rank deficient, ``np.linalg.pinv`` plus a null-space
  test; parameters with more than ``1e-6`` of their squared norm in the null space are unidentifiable).
  Unidentifiable parameters get ``inf``; known ones ``0.0``.

Memory: ``J`` is never held in full. For the reference scenario (M = 16, K = 25000) it would have
``400000 x 6P`` complex entries (154 MB for P = 4); ``J^H J`` is accumulated over blocks of snapshots of at
most ``_CHUNK_BYTES`` of Jacobian each, so memory stays bounded (``O(_CHUNK_BYTES + P**2)``).

Parameter objects are duck-typed like in :mod:`dsrsic_cpp.reference` (``ula.n_sensors, .spacing,
.wavelength``; ``sampling.fs, .n_snapshots``; targets ``.theta0_deg, .omega_e, .v_r, .a_r, .amplitude``).
"""

from __future__ import annotations

import math

import numpy as np

from .._crb import TargetCrb, check_known, check_noise_power
from .._reference_frame import jacobian, resolve_reference, to_reference, transform_covariance
from .._validate import as_bool, check_sampling, check_ula, finite_float, target_list

__all__ = ["bounds_from_covariance", "covariance", "crb", "fisher_information", "fisher_information_moments"]

#: Upper bound on one block of the Jacobian (bytes).
_CHUNK_BYTES = 32 * 2**20
#: Relative eigenvalue threshold of the unit-diagonal FIM (same value as dsrsic::kCrbRankTol).
_RANK_TOL = 1e-11
#: Squared null-space component above which a parameter is unidentifiable (dsrsic::kCrbNullTol).
_NULL_TOL = 1e-6

_NAMES = ("theta0_deg", "omega_e", "v_r", "a_r")


_real = finite_float


def _check_inputs(ula, sampling, targets):
    M, d, lam = check_ula(ula)
    fs, K = check_sampling(sampling)
    targets = target_list(targets, allow_empty=False)
    rows = []
    for i, t in enumerate(targets):
        if not all(hasattr(t, a) for a in (*_NAMES, "amplitude")):
            raise TypeError(f"targets[{i}]: expected Target, got {type(t).__name__}")
        th = _real(f"targets[{i}].theta0_deg", t.theta0_deg)
        if not -90.0 <= th <= 90.0:
            raise ValueError(f"targets[{i}].theta0_deg: expected a value in [-90, 90] deg, got {th!r}")
        amp = complex(t.amplitude)
        if not (math.isfinite(amp.real) and math.isfinite(amp.imag)):
            raise ValueError(f"targets[{i}].amplitude: expected a finite complex value")
        rows.append((th, _real(f"targets[{i}].omega_e", t.omega_e), _real(f"targets[{i}].v_r", t.v_r),
                     _real(f"targets[{i}].a_r", t.a_r), amp))
    return M, d, lam, fs, K, rows


def _jacobian(k0, d, m, t, rows) -> np.ndarray:
    """J for the snapshots ``t`` (all sensors ``m``): shape (M*len(t), 6P), rows ordered (m, k)."""
    mm, tt = m[:, None], t[None, :]
    cols = []
    for th_deg, om, vr, ar, alpha in rows:
        th = np.radians(th_deg)
        A = np.exp(-1j * k0 * (mm * d * (np.sin(th) + om * tt) + vr * tt + 0.5 * ar * tt**2))
        cols += [
            -1j * k0 * mm * d * np.cos(th) * alpha * A,  # d/d theta0 [rad]
            -1j * k0 * mm * d * tt * alpha * A,          # d/d omega_e
            -1j * k0 * tt * alpha * A,                   # d/d v_r
            -1j * k0 * 0.5 * tt**2 * alpha * A,          # d/d a_r
            A,                                           # d/d Re alpha
            1j * A,                                      # d/d Im alpha
        ]
    return np.stack([c.ravel() for c in cols], axis=1)


def fisher_information(ula, sampling, targets, noise_power=1.0) -> np.ndarray:
    """Full ``6P x 6P`` FIM ``2/sigma**2 Re(J^H J)``, order (theta0 [rad], omega_e, v_r, a_r, Re, Im)."""
    M, d, lam, fs, K, rows = _check_inputs(ula, sampling, targets)
    sigma2 = check_noise_power(noise_power)
    k0 = 2.0 * np.pi / lam
    n = 6 * len(rows)
    m = np.arange(M, dtype=np.float64)
    chunk = max(1, _CHUNK_BYTES // (16 * n * M))
    G = np.zeros((n, n), dtype=np.complex128)
    for k_lo in range(0, K, chunk):
        t = np.arange(k_lo, min(K, k_lo + chunk), dtype=np.float64) / fs
        J = _jacobian(k0, d, m, t, rows)
        G += J.conj().T @ J
    return 2.0 / sigma2 * G.real


def fisher_information_moments(ula, sampling, targets, noise_power=1.0) -> np.ndarray:
    """The same FIM from the moments of ``dsrsic/crb.hpp`` (exact, full rate, vectorised; used by the
    reference estimator's per-target CRB, ~10x faster than the explicit Jacobian):
    ``F[6p+c, 6q+c'] = 2/sigma**2 Re(conj(beta_pc) beta_qc' S_pq[i_c + i_c', l_c + l_c'])`` with
    ``S_pq[i][l] = sum_{m,k} m**i t_k**l conj(A_p[m,k]) A_q[m,k]`` and the column factors ``beta`` and
    monomials ``m**i_c t**l_c`` of the module docstring."""
    M, d, lam, fs, K, rows = _check_inputs(ula, sampling, targets)
    sigma2 = check_noise_power(noise_power)
    k0 = 2.0 * np.pi / lam
    P = len(rows)
    m = np.arange(M, dtype=np.float64)
    t = np.arange(K, dtype=np.float64) / fs
    Tl = t[:, None] ** np.arange(5)[None, :]          # (K, 5): t^l
    Mi = m[:, None] ** np.arange(3)[None, :]          # (M, 3): m^i
    pow_m, pow_t = (1, 1, 0, 0, 0, 0), (0, 1, 1, 2, 0, 0)
    beta, psi = [], []
    for th_deg, om, vr, ar, alpha in rows:
        th = np.radians(th_deg)
        beta.append(np.array([-1j * k0 * d * np.cos(th) * alpha, -1j * k0 * d * alpha, -1j * k0 * alpha,
                              -0.5j * k0 * alpha, 1.0, 1j]))
        psi.append(k0 * (m[:, None] * d * (np.sin(th) + om * t[None, :]) + vr * t[None, :] + 0.5 * ar * t[None, :] ** 2))
    F = np.zeros((6 * P, 6 * P))
    for p in range(P):
        for q in range(p, P):
            if p == q:
                S = np.outer(Mi.sum(axis=0), Tl.sum(axis=0)).astype(complex)
            else:
                E = np.exp(1j * (psi[p] - psi[q]))         # conj(A_p) A_q
                S = Mi.T @ (E @ Tl)                         # (3, 5)
            for c in range(6):
                for c2 in range(6):
                    f = 2.0 / sigma2 * (np.conj(beta[p][c]) * beta[q][c2]
                                        * S[pow_m[c] + pow_m[c2], pow_t[c] + pow_t[c2]]).real
                    F[6 * p + c, 6 * q + c2] = F[6 * q + c2, 6 * p + c] = f
    return F


def covariance(F: np.ndarray, known=()) -> np.ndarray:
    """Covariance bound of the FIM ``F`` (6P x 6P) with the ``known`` parameters removed: known rows and
    columns 0, unidentifiable parameters ``inf`` on the diagonal and 0 elsewhere in their row/column."""
    P = F.shape[0] // 6
    free, unident = [], []
    for p in range(P):
        for c in range(6):
            i = 6 * p + c
            if c < 4 and _NAMES[c] in known:
                continue
            (free if F[i, i] > 0.0 else unident).append(i)
    free = np.array(free, dtype=int)

    cov = np.zeros_like(F)
    if free.size:
        Fr = F[np.ix_(free, free)]
        s = 1.0 / np.sqrt(np.diag(Fr))
        C = s[:, None] * Fr * s[None, :]
        C = 0.5 * (C + C.T)
        lam, V = np.linalg.eigh(C)
        null = lam <= _RANK_TOL * lam[-1]
        if not null.any():
            Cinv = np.linalg.inv(C)
            bad = np.zeros(free.size, dtype=bool)
        else:
            Cinv = np.linalg.pinv(C, rcond=_RANK_TOL, hermitian=True)
            bad = np.sum(V[:, null] ** 2, axis=1) > _NULL_TOL
        bad |= ~(np.diag(Cinv) > 0)
        good = free[~bad]
        sg = s[~bad]
        cov[np.ix_(good, good)] = sg[:, None] * Cinv[np.ix_(~bad, ~bad)] * sg[None, :]
        unident = unident + list(free[bad])
    for i in unident:
        cov[i, :] = 0.0
        cov[:, i] = 0.0
        cov[i, i] = np.inf
    return cov


def crb(ula, sampling, targets, *, noise_power=1.0, known=(), reference_epoch=0.0, reference_element=0.0,
        return_fim=False):
    """Exact deterministic CRB, NumPy reference; same signature and outputs as :func:`dsrsic_cpp._crb.crb`.

    ``FIM = 2/sigma**2 Re(J^H J)`` with the explicit Jacobian of the module docstring; the CRB of the
    parameters not in ``known`` is the inverse of the FIM with the known rows/columns removed. At a
    reference other than ``(0, 0)`` (:mod:`dsrsic_cpp._reference_frame`) the covariance is transformed,
    ``G C G^T``, with the Jacobian ``G`` of the conversion at the given (paper-convention) targets.

    Returns
    -------
    list of TargetCrb
        Standard deviations (deg, 1/s, m/s, m/s^2) at the reference, ``0.0`` for known and ``inf`` for
        unidentifiable parameters.
    numpy.ndarray, shape (6P, 6P)
        Only with ``return_fim=True``: the full FIM (paper convention).
    """
    known = check_known(known)
    return_fim = as_bool(return_fim, "return_fim")
    M, d, lam, fs, K, rows = _check_inputs(ula, sampling, targets)
    t_ref, m_ref = resolve_reference(reference_epoch, reference_element, M, fs, K)
    F = fisher_information(ula, sampling, targets, noise_power)
    cov = covariance(F, known)
    if t_ref != 0.0 or m_ref != 0.0:
        blocks = []
        for i, row in enumerate(rows):
            try:
                to_reference(d, lam, row, t_ref, m_ref)
            except ValueError as e:
                raise ValueError(f"targets[{i}]: {e}") from None
            blocks.append(jacobian(d, lam, row, t_ref, m_ref))
        cov = transform_covariance(cov, blocks)
    bounds = bounds_from_covariance(cov, reference=(t_ref, m_ref))
    if return_fim:
        return bounds, F
    return bounds


def bounds_from_covariance(cov: np.ndarray, scale: float = 1.0, reference=(0.0, 0.0)) -> list:
    """Per-target TargetCrb from the diagonal of ``cov`` (theta in rad -> deg), std multiplied by ``scale``,
    labelled with ``reference = (t_ref, m_ref)``."""
    var = np.diag(cov)
    std = np.where(np.isfinite(var), np.sqrt(np.where(np.isfinite(var), var, 0.0)) * scale, np.inf)
    bounds = []
    for p in range(cov.shape[0] // 6):
        th, om, vr, ar = std[6 * p: 6 * p + 4]
        bounds.append(TargetCrb(theta0_deg=float(np.degrees(th)), omega_e=float(om), v_r=float(vr),
                                a_r=float(ar), reference_epoch=float(reference[0]),
                                reference_element=float(reference[1])))
    return bounds
