r"""Reporting frame of the target parameters (NumPy transcription of ``dsrsic/reference_frame.hpp``).

With ``tau = t - t_ref`` and ``mu = m - m_ref`` the SPEC phase is, identically in ``(m, t)``,

    m d (s0 + omega_e t) + v_r t + a_r t**2/2 = mu d (s_c + omega_e tau) + v_c tau + a_r tau**2/2 + phi,

    s_c = sin(theta_c) = s0 + omega_e t_ref,   v_c = v_r + a_r t_ref + m_ref d omega_e,
    phi = m_ref d (s0 + omega_e t_ref) + v_r t_ref + a_r t_ref**2/2,   alpha_c = alpha exp(-1j k0 phi),

with ``omega_e`` and ``a_r`` unchanged. ``t_ref = 0, m_ref = 0`` is the paper convention. The bound of the
converted parameters is ``G C G^T`` with the Jacobian ``G = d eta_c / d eta`` of :func:`jacobian`.

``reference_epoch`` [s] may be any finite value or ``"centre"`` (the mean sample time ``(K-1)/(2 fs)``);
``reference_element`` a sensor index in ``[0, M-1]`` (fractional allowed) or ``"centre"`` (``(M-1)/2``).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["cpi_centre", "from_reference", "jacobian", "phase_centre", "resolve_reference", "to_reference",
           "transform_covariance"]

CENTRE = "centre"


def cpi_centre(fs: float, K: int) -> float:
    """Mean sample time ``(K-1)/(2 fs)`` [s]: the epoch that makes ``sum_k (t_k - t_ref) = 0``."""
    return 0.5 * (K - 1) / fs


def phase_centre(M: int) -> float:
    """Phase centre ``(M-1)/2`` of an M-element array (a sensor index)."""
    return 0.5 * (M - 1)


def _value(x, name: str, centre: float) -> float:
    if isinstance(x, str):
        if x != CENTRE:
            raise ValueError(f"{name}: expected a number or 'centre', got {x!r}")
        return centre
    if isinstance(x, bool) or not isinstance(x, numbers.Real):
        raise TypeError(f"{name}: expected a real number or 'centre', got {type(x).__name__}")
    return float(x)


#: Largest |reference_epoch| [s] (dsrsic/reference_frame.hpp kMaxReferenceEpoch).
MAX_REFERENCE_EPOCH = 1e6


def resolve_reference(reference_epoch, reference_element, M: int, fs: float, K: int) -> tuple[float, float]:
    """(t_ref, m_ref) as floats, ``"centre"`` resolved; ValueError/TypeError naming the argument."""
    t_ref = _value(reference_epoch, "reference_epoch", cpi_centre(fs, K))
    m_ref = _value(reference_element, "reference_element", phase_centre(M))
    if not (math.isfinite(t_ref) and abs(t_ref) <= MAX_REFERENCE_EPOCH):
        raise ValueError(f"reference_epoch: expected a time [s] in [-{MAX_REFERENCE_EPOCH:g}, "
                         f"{MAX_REFERENCE_EPOCH:g}] (0 = start of the CPI), got {t_ref!r}")
    if not (math.isfinite(m_ref) and 0.0 <= m_ref <= M - 1):
        raise ValueError(f"reference_element: expected a sensor index in [0, M-1] = [0, {M - 1}] (may be "
                         f"fractional; (M-1)/2 is the phase centre), got {m_ref!r}")
    return t_ref, m_ref


def _phi(d, s0, omega_e, v_r, a_r, t_ref, m_ref):
    return m_ref * d * (s0 + omega_e * t_ref) + v_r * t_ref + 0.5 * a_r * t_ref**2


def shift(d: float, lam: float, s0: float, om: float, vr: float, ar: float, t_ref: float, m_ref: float):
    """The conversion itself, without checks, for ``s0 = sin(theta0)``: ``(sin(theta) at the reference (may
    leave [-1, 1]), v_r at the reference, amplitude factor exp(-1j k0 phi))``. Shared by :func:`to_reference`
    (which checks) and the reference estimator (which clamps)."""
    k0 = 2.0 * math.pi / lam
    phi = _phi(d, s0, om, vr, ar, t_ref, m_ref)
    return s0 + om * t_ref, vr + ar * t_ref + m_ref * d * om, complex(np.exp(-1j * k0 * phi))


def to_reference(d: float, lam: float, params, t_ref: float, m_ref: float):
    """``(theta0_deg, omega_e, v_r, a_r, alpha)`` in the paper convention -> the same at the reference.

    Raises ValueError if ``|sin(theta0) + omega_e t_ref| > 1`` (no real DOA at the reference epoch).
    """
    th, om, vr, ar, alpha = params
    sc, vc, factor = shift(d, lam, math.sin(math.radians(th)), om, vr, ar, t_ref, m_ref)
    if abs(sc) > 1.0:
        raise ValueError(f"reference_epoch: sin(theta) at the reference epoch, sin(theta0) + omega_e * "
                         f"reference_epoch = {sc!r}, leaves [-1, 1] (the drift passes endfire)")
    return math.degrees(math.asin(sc)), om, vc, ar, complex(alpha) * factor


def from_reference(d: float, lam: float, params, t_ref: float, m_ref: float):
    """Inverse of :func:`to_reference`; ValueError if ``|sin(theta_c) - omega_e t_ref| > 1``."""
    th, om, vc, ar, alpha_c = params
    s0 = math.sin(math.radians(th)) - om * t_ref
    if abs(s0) > 1.0:
        raise ValueError(f"reference_epoch: sin(theta0) at t = 0, sin(theta_c) - omega_e * reference_epoch = "
                         f"{s0!r}, leaves [-1, 1] (the drift passes endfire)")
    vr = vc - ar * t_ref - m_ref * d * om
    k0 = 2.0 * math.pi / lam
    phi = _phi(d, s0, om, vr, ar, t_ref, m_ref)
    return (math.degrees(math.asin(s0)), om, vr, ar, complex(alpha_c) * complex(np.exp(1j * k0 * phi)))


def jacobian(d: float, lam: float, params, t_ref: float, m_ref: float) -> np.ndarray:
    """``G = d eta_c / d eta`` (6 x 6), order ``(theta [rad], omega_e, v_r, a_r, Re alpha, Im alpha)``."""
    th_deg, om, vr, ar, alpha = params
    th = math.radians(th_deg)
    s0, c0 = math.sin(th), math.cos(th)
    sc = s0 + om * t_ref
    cc = math.sqrt(max(0.0, 1.0 - sc * sc))
    k0 = 2.0 * math.pi / lam
    rot = complex(np.exp(-1j * k0 * _phi(d, s0, om, vr, ar, t_ref, m_ref)))
    ac = complex(alpha) * rot
    G = np.zeros((6, 6))
    G[0, 0] = c0 / cc if cc > 0 else np.inf
    G[0, 1] = t_ref / cc if cc > 0 else (np.inf if t_ref != 0 else 0.0)
    G[1, 1] = 1.0
    G[2, 1:4] = (m_ref * d, 1.0, t_ref)
    G[3, 3] = 1.0
    dphi = (m_ref * d * c0, m_ref * d * t_ref, t_ref, 0.5 * t_ref**2)
    for c in range(4):
        g = -1j * k0 * dphi[c] * ac
        G[4, c], G[5, c] = g.real, g.imag
    G[4, 4], G[5, 4] = rot.real, rot.imag
    G[4, 5], G[5, 5] = (1j * rot).real, (1j * rot).imag
    return G


def transform_covariance(cov: np.ndarray, blocks) -> np.ndarray:
    """``G C G^T`` for block-diagonal G; inputs with +inf variance, or infinite G entries, make every output
    that depends on them +inf (0 off the diagonal), like ``dsrsic::detail::transform_covariance``."""
    n = cov.shape[0]
    G = np.zeros((n, n))
    for p, B in enumerate(blocks):
        G[6 * p:6 * p + 6, 6 * p:6 * p + 6] = B
    bad_in = ~np.isfinite(np.diag(cov))
    C = cov.copy()
    C[bad_in, :] = 0.0
    C[:, bad_in] = 0.0
    nz = G != 0.0
    bad_out = np.any(nz & (~np.isfinite(G) | bad_in[None, :]), axis=1)
    G[bad_out, :] = 0.0
    out = G @ C @ G.T
    out[bad_out, :] = 0.0
    out[:, bad_out] = 0.0
    out[bad_out, bad_out] = np.inf
    return out
